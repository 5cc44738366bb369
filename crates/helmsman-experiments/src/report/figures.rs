//! Figures: the benchmark path, several controllers on one scenario, and training curves
//! (mean ± sd over seeds).

use helmsman_env::{EnvConfig, EvalResult, PathConfig, PathFollowingEnv, TrajectorySample};
use helmsman_plot::{Figure, Panel, Series};
use std::path::Path;

use crate::error::{Error, Result};

/// Writes a figure as SVG.
///
/// # Errors
/// [`Error::Plot`].
pub fn write_svg(fig: &Figure, path: &Path) -> Result<()> {
    fig.write_svg(path).map_err(|source| Error::Plot {
        path: path.to_path_buf(),
        source,
    })
}

/// Samples a path for drawing: `(east, north)`.
///
/// # Errors
/// [`Error::Env`] for a path that cannot be built.
pub fn path_polyline(path: &PathConfig) -> Result<(Vec<f64>, Vec<f64>)> {
    let env = PathFollowingEnv::new(EnvConfig {
        path: path.clone(),
        ..EnvConfig::default()
    })
    .map_err(|source| Error::Env {
        path: "(benchmark path)".into(),
        source: Box::new(source),
    })?;
    let p = env.geometry().path();
    let (lo, hi) = p.range();
    let n = 800;
    let (mut east, mut north) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
    for i in 0..=n {
        let w = lo + (hi - lo) * i as f64 / n as f64;
        let pt = p.eval(w);
        north.push(pt.position[0]);
        east.push(pt.position[1]);
    }
    Ok((east, north))
}

/// One column of a trajectory.
#[must_use]
pub fn column(r: &EvalResult, f: fn(&TrajectorySample) -> f64) -> Vec<f64> {
    r.trajectory.iter().map(f).collect()
}

/// Figure of several controllers on one scenario: the path followed, the cross-track
/// error over time and the rudder angle with its command.
#[must_use]
pub fn comparison_figure(
    title: &str,
    path: &(Vec<f64>, Vec<f64>),
    runs: &[(String, EvalResult)],
    rudder_sign: f64,
) -> Figure {
    let mut map = Panel::new("Path followed", "east [m]", "north [m]")
        .equal_aspect()
        .with(Series::dashed("desired path", &path.0, &path.1).color(7));
    let mut ye = Panel::new("Cross-track error", "time [s]", "y_e [m]");
    let mut rudder = Panel::new(
        "Rudder angle (solid) and command (dashed)",
        "time [s]",
        "rudder [deg]",
    );
    for (i, (name, r)) in runs.iter().enumerate() {
        let t = column(r, |p| p.t);
        let delta: Vec<f64> = column(r, |p| p.delta.to_degrees())
            .iter()
            .map(|d| rudder_sign * d)
            .collect();
        map = map.with(Series::line(name, &column(r, |p| p.y), &column(r, |p| p.x)).color(i));
        ye = ye.with(Series::line(name, &t, &column(r, |p| p.y_e)).color(i));
        rudder = rudder
            .with(Series::line(name, &t, &delta).color(i))
            .with(Series::dashed("", &t, &column(r, |p| p.delta_c.to_degrees())).color(i));
    }
    Figure::new(vec![map, ye, rudder])
        .panel_size(900, 420)
        .caption(title)
}

/// Mean and standard deviation over runs of per-episode returns (shortest run length),
/// smoothed by a trailing moving average of `window` episodes.
///
/// ```
/// use helmsman_experiments::report::figures::mean_std;
/// let (m, s) = mean_std(&[vec![0.0, 2.0, 4.0], vec![2.0, 2.0]], 1);
/// assert_eq!((m, s), (vec![1.0, 2.0], vec![1.0, 0.0]));
/// ```
#[must_use]
pub fn mean_std(curves: &[Vec<f64>], window: usize) -> (Vec<f64>, Vec<f64>) {
    let n = curves.iter().map(Vec::len).min().unwrap_or(0);
    let smooth: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| {
            (0..n)
                .map(|i| {
                    let lo = (i + 1).saturating_sub(window.max(1));
                    c[lo..=i].iter().sum::<f64>() / (i + 1 - lo) as f64
                })
                .collect()
        })
        .collect();
    let k = smooth.len().max(1) as f64;
    let mean: Vec<f64> = (0..n)
        .map(|i| smooth.iter().map(|c| c[i]).sum::<f64>() / k)
        .collect();
    let std: Vec<f64> = (0..n)
        .map(|i| (smooth.iter().map(|c| (c[i] - mean[i]).powi(2)).sum::<f64>() / k).sqrt())
        .collect();
    (mean, std)
}

/// Adds a training curve to a panel: the mean over `curves` (moving average of 10
/// episodes) and, with `band`, the ± sd band around it.
#[must_use]
pub fn with_curve(
    panel: Panel,
    label: &str,
    curves: &[Vec<f64>],
    color: usize,
    band: bool,
) -> Panel {
    let (m, s) = mean_std(curves, 10);
    let x: Vec<f64> = (0..m.len()).map(|i| i as f64).collect();
    let panel = if band {
        let lo: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a - b).collect();
        let hi: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a + b).collect();
        panel.with(Series::band("", &x, &lo, &hi).color(color))
    } else {
        panel
    };
    panel.with(Series::line(label, &x, &m).color(color))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_of_two_runs() {
        let (m, s) = mean_std(&[vec![0.0, 2.0, 4.0], vec![2.0, 2.0]], 1);
        assert_eq!(m, vec![1.0, 2.0]);
        assert_eq!(s, vec![1.0, 0.0]);
        let (m, _) = mean_std(&[vec![0.0, 2.0, 4.0]], 2);
        assert_eq!(m, vec![0.0, 1.0, 3.0]);
    }
}
