//! `helmsman experiment NAME [--quick] [--retrain] [--study FILE] [--report-seed S]`:
//! the studies (`configs/studies/NAME.toml`, or `--study FILE`, which then decides
//! everything; `all` runs every shipped study that draws no figures), each answered in
//! one pass by [`crate::study`], ending with its verdict table. Finished trainings are
//! reused, interrupted ones resume from their last checkpoint; Ctrl-C (or SIGTERM) lets
//! every running training finish its episode and write its checkpoint, starts no other,
//! and exits with status 130; a second one exits at once.

use anyhow::{Result, bail};
use std::path::PathBuf;

/// What `--quick` and `--retrain` ask of every study run.
#[derive(Debug, Clone, Copy, Default)]
struct Options {
    /// The same code path at a tiny size.
    quick: bool,
    /// Train again even where finished trainings exist.
    retrain: bool,
}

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

/// The shipped studies, listed under `helmsman experiment --help`.
fn listing() -> String {
    format!(
        "studies: {} (all: {})",
        crate::study::shipped_names().join(", "),
        crate::study::benchmark_names().join(", ")
    )
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Answers a study (configs/studies/NAME.toml, or --study FILE, which then decides
everything) in one pass, ending with its verdict table; a figure study (training,
rudder-penalty, convergence: thesis Figs. 24-27) writes its figures beside it. `all` runs
every shipped study that draws no figures, then counts their cells together.

Finished trainings are reused, interrupted ones resume from their last checkpoint.
Ctrl-C (or SIGTERM) lets every running training finish its episode and write its
checkpoint, starts no other, and exits with status 130; a second one exits at once.";

/// The arguments of `helmsman experiment`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true, args_override_self = true,
    override_usage = "\
helmsman experiment NAME [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment --study FILE [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment NAME|--study FILE --executor slurm [--quick] [--out DIR] [--dry-run]",
        after_long_help = listing()
)]
pub struct ExperimentArgs {
    /// A shipped study (configs/studies/NAME.toml), or `all` (every shipped study that
    /// draws no figures, then their cells together).
    #[arg(value_name = "NAME")]
    pub name: Option<String>,
    /// Run this study file; it decides everything (NAME is not given).
    #[arg(long, value_name = "FILE", conflicts_with = "name")]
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
    /// Where the study's jobs run.
    #[arg(long, value_enum, value_name = "E", default_value_t = Executor::Local)]
    pub executor: Executor,
    /// With --executor slurm: write the scripts, submit nothing.
    #[arg(long)]
    pub dry_run: bool,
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
        executor,
        dry_run,
    } = a;
    let opts = Options { quick, retrain };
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
    if !crate::study::shipped_names().contains(&name) {
        bail!(
            "unknown study `{name}`; shipped: {}, all (or give --study FILE)",
            crate::study::shipped_names().join(", ")
        );
    }
    let f = crate::study::shipped(&name);
    run_studies(&[f], &opts, report_seed, out.as_deref())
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
    if opts.retrain {
        bail!("--executor slurm submits a study as it is: no --retrain");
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
            (&["all", "--out", "o"][..], "`all` runs several"),
            (
                &["straight-line", "--config", "c.toml"][..],
                "unexpected argument '--config'",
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
