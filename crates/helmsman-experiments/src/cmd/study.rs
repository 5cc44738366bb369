//! `helmsman study jobs|run-job|report|submit STUDY ...`: a study as a list of
//! independent jobs ([`crate::study::jobs`]), one of them run at a time
//! ([`crate::study::execute`]), or all of them submitted to Slurm
//! ([`crate::study::slurm`]). STUDY is a shipped study's name or a study file.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

use crate::study::{execute, file, jobs, plan, slurm};

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
A study as a list of independent jobs (each cell's tuning, each training run, the
report), one of them run at a time, or all of them submitted to Slurm. STUDY is a
shipped study (configs/studies/NAME.toml) or a study file.";

/// The arguments of `helmsman study`.
#[derive(Debug, Clone, clap::Args)]
#[command(subcommand_required = true)]
pub struct StudyArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: Action,
}

/// What `helmsman study` does.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum Action {
    /// The job list: each cell's tuning, each training run, the report (inputs,
    /// outputs, cores, memory and expected time; `done` where its outputs are there).
    Jobs(JobsArgs),
    /// Run job INDEX of that list, as a local run would (a Slurm array task runs this
    /// with INDEX = $SLURM_ARRAY_TASK_ID); a finished job is a no-op.
    RunJob(RunJobArgs),
    /// Score, judge and report; refuses, naming them, while any tuning or run is
    /// missing.
    Report(StudyTarget),
    /// Write `<results>/slurm/{tune,train,report}.sbatch` for the jobs not yet done and
    /// submit them with sbatch (tunings, then trainings, then the report with
    /// --dependency=afterok); prints the job ids.
    Submit(SubmitArgs),
}

/// The study an action works on, and its results folder.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct StudyTarget {
    /// A shipped study (configs/studies/NAME.toml) or a study file.
    #[arg(value_name = "STUDY")]
    pub study: String,
    /// The study's tiny version (as `helmsman experiment NAME --quick`).
    #[arg(long)]
    pub quick: bool,
    /// Results folder [default: `results/<study>[-quick]`]; on a cluster, one that every
    /// node sees.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// How `helmsman study jobs` prints the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// An aligned table for reading.
    Table,
    /// Tab-separated values.
    Tsv,
    /// JSON.
    Json,
}

/// The arguments of `helmsman study jobs`.
#[derive(Debug, Clone, clap::Args)]
pub struct JobsArgs {
    /// The study.
    #[command(flatten)]
    pub target: StudyTarget,
    /// The list's format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// The arguments of `helmsman study run-job`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunJobArgs {
    /// The study.
    #[command(flatten)]
    pub target: StudyTarget,
    /// The job's index in `helmsman study jobs` (0, 1, ...).
    #[arg(value_name = "INDEX",
          value_parser = |s: &str| s.parse::<usize>()
              .map_err(|_| format!("`{s}` is not a job index (0, 1, ...)")))]
    pub index: usize,
}

/// The arguments of `helmsman study submit`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct SubmitArgs {
    /// The study.
    #[command(flatten)]
    pub target: StudyTarget,
    /// Write the scripts and print the sbatch commands; submit nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// The Slurm partition, passed to every job.
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// The Slurm account, passed to every job.
    #[arg(long, value_name = "A")]
    pub account: Option<String>,
    /// At most N tasks of an array at a time (--array=...%N; N ≥ 1) [default: no limit].
    #[arg(long, value_name = "N", value_parser = throttle)]
    pub throttle: Option<usize>,
    /// Time limit of every job (Slurm's form, e.g. 2:00:00) [default: four times the
    /// job's expected time plus ten minutes].
    #[arg(long, value_name = "T")]
    pub time: Option<String>,
    /// The helmsman binary the jobs run [default: this one; $HELMSMAN at run time
    /// overrides it].
    #[arg(long, value_name = "PATH")]
    pub binary: Option<PathBuf>,
}

/// `--throttle`: a whole number ≥ 1.
fn throttle(s: &str) -> Result<usize, String> {
    let n = super::count(s)?;
    if n == 0 {
        return Err("0: give at least 1 task at a time".to_owned());
    }
    usize::try_from(n).map_err(|_| format!("{n}: too large"))
}

/// Entry point of `helmsman study`.
///
/// # Errors
/// A refused output folder, an unknown study, or the action's failure with its causes.
pub fn run(args: StudyArgs) -> Result<()> {
    match args.action {
        Action::Jobs(a) => {
            let p = load(&a.target)?;
            let list = jobs::list(&p);
            let text = match a.format {
                Format::Table => jobs::table(&p, &list),
                Format::Tsv => jobs::tsv(&p, &list),
                Format::Json => jobs::json(&p, &list),
            };
            print!("{text}");
        }
        Action::RunJob(a) => {
            let p = load(&a.target)?;
            crate::interrupt::install()?;
            println!("{}", execute::run_job(&p, a.index)?);
        }
        Action::Report(a) => {
            let p = load(&a)?;
            crate::interrupt::install()?;
            let v = execute::report(&p)?;
            println!(
                "\n{}\n\n{}",
                crate::study::verdict::sentence(&p, &v),
                crate::study::report::verdict_table(&v)
            );
        }
        Action::Submit(a) => {
            let p = load(&a.target)?;
            submit(&p, &a)?;
        }
    }
    Ok(())
}

/// The study file the arguments name, and how a task names it (the shipped name, or
/// the file's absolute path).
fn study_file(a: &StudyTarget) -> Result<(PathBuf, String)> {
    let study = a.study.as_str();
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
fn load(a: &StudyTarget) -> Result<plan::Plan> {
    if let Some(out) = &a.out {
        super::output_folder(out)?;
    }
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
fn submit(p: &plan::Plan, a: &SubmitArgs) -> Result<()> {
    let binary = match &a.binary {
        Some(b) if !b.as_os_str().is_empty() => b.clone(),
        _ => std::env::current_exe().context("cannot tell this binary's path")?,
    };
    let opts = slurm::Options {
        study: study_file(&a.target)?.1,
        binary: std::path::absolute(&binary)?,
        partition: a.partition.clone(),
        account: a.account.clone(),
        throttle: a.throttle,
        time: a.time.clone(),
    };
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

super::run_from!("study", Study);
