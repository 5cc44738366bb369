//! The multi-start suite's files: `suite.csv` (one row per controller and cell),
//! `verdicts.csv` (one row per cell) and `suite-runs.csv` (one row per run, the data the
//! other two are computed from, which `helmsman verdict` reads back to combine runs),
//! each under the provenance comment lines (`# ...`) that `table.csv` carries too.
//!
//! ```
//! use helmsman_experiments::evaluation::suite::SuiteGrid;
//! use helmsman_experiments::report::suite::{suite_csv, verdicts_csv};
//! let grid = SuiteGrid::new(vec!["LOS".into()], vec!["Mariner 0 m/s".into()]);
//! assert_eq!(suite_csv(&grid, ""), format!("{}\n", helmsman_experiments::report::suite::SUITE_HEADER));
//! assert!(verdicts_csv(&grid, "# x\n").starts_with("# x\ncell,"));
//! ```

use std::fmt::Write as _;
use std::path::Path;

use super::{Provenance, write_text};
use crate::error::Result;
use crate::evaluation::combine::{RUNS_FILE, RUNS_HEADER};
use crate::evaluation::suite::{SuiteGrid, verdicts};

/// Header of `suite.csv`.
pub const SUITE_HEADER: &str = "controller,cell,n,mean,ci95_low,ci95_high,mean_abs_ye_m,rudder_travel_deg,hard_over_percent,settled_share";
/// Header of `verdicts.csv`.
pub const VERDICTS_HEADER: &str =
    "cell,best_baseline,best_learned,diff_mean,diff_ci95_low,diff_ci95_high,verdict";

/// A CSV field, quoted when it holds a comma or a quote.
pub(crate) fn field(s: &str) -> String {
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// A number with 3 decimals; one that rounds to zero is written `0.000`, never `-0.000`.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.3}");
    if s == "-0.000" { "0.000".to_owned() } else { s }
}

/// `suite.csv` of a grid under the comment lines `comment`: a row per controller and
/// non-empty cell.
#[must_use]
pub fn suite_csv(grid: &SuiteGrid, comment: &str) -> String {
    let mut s = format!("{comment}{SUITE_HEADER}\n");
    for (r, name) in grid.rows.iter().enumerate() {
        for (c, cell) in grid.columns.iter().enumerate() {
            let Some(m) = grid.summary(r, c) else {
                continue;
            };
            let iv = m.reward;
            let values = [
                iv.mean,
                iv.low,
                iv.high,
                m.mean_abs_ye,
                m.rudder_travel_deg,
                m.hard_over_percent,
                m.settled_share,
            ]
            .map(num);
            let _ = writeln!(
                s,
                "{},{},{},{}",
                field(name),
                field(cell),
                iv.n,
                values.join(",")
            );
        }
    }
    s
}

/// `verdicts.csv` of a grid under the comment lines `comment`: a row per cell with a
/// baseline and a learned controller.
#[must_use]
pub fn verdicts_csv(grid: &SuiteGrid, comment: &str) -> String {
    let mut s = format!("{comment}{VERDICTS_HEADER}\n");
    for v in verdicts(grid) {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            field(&v.cell),
            field(&v.best_baseline),
            field(&v.best_learned),
            num(v.diff.mean),
            num(v.diff.low),
            num(v.diff.high),
            v.verdict
        );
    }
    s
}

/// `suite-runs.csv` of a grid under the comment lines `comment`: a row per run
/// (controller, cell, training seed — empty for a baseline —, start index and pose, and
/// the run's scores in SI units), every number in Rust's shortest round-trip form, so
/// that reading the file back gives the grid bit for bit
/// ([`crate::evaluation::combine::parse_runs`]).
#[must_use]
pub fn runs_csv(grid: &SuiteGrid, comment: &str) -> String {
    let mut s = format!("{comment}{RUNS_HEADER}\n");
    for (r, name) in grid.rows.iter().enumerate() {
        for (c, cell) in grid.columns.iter().enumerate() {
            let starts = grid.starts(c);
            for seed in grid.cell(r, c) {
                let label = seed.seed.map(|x| x.to_string()).unwrap_or_default();
                for (k, run) in seed.runs.iter().enumerate() {
                    let p = starts.get(k).copied().unwrap_or_default();
                    let _ = writeln!(
                        s,
                        "{},{},{label},{k},{},{},{},{},{},{},{},{}",
                        field(name),
                        field(cell),
                        p.north,
                        p.east,
                        p.psi,
                        run.reward,
                        run.mean_abs_ye,
                        run.rudder_travel,
                        run.hard_over_fraction,
                        run.final_abs_ye
                    );
                }
            }
        }
    }
    s
}

/// Writes `suite.csv`, `verdicts.csv` and `suite-runs.csv` into `out`.
///
/// # Errors
/// [`crate::Error::Write`].
pub fn write(out: &Path, prov: &Provenance, grid: &SuiteGrid) -> Result<()> {
    let comment = prov.csv_comment();
    write_text(&out.join("suite.csv"), &suite_csv(grid, &comment))?;
    write_text(&out.join("verdicts.csv"), &verdicts_csv(grid, &comment))?;
    write_text(&out.join(RUNS_FILE), &runs_csv(grid, &comment))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_decimals_and_no_negative_zero() {
        assert_eq!(num(-0.0), "0.000");
        assert_eq!(num(-0.0004), "0.000");
        assert_eq!(num(-0.0006), "-0.001");
        assert_eq!(num(1234.5678), "1234.568");
    }

    #[test]
    fn fields_with_commas_are_quoted() {
        assert_eq!(field("LOS (tuned, straight)"), "\"LOS (tuned, straight)\"");
        assert_eq!(field("say \"x\", y"), "\"say \"\"x\"\", y\"");
        assert_eq!(field("Mariner 0.9 m/s"), "Mariner 0.9 m/s");
    }
}
