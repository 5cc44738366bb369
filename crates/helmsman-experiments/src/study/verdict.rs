//! The study's answer, from the results grid alone: per cell, the arm chosen on the
//! selection episodes (best mean over all its seeds) against the strongest baseline on
//! the report starts (the baseline with the best report mean: a choice that can only
//! favour the baseline), with the paired difference's stratified-bootstrap interval and
//! the rule of [`super::file::VerdictRule`].

use super::evaluate::{Grid, SeedRuns};
use super::plan::{Plan, RowKind};
use super::score::mean_reward;
use super::stats::{Interval, bootstrap_interval, probability_of_improvement};
use crate::evaluation::suite::RunScore;
use crate::evaluation::verdict::Verdict;

/// The verdict of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellVerdict {
    /// Cell title.
    pub cell: String,
    /// The arm chosen on the selection episodes.
    pub chosen_arm: String,
    /// The baseline with the best report mean.
    pub best_baseline: String,
    /// Report mean of the chosen arm (over seeds and starts).
    pub learned_mean: f64,
    /// Report mean of the baseline.
    pub baseline_mean: f64,
    /// Mean paired difference with its 95 % interval.
    pub diff: Interval,
    /// Share of paired differences above zero (ties half).
    pub p_improve: f64,
    /// `diff.mean / |baseline_mean|`.
    pub gain: f64,
    /// Mean |y_e| of the arm and of the baseline, m.
    pub mean_abs_ye_m: (f64, f64),
    /// Rudder travel of the arm over the baseline's.
    pub rudder_travel_ratio: f64,
    /// Time hard over of the arm over the baseline's (1 when both are 0).
    pub hard_over_ratio: f64,
    /// Seeds of the arm.
    pub seeds: usize,
    /// Report starts.
    pub starts: usize,
    /// The thesis's single start: the arm's mean over seeds, and the baseline's.
    pub thesis_start: (f64, f64),
    /// Win, tie or loss.
    pub verdict: Verdict,
}

/// Mean of a field over runs.
fn mean_of(runs: &[&RunScore], f: impl Fn(&RunScore) -> f64) -> f64 {
    if runs.is_empty() {
        return f64::NAN;
    }
    runs.iter().map(|r| f(r)).sum::<f64>() / runs.len() as f64
}

/// The selection mean of a row: over all its seeds' selection episodes.
#[must_use]
pub fn selection_mean(seeds: &[SeedRuns]) -> f64 {
    let all: Vec<RunScore> = seeds.iter().flat_map(|s| s.selection.clone()).collect();
    mean_reward(&all)
}

/// The report mean of a row.
#[must_use]
pub fn report_mean(seeds: &[SeedRuns]) -> f64 {
    let all: Vec<RunScore> = seeds.iter().flat_map(|s| s.report.clone()).collect();
    mean_reward(&all)
}

/// The index of the row with the largest `f` among `rows` (the first of equals).
fn argmax(rows: impl Iterator<Item = (usize, f64)>) -> Option<usize> {
    rows.fold(None, |best: Option<(usize, f64)>, (i, v)| match best {
        Some((_, b)) if b >= v => best,
        _ => Some((i, v)),
    })
    .map(|(i, _)| i)
}

/// A ratio with 0/0 = 1.
fn ratio(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        if a == 0.0 { 1.0 } else { f64::INFINITY }
    } else {
        a / b
    }
}

/// The verdict of every cell.
#[must_use]
pub fn verdicts(plan: &Plan, grid: &Grid) -> Vec<CellVerdict> {
    let seed = u64::from_str_radix(&plan.digest, 16).unwrap_or(0);
    plan.cells
        .iter()
        .zip(&grid.cells)
        .enumerate()
        .filter_map(|(ci, (cell, res))| {
            let learned = argmax(
                plan.rows
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| matches!(r.kind, RowKind::Learned(_)))
                    .map(|(i, _)| (i, selection_mean(&res.rows[i]))),
            )?;
            let base = argmax(
                plan.baseline_rows()
                    .filter(|(i, _)| !res.rows[*i].is_empty())
                    .map(|(i, _)| (i, report_mean(&res.rows[i]))),
            )?;
            let (l, b) = (&res.rows[learned], &res.rows[base].first()?);
            let diffs: Vec<Vec<f64>> = l
                .iter()
                .map(|s| {
                    s.report
                        .iter()
                        .zip(&b.report)
                        .map(|(x, y)| x.reward - y.reward)
                        .collect()
                })
                .collect();
            let diff = bootstrap_interval(&diffs, plan.rule.resamples, seed ^ ci as u64)?;
            let lr: Vec<&RunScore> = l.iter().flat_map(|s| &s.report).collect();
            let br: Vec<&RunScore> = b.report.iter().collect();
            let baseline_mean = mean_of(&br, |r| r.reward);
            let gain = diff.mean / baseline_mean.abs().max(f64::MIN_POSITIVE);
            let rudder_travel_ratio = ratio(
                mean_of(&lr, |r| r.rudder_travel),
                mean_of(&br, |r| r.rudder_travel),
            );
            let hard_over_ratio = ratio(
                mean_of(&lr, |r| r.hard_over_fraction),
                mean_of(&br, |r| r.hard_over_fraction),
            );
            let rule = &plan.rule;
            let rudder_ok = rudder_travel_ratio <= rule.max_rudder_ratio
                && hard_over_ratio <= rule.max_rudder_ratio;
            let verdict = if diff.low > 0.0 && gain >= rule.min_gain && rudder_ok {
                Verdict::Win
            } else if diff.high < 0.0 {
                Verdict::Loss
            } else {
                Verdict::Tie
            };
            let thesis: Vec<&RunScore> = l.iter().map(|s| &s.thesis).collect();
            Some(CellVerdict {
                cell: cell.title.clone(),
                chosen_arm: plan.rows[learned].name.clone(),
                best_baseline: plan.rows[base].name.clone(),
                learned_mean: mean_of(&lr, |r| r.reward),
                baseline_mean,
                diff,
                p_improve: probability_of_improvement(&diffs)?,
                gain,
                mean_abs_ye_m: (
                    mean_of(&lr, |r| r.mean_abs_ye),
                    mean_of(&br, |r| r.mean_abs_ye),
                ),
                rudder_travel_ratio,
                hard_over_ratio,
                seeds: l.len(),
                starts: b.report.len(),
                thesis_start: (mean_of(&thesis, |r| r.reward), b.thesis.reward),
                verdict,
            })
        })
        .collect()
}

/// The verdict of a cell among `v` (a cell without a learned or baseline row has none).
#[must_use]
pub fn of_cell<'a>(v: &'a [CellVerdict], cell: &super::plan::Cell) -> Option<&'a CellVerdict> {
    v.iter().find(|c| c.cell == cell.title)
}

/// The sentence that answers the study, from its verdicts.
#[must_use]
pub fn sentence(plan: &Plan, v: &[CellVerdict]) -> String {
    let count = |k: Verdict| v.iter().filter(|c| c.verdict == k).count();
    let (w, t, l) = (
        count(Verdict::Win),
        count(Verdict::Tie),
        count(Verdict::Loss),
    );
    let seeds = plan.arms.iter().map(|a| a.seeds.len()).min().unwrap_or(0);
    let answer = if w == v.len() && !v.is_empty() {
        "Yes"
    } else if w > 0 {
        "In part"
    } else {
        "No"
    };
    let against = if plan
        .rows
        .iter()
        .any(|r| matches!(r.kind, super::plan::RowKind::Tuned(_)))
    {
        "the strongest tuned classical controller"
    } else {
        "the strongest classical row (fixed tunings: none is tuned in this study)"
    };
    format!(
        "{answer}: the chosen learned arm wins {w} of {n} cells, ties {t} and loses {l} \
         against {against} ({starts} fresh report starts \
         per cell, at least {seeds} training seeds per arm; a win needs the 95 % \
         stratified-bootstrap interval above zero, a gain of at least {gain:.0} % and at \
         most {rudder:.0} % of the baseline's rudder travel and time hard over).",
        n = v.len(),
        starts = plan.sets.report,
        gain = plan.rule.min_gain * 100.0,
        rudder = plan.rule.max_rudder_ratio * 100.0,
    )
}
