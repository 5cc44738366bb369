//! The learned rows an earlier verdict chose (`helmsman verdict --rows-from`): read back
//! from its `verdict.csv`, so that a verdict over other starts (the hold-out suite's)
//! scores, in each cell, the row chosen on the first suite instead of choosing again.
//!
//! A row is named by its run and its name there. A run of the new verdict stands for the
//! chosen run when it has the same name, or the name that the older driver's
//! `--holdout-suite SEED` gave its output, `RUN-holdout-SEED`.
//!
//! ```
//! use helmsman_experiments::evaluation::chosen::ChosenRows;
//! let text = "# made by: helmsman verdict ...\n\
//!     experiment,cell,best_learned,learned_run\n\
//!     straight-line,Mariner 0 m/s,DRL a (run-b),run-b\n";
//! let chosen = ChosenRows::parse(text, "verdict.csv".as_ref())?;
//! let col = "straight-line: Mariner 0 m/s";
//! assert!(chosen.admits(col, "run-b-holdout-30000000", "DRL a"));
//! assert!(!chosen.admits(col, "run-a", "DRL a"));
//! assert!(!chosen.admits("curved: Mariner 0 m/s", "run-b", "DRL a"));
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use std::collections::HashMap;
use std::path::Path;

use super::combine::{Merged, split_csv};
use super::suite::{holdout_name, is_learned};
use crate::error::{Error, Result};

/// The columns of `verdict.csv` that name a cell's chosen row.
const NEEDED: [&str; 4] = ["experiment", "cell", "best_learned", "learned_run"];

/// Per column `EXPERIMENT: CELL`, the run and the row name (as in that run) of the
/// learned row an earlier verdict chose.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ChosenRows {
    rows: HashMap<String, (String, String)>,
}

impl ChosenRows {
    /// Reads the chosen rows from the text of a `verdict.csv` (`path` names it in
    /// errors). The row's name in its run is `best_learned` without the ` (RUN)` that
    /// the verdict adds to a name two runs share.
    ///
    /// # Errors
    /// [`Error::Results`] without a header naming the needed columns, for a line that
    /// does not split into as many fields as the header, or a cell named twice.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let bad = |line: Option<usize>, reason: String| Error::Results {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| bad(None, "no header line".into()))?;
        let header = split_csv(header).map_err(|e| bad(None, e))?;
        let index: Vec<usize> = NEEDED
            .iter()
            .map(|n| header.iter().position(|h| h == n))
            .collect::<Option<_>>()
            .ok_or_else(|| bad(None, format!("the header lacks one of {NEEDED:?}")))?;
        let mut rows = HashMap::new();
        for (i, line) in lines {
            let f = split_csv(line).map_err(|e| bad(Some(i + 1), e))?;
            if f.len() != header.len() {
                let reason = format!("{} fields, the header has {}", f.len(), header.len());
                return Err(bad(Some(i + 1), reason));
            }
            let [experiment, cell, learned, run] = [0, 1, 2, 3].map(|k| f[index[k]].as_str());
            let name = learned
                .strip_suffix(&format!(" ({run})"))
                .unwrap_or(learned);
            let column = format!("{experiment}: {cell}");
            if rows
                .insert(column.clone(), (run.to_owned(), name.to_owned()))
                .is_some()
            {
                return Err(bad(Some(i + 1), format!("cell `{column}` named twice")));
            }
        }
        Ok(Self { rows })
    }

    /// Whether row `row` of run `run` is the chosen row of column `column`.
    #[must_use]
    pub fn admits(&self, column: &str, run: &str, row: &str) -> bool {
        self.rows
            .get(column)
            .is_some_and(|(r, name)| name == row && stands_for(run, r))
    }

    /// Empties, in every column, each learned row's cell but the chosen row's, so that
    /// only the chosen row is a candidate there (a column without a chosen row keeps no
    /// learned row). Baseline rows are kept.
    pub fn restrict(&self, merged: &mut Merged) {
        let Merged { grid, sources } = merged;
        grid.retain(|row, column, at| {
            !is_learned(row)
                || sources
                    .get(&at)
                    .is_some_and(|(run, name)| self.admits(column, run, name))
        });
    }
}

/// Whether a run named `run` is the run `chosen`: the same name, or `chosen` scored on a
/// hold-out suite ([`holdout_name`]).
fn stands_for(run: &str, chosen: &str) -> bool {
    run == chosen
        || run
            .rsplit_once("-holdout-")
            .and_then(|(_, seed)| seed.parse::<u64>().ok())
            .is_some_and(|seed| holdout_name(chosen, seed) == run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::combine::{merge, parse_runs};

    const VERDICT: &str = "# made by: helmsman verdict --run a --run b --out v\n\
        experiment,cell,best_baseline,best_learned,learned_run,verdict\n\
        straight-line,Mariner 0 m/s,LOS,DRL x (b),b,win\n";

    fn run(name: &str, learned: f64) -> crate::evaluation::combine::RunSuite {
        let text = format!(
            "# experiment: straight-line\n{}\n\
             LOS,Mariner 0 m/s,,0,0,0,0,10,5,1,0.1,2\n\
             DRL x,Mariner 0 m/s,1,0,0,0,0,{learned},4,1,0.1,2\n",
            crate::evaluation::combine::RUNS_HEADER
        );
        let path = std::path::Path::new(name).join("suite-runs.csv");
        parse_runs(&text, &path).expect("parses")
    }

    #[test]
    fn the_suffix_a_shared_name_got_is_taken_off_and_hold_out_runs_stand_for_theirs() {
        let c = ChosenRows::parse(VERDICT, "v.csv".as_ref()).expect("parses");
        let col = "straight-line: Mariner 0 m/s";
        assert!(c.admits(col, "b", "DRL x"));
        assert!(c.admits(col, "b-holdout-30000000", "DRL x"));
        for (run, row) in [
            ("a", "DRL x"),
            ("b", "DRL x (b)"),
            ("b-holdout-", "DRL x"),
            ("b-holdout-3e7", "DRL x"),
            ("bb", "DRL x"),
        ] {
            assert!(!c.admits(col, run, row), "{run} / {row}");
        }
    }

    #[test]
    fn restricting_keeps_the_chosen_row_even_when_another_scores_higher() {
        // Run a's row scores 30, run b's (the chosen one) 12: without the restriction
        // the verdict would pick a's.
        let mut merged = merge(&[run("a", 30.0), run("b-holdout-7", 12.0)]).expect("merges");
        let c = ChosenRows::parse(VERDICT, "v.csv".as_ref()).expect("parses");
        c.restrict(&mut merged);
        let g = &merged.grid;
        let kept: Vec<&str> = (0..g.rows.len())
            .filter(|&r| !g.cell(r, 0).is_empty())
            .map(|r| g.rows[r].as_str())
            .collect();
        assert_eq!(kept, ["LOS", "DRL x (b-holdout-7)"]);
    }

    #[test]
    fn malformed_files_are_refused_with_the_line() {
        for (text, want) in [
            ("", "no header"),
            ("experiment,cell\nstraight-line,x\n", "lacks"),
            (
                "experiment,cell,best_learned,learned_run\na,b,c\n",
                "line 2",
            ),
            (
                "experiment,cell,best_learned,learned_run\na,b,c,d\na,b,e,f\n",
                "named twice",
            ),
            (
                "experiment,cell,best_learned,learned_run\na,\"b,c,d\n",
                "quote",
            ),
        ] {
            let e = ChosenRows::parse(text, "v.csv".as_ref()).expect_err(text);
            assert!(e.to_string().contains(want), "{text:?}: {e}");
        }
    }
}
