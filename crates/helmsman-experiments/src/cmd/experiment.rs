//! `helmsman experiment NAME [--quick] [--retrain] [--study FILE] [--report-seed S]`:
//! the studies (`configs/studies/NAME.toml`, or `--study FILE`, which then decides
//! everything; `all` runs every shipped study), each answered in one pass by
//! [`crate::study`], ending with its verdict table.
//!
//! The figure experiments `training`, `rudder-penalty` and `convergence` (and
//! `--config FILE`) still run the older drivers: each reads `configs/experiments/NAME.toml` (or `--config`), trains what
//! is not trained yet (finished trainings are reused, interrupted ones resume from their
//! last checkpoint), evaluates, and writes tables and figures under `results/NAME/`.
//! Ctrl-C (or SIGTERM) lets every running training finish its episode and write its
//! checkpoint, starts no other, and exits with status 130; a second one exits at once.
//! `--holdout-suite SEED` evaluates finished runs on a second suite of fresh starts.

use anyhow::{Result, bail};
use std::ffi::OsString;
use std::path::PathBuf;

use crate::experiment::{Options, Prepared};
use crate::plan::ExperimentKind;

const USAGE: &str =
    "usage: helmsman experiment NAME [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment --study FILE [--quick] [--retrain] [--report-seed SEED] [--out DIR]
       helmsman experiment NAME --config FILE [--quick] [--retrain] [--holdout-suite SEED]
       helmsman experiment NAME|--study FILE --executor slurm [--quick] [--out DIR] [--dry-run]

  NAME                  a shipped study (configs/studies/NAME.toml), `all` (every shipped
                        study, then their cells together), or a figure experiment
  --study FILE          run this study file; it decides everything (NAME is not needed)
  --quick               the same code path at a tiny size (under a minute)
  --retrain             train again even where finished trainings exist
  --report-seed SEED    score the study's rows on the report starts of SEED instead of
                        the study digest's (trains nothing new: finished runs and tunings
                        are reused), into <results>/report-seed-SEED/
  --out DIR             the study's results folder (default results/<study>[-quick]);
                        one study only
  --config FILE         an experiment config of the older drivers
  --executor E          `local` (the default: everything in this process) or `slurm`:
                        submit the study's jobs as Slurm job arrays instead, as
                        `helmsman study submit` does (which has the cluster's options:
                        partition, account, throttle, time; docs/cluster.md)
  --dry-run             with --executor slurm: write the scripts, submit nothing

  --holdout-suite SEED  evaluate the finished runs of straight-line or curved on a second
                        multi-start suite, its starts drawn from SEED instead of the
                        config's suite_seed, into <output>-holdout-SEED/ beside the
                        output folder (suite.csv, verdicts.csv, suite-runs.csv and
                        a copy of table.csv); trains nothing";

fn known() -> String {
    ExperimentKind::ALL.map(ExperimentKind::name).join(", ")
}

/// Entry point of `helmsman experiment`.
///
/// # Errors
/// Bad arguments, or the experiment's failure with its causes.
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut parser = lexopt::Parser::from_args(args);
    let mut name: Option<String> = None;
    let mut opts = Options::default();
    let mut study: Option<PathBuf> = None;
    let mut report_seed: Option<u64> = None;
    let mut out: Option<PathBuf> = None;
    let mut slurm = false;
    let mut dry_run = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("executor") => {
                let v = parser.value()?.string()?;
                slurm = match v.as_str() {
                    "local" => false,
                    "slurm" => true,
                    _ => bail!("--executor {v}: expected local or slurm"),
                };
            }
            Long("dry-run") => dry_run = true,
            Long("study") => study = Some(PathBuf::from(parser.value()?)),
            Long("report-seed") => {
                let v = parser.value()?;
                match v.to_str().and_then(|t| t.parse::<u64>().ok()) {
                    Some(seed) => report_seed = Some(seed),
                    None => bail!("--report-seed takes a seed (a whole number), got {v:?}"),
                }
            }
            Long("out") => {
                let o = PathBuf::from(parser.value()?);
                super::output_folder(&o)?;
                out = Some(o);
            }
            Long("quick") => opts.quick = true,
            Long("retrain") => opts.retrain = true,
            Long("config") => opts.config = Some(PathBuf::from(parser.value()?)),
            Long("holdout-suite") => {
                let v = parser.value()?;
                match v.to_str().and_then(|t| t.parse::<u64>().ok()) {
                    Some(seed) => opts.holdout_suite = Some(seed),
                    None => bail!("--holdout-suite takes a seed (a whole number), got {v:?}"),
                }
            }
            Short('h') | Long("help") => {
                println!(
                    "{USAGE}\n\nstudies: {}, all",
                    crate::study::shipped_names().join(", ")
                );
                println!("\nfigure experiments:");
                for k in ExperimentKind::ALL {
                    println!("  {:<16} {}", k.name(), k.description());
                }
                return Ok(());
            }
            Value(v) if name.is_none() => name = Some(v.string()?),
            other => return Err(other.unexpected().into()),
        }
    }
    if dry_run && !slurm {
        bail!("--dry-run applies to --executor slurm (writes its scripts, submits nothing)");
    }
    if slurm {
        return submit(name, study, &opts, report_seed, out, dry_run);
    }
    if let Some(file) = study {
        if name.is_some() || opts.config.is_some() {
            bail!("--study FILE decides everything: give no NAME and no --config with it");
        }
        return run_studies(&[file], &opts, report_seed, out.as_deref());
    }
    let Some(name) = name else {
        bail!("{USAGE}\nexperiments: {}", known());
    };
    if opts.config.is_none() {
        let shipped = crate::study::shipped_names();
        if name == "all" {
            let files: Vec<PathBuf> = shipped.iter().map(|n| crate::study::shipped(n)).collect();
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
    if out.is_some() {
        bail!(
            "--out applies to studies; `{name}` is a figure experiment (its config names its output)"
        );
    }
    if report_seed.is_some() {
        bail!("--report-seed applies to studies; `{name}` is a figure experiment");
    }
    let Some(kind) = ExperimentKind::from_name(&name) else {
        bail!("unknown experiment `{name}`; known: {}", known());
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
    let target: OsString = match (name, study) {
        (Some(_), Some(_)) => bail!("give a NAME or --study FILE, not both"),
        (None, Some(f)) => f.into(),
        (Some(n), None) if crate::study::shipped_names().contains(&n) => n.into(),
        (Some(n), None) => bail!(
            "--executor slurm runs studies ({}); `{n}` is none",
            crate::study::shipped_names().join(", ")
        ),
        (None, None) => bail!("{USAGE}"),
    };
    let mut args: Vec<OsString> = vec!["submit".into(), target];
    if opts.quick {
        args.push("--quick".into());
    }
    if let Some(o) = out {
        args.extend(["--out".into(), o.into_os_string()]);
    }
    if dry_run {
        args.push("--dry-run".into());
    }
    super::study::run(args)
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
