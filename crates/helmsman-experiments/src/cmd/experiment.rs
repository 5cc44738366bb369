//! `helmsman experiment NAME [--quick] [--retrain] [--study FILE] [--report-seed S]`:
//! the studies (`configs/studies/NAME.toml`, or `--study FILE`, which then decides
//! everything; `all` runs every shipped study), each answered in one pass by
//! [`crate::study`], ending with its verdict table.
//!
//! `NAME --config FILE` (NAME `straight-line` or `curved`) still runs the older driver on
//! an experiment config of `configs/experiments/`: it trains what is not trained yet
//! (finished trainings are reused, interrupted ones resume from their last checkpoint),
//! evaluates, and writes tables and figures into the config's output folder.
//! Ctrl-C (or SIGTERM) lets every running training finish its episode and write its
//! checkpoint, starts no other, and exits with status 130; a second one exits at once.
//! `--holdout-suite SEED` evaluates finished runs on a second suite of fresh starts.

use anyhow::{Result, bail};
use std::path::PathBuf;

use crate::experiment::{Options, Prepared};
use crate::plan::ExperimentKind;

/// Where a study's jobs run (`--executor`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    /// Everything in this process.
    Local,
    /// Submit the study's jobs as Slurm job arrays instead, as `helmsman study submit`
    /// does (which has the cluster's options: partition, account, throttle, time;
    /// docs/cluster.md).
    Slurm,
}

/// The studies and the older driver's experiments, listed under `helmsman experiment
/// --help`.
fn listing() -> String {
    let mut s = format!(
        "studies: {} (all: {})\n\nthe older driver (NAME --config FILE):",
        crate::study::shipped_names().join(", "),
        crate::study::benchmark_names().join(", ")
    );
    for k in ExperimentKind::ALL {
        s.push_str(&format!("\n  {:<16} {}", k.name(), k.description()));
    }
    s
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Answers a study (configs/studies/NAME.toml, or --study FILE, which then decides
everything) in one pass, ending with its verdict table; a figure study (training,
rudder-penalty, convergence: thesis Figs. 24-27) writes its figures beside it. `all` runs
every shipped study that draws no figures, then counts their cells together.

NAME --config FILE (straight-line or curved) runs the older driver on an experiment
config: it trains what is not trained yet (finished trainings are reused, interrupted ones
resume from their last checkpoint), evaluates, and writes tables and figures into the
config's output folder. Ctrl-C (or SIGTERM) lets every running training finish its
episode and write its checkpoint, starts no other, and exits with status 130; a second
one exits at once.";

/// The arguments of `helmsman experiment`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true, args_override_self = true,
    override_usage = "\
helmsman experiment NAME [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment --study FILE [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment NAME --config FILE [--quick] [--retrain] [--holdout-suite SEED]
       helmsman experiment NAME|--study FILE --executor slurm [--quick] [--out DIR] [--dry-run]",
        after_long_help = listing()
)]
pub struct ExperimentArgs {
    /// A shipped study (configs/studies/NAME.toml), or `all` (every shipped study that
    /// draws no figures, then their cells together).
    #[arg(value_name = "NAME")]
    pub name: Option<String>,
    /// Run this study file; it decides everything (NAME and --config are not given).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["name", "config"])]
    pub study: Option<PathBuf>,
    /// The same code path at a tiny size (under a minute).
    #[arg(long)]
    pub quick: bool,
    /// Train again even where finished trainings exist.
    #[arg(long)]
    pub retrain: bool,
    /// Score the study's rows on the report starts of SEED instead of the study
    /// digest's (trains nothing new: finished runs and tunings are reused), into
    /// `<results>/report-seed-SEED/`.
    #[arg(long, value_name = "SEED")]
    pub report_seed: Option<u64>,
    /// The study's results folder [default: `results/<study>[-quick]`]; one study
    /// only.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// An experiment config of the older driver (NAME straight-line or curved).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Where the study's jobs run.
    #[arg(long, value_enum, value_name = "E", default_value_t = Executor::Local)]
    pub executor: Executor,
    /// With --executor slurm: write the scripts, submit nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Evaluate the finished runs of straight-line or curved on a second multi-start
    /// suite, its starts drawn from SEED instead of the config's suite_seed, into
    /// `<output>-holdout-SEED/` beside the output folder (suite.csv, verdicts.csv,
    /// suite-runs.csv and a copy of table.csv); trains nothing.
    #[arg(long, value_name = "SEED")]
    pub holdout_suite: Option<u64>,
}

fn known() -> String {
    ExperimentKind::ALL.map(ExperimentKind::name).join(", ")
}

/// Entry point of `helmsman experiment`.
///
/// # Errors
/// Options that do not apply, or the experiment's failure with its causes.
pub fn run(a: ExperimentArgs) -> Result<()> {
    let ExperimentArgs {
        name,
        study,
        quick,
        retrain,
        report_seed,
        out,
        config,
        executor,
        dry_run,
        holdout_suite,
    } = a;
    let opts = Options {
        quick,
        retrain,
        config,
        holdout_suite,
    };
    if let Some(o) = &out {
        super::output_folder(o)?;
    }
    let slurm = executor == Executor::Slurm;
    if dry_run && !slurm {
        bail!("--dry-run applies to --executor slurm (writes its scripts, submits nothing)");
    }
    if slurm {
        return submit(name, study, &opts, report_seed, out, dry_run);
    }
    if let Some(file) = study {
        return run_studies(&[file], &opts, report_seed, out.as_deref());
    }
    let Some(name) = name else {
        bail!(
            "give a NAME or --study FILE (run `helmsman experiment --help`); studies: {}, all",
            crate::study::shipped_names().join(", ")
        );
    };
    if opts.config.is_none() {
        let shipped = crate::study::shipped_names();
        if name == "all" {
            let files: Vec<PathBuf> = crate::study::benchmark_names()
                .iter()
                .map(|n| crate::study::shipped(n))
                .collect();
            if out.is_some() {
                bail!("--out names one study's results folder; `all` runs several");
            }
            return run_studies(&files, &opts, report_seed, None);
        }
        if shipped.contains(&name) {
            let f = crate::study::shipped(&name);
            return run_studies(&[f], &opts, report_seed, out.as_deref());
        }
    }
    if opts.config.is_none() {
        bail!(
            "unknown study `{name}`; shipped: {}, all (or give --study FILE)",
            crate::study::shipped_names().join(", ")
        );
    }
    if out.is_some() {
        bail!(
            "--out applies to studies; --config runs the older driver, whose config names its output"
        );
    }
    if report_seed.is_some() {
        bail!("--report-seed applies to studies; --config runs the older driver");
    }
    let Some(kind) = ExperimentKind::from_name(&name) else {
        bail!(
            "--config runs the older driver of {}; `{name}` is none",
            known()
        );
    };
    let exp = Prepared::new(kind, opts)?;
    crate::interrupt::install()?;
    let started = std::time::Instant::now();
    crate::experiment::run(&exp)?;
    eprintln!(
        "{name}: finished in {:.1} min",
        started.elapsed().as_secs_f64() / 60.0
    );
    Ok(())
}

/// `--executor slurm`: the study's jobs submitted through `helmsman study submit`.
fn submit(
    name: Option<String>,
    study: Option<PathBuf>,
    opts: &Options,
    report_seed: Option<u64>,
    out: Option<PathBuf>,
    dry_run: bool,
) -> Result<()> {
    if opts.retrain || opts.config.is_some() || opts.holdout_suite.is_some() {
        bail!(
            "--executor slurm submits a study as it is: no --retrain, --config or --holdout-suite"
        );
    }
    if report_seed.is_some() {
        bail!(
            "--executor slurm trains and reports the study; re-score it locally with --report-seed"
        );
    }
    let study = match (name, study) {
        (Some(_), Some(_)) => bail!("give a NAME or --study FILE, not both"),
        (None, Some(f)) => f.display().to_string(),
        (Some(n), None) if crate::study::shipped_names().contains(&n) => n,
        (Some(n), None) => bail!(
            "--executor slurm runs studies ({}); `{n}` is none",
            crate::study::shipped_names().join(", ")
        ),
        (None, None) => bail!("give a NAME or --study FILE (run `helmsman experiment --help`)"),
    };
    super::study::run(super::study::StudyArgs {
        action: super::study::Action::Submit(super::study::SubmitArgs {
            target: super::study::StudyTarget {
                study,
                quick: opts.quick,
                out,
            },
            dry_run,
            partition: None,
            account: None,
            throttle: None,
            time: None,
            binary: None,
        }),
    })
}

/// Runs studies one after the other, prints each verdict table, and with more than one
/// the count over all their cells.
fn run_studies(
    files: &[PathBuf],
    opts: &Options,
    report_seed: Option<u64>,
    out: Option<&std::path::Path>,
) -> Result<()> {
    use crate::evaluation::verdict::Verdict;
    use crate::study::{file, plan, report};
    crate::interrupt::install()?;
    let mut all = Vec::new();
    for f in files {
        let resolved = file::load(&crate::workspace::resolve(f))?;
        let mut popts = plan::PlanOptions {
            quick: opts.quick,
            report_seed,
            out: out.map(std::path::absolute).transpose()?,
        };
        let mut p = plan::plan(&resolved, &popts)?;
        if let Some(seed) = report_seed {
            popts.out = Some(p.out.join(format!("report-seed-{seed}")));
            let runs_from = p.out.clone();
            p = plan::plan(&resolved, &popts)?;
            p.reuse_from(&runs_from);
        }
        let v = crate::study::run(&p, opts.retrain)?;
        println!(
            "\n{}\n\n{}",
            crate::study::verdict::sentence(&p, &v),
            report::verdict_table(&v)
        );
        all.extend(v);
    }
    if files.len() > 1 {
        let n = |k: Verdict| all.iter().filter(|c| c.verdict == k).count();
        println!(
            "all studies: {} wins, {} ties, {} losses in {} cells",
            n(Verdict::Win),
            n(Verdict::Tie),
            n(Verdict::Loss),
            all.len()
        );
    }
    Ok(())
}

super::run_from!("experiment", Experiment);

#[cfg(test)]
mod tests {
    use super::run_from;

    /// Options that do not apply are refused before anything runs.
    #[test]
    fn options_that_do_not_apply_are_refused() {
        for (args, says) in [
            (
                &["straight-line", "--dry-run"][..],
                "--dry-run applies to --executor slurm",
            ),
            (
                &["straight-line", "--study", "s.toml"][..],
                "cannot be used with",
            ),
            (
                &["--study", "s.toml", "--config", "c.toml"][..],
                "cannot be used with",
            ),
            (&["all", "--out", "o"][..], "`all` runs several"),
            (
                &["straight-line", "--config", "c.toml", "--report-seed", "3"][..],
                "--report-seed applies to studies",
            ),
            (
                &["straight-line", "--config", "c.toml", "--out", "o"][..],
                "--out applies to studies",
            ),
            (
                &["training", "--config", "c.toml"][..],
                "`training` is none",
            ),
            (&["spiral"][..], "unknown study `spiral`"),
            (&["spiral", "--executor", "slurm"][..], "`spiral` is none"),
            (
                &["straight-line", "--executor", "slurm", "--retrain"][..],
                "no --retrain",
            ),
            (&["--executor", "pbs", "curved"][..], "invalid value 'pbs'"),
            (&[][..], "give a NAME or --study FILE"),
        ] {
            let e = format!("{:#}", run_from(args).expect_err(says));
            assert!(e.contains(says), "{args:?}: {e}");
        }
        assert!(!std::path::Path::new("o").exists());
    }
}
