//! The format of `suite-runs.csv`, one row per run of the older experiment driver's
//! multi-start suite, which `helmsman verdict` reads back to combine result folders of
//! earlier revisions ([`crate::evaluation::combine::parse_runs`]); and the CSV field
//! helpers of the verdict's tables.
//!
//! ```
//! use helmsman_experiments::evaluation::suite::SuiteGrid;
//! use helmsman_experiments::report::suite::runs_csv;
//! let grid = SuiteGrid::new(vec!["LOS".into()], vec!["Mariner 0 m/s".into()]);
//! assert!(runs_csv(&grid, "# x\n").starts_with("# x\ncontroller,"));
//! ```

use std::fmt::Write as _;

use crate::evaluation::combine::RUNS_HEADER;
use crate::evaluation::suite::SuiteGrid;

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
