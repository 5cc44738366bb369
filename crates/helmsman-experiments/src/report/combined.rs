//! The combined verdict's files (`helmsman verdict`): per cell of the merged runs
//! ([`crate::evaluation::combine`]) the best learned row against the best baseline on
//! the suite, with the paired 95 % interval, both rows' rudder use and the thesis's
//! single start, as `verdict.csv` and `verdict.md`.
//!
//! ```
//! use helmsman_experiments::report::combined::rudder_within;
//! assert!(rudder_within((110.0, 22.0), (100.0, 20.0), 0.10));
//! assert!(!rudder_within((111.0, 20.0), (100.0, 20.0), 0.10));
//! ```

use std::collections::HashMap;
use std::fmt::Write as _;

use super::suite::{field, num};
use crate::evaluation::combine::Merged;
use crate::evaluation::suite::{SuiteSummary, is_learned, verdicts};
use crate::evaluation::verdict::{Interval, Verdict};

/// Single-start scores of one run: `(controller, EXPERIMENT: CELL) → score`.
pub type SingleStart = HashMap<(String, String), f64>;

/// How much more rudder a win may use than its baseline: 10 % (issue's bound).
pub const RUDDER_MARGIN: f64 = 0.10;

/// The verdict of one cell over all runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CombinedCell {
    /// The experiment (`straight-line`, `curved`).
    pub experiment: String,
    /// The cell within it (`Mariner 0 m/s`).
    pub cell: String,
    /// Best baseline row (highest suite mean) and its suite summary.
    pub baseline: (String, SuiteSummary),
    /// Best learned row and its suite summary.
    pub learned: (String, SuiteSummary),
    /// The run the learned row's cell comes from.
    pub learned_run: String,
    /// Training seeds of the learned row in this cell.
    pub learned_seeds: usize,
    /// Learned − baseline, paired over starts and seeds.
    pub diff: Interval,
    /// Each training seed's mean of learned − baseline over the starts.
    pub seed_diffs: Vec<(Option<u64>, f64)>,
    /// Win, tie or loss.
    pub verdict: Verdict,
    /// Whether the learned row's rudder travel and time hard over are both within
    /// [`RUDDER_MARGIN`] of the baseline's.
    pub rudder_within: bool,
    /// Single start: the learned row's score, the best baseline score and that row.
    pub single_start: Option<(f64, f64, String)>,
}

/// Whether `(travel, hard over)` of a learned row are each at most `margin` (a share)
/// above the baseline's.
#[must_use]
pub fn rudder_within(learned: (f64, f64), baseline: (f64, f64), margin: f64) -> bool {
    learned.0 <= (1.0 + margin) * baseline.0 && learned.1 <= (1.0 + margin) * baseline.1
}

/// Every cell's combined verdict; `single` holds each run's single-start scores by run
/// name.
#[must_use]
pub fn cells(merged: &Merged, single: &HashMap<String, SingleStart>) -> Vec<CombinedCell> {
    let g = &merged.grid;
    verdicts(g)
        .into_iter()
        .filter_map(|v| {
            let col = g.columns.iter().position(|c| *c == v.cell)?;
            let row = |name: &str| g.rows.iter().position(|r| r == name);
            let (b, l) = (row(&v.best_baseline)?, row(&v.best_learned)?);
            let (bs, ls) = (g.summary(b, col)?, g.summary(l, col)?);
            let (experiment, cell) = v.cell.split_once(": ").unwrap_or(("", &v.cell));
            Some(CombinedCell {
                experiment: experiment.to_owned(),
                cell: cell.to_owned(),
                rudder_within: rudder_within(
                    (ls.rudder_travel_deg, ls.hard_over_percent),
                    (bs.rudder_travel_deg, bs.hard_over_percent),
                    RUDDER_MARGIN,
                ),
                single_start: single_start(merged, single, l, col, &v.cell),
                learned_run: merged.source(l, col)?.0.to_owned(),
                learned_seeds: g.cell(l, col).len(),
                baseline: (v.best_baseline, bs),
                learned: (v.best_learned, ls),
                diff: v.diff,
                seed_diffs: v.seed_diffs,
                verdict: v.verdict,
            })
        })
        .collect()
}

/// The single start of learned row `l` in column `col` (from its run's table) against
/// the best baseline of any run there.
fn single_start(
    merged: &Merged,
    single: &HashMap<String, SingleStart>,
    l: usize,
    c: usize,
    col: &str,
) -> Option<(f64, f64, String)> {
    let (run, name) = merged.source(l, c)?;
    let learned = single.get(run)?.get(&(name.to_owned(), col.to_owned()))?;
    let best = single
        .values()
        .flatten()
        .filter(|((name, c), _)| c == col && !is_learned(name))
        .fold(None::<(f64, &str)>, |best, ((name, _), &x)| match best {
            Some((b, n)) if b > x || (b == x && n <= name.as_str()) => best,
            _ => Some((x, name)),
        })?;
    Some((*learned, best.0, best.1.to_owned()))
}

/// Header of `verdict.csv`.
pub const CSV_HEADER: &str = "experiment,cell,best_baseline,baseline_mean,best_learned,learned_mean,learned_run,diff_mean,diff_ci95_low,diff_ci95_high,verdict,learned_rudder_travel_deg,baseline_rudder_travel_deg,learned_hard_over_percent,baseline_hard_over_percent,rudder_within_10_percent,single_start_learned,single_start_best_baseline,single_start_best_baseline_row,learned_seeds,seed_diffs";

/// `verdict.csv` under the comment lines `comment`.
#[must_use]
pub fn csv(cells: &[CombinedCell], comment: &str) -> String {
    let mut s = format!("{comment}{CSV_HEADER}\n");
    for c in cells {
        let (b, l) = (&c.baseline.1, &c.learned.1);
        let (sl, sb, sn) = c.single_start.as_ref().map_or(
            (String::new(), String::new(), String::new()),
            |(x, y, n)| (num(*x), num(*y), n.clone()),
        );
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{sl},{sb},{},{},{}",
            field(&c.experiment),
            field(&c.cell),
            field(&c.baseline.0),
            num(b.reward.mean),
            field(&c.learned.0),
            num(l.reward.mean),
            field(&c.learned_run),
            num(c.diff.mean),
            num(c.diff.low),
            num(c.diff.high),
            c.verdict,
            num(l.rudder_travel_deg),
            num(b.rudder_travel_deg),
            num(l.hard_over_percent),
            num(b.hard_over_percent),
            c.rudder_within,
            field(&sn),
            c.learned_seeds,
            field(&seed_list(&c.seed_diffs, ";", num))
        );
    }
    s
}

/// Each seed's mean difference as `SEED:VALUE` joined by `sep` (`?` for a seed its run
/// did not record), each value written by `value`.
#[must_use]
pub fn seed_list(diffs: &[(Option<u64>, f64)], sep: &str, value: impl Fn(f64) -> String) -> String {
    diffs
        .iter()
        .map(|(seed, d)| {
            let seed = seed.map_or_else(|| "?".to_owned(), |s| s.to_string());
            format!("{seed}:{}", value(*d))
        })
        .collect::<Vec<_>>()
        .join(sep)
}

/// A signed number with one decimal (`+8.6`, `−32.0`).
fn signed(x: f64) -> String {
    let s = format!("{x:+.1}");
    if s == "-0.0" || s == "+0.0" {
        "0.0".to_owned()
    } else {
        s.replace('-', "−")
    }
}

/// The counts line: wins, ties, losses, and wins within the rudder bound.
#[must_use]
pub fn counts(cells: &[CombinedCell]) -> String {
    let n = |v: Verdict| cells.iter().filter(|c| c.verdict == v).count();
    let bounded = cells
        .iter()
        .filter(|c| c.verdict == Verdict::Win && c.rudder_within)
        .count();
    format!(
        "{} of {} cells won ({bounded} of them within the rudder bound), {} tied, {} lost",
        n(Verdict::Win),
        cells.len(),
        n(Verdict::Tie),
        n(Verdict::Loss)
    )
}

/// The merged columns (`EXPERIMENT: CELL`) that have no verdict in `cells`: those where
/// no learned row (or no baseline) was left to compare, e.g. under `--min-seeds`.
#[must_use]
pub fn without_verdict(columns: &[String], cells: &[CombinedCell]) -> Vec<String> {
    columns
        .iter()
        .filter(|col| {
            !cells
                .iter()
                .any(|c| **col == format!("{}: {}", c.experiment, c.cell))
        })
        .cloned()
        .collect()
}

/// `1 seed`, `5 seeds`.
fn seeds(n: usize) -> String {
    if n == 1 {
        "1 seed".to_owned()
    } else {
        format!("{n} seeds")
    }
}

/// `verdict.md`: the counts, the table, the cells without a verdict (`missing`,
/// [`without_verdict`]) and the runs it was made from (`command` is the invocation that
/// wrote it; `min_seeds` the fewest training seeds a learned row needed in a cell to be
/// a candidate there, [`crate::evaluation::suite::SuiteGrid::drop_learned_below`];
/// `rows_from` the earlier `verdict.csv` whose learned rows were scored, when the rows
/// were not chosen here, [`crate::evaluation::chosen`]).
#[must_use]
pub fn markdown(
    cells: &[CombinedCell],
    missing: &[String],
    runs: &[String],
    command: &str,
    min_seeds: usize,
    rows_from: Option<&str>,
) -> String {
    let mut s = String::from("# Verdict over runs\n\n");
    let _ = writeln!(s, "**{}.**\n", counts(cells));
    s.push_str(
        "| experiment | cell | best baseline: suite mean | best learned: suite mean (run, seeds) | \
         learned − baseline [95 %] | verdict | rudder travel [deg], learned vs baseline | \
         time hard over [%] | rudder within 10 % | single start, learned vs best baseline | \
         learned − baseline per seed |\n\
         |---|---|---|---|---:|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let (b, l) = (&c.baseline.1, &c.learned.1);
        let verdict = match c.verdict {
            Verdict::Tie => "tie".to_owned(),
            v => format!("**{v}**"),
        };
        let single = c.single_start.as_ref().map_or("–".to_owned(), |(x, y, n)| {
            let word = if x > y { "won" } else { "lost" };
            format!("{x:.0} vs {y:.0}, {n}: {word}")
        });
        let _ = writeln!(
            s,
            "| {} | {} | {}: {:.0} | {}: {:.0} ({}, {}) | {} [{}, {}] | {verdict} | {:.0} vs \
             {:.0} | {:.1} vs {:.1} | {} | {single} | {} |",
            c.experiment,
            c.cell,
            c.baseline.0,
            b.reward.mean,
            c.learned.0,
            l.reward.mean,
            c.learned_run,
            seeds(c.learned_seeds),
            signed(c.diff.mean),
            signed(c.diff.low),
            signed(c.diff.high),
            l.rudder_travel_deg,
            b.rudder_travel_deg,
            l.hard_over_percent,
            b.hard_over_percent,
            match (c.verdict, c.rudder_within) {
                (Verdict::Win, true) => "yes",
                (Verdict::Win, false) => "no",
                _ => "–",
            },
            seed_list(&c.seed_diffs, ", ", signed),
        );
    }
    let _ = write!(
        s,
        "\nPer cell, {} and the baseline row with the \
         highest suite mean over all runs; the interval is the 95 % interval of the paired \
         difference over the starts and the learned row's training seeds (two-way model, \
         `evaluation::verdict`). **win**: the interval lies above 0, **loss**: below, \
         **tie**: it holds 0. \"Rudder within 10 %\" (wins only): the learned row's rudder \
         travel and time hard over each at most 10 % above the baseline's. Single start: the thesis's \
         start, from the runs' `table.csv` (mean over the learned row's seeds; the best \
         baseline of any run). Per seed: `SEED:` the mean paired difference over the \
         starts of the learned row's run of that training seed.{}\n\nRuns: {}.\n\nMade by `{command}`.\n",
        rows_from.map_or(
            "the learned row (name starting `DRL` or `ARS`)".to_owned(),
            |f| format!(
                "the learned row (name starting `DRL` or `ARS`) that `{f}` chose, the \
                 verdict of other starts, whatever its suite mean here,"
            )
        ),
        if min_seeds > 1 {
            format!(
                " Learned rows with fewer than {min_seeds} training seeds in a cell are no \
                 candidates there."
            )
        } else {
            String::new()
        },
        runs.iter()
            .map(|r| format!("`{r}`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !missing.is_empty() {
        let _ = writeln!(
            s,
            "\nCells without a verdict (no baseline, no learned row, or none with enough \
             training seeds): {}.",
            missing.join("; ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::combine::{RUNS_FILE, RunSuite, merge, parse_runs};
    use crate::evaluation::suite::{RunScore, SeedRuns, SuiteGrid};
    use crate::report::suite::runs_csv;
    use helmsman_env::StartPose;
    use std::path::Path;

    /// A run with a baseline `base` and a learned row `learned` in one straight cell;
    /// `travel` is the learned row's rudder travel, rad (the baseline's is 1).
    fn run(
        dir: &str,
        base: (&str, f64),
        learned: (&str, f64),
        travel: f64,
    ) -> crate::evaluation::combine::RunSuite {
        let mut g = SuiteGrid::new(
            vec![base.0.into(), learned.0.into()],
            vec!["Tanker 0 m/s".into()],
        );
        g.set_starts(
            0,
            vec![
                StartPose::default(),
                StartPose {
                    north: 5.0,
                    ..StartPose::default()
                },
            ],
        );
        let runs = |r: f64, travel| SeedRuns {
            seed: None,
            runs: vec![
                RunScore {
                    reward: r,
                    mean_abs_ye: 1.0,
                    rudder_travel: travel,
                    hard_over_fraction: 0.2,
                    final_abs_ye: 1.0,
                },
                RunScore {
                    reward: r + 2.0,
                    mean_abs_ye: 1.0,
                    rudder_travel: travel,
                    hard_over_fraction: 0.2,
                    final_abs_ye: 1.0,
                },
            ],
        };
        g.push_seed(0, 0, runs(base.1, 1.0));
        g.push_seed(
            1,
            0,
            SeedRuns {
                seed: Some(1),
                ..runs(learned.1, travel)
            },
        );
        let text = runs_csv(&g, "# experiment: straight-line\n");
        parse_runs(&text, &Path::new(dir).join(RUNS_FILE)).expect("parses")
    }

    #[test]
    fn the_cell_pairs_the_best_rows_and_their_single_starts() {
        let a = run("a", ("LOS", 10.0), ("DRL a", 12.0), 1.05);
        let b = run("b", ("ALOS", 11.0), ("DRL b", 9.0), 1.5);
        let m = merge(&[a, b]).expect("merges");
        let single: HashMap<String, SingleStart> = [
            ("a", [("LOS", 50.0), ("DRL a", 55.0), ("DRL b", 99.0)]),
            ("b", [("ALOS", 60.0), ("DRL b", 70.0), ("LOS", 50.0)]),
        ]
        .into_iter()
        .map(|(run, rows)| {
            let col = "straight-line: Tanker 0 m/s".to_owned();
            let m = rows
                .into_iter()
                .map(|(r, x)| ((r.to_owned(), col.clone()), x))
                .collect();
            (run.to_owned(), m)
        })
        .collect();
        let c = cells(&m, &single);
        assert_eq!(c.len(), 1);
        let c = &c[0];
        assert_eq!(
            (c.experiment.as_str(), c.cell.as_str()),
            ("straight-line", "Tanker 0 m/s")
        );
        assert_eq!(
            (c.baseline.0.as_str(), c.learned.0.as_str()),
            ("ALOS", "DRL a")
        );
        assert_eq!(c.learned_run, "a");
        // Paired over the two starts: 12 − 11 and 14 − 13, no spread: a win.
        assert!((c.diff.mean - 1.0).abs() < 1e-12);
        assert_eq!(c.verdict, Verdict::Win);
        assert!(c.rudder_within, "5 % more travel, the same time hard over");
        // The learned row's own run scores it 55; the best baseline of any run is 60.
        assert_eq!(c.single_start, Some((55.0, 60.0, "ALOS".to_owned())));
        let md = markdown(
            std::slice::from_ref(c),
            &["a".into(), "b".into()],
            &[],
            "helmsman verdict ...",
            1,
            None,
        );
        assert!(
            md.contains(
                "**1 of 1 cells won (1 of them within the rudder bound), 0 tied, 0 lost.**"
            ),
            "{md}"
        );
        assert!(md.contains("+1.0 [+1.0, +1.0] | **win**"), "{md}");
        assert!(md.contains("55 vs 60, ALOS: lost"), "{md}");
        assert!(md.contains("| ALOS: 12 | DRL a: 13 (a, 1 seed) |"), "{md}");
        assert!(md.contains("| 20.0 vs 20.0 | yes | 55 vs 60"), "{md}");
        // The rudder bound is a condition of a win: a tie's column is empty.
        let mut tie = c.clone();
        tie.verdict = Verdict::Tie;
        let md = markdown(
            std::slice::from_ref(&tie),
            &[],
            &["a".into()],
            "...",
            3,
            None,
        );
        assert!(
            md.contains("| tie | ") && md.contains("| – | 55 vs 60"),
            "{md}"
        );
        let text = csv(std::slice::from_ref(c), "# x\n");
        assert!(
            text.lines().nth(2).expect("row").starts_with(
                "straight-line,Tanker 0 m/s,ALOS,12.000,DRL a,13.000,a,1.000,1.000,1.000,win,"
            ),
            "{text}"
        );
    }

    /// `run` with the learned row's seed repeated `n` times (seeds 1..=n, equal scores).
    fn run_with_seeds(dir: &str, learned: (&str, f64), n: u64) -> RunSuite {
        let mut r = run(dir, ("LOS", 10.0), learned, 1.0);
        let row = r
            .grid
            .rows
            .iter()
            .position(|x| x == learned.0)
            .expect("row");
        let one = r.grid.cell(row, 0)[0].clone();
        for seed in 2..=n {
            r.grid.push_seed(
                row,
                0,
                SeedRuns {
                    seed: Some(seed),
                    ..one.clone()
                },
            );
        }
        r
    }

    #[test]
    fn a_row_with_too_few_seeds_is_no_candidate_and_the_seed_count_is_shown() {
        // One seed scoring 20 against three scoring 12.
        let merged = || {
            merge(&[
                run_with_seeds("one", ("DRL one", 20.0), 1),
                run_with_seeds("three", ("DRL three", 12.0), 3),
            ])
            .expect("merges")
        };
        let all = cells(&merged(), &HashMap::new());
        assert_eq!(
            (all[0].learned.0.as_str(), all[0].learned_seeds),
            ("DRL one", 1)
        );
        let mut m = merged();
        m.grid.drop_learned_below(3);
        let three = cells(&m, &HashMap::new());
        assert_eq!(
            (three[0].learned.0.as_str(), three[0].learned_seeds),
            ("DRL three", 3)
        );
        // The baseline row has one "seed" (it is deterministic) and stays.
        assert_eq!(three[0].baseline.0, "LOS");
        let md = markdown(&three, &[], &["one".into(), "three".into()], "…", 3, None);
        assert!(md.contains("DRL three: 13 (three, 3 seeds)"), "{md}");
        assert!(md.contains("fewer than 3 training seeds"), "{md}");
        assert!(
            csv(&three, "")
                .lines()
                .nth(1)
                .expect("row")
                .ends_with(",3,1:2.000;2:2.000;3:2.000")
        );
        assert!(without_verdict(&m.grid.columns, &three).is_empty());
        // With every row below the bar the cell has no verdict, and is named as such.
        let mut m = merged();
        m.grid.drop_learned_below(4);
        assert!(cells(&m, &HashMap::new()).is_empty());
        let missing = without_verdict(&m.grid.columns, &[]);
        assert_eq!(missing, ["straight-line: Tanker 0 m/s"]);
        let md = markdown(&[], &missing, &["one".into()], "…", 4, None);
        assert!(
            md.contains("enough training seeds): straight-line: Tanker 0 m/s."),
            "{md}"
        );
    }

    #[test]
    fn each_seed_s_mean_difference_is_reported_in_the_cell_s_seed_order() {
        // Seed 1 scores 12 and 14 against the baseline's 10 and 12: +2 on each start.
        let mut r = run("a", ("LOS", 10.0), ("DRL a", 12.0), 1.0);
        let mut other = r.grid.cell(1, 0)[0].clone();
        other.seed = Some(7);
        other.runs[0].reward -= 4.0;
        other.runs[1].reward -= 6.0;
        r.grid.push_seed(1, 0, other);
        let c = &cells(&merge(&[r]).expect("merges"), &HashMap::new())[0];
        // Seed 7: −2 and −4 on the two starts.
        assert_eq!(c.seed_diffs, [(Some(1), 2.0), (Some(7), -3.0)]);
        assert!((c.diff.mean - -0.5).abs() < 1e-12, "the seeds' mean");
        let md = markdown(std::slice::from_ref(c), &[], &["a".into()], "…", 1, None);
        assert!(md.contains("| 1:+2.0, 7:−3.0 |"), "{md}");
        let text = csv(std::slice::from_ref(c), "");
        assert!(
            text.lines()
                .nth(1)
                .expect("row")
                .ends_with(",2,1:2.000;7:-3.000"),
            "{text}"
        );
        assert_eq!(seed_list(&[(None, 1.25)], ";", signed), "?:+1.2");
    }

    #[test]
    fn more_rudder_than_the_margin_is_out_of_bounds() {
        assert!(rudder_within((100.0, 10.0), (100.0, 10.0), RUDDER_MARGIN));
        assert!(!rudder_within((100.0, 11.5), (100.0, 10.0), RUDDER_MARGIN));
        assert!(!rudder_within((120.0, 5.0), (100.0, 10.0), RUDDER_MARGIN));
        assert_eq!(signed(-0.04), "0.0");
        assert_eq!(signed(-32.04), "−32.0");
    }
}
