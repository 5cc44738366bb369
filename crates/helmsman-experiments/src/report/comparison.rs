//! The reports of the comparison experiments (`training`, Fig. 24; `rudder-penalty`,
//! Figs. 25–26; `convergence`, Fig. 27): arms compared on their training curves, their
//! rudder activity or their cross-track error.

use helmsman_env::{EvalResult, VesselKind};
use helmsman_plot::{Figure, Panel, Series};
use std::fmt::Write as _;
use std::path::Path;

use super::{Metric, Table, figures, metric_table, write_text};
use crate::config::ExperimentConfig;
use crate::error::Result;
use crate::evaluation::MetricsGrid;
use crate::plan::Job;
use crate::vessels;

/// Half-height of the zoomed cross-track panel of the convergence figure, m.
const ZOOM_BAND: f64 = 25.0;

/// The returns of every run of one vessel and arm, seed by seed.
fn arm_curves(jobs: &[Job], vessel: VesselKind, arm: usize) -> Result<Vec<(u64, Vec<f64>)>> {
    jobs.iter()
        .filter(|j| j.vessel == vessel && j.setup == arm)
        .map(|j| Ok((j.seed, j.spec.dir.returns()?)))
        .collect()
}

/// Mean return over the last 20 % of episodes of the smoothed mean curve, and the first
/// episode whose smoothed mean return reaches half of the best smoothed value.
fn curve_summary(curves: &[Vec<f64>]) -> (Option<f64>, Option<f64>) {
    let (m, _) = figures::mean_std(curves, 10);
    let tail = (m.len() / 5).max(1);
    let last = (!m.is_empty()).then(|| m[m.len() - tail..].iter().sum::<f64>() / tail as f64);
    let best = m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reach = if best > 0.0 {
        m.iter().position(|&v| v >= 0.5 * best).map(|e| e as f64)
    } else {
        None
    };
    (last, reach)
}

/// `training`: the curves figure, `training.csv` and the two summary tables.
///
/// # Errors
/// A run without a training log, or a file that cannot be written.
pub fn training_outputs(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    out: &Path,
    md: &mut String,
) -> Result<()> {
    let columns: Vec<String> = cfg
        .vessels
        .iter()
        .map(|&v| vessels::title(v).to_owned())
        .collect();
    let (mut final_rows, mut reach_rows) = (Vec::new(), Vec::new());
    let mut csv = String::from("vessel,arm,seed,episode,return\n");
    let mut panels: Vec<Panel> = cfg
        .vessels
        .iter()
        .map(|&v| Panel::new(vessels::title(v), "episode [-]", "return per episode [-]"))
        .collect();
    for (ai, arm) in cfg.arms.iter().enumerate() {
        let (mut finals, mut reach) = (Vec::new(), Vec::new());
        for (vi, &vessel) in cfg.vessels.iter().enumerate() {
            let runs = arm_curves(jobs, vessel, ai)?;
            for (seed, c) in &runs {
                for (e, v) in c.iter().enumerate() {
                    let _ = writeln!(csv, "{},{},{seed},{e},{v}", vessel.name(), arm.name);
                }
            }
            let curves: Vec<Vec<f64>> = runs.into_iter().map(|(_, c)| c).collect();
            let (last, first) = curve_summary(&curves);
            finals.push(last);
            reach.push(first);
            let label = format!("{} (mean ± sd of {} seeds)", arm.name, curves.len());
            panels[vi] = figures::with_curve(panels[vi].clone(), &label, &curves, ai, true);
        }
        final_rows.push((arm.name.clone(), finals));
        reach_rows.push((arm.name.clone(), reach));
    }
    let fig = Figure::new(panels)
        .caption("Training return per episode, moving average of 10 episodes (thesis Fig. 24)");
    figures::write_svg(&fig, &out.join("plots").join("training.svg"))?;
    write_text(&out.join("training.csv"), &csv)?;
    let table = |title: &str, rows, lower| Table {
        title: title.into(),
        groups: Vec::new(),
        columns: columns.clone(),
        rows,
        spread: Vec::new(),
        decimals: 0,
        mark_best: true,
        lower_is_better: lower,
    };
    md.push_str(
        &table(
            "Mean return over the last 20 % of episodes (higher is better)",
            final_rows,
            false,
        )
        .markdown(),
    );
    md.push('\n');
    md.push_str(
        &table(
            "First episode whose smoothed return reaches half of the best (lower is faster)",
            reach_rows,
            true,
        )
        .markdown(),
    );
    md.push_str("\nFigure: `plots/training.svg`; per-episode returns: `training.csv`.\n");
    Ok(())
}

/// Which figure an evaluated comparison draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalFigure {
    /// Rudder angle and command, one panel per shown run (Figs. 25–26).
    Rudder,
    /// Cross-track error, whole run and zoomed, per vessel (Fig. 27).
    CrossTrack,
}

/// The panels of one vessel's shown runs.
pub fn vessel_panels(
    kind: EvalFigure,
    vessel: VesselKind,
    shown: &[(String, EvalResult)],
) -> Vec<Panel> {
    let title = vessels::title(vessel);
    match kind {
        EvalFigure::Rudder => {
            let sign = vessels::rudder_display_sign(vessel);
            shown
                .iter()
                .enumerate()
                .map(|(i, (label, res))| {
                    let t = figures::column(res, |p| p.t);
                    let d: Vec<f64> = figures::column(res, |p| p.delta.to_degrees())
                        .into_iter()
                        .map(|x| sign * x)
                        .collect();
                    let dc = figures::column(res, |p| p.delta_c.to_degrees());
                    Panel::new(&format!("{title} — {label}"), "time [s]", "rudder [deg]")
                        .with(Series::line("rudder angle δ", &t, &d).color(2 * i))
                        .with(Series::dashed("command δ_c", &t, &dc).color(2 * i + 1))
                })
                .collect()
        }
        EvalFigure::CrossTrack => {
            // The whole run, and a zoom on the band around the path where a
            // steady-state error shows (thesis Fig. 27 is about that band).
            let mut p = Panel::new(title, "time [s]", "y_e [m]");
            let mut zoom = Panel::new(
                &format!("{title} — zoom: |y_e| ≤ {ZOOM_BAND} m (steady-state error)"),
                "time [s]",
                "y_e [m]",
            )
            .y_range(-ZOOM_BAND, ZOOM_BAND);
            for (i, (label, res)) in shown.iter().enumerate() {
                let t = figures::column(res, |p| p.t);
                let y = figures::column(res, |p| p.y_e);
                p = p.with(Series::line(label, &t, &y).color(i));
                zoom = zoom.with(Series::line(label, &t, &y).color(i));
            }
            vec![p, zoom]
        }
    }
}

/// The metrics of an evaluated comparison, in the order of its summary.
fn eval_metrics(kind: EvalFigure) -> Vec<Metric> {
    let m = |title, decimals, lower_is_better, value| Metric {
        key: "",
        title,
        decimals,
        lower_is_better,
        value,
    };
    let common = [
        m(
            "Cumulative Gaussian reward (higher is better)",
            0,
            false,
            |m| Some(m.cumulative_gaussian_reward),
        ),
        m("Final |y_e| [m]", 2, true, |m| {
            Some(m.final_abs_cross_track)
        }),
        m("Mean |y_e| [m]", 1, true, |m| Some(m.mean_abs_cross_track)),
    ];
    match kind {
        EvalFigure::Rudder => {
            let mut v = vec![
                m(
                    "Rudder travel Σ|δ̇|·dt [deg] (lower is smoother)",
                    0,
                    true,
                    |m| Some(m.rudder_travel.to_degrees()),
                ),
                m(
                    "Time with the rudder hard over (|δ| ≥ 98 % of its limit) [%]",
                    0,
                    true,
                    |m| Some(100.0 * m.rudder_saturated_fraction),
                ),
            ];
            v.extend(common);
            v.push(m("Evaluation run length [s]", 0, false, |m| {
                Some(m.duration)
            }));
            v
        }
        EvalFigure::CrossTrack => {
            let mut v = common.to_vec();
            v.push(m(
                "Time until |y_e| stays within 10 m [s] (– : never)",
                0,
                true,
                |m| m.settle_time,
            ));
            v
        }
    }
}

/// An evaluated comparison's figure (from `panels`) and tables (from `grid`).
///
/// # Errors
/// The figure cannot be written.
pub fn eval_outputs(
    kind: EvalFigure,
    name: &str,
    cfg: &ExperimentConfig,
    grid: &MetricsGrid,
    panels: Vec<Panel>,
    out: &Path,
    md: &mut String,
) -> Result<()> {
    let (caption, file, cols) = match kind {
        EvalFigure::Rudder => (
            "Rudder angle δ and command δ_c with and without the rudder-rate penalty (thesis Figs. 25–26); δ shown in the command's sign convention",
            "rudder.svg",
            cfg.arms.len().max(1),
        ),
        EvalFigure::CrossTrack => (
            "Cross-track error on the straight-line path (thesis Fig. 27)",
            "cross-track.svg",
            2,
        ),
    };
    let fig = Figure::new(panels)
        .columns(cols)
        .caption(&format!("{caption} ({name})"));
    figures::write_svg(&fig, &out.join("plots").join(file))?;
    let columns: Vec<String> = cfg
        .vessels
        .iter()
        .map(|&v| vessels::title(v).to_owned())
        .collect();
    for metric in eval_metrics(kind) {
        md.push_str(&metric_table(grid, &metric, &[], &columns).markdown());
        md.push('\n');
    }
    let _ = writeln!(md, "Figure: `plots/{file}`; trajectories: `eval/`.");
    Ok(())
}
