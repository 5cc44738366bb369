//! `helmsman study jobs|run-job|report|submit STUDY ...`: a study as a list of
//! independent jobs ([`crate::study::jobs`]), one of them run at a time
//! ([`crate::study::execute`]), or all of them submitted to Slurm
//! ([`crate::study::slurm`]). STUDY is a shipped study's name or a study file.

use anyhow::{Context, Result, bail};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

use crate::study::{execute, file, jobs, plan, slurm};

const USAGE: &str =
    "usage: helmsman study jobs STUDY [--quick] [--out DIR] [--format table|tsv|json]
       helmsman study run-job STUDY INDEX [--quick] [--out DIR]
       helmsman study report STUDY [--quick] [--out DIR]
       helmsman study submit STUDY [--quick] [--out DIR] [--dry-run] [--partition P]
                             [--account A] [--throttle N] [--time T] [--binary PATH]

  STUDY           a shipped study (configs/studies/NAME.toml) or a study file
  --quick         the study's tiny version (as `helmsman experiment NAME --quick`)
  --out DIR       results folder (default results/<study>[-quick]); on a cluster, one
                  that every node sees

  jobs            the job list: each cell's tuning, each training run, the report
                  (inputs, outputs, cores, memory and expected time; `done` where its
                  outputs are there)
  run-job         run job INDEX of that list, as a local run would (a Slurm array task
                  runs this with INDEX = $SLURM_ARRAY_TASK_ID); a finished job is a no-op
  report          score, judge and report; refuses, naming them, while any tuning or
                  run is missing
  submit          write <results>/slurm/{tune,train,report}.sbatch for the jobs not yet
                  done and submit them with sbatch (tunings, then trainings, then the
                  report with --dependency=afterok); prints the job ids
    --dry-run     write the scripts and print the sbatch commands; submit nothing
    --partition P, --account A   passed to every job
    --throttle N  at most N tasks of an array at a time (--array=...%N)
    --time T      time limit of every job (Slurm's form, e.g. 2:00:00); default four
                  times the job's expected time plus ten minutes
    --binary PATH the helmsman binary the jobs run (default: this one; $HELMSMAN at
                  run time overrides it)";

/// What to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Action {
    Jobs,
    RunJob,
    Report,
    Submit,
}

/// Everything the command line gave.
#[derive(Debug, Default)]
struct Args {
    study: Option<String>,
    index: Option<usize>,
    quick: bool,
    out: Option<PathBuf>,
    format: Option<String>,
    dry_run: bool,
    slurm: slurm::Options,
}

/// Entry point of `helmsman study`.
///
/// # Errors
/// Bad arguments, or the action's failure with its causes.
pub fn run(args: Vec<OsString>) -> Result<()> {
    let mut args = args.into_iter();
    let Some(action) = args.next() else {
        bail!("{USAGE}");
    };
    let action = match action.to_string_lossy().as_ref() {
        "jobs" => Action::Jobs,
        "run-job" => Action::RunJob,
        "report" => Action::Report,
        "submit" => Action::Submit,
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            return Ok(());
        }
        other => bail!("unknown action `{other}`\n\n{USAGE}"),
    };
    let Some(a) = parse(action, args.collect())? else {
        println!("{USAGE}");
        return Ok(());
    };
    let p = load(&a)?;
    match action {
        Action::Jobs => {
            let list = jobs::list(&p);
            let text = match a.format.as_deref().unwrap_or("table") {
                "table" => jobs::table(&p, &list),
                "tsv" => jobs::tsv(&p, &list),
                "json" => jobs::json(&p, &list),
                f => bail!("--format {f}: expected table, tsv or json"),
            };
            print!("{text}");
        }
        Action::RunJob => {
            crate::interrupt::install()?;
            let index = a.index.context("run-job needs an INDEX")?;
            println!("{}", execute::run_job(&p, index)?);
        }
        Action::Report => {
            crate::interrupt::install()?;
            let v = execute::report(&p)?;
            println!(
                "\n{}\n\n{}",
                crate::study::verdict::sentence(&p, &v),
                crate::study::report::verdict_table(&v)
            );
        }
        Action::Submit => submit(&p, &a)?,
    }
    Ok(())
}

/// Parses the arguments after the action; `None` for `--help`.
fn parse(action: Action, args: Vec<OsString>) -> Result<Option<Args>> {
    use lexopt::prelude::*;
    let mut parser = lexopt::Parser::from_args(args);
    let mut a = Args::default();
    let submit_only = |name: &str| -> Result<()> {
        if action == Action::Submit {
            Ok(())
        } else {
            bail!("--{name} applies to `helmsman study submit` only")
        }
    };
    while let Some(arg) = parser.next()? {
        match arg {
            Long("quick") => a.quick = true,
            Long("out") => a.out = Some(PathBuf::from(parser.value()?)),
            Long("format") if action == Action::Jobs => a.format = Some(parser.value()?.string()?),
            Long("dry-run") => {
                submit_only("dry-run")?;
                a.dry_run = true;
            }
            Long("partition") => {
                submit_only("partition")?;
                a.slurm.partition = Some(parser.value()?.string()?);
            }
            Long("account") => {
                submit_only("account")?;
                a.slurm.account = Some(parser.value()?.string()?);
            }
            Long("throttle") => {
                submit_only("throttle")?;
                let n = super::count(&mut parser, "--throttle")?;
                if n == 0 {
                    bail!("--throttle 0: give at least 1 task at a time");
                }
                a.slurm.throttle = Some(usize::try_from(n).context("--throttle: too large")?);
            }
            Long("time") => {
                submit_only("time")?;
                a.slurm.time = Some(parser.value()?.string()?);
            }
            Long("binary") => {
                submit_only("binary")?;
                a.slurm.binary = PathBuf::from(parser.value()?);
            }
            Short('h') | Long("help") => return Ok(None),
            Value(v) if a.study.is_none() => a.study = Some(v.string()?),
            Value(v) if action == Action::RunJob && a.index.is_none() => {
                let s = v.string()?;
                a.index = Some(
                    s.parse()
                        .with_context(|| format!("INDEX: `{s}` is not a job index (0, 1, ...)"))?,
                );
            }
            other => return Err(other.unexpected().into()),
        }
    }
    if a.study.is_none() {
        bail!("give a STUDY (a shipped study's name or a study file)\n\n{USAGE}");
    }
    if let Some(out) = &a.out {
        super::output_folder(out)?;
    }
    Ok(Some(a))
}

/// The study file the arguments name, and how a task names it (the shipped name, or
/// the file's absolute path).
fn study_file(a: &Args) -> Result<(PathBuf, String)> {
    let study = a.study.as_deref().unwrap_or_default();
    let shipped = crate::study::shipped_names();
    if shipped.iter().any(|n| n == study) {
        Ok((crate::study::shipped(study), study.to_owned()))
    } else if Path::new(study).is_file() {
        let abs = std::path::absolute(study)?;
        Ok((PathBuf::from(study), abs.display().to_string()))
    } else {
        bail!(
            "`{study}` is no shipped study ({}) and no study file",
            shipped.join(", ")
        )
    }
}

/// The plan of the study the arguments name (read as `helmsman experiment` reads it).
fn load(a: &Args) -> Result<plan::Plan> {
    let (f, _) = study_file(a)?;
    let resolved = file::load(&crate::workspace::resolve(&f))?;
    let out = match &a.out {
        Some(o) => Some(std::path::absolute(o)?),
        None => None,
    };
    let popts = plan::PlanOptions {
        quick: a.quick,
        report_seed: None,
        out,
    };
    Ok(plan::plan(&resolved, &popts)?)
}

/// `helmsman study submit`.
fn submit(p: &plan::Plan, a: &Args) -> Result<()> {
    let mut opts = a.slurm.clone();
    opts.study = study_file(a)?.1;
    if opts.binary.as_os_str().is_empty() {
        opts.binary = std::env::current_exe().context("cannot tell this binary's path")?;
    }
    opts.binary = std::path::absolute(&opts.binary)?;
    let list = jobs::list(p);
    let batches = slurm::batches(p, &list, &opts);
    if batches.len() == 1 && jobs::is_done(p, &list[list.len() - 1]) {
        println!(
            "{}: every job is done; results in {}",
            p.name,
            p.out.display()
        );
        return Ok(());
    }
    if !a.dry_run {
        let queued = slurm::still_queued(p)?;
        if !queued.is_empty() {
            bail!(
                "{}: the last submission's jobs {} are still queued or running; wait for them \
                 (squeue -j {}) or cancel them (scancel) before submitting again",
                p.name,
                queued.join(", "),
                queued.join(",")
            );
        }
    }
    let paths = slurm::write(p, &batches)?;
    if a.dry_run {
        println!("{}: wrote {} scripts; to submit them:", p.name, paths.len());
        for (b, path) in batches.iter().zip(&paths) {
            let after: Vec<String> = b.after.iter().map(|s| format!("${s}")).collect();
            let after: Vec<&str> = after.iter().map(String::as_str).collect();
            let args = slurm::sbatch_args(path, &after);
            println!("  {}=$(sbatch {})", b.stage, args.join(" "));
        }
        return Ok(());
    }
    let done = slurm::submit(p, &batches, &paths)?;
    for s in &done {
        println!("submitted {} {} (jobs {})", s.stage, s.job_id, s.indices);
    }
    let ids: Vec<&str> = done.iter().map(|s| s.job_id.as_str()).collect();
    println!(
        "follow them: squeue -j {}; logs in {}; then the report in {}",
        ids.join(","),
        slurm::folder(p).join("logs").display(),
        p.out.join("verdict.md").display()
    );
    Ok(())
}
