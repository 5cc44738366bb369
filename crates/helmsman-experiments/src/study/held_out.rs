//! Generalisation beside the verdict: each cell's chosen arm (every seed) and its best
//! baseline scored on the cell's held-out paths ([`super::plan::held_out_paths`]), paths
//! of the benchmark path's family that no controller was fitted, tuned or selected on.
//!
//! This stage runs after the verdicts, reads them only to know which two rows to score,
//! and writes nothing the verdict reads: whatever it finds, the verdict is the same.

use super::evaluate::{Grid, baseline};
use super::plan::{HELD_OUT_SEED, Plan, RowKind};
use super::progress::Phase;
use super::score::{Controller, Episode, run_on};
use super::stats::{bootstrap_interval, probability_of_improvement};
use super::verdict::CellVerdict;
use crate::error::Result;
use crate::evaluation::suite::{RunScore, draw_starts};
use crate::evaluation::verdict::Interval;

/// The held-out runs of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOutCell {
    /// The chosen arm's row (index into the plan's rows).
    pub learned_row: usize,
    /// The best baseline's row.
    pub baseline_row: usize,
    /// Per seed of the arm: its seed and its runs, path by path (start `j` of path `k`
    /// at `k · starts + j`).
    pub learned: Vec<(u64, Vec<RunScore>)>,
    /// The baseline's runs, in the same order.
    pub baseline: Vec<RunScore>,
    /// Their comparison (`None` without held-out paths).
    pub summary: Option<HeldOutSummary>,
}

/// The comparison of the chosen arm with the baseline on the held-out paths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldOutSummary {
    /// Mean score of the arm over seeds, paths and starts.
    pub learned_mean: f64,
    /// Mean score of the baseline.
    pub baseline_mean: f64,
    /// Mean paired difference with its 95 % stratified-bootstrap interval (strata: seeds).
    pub diff: Interval,
    /// Share of paired differences above zero (ties half).
    pub p_improve: f64,
    /// `diff.mean / |baseline_mean|`.
    pub gain: f64,
    /// Mean |y_e| of the arm and of the baseline, m.
    pub mean_abs_ye_m: (f64, f64),
}

/// The episodes of a cell's held-out paths: per path, its starts in the cell's current.
///
/// # Errors
/// An environment that cannot be built on a held-out path, or a failed reset.
pub fn episodes(plan: &Plan, ci: usize) -> Result<Vec<Vec<Episode>>> {
    let cell = &plan.cells[ci];
    cell.held_out
        .iter()
        .enumerate()
        .map(|(k, path)| {
            let seed = HELD_OUT_SEED + ((k as u64 + 1) << 16);
            Ok(draw_starts(&cell.fitting, path, plan.sets.held_out, seed)?
                .into_iter()
                .map(|start| Episode {
                    start,
                    current: cell.current,
                })
                .collect())
        })
        .collect()
}

/// The controllers [`score_cell`] runs: the arm's seeds and the baseline.
#[must_use]
pub fn controllers(plan: &Plan, ci: usize, v: &CellVerdict) -> u64 {
    let arm = plan
        .rows
        .iter()
        .find(|r| r.name == v.chosen_arm)
        .and_then(|r| match r.kind {
            RowKind::Learned(a) => Some(a),
            _ => None,
        });
    arm.map_or(0, |a| plan.runs_of(ci, a).count() as u64 + 1)
}

/// Scores cell `ci`'s chosen arm and best baseline (named by its verdict) on its held-out
/// paths; `None` when the cell has none or its verdict names no such rows.
///
/// # Errors
/// A controller that cannot be built, a failed run, or an interruption.
pub fn score_cell(
    plan: &Plan,
    grid: &Grid,
    ci: usize,
    v: &CellVerdict,
    progress: &Phase,
) -> Result<Option<HeldOutCell>> {
    let cell = &plan.cells[ci];
    let row_of = |name: &str| plan.rows.iter().position(|r| r.name == name);
    let (Some(lr), Some(br)) = (row_of(&v.chosen_arm), row_of(&v.best_baseline)) else {
        return Ok(None);
    };
    let (RowKind::Learned(arm), false) = (&plan.rows[lr].kind, cell.held_out.is_empty()) else {
        return Ok(None);
    };
    let Some(ap) = baseline(&plan.rows[br], cell, &grid.cells[ci].tuning)? else {
        return Ok(None);
    };
    let eps = episodes(plan, ci)?;
    let groups: Vec<_> = cell
        .held_out
        .iter()
        .zip(&eps)
        .map(|(p, e)| (p, e.as_slice()))
        .collect();
    let limit = plan.episodes.report_time_limit;
    let keep = |r: helmsman_env::EvalResult| RunScore::from(&r.metrics);
    let base: Vec<RunScore> =
        run_on(plan, cell, &Controller::Classical(ap), limit, &groups, keep)?.concat();
    progress.step(&format!("{} scored on the held-out paths", v.best_baseline));
    let mut learned = Vec::new();
    for job in plan.runs_of(ci, *arm) {
        if crate::interrupt::requested() {
            return Err(crate::Error::Interrupted {
                what: "the held-out scoring",
            });
        }
        let runs = run_on(plan, cell, &Controller::Learned(job), limit, &groups, keep)?;
        learned.push((job.seed, runs.concat()));
        progress.step(&format!(
            "{} seed {} scored on the held-out paths",
            v.chosen_arm, job.seed
        ));
    }
    let summary = summarise(plan, ci, &learned, &base);
    Ok(Some(HeldOutCell {
        learned_row: lr,
        baseline_row: br,
        learned,
        baseline: base,
        summary,
    }))
}

/// Mean of a field over runs.
fn mean(runs: &[&RunScore], f: impl Fn(&RunScore) -> f64) -> f64 {
    runs.iter().map(|r| f(r)).sum::<f64>() / runs.len().max(1) as f64
}

/// The paired comparison, as the verdict compares on the report set.
fn summarise(
    plan: &Plan,
    ci: usize,
    learned: &[(u64, Vec<RunScore>)],
    base: &[RunScore],
) -> Option<HeldOutSummary> {
    let diffs: Vec<Vec<f64>> = learned
        .iter()
        .map(|(_, runs)| {
            runs.iter()
                .zip(base)
                .map(|(x, y)| x.reward - y.reward)
                .collect()
        })
        .collect();
    let seed = u64::from_str_radix(&plan.digest, 16).unwrap_or(0) ^ HELD_OUT_SEED ^ ci as u64;
    let diff = bootstrap_interval(&diffs, plan.rule.resamples, seed)?;
    let lr: Vec<&RunScore> = learned.iter().flat_map(|(_, r)| r).collect();
    let br: Vec<&RunScore> = base.iter().collect();
    if lr.is_empty() || br.is_empty() {
        return None;
    }
    let baseline_mean = mean(&br, |r| r.reward);
    Some(HeldOutSummary {
        learned_mean: mean(&lr, |r| r.reward),
        baseline_mean,
        diff,
        p_improve: probability_of_improvement(&diffs)?,
        gain: diff.mean / baseline_mean.abs().max(f64::MIN_POSITIVE),
        mean_abs_ye_m: (mean(&lr, |r| r.mean_abs_ye), mean(&br, |r| r.mean_abs_ye)),
    })
}
