//! `helmsman verdict --run DIR [--run DIR ...] --out DIR`: one verdict over the result
//! folders of several runs of the older experiment driver (earlier revisions; a study
//! answers itself, and `experiment all` counts the studies' cells together). Reads each run's `suite-runs.csv` and `table.csv`, merges the suites
//! ([`crate::evaluation::combine`]: a cell's starts must agree between runs, and a
//! baseline held by two runs must have scored the same), and writes `verdict.md` and
//! `verdict.csv` ([`crate::report::combined`]): per cell the best learned row of any run
//! against the best baseline of any run, with the paired 95 % interval computed from the
//! runs themselves. Paths are taken as given, relative to the working folder (the
//! workspace root under `cargo xtask helmsman verdict`).

use anyhow::{Result, bail};
use std::collections::HashMap;
use std::path::PathBuf;

use crate::evaluation::chosen::ChosenRows;
use crate::evaluation::combine::{
    Merged, RunSuite, merge, parse_single_start, read_bounded, read_run,
};
use crate::report::FolderWriter;
use crate::report::combined::{SingleStart, cells, counts, csv, markdown, without_verdict};

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
One verdict over the result folders of several runs of the older experiment driver
(earlier revisions; a study answers itself, and `experiment all` counts the studies'
cells together). Reads each run's suite-runs.csv and table.csv,
merges the suites (a cell's starts must agree between runs, and a baseline held by two
runs must have scored the same), and writes verdict.md and verdict.csv: per cell the best
learned row of any run against the best baseline of any run, with the paired 95 %
interval computed from the runs themselves. Paths are taken as given, relative to the
working folder (the workspace root under `cargo xtask helmsman verdict`).";

/// The arguments of `helmsman verdict`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct VerdictArgs {
    /// An experiment's output folder (holding suite-runs.csv and table.csv), e.g.
    /// results/straight-line-residual-5seeds; give one per run, in the order their
    /// learned rows should take a shared name (a later run's row of the same name in the
    /// same cell is renamed `NAME (RUN)`).
    #[arg(long = "run", value_name = "DIR", required = true)]
    pub runs: Vec<PathBuf>,
    /// Output folder: verdict.md and verdict.csv are written into it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A learned row is a candidate in a cell only with at least N training seeds there
    /// (≥ 1; 1: every row; the default 3 is what every documented verdict used).
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = min_seeds)]
    pub min_seeds: usize,
    /// Score, in each cell, only the learned row that an earlier verdict's verdict.csv
    /// chose (its run, or that run's RUN-holdout-SEED output), instead of choosing the
    /// best here: the check of a hold-out suite.
    #[arg(long, value_name = "FILE")]
    pub rows_from: Option<PathBuf>,
}

/// `--min-seeds`: a whole number of at least 1.
fn min_seeds(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("`{s}` is not a whole number of at least 1")),
    }
}

/// Entry point of `helmsman verdict`.
///
/// # Errors
/// Unreadable or disagreeing runs, or an unwritable output.
pub fn run(a: VerdictArgs) -> Result<()> {
    let VerdictArgs {
        runs: dirs,
        out,
        min_seeds,
        rows_from,
    } = a;
    let chosen = match &rows_from {
        Some(f) => Some(ChosenRows::parse(&read_bounded(f)?, f)?),
        None => None,
    };
    let out_arg = out.display().to_string();
    let from = rows_from.as_ref().map(|f| f.display().to_string());
    super::output_folder(&out)?;
    let mut runs = Vec::with_capacity(dirs.len());
    let mut single = HashMap::new();
    for d in &dirs {
        let run = read_run(d)?;
        let table = d.join("table.csv");
        single.insert(
            run.name.clone(),
            parse_single_start(&read_bounded(&table)?, &table)?,
        );
        runs.push(run);
    }
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    if let Some(dup) = names
        .iter()
        .enumerate()
        .find_map(|(i, n)| names[..i].contains(n).then_some(n))
    {
        bail!("two runs are named `{dup}` (their folders' names): give each run once");
    }
    let mut merged = merge(&runs)?;
    if merged.grid.rows.is_empty() || merged.grid.columns.is_empty() {
        bail!(
            "the suites of {} hold no scored cell (suite-runs.csv without rows): there is \
             nothing to give a verdict on",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    check_tables(&merged, &single, &runs, &dirs)?;
    let min = min_seeds;
    merged.grid.drop_learned_below(min);
    if let Some(chosen) = &chosen {
        chosen.restrict(&mut merged);
    }
    let verdicts = cells(&merged, &single);
    let mut extra = String::new();
    // Always written: a reader of the file needs no default to know what was asked.
    extra.push_str(&format!(" --min-seeds {min_seeds}"));
    if let Some(f) = &from {
        extra.push_str(&format!(" --rows-from {f}"));
    }
    let command = format!(
        "helmsman verdict {} --out {out_arg}{extra}",
        dirs.iter()
            .map(|d| format!("--run {}", d.display()))
            .collect::<Vec<_>>()
            .join(" "),
    );
    let comment = format!("# made by: {command}\n");
    let missing = without_verdict(&merged.grid.columns, &verdicts);
    if verdicts.is_empty() {
        bail!(
            "no cell has a verdict (no cell holds both a baseline and a learned row{}): \
             {}",
            if min > 1 {
                format!(" with at least {min} seeds")
            } else {
                String::new()
            },
            missing.join("; ")
        );
    }
    // The folder is replaced as a whole: a kill leaves the old verdict or the new one.
    let folder = FolderWriter::begin(&out, |n| ["verdict.csv", "verdict.md"].contains(&n))?;
    folder.write("verdict.csv", &csv(&verdicts, &comment))?;
    if !missing.is_empty() {
        eprintln!("verdict: no verdict in {}", missing.join("; "));
    }
    let md = markdown(&verdicts, &missing, &names, &command, min, from.as_deref());
    folder.write("verdict.md", &md)?;
    folder.commit()?;
    eprintln!(
        "verdict: {}; wrote {}",
        counts(&verdicts),
        out.join("verdict.md").display()
    );
    Ok(())
}

/// Every row of the merged suites, in every cell it holds, has its single-start score
/// in its run's `table.csv`: a missing row would let the single-start comparison pick
/// another baseline without a word.
///
/// # Errors
/// The first row missing from its run's table, naming the file, the row and the cell.
fn check_tables(
    merged: &Merged,
    single: &HashMap<String, SingleStart>,
    runs: &[RunSuite],
    dirs: &[PathBuf],
) -> Result<()> {
    let mut held: Vec<_> = merged.sources.iter().collect();
    held.sort();
    for ((_, c), (run, name)) in held {
        let Some(col) = merged.grid.columns.get(*c) else {
            continue;
        };
        let key = (name.clone(), col.clone());
        if single.get(run).is_some_and(|t| t.contains_key(&key)) {
            continue;
        }
        let dir = runs
            .iter()
            .zip(dirs)
            .find_map(|(r, d)| (r.name == *run).then_some(d))
            .map_or_else(|| PathBuf::from(run), Clone::clone);
        bail!(
            "{}: no single-start score of `{name}` in `{col}`, which its suite-runs.csv \
             holds; the verdict would compare against another row. Evaluate the run \
             again, or leave it out",
            dir.join("table.csv").display()
        );
    }
    Ok(())
}

super::run_from!("verdict", Verdict);

#[cfg(test)]
mod tests {
    use super::run_from as run;

    #[test]
    fn a_min_seeds_below_one_or_not_a_number_is_refused_before_anything_is_read() {
        for bad in ["0", "-1", "three", "2.5"] {
            let args = [
                "--run",
                "no-such-run",
                "--out",
                "no-such-out",
                "--min-seeds",
                bad,
            ];
            let e = run(args).expect_err(bad);
            assert!(e.to_string().contains("--min-seeds"), "{bad}: {e}");
        }
        assert!(!std::path::Path::new("no-such-out").exists());
    }

    #[test]
    fn an_unreadable_rows_from_file_is_refused_before_the_output_folder_is_made() {
        let args = [
            "--run",
            "no-such-run",
            "--out",
            "no-such-out-rows",
            "--rows-from",
            "no-such-verdict.csv",
        ];
        let e = run(args).expect_err("no such file");
        assert!(format!("{e:#}").contains("no-such-verdict.csv"), "{e:#}");
        assert!(!std::path::Path::new("no-such-out-rows").exists());
    }

    /// An experiment folder `dir/name` holding `suite-runs.csv` (LOS, ALOS and a learned
    /// row over two starts of one cell) and a `table.csv` with the rows `table_rows`.
    fn experiment(dir: &std::path::Path, name: &str, table_rows: &[&str]) -> std::path::PathBuf {
        use crate::evaluation::combine::RUNS_HEADER;
        let run = dir.join(name);
        std::fs::create_dir_all(&run).expect("dir");
        let mut suite = format!("# experiment: straight-line\n{RUNS_HEADER}\n");
        for (row, seed, reward) in [("LOS", "", 10), ("ALOS", "", 11), ("DRL a", "1", 14)] {
            for start in 0..2 {
                suite.push_str(&format!(
                    "{row},Mariner 0 m/s,{seed},{start},0,0,0,{},5,1,0.1,2\n",
                    reward + start
                ));
            }
        }
        std::fs::write(run.join("suite-runs.csv"), suite).expect("suite");
        let mut table = "# experiment: straight-line\nmetric,controller,Mariner 0 m/s\n".to_owned();
        for (i, row) in table_rows.iter().enumerate() {
            table.push_str(&format!("cumulative_gaussian_reward,{row},{}\n", 10 + i));
        }
        std::fs::write(run.join("table.csv"), table).expect("table");
        run
    }

    fn verdict(runs: &[&std::path::Path], out: &std::path::Path) -> anyhow::Result<()> {
        let mut args: Vec<std::ffi::OsString> = Vec::new();
        for r in runs {
            args.extend(["--run".into(), r.as_os_str().to_owned()]);
        }
        args.extend(["--out".into(), out.as_os_str().to_owned()]);
        // The synthetic runs have one seed per row.
        args.extend(["--min-seeds".into(), "1".into()]);
        run(args)
    }

    /// A verdict needs every suite row in its run's table, and at least one cell.
    #[test]
    fn a_table_missing_a_suite_row_or_an_empty_suite_is_an_error() {
        let dir = std::env::temp_dir().join(format!("helmsman-verdict-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let whole = experiment(&dir, "whole", &["LOS", "ALOS", "DRL a"]);
        let out = dir.join("out");
        verdict(&[&whole], &out).expect("a complete run");
        assert!(out.join("verdict.csv").is_file());
        let short = experiment(&dir, "short", &["LOS", "DRL a"]);
        let out_short = dir.join("out-short");
        let e = format!(
            "{:#}",
            verdict(&[&short], &out_short).expect_err("ALOS missing")
        );
        assert!(
            e.contains("short/table.csv") && e.contains("`ALOS`") && e.contains("Mariner 0 m/s"),
            "{e}"
        );
        let empty = dir.join("empty");
        std::fs::create_dir_all(&empty).expect("dir");
        std::fs::write(
            empty.join("suite-runs.csv"),
            format!(
                "# experiment: straight-line\n{}\n",
                crate::evaluation::combine::RUNS_HEADER
            ),
        )
        .expect("suite");
        std::fs::write(
            empty.join("table.csv"),
            "# experiment: straight-line\nmetric,controller,Mariner 0 m/s\n",
        )
        .expect("table");
        let out_empty = dir.join("out-empty");
        let e = format!("{:#}", verdict(&[&empty], &out_empty).expect_err("empty"));
        assert!(e.contains("nothing to give a verdict on"), "{e}");
        assert!(!out_short.join("verdict.csv").exists() && !out_empty.join("verdict.csv").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
