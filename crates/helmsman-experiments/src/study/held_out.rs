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
    let seeds: Vec<u64> = plan.runs_of(ci, *arm).map(|j| j.seed).collect();
    let key = kept::key(plan, ci, (lr, br), &ap);
    if let Some((learned, base)) = kept::read(plan, ci, &key, (lr, br), &seeds)? {
        progress.step("the held-out scores kept by an interrupted run reused");
        let summary = summarise(plan, ci, &learned, &base);
        return Ok(Some(HeldOutCell {
            learned_row: lr,
            baseline_row: br,
            learned,
            baseline: base,
            summary,
        }));
    }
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
    kept::write(plan, ci, &key, (lr, br), &learned, &base)?;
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

/// The held-out scores of a cell, kept once scored (`<results>/scores/<cell>.held-out.csv`,
/// written atomically when the cell's held-out scoring ends), so that a study stopped in
/// this stage scores again only the cells it had not finished. As the cell scores of
/// [`super::scores`]: the file opens with the key of what it scored and a digest of its
/// rows, numbers in shortest round-trip form; a file whose key, digest or shape differs
/// is scored again, never trusted.
mod kept {
    use helmsman_los::LosAutopilot;

    use super::super::plan::Plan;
    use super::super::scores::{held_out_file, parse_score, score_line};
    use crate::error::Result;
    use crate::evaluation::suite::RunScore;

    /// The arm's runs per seed and the baseline's runs.
    pub type Runs = (Vec<(u64, Vec<RunScore>)>, Vec<RunScore>);

    /// What a cell's held-out scores depend on besides the trained runs (which the
    /// study's digest fixes): the study, its sets and episode settings, the cell, the
    /// two rows and the baseline's autopilot as built.
    pub fn key(plan: &Plan, ci: usize, rows: (usize, usize), baseline: &LosAutopilot) -> String {
        crate::study::file::digest(&format!(
            "held-out|{}|{:?}|{:?}|{}|{}|{}|{rows:?}|{baseline:?}",
            plan.digest,
            plan.sets,
            plan.episodes,
            plan.quick,
            plan.held_out_offset,
            plan.cells[ci].slug
        ))
    }

    fn body(rows: (usize, usize), learned: &[(u64, Vec<RunScore>)], base: &[RunScore]) -> String {
        let mut out = String::from(
            "row,seed,set,start,reward,mean_abs_ye_m,rudder_travel_rad,hard_over_fraction,final_abs_ye_m\n",
        );
        for (k, r) in base.iter().enumerate() {
            score_line(&mut out, rows.1, "-", "held-out", k, r);
        }
        for (seed, runs) in learned {
            for (k, r) in runs.iter().enumerate() {
                score_line(&mut out, rows.0, &seed.to_string(), "held-out", k, r);
            }
        }
        out
    }

    /// Writes a cell's held-out scores (atomically: temporary file, fsync, rename).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write(
        plan: &Plan,
        ci: usize,
        key: &str,
        rows: (usize, usize),
        learned: &[(u64, Vec<RunScore>)],
        base: &[RunScore],
    ) -> Result<()> {
        let body = body(rows, learned, base);
        let text = format!(
            "# held-out scores of {} in study {}\nkey = {key}\ndigest = {}\n{body}",
            plan.cells[ci].title,
            plan.name,
            crate::study::file::digest(&body)
        );
        crate::report::write_text(&held_out_file(plan, ci), &text)
    }

    /// The held-out scores kept for cell `ci` under `key`, when the file is there, its
    /// key and digest match and it holds every start of the baseline and of each of
    /// `seeds`; `None` otherwise.
    ///
    /// # Errors
    /// A file that exists but cannot be read.
    pub fn read(
        plan: &Plan,
        ci: usize,
        key: &str,
        rows: (usize, usize),
        seeds: &[u64],
    ) -> Result<Option<Runs>> {
        let path = held_out_file(plan, ci);
        if !path.is_file() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(crate::error::read_err(&path))?;
        let n = plan.cells[ci].held_out.len() * plan.sets.held_out;
        Ok(parse(&text, key, rows, seeds, n))
    }

    fn parse(text: &str, key: &str, rows: (usize, usize), seeds: &[u64], n: usize) -> Option<Runs> {
        let mut lines = text.splitn(4, '\n');
        let _title = lines.next()?;
        let k = lines.next()?.strip_prefix("key = ")?;
        let d = lines.next()?.strip_prefix("digest = ")?;
        let body = lines.next()?;
        if k != key || d != crate::study::file::digest(body) {
            return None;
        }
        let mut learned: Vec<(u64, Vec<RunScore>)> =
            seeds.iter().map(|&s| (s, Vec::new())).collect();
        let mut base = Vec::new();
        for line in body.lines().skip(1) {
            let fields: Vec<&str> = line.split(',').collect();
            let row: usize = fields.first()?.parse().ok()?;
            let start: usize = fields.get(3)?.parse().ok()?;
            if *fields.get(2)? != "held-out" {
                return None;
            }
            let runs = match *fields.get(1)? {
                "-" if row == rows.1 => &mut base,
                s if row == rows.0 => {
                    let seed: u64 = s.parse().ok()?;
                    &mut learned.iter_mut().find(|(k, _)| *k == seed)?.1
                }
                _ => return None,
            };
            if start != runs.len() {
                return None;
            }
            runs.push(parse_score(&fields)?);
        }
        let whole = base.len() == n && learned.iter().all(|(_, r)| r.len() == n);
        whole.then_some((learned, base))
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        fn run(x: f64) -> RunScore {
            RunScore {
                reward: x,
                mean_abs_ye: x / 3.0,
                rudder_travel: 0.1,
                hard_over_fraction: 0.0,
                final_abs_ye: f64::NAN,
            }
        }

        fn text(key: &str, learned: &[(u64, Vec<RunScore>)], base: &[RunScore]) -> String {
            let body = body((4, 1), learned, base);
            format!(
                "# t\nkey = {key}\ndigest = {}\n{body}",
                crate::study::file::digest(&body)
            )
        }

        #[test]
        fn kept_held_out_scores_read_back_bit_for_bit_under_their_key_and_shape_only() {
            let learned = vec![
                (3, vec![run(1.0), run(0.1 + 0.2)]),
                (7, vec![run(-2.5), run(1e-300)]),
            ];
            let base = vec![run(1.0 / 3.0), run(2.0)];
            let t = text("k", &learned, &base);
            let (l, b) = parse(&t, "k", (4, 1), &[3, 7], 2).expect("reads back");
            assert_eq!(b.len(), 2);
            assert_eq!(l.len(), 2);
            for ((s, r), (s0, r0)) in l.iter().zip(&learned) {
                assert_eq!(s, s0);
                for (x, y) in r.iter().zip(r0) {
                    assert_eq!(x.reward.to_bits(), y.reward.to_bits());
                    assert_eq!(x.mean_abs_ye.to_bits(), y.mean_abs_ye.to_bits());
                    assert!(x.final_abs_ye.is_nan());
                }
            }
            assert_eq!(b[0].reward.to_bits(), (1.0f64 / 3.0).to_bits());
            // Another key, rows, seed set or count; an edited row: scored again.
            assert!(parse(&t, "other", (4, 1), &[3, 7], 2).is_none());
            assert!(parse(&t, "k", (5, 1), &[3, 7], 2).is_none());
            assert!(parse(&t, "k", (4, 1), &[3, 8], 2).is_none());
            assert!(parse(&t, "k", (4, 1), &[3, 7], 3).is_none());
            assert!(parse(&t.replace(",-2.5,", ",-2.6,"), "k", (4, 1), &[3, 7], 2).is_none());
            assert!(parse(&t[..t.len() - 20], "k", (4, 1), &[3, 7], 2).is_none());
        }
    }
}
