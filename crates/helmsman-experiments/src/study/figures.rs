//! The figures a study draws beside its verdict (`figures = [...]` in the study file):
//! training curves (thesis Fig. 24), the rudder (Figs. 25–26) and the cross-track error
//! (Fig. 27), with their tables in `figures.md`.
//!
//! They are drawn from the plan, the grid and the verdicts, like the rest of the
//! report. Training curves read each run's training log. The rudder and cross-track
//! figures need whole trajectories, which the grid does not keep: the thesis-start run of
//! each row drawn (the cell's best baseline, and the first seed of each arm) is run
//! again, and must give the score the grid holds for it bit for bit, so that a figure
//! never shows another run than the one scored.

use helmsman_env::EvalResult;
use helmsman_plot::{Figure, Panel, Series};
use std::fmt::Write as _;

use super::evaluate::{Grid, baseline};
use super::file::FigureKind;
use super::plan::{Plan, RowKind};
use super::score::{Controller, Set, run_each, thesis_episode};
use super::verdict::CellVerdict;
use crate::error::{Error, Result};
use crate::evaluation::suite::RunScore;
use crate::report::{Table, figures};
use crate::vessels;

/// Half-height of the zoomed cross-track panel, m.
const ZOOM_BAND: f64 = 25.0;
/// Episodes of the moving average of a training curve.
const SMOOTHING: usize = 10;

/// One file of the figures: its name in the results folder and its text.
pub type FigureFile = (String, String);

/// A thesis-start run drawn in a figure.
struct Shown {
    /// Index into the plan's cells.
    cell: usize,
    /// Row name (with the seed for a learned row).
    label: String,
    /// The run.
    result: EvalResult,
}

/// The figure files of a study (none when it asks for no figure): `figures.md` first,
/// then each figure's files.
///
/// # Errors
/// A run without a training log, a controller that cannot be built, a thesis-start
/// run that does not give its score again, or a figure that cannot be drawn.
pub fn files(plan: &Plan, grid: &Grid, v: &[CellVerdict]) -> Result<Vec<FigureFile>> {
    if plan.figures.is_empty() {
        return Ok(Vec::new());
    }
    let replayed = plan
        .figures
        .iter()
        .any(|f| *f != FigureKind::TrainingCurves);
    let mut md = format!(
        "# {}: figures\n\n{}\n\nStudy digest `{}`.{}\n\n",
        plan.name,
        plan.question,
        plan.digest,
        if replayed {
            " The runs drawn are the thesis's single start of each cell: the cell's best baseline and the first seed of each arm."
        } else {
            ""
        }
    );
    let shown = if replayed {
        shown_runs(plan, grid, v)?
    } else {
        Vec::new()
    };
    let mut out = Vec::new();
    for f in &plan.figures {
        match f {
            FigureKind::TrainingCurves => training_curves(plan, &mut md, &mut out)?,
            FigureKind::Rudder => rudder(plan, &shown, &mut md, &mut out)?,
            FigureKind::CrossTrack => cross_track(plan, &shown, &mut md, &mut out)?,
        }
    }
    out.insert(0, ("figures.md".into(), md));
    Ok(out)
}

/// The thesis-start runs drawn, cell by cell: the cell's best baseline, then the first
/// seed of each arm, each run again and checked against its score in the grid.
fn shown_runs(plan: &Plan, grid: &Grid, v: &[CellVerdict]) -> Result<Vec<Shown>> {
    let mut shown = Vec::new();
    for (ci, cell) in plan.cells.iter().enumerate() {
        let res = &grid.cells[ci];
        let episode = [thesis_episode(cell)];
        for (ri, row) in plan.rows.iter().enumerate() {
            let (controller, label, scored) = match &row.kind {
                RowKind::Learned(arm) => {
                    let Some(job) = plan.runs_of(ci, *arm).next() else {
                        continue;
                    };
                    let scored = res.rows[ri].iter().find(|r| r.seed == Some(job.seed));
                    (
                        Controller::Learned(job),
                        format!("{} (seed {})", row.name, job.seed),
                        scored,
                    )
                }
                _ if super::verdict::of_cell(v, cell)
                    .is_some_and(|c| c.best_baseline == row.name) =>
                {
                    let Some(ap) = baseline(row, cell, &res.tuning)? else {
                        continue;
                    };
                    (
                        Controller::Classical(ap),
                        row.name.clone(),
                        res.rows[ri].first(),
                    )
                }
                _ => continue,
            };
            let result = run_each(plan, cell, &controller, Set::ThesisStart, &episode, |r| r)?
                .pop()
                .ok_or_else(|| replay_error(plan, &cell.title, &label, "no run"))?;
            let again = RunScore::from(&result.metrics);
            if scored.map(|s| s.thesis) != Some(again) {
                let why = format!(
                    "run again it scored {}, the grid holds {:?}: the figure would show another run than the one scored",
                    again.reward,
                    scored.map(|s| s.thesis.reward)
                );
                return Err(replay_error(plan, &cell.title, &label, &why));
            }
            shown.push(Shown {
                cell: ci,
                label,
                result,
            });
        }
    }
    Ok(shown)
}

fn replay_error(plan: &Plan, cell: &str, label: &str, why: &str) -> Error {
    Error::Report {
        dir: plan.out.clone(),
        reason: format!("the thesis-start run of {label} in {cell}: {why}"),
    }
}

/// An SVG file of a figure.
fn svg(fig: &Figure, name: &str) -> Result<FigureFile> {
    let text = fig.to_svg(name).map_err(|source| Error::Plot {
        path: name.into(),
        source,
    })?;
    Ok((name.to_owned(), text))
}

/// Mean return over the last 20 % of episodes of the smoothed mean curve, and the first
/// episode whose smoothed mean return reaches half of the best smoothed value (`None`
/// where the best is not positive).
#[must_use]
pub fn curve_summary(curves: &[Vec<f64>]) -> (Option<f64>, Option<f64>) {
    let (m, _) = figures::mean_std(curves, SMOOTHING);
    let tail = (m.len() / 5).max(1);
    let last = (!m.is_empty()).then(|| m[m.len() - tail..].iter().sum::<f64>() / tail as f64);
    let best = m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reach = if best > 0.0 {
        m.iter().position(|&x| x >= 0.5 * best).map(|e| e as f64)
    } else {
        None
    };
    (last, reach)
}

/// A table of one value per row label and cell.
fn cell_table(plan: &Plan, title: &str, rows: Vec<(String, Vec<Option<f64>>)>) -> Table {
    Table {
        title: title.into(),
        columns: plan.cells.iter().map(|c| c.title.clone()).collect(),
        rows,
        decimals: 0,
        mark_best: true,
        ..Table::default()
    }
}

/// Fig. 24: every DDPG arm's return per training episode, one panel per cell.
fn training_curves(plan: &Plan, md: &mut String, out: &mut Vec<FigureFile>) -> Result<()> {
    let mut csv = String::from("cell,arm,seed,episode,return\n");
    let mut panels: Vec<Panel> = plan
        .cells
        .iter()
        .map(|c| Panel::new(&c.title, "episode [-]", "return per episode [-]"))
        .collect();
    let (mut finals, mut reach) = (Vec::new(), Vec::new());
    for (ai, arm) in plan.arms.iter().enumerate() {
        let (mut f, mut r) = (Vec::new(), Vec::new());
        for (ci, cell) in plan.cells.iter().enumerate() {
            let mut curves = Vec::new();
            for job in plan.runs_of(ci, ai) {
                let c = job.spec.dir.returns()?;
                for (e, x) in c.iter().enumerate() {
                    let _ = writeln!(csv, "{},{},{},{e},{x:?}", cell.slug, arm.name, job.seed);
                }
                curves.push(c);
            }
            let (last, first) = curve_summary(&curves);
            f.push(last);
            r.push(first);
            let label = format!("{} (mean ± sd of {} seeds)", arm.name, curves.len());
            panels[ci] = figures::with_curve(panels[ci].clone(), &label, &curves, ai, true);
        }
        finals.push((arm.name.clone(), f));
        reach.push((arm.name.clone(), r));
    }
    let fig = Figure::new(panels).caption(&format!(
        "Training return per episode, moving average of {SMOOTHING} episodes (thesis Fig. 24; {})",
        plan.name
    ));
    out.push(svg(&fig, "plots/training.svg")?);
    out.push(("training.csv".into(), csv));
    md.push_str("## Training curves (thesis Fig. 24)\n\n");
    md.push_str(
        &cell_table(
            plan,
            "Mean return over the last 20 % of episodes (higher is better)",
            finals,
        )
        .markdown(),
    );
    md.push('\n');
    let mut t = cell_table(
        plan,
        "First episode whose smoothed return reaches half of the best (lower is faster)",
        reach,
    );
    t.lower_is_better = true;
    md.push_str(&t.markdown());
    md.push_str("\nFigure: `plots/training.svg`; per-episode returns: `training.csv`.\n\n");
    Ok(())
}

/// A metric of the shown runs, one row per label, one column per cell.
fn shown_table(
    plan: &Plan,
    shown: &[Shown],
    title: &str,
    decimals: usize,
    lower_is_better: bool,
    value: fn(&EvalResult) -> Option<f64>,
) -> String {
    let mut rows: Vec<(String, Vec<Option<f64>>)> = Vec::new();
    for s in shown {
        let i = match rows.iter().position(|(l, _)| *l == s.label) {
            Some(i) => i,
            None => {
                rows.push((s.label.clone(), vec![None; plan.cells.len()]));
                rows.len() - 1
            }
        };
        rows[i].1[s.cell] = value(&s.result);
    }
    let mut t = cell_table(plan, title, rows);
    t.decimals = decimals;
    t.lower_is_better = lower_is_better;
    t.markdown()
}

/// Figs. 25–26: rudder angle and command of each shown run, one panel each.
fn rudder(plan: &Plan, shown: &[Shown], md: &mut String, out: &mut Vec<FigureFile>) -> Result<()> {
    let panels: Vec<Panel> = shown
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let cell = &plan.cells[s.cell];
            let sign = vessels::rudder_display_sign(cell.vessel);
            let t = figures::column(&s.result, |p| p.t);
            let d: Vec<f64> = figures::column(&s.result, |p| p.delta.to_degrees())
                .into_iter()
                .map(|x| sign * x)
                .collect();
            let dc = figures::column(&s.result, |p| p.delta_c.to_degrees());
            Panel::new(
                &format!("{} — {}", cell.title, s.label),
                "time [s]",
                "rudder [deg]",
            )
            .with(Series::line("rudder angle δ", &t, &d).color(2 * i))
            .with(Series::dashed("command δ_c", &t, &dc).color(2 * i + 1))
        })
        .collect();
    let per_cell = shown.len().div_ceil(plan.cells.len().max(1)).max(1);
    let fig = Figure::new(panels).columns(per_cell).caption(&format!(
        "Rudder angle δ and command δ_c on the thesis's start (thesis Figs. 25–26; δ in the command's sign convention; {})",
        plan.name
    ));
    out.push(svg(&fig, "plots/rudder.svg")?);
    md.push_str("## Rudder on the thesis's start (thesis Figs. 25–26)\n\n");
    let tables = [
        shown_table(
            plan,
            shown,
            "Rudder travel Σ|δ̇|·dt [deg] (lower is smoother)",
            0,
            true,
            |r| Some(r.metrics.rudder_travel.to_degrees()),
        ),
        shown_table(
            plan,
            shown,
            "Time with the rudder hard over (|δ| ≥ 98 % of its limit) [%]",
            0,
            true,
            |r| Some(100.0 * r.metrics.rudder_saturated_fraction),
        ),
        shown_table(
            plan,
            shown,
            "Cumulative Gaussian reward (higher is better)",
            0,
            false,
            |r| Some(r.metrics.cumulative_gaussian_reward),
        ),
        shown_table(plan, shown, "Mean |y_e| [m]", 1, true, |r| {
            Some(r.metrics.mean_abs_cross_track)
        }),
    ];
    for t in tables {
        md.push_str(&t);
        md.push('\n');
    }
    md.push_str("Figure: `plots/rudder.svg`.\n\n");
    Ok(())
}

/// Fig. 27: the cross-track error of each shown run, per cell whole and zoomed.
fn cross_track(
    plan: &Plan,
    shown: &[Shown],
    md: &mut String,
    out: &mut Vec<FigureFile>,
) -> Result<()> {
    let mut panels = Vec::new();
    for (ci, cell) in plan.cells.iter().enumerate() {
        let mut whole = Panel::new(&cell.title, "time [s]", "y_e [m]");
        let mut zoom = Panel::new(
            &format!(
                "{} — zoom: |y_e| ≤ {ZOOM_BAND} m (steady-state error)",
                cell.title
            ),
            "time [s]",
            "y_e [m]",
        )
        .y_range(-ZOOM_BAND, ZOOM_BAND);
        for (i, s) in shown.iter().filter(|s| s.cell == ci).enumerate() {
            let t = figures::column(&s.result, |p| p.t);
            let y = figures::column(&s.result, |p| p.y_e);
            whole = whole.with(Series::line(&s.label, &t, &y).color(i));
            zoom = zoom.with(Series::line(&s.label, &t, &y).color(i));
        }
        panels.push(whole);
        panels.push(zoom);
    }
    let fig = Figure::new(panels).columns(2).caption(&format!(
        "Cross-track error on the thesis's start (thesis Fig. 27; {})",
        plan.name
    ));
    out.push(svg(&fig, "plots/cross-track.svg")?);
    md.push_str("## Cross-track error on the thesis's start (thesis Fig. 27)\n\n");
    let tables = [
        shown_table(plan, shown, "Final |y_e| [m]", 2, true, |r| {
            Some(r.metrics.final_abs_cross_track)
        }),
        shown_table(plan, shown, "Mean |y_e| [m]", 1, true, |r| {
            Some(r.metrics.mean_abs_cross_track)
        }),
        shown_table(
            plan,
            shown,
            "Time until |y_e| stays within 10 m [s] (– : never)",
            0,
            true,
            |r| r.metrics.settle_time,
        ),
    ];
    for t in tables {
        md.push_str(&t);
        md.push('\n');
    }
    md.push_str("Figure: `plots/cross-track.svg`.\n\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_summary_is_the_tail_mean_and_the_first_half_of_the_best() {
        // One seed, 10 episodes rising 0, 10, …, 90: the 10-episode moving average at
        // episode i is 5·i; the best is 45 (episode 9), half of it first reached at 5.
        let c: Vec<f64> = (0..10).map(|i| 10.0 * f64::from(i)).collect();
        let (last, reach) = curve_summary(&[c]);
        // The last 20 % is the last 2 episodes: (40 + 45) / 2.
        assert_eq!(last, Some(42.5));
        assert_eq!(reach, Some(5.0));
        // Never above zero: no episode reaches half of the best.
        assert_eq!(curve_summary(&[vec![-1.0, -2.0]]).1, None);
        assert_eq!(curve_summary(&[]), (None, None));
    }
}
