//! The Slurm executor: a study's unfinished [`jobs`] as `sbatch` scripts in
//! `<results>/slurm/`, one job array per stage (tunings, then trainings, each task
//! `helmsman study run-job STUDY $SLURM_ARRAY_TASK_ID`), then one report job that
//! waits for them (`--dependency=afterok`, `--kill-on-invalid-dep=yes`). Tasks are
//! `--requeue`able (a requeued task resumes its run from the last checkpoint) and log
//! with `--open-mode=append` into `<results>/slurm/logs/`, so a requeued task's log
//! keeps every attempt. The scripts name only the binary and the study and results
//! paths they were written for (from the options, or the running binary itself).
//!
//! ```
//! use helmsman_experiments::study::{file, jobs, plan, slurm};
//! use helmsman_experiments::workspace::resolve;
//! let r = file::load(&resolve("configs/studies/straight-line.toml".as_ref()))?;
//! let out = std::env::temp_dir().join("helmsman-doc-slurm");
//! let popts = plan::PlanOptions { quick: true, out: Some(out), ..Default::default() };
//! let p = plan::plan(&r, &popts)?;
//! let opts = slurm::Options { binary: "/opt/helmsman".into(), ..Default::default() };
//! let batches = slurm::batches(&p, &jobs::list(&p), &opts);
//! // Residual arms read their cell's tuned baseline: tune, then train, then report.
//! assert_eq!(batches.iter().map(|b| b.stage).collect::<Vec<_>>(), ["tune", "train", "report"]);
//! assert!(batches[1].script.contains("#SBATCH --requeue"));
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::jobs::{self, JobKind, StudyJob};
use super::plan::Plan;
use crate::error::{Error, Result, read_err, write_err};

/// Submission options that are not part of the study.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// How the tasks name the study: a shipped study's name (found from the job's
    /// working folder, the one `sbatch` ran in), or a study file's absolute path; empty
    /// for the plan's file.
    pub study: String,
    /// The `helmsman` binary the tasks run (on a filesystem every node sees).
    pub binary: PathBuf,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// Most tasks of one array running at a time (`--array=…%N`).
    pub throttle: Option<usize>,
    /// `--time` of every job, in Slurm's form; default from the expected times.
    pub time: Option<String>,
}

/// One `sbatch` script: a stage's unfinished jobs.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    /// `tune`, `train` or `report`.
    pub stage: &'static str,
    /// The job indices it runs (array task ids; the report's one index).
    pub indices: Vec<usize>,
    /// The stages of the batches before it that it waits for (`afterok` on each).
    pub after: Vec<&'static str>,
    /// The script's text.
    pub script: String,
}

impl Batch {
    /// The script's file name.
    #[must_use]
    pub fn file_name(&self) -> String {
        format!("{}.sbatch", self.stage)
    }
}

/// A submitted batch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Submitted {
    /// `tune`, `train` or `report`.
    pub stage: String,
    /// Slurm's job id (of the array, for an array).
    pub job_id: String,
    /// The job indices.
    pub indices: String,
}

/// File of the jobs submitted last, `stage\tjob_id\tindices` per line.
pub const SUBMITTED_FILE: &str = "submitted.tsv";

/// The folder of the scripts and logs.
#[must_use]
pub fn folder(plan: &Plan) -> PathBuf {
    plan.out.join("slurm")
}

/// The batches of a study's unfinished jobs, in submission order: the tuning array
/// (when a tuning is missing), the training array (when a run is missing), the report.
/// A training array waits for the tuning array only when one of its runs reads a
/// tuning; the report waits for every batch before it.
#[must_use]
pub fn batches(plan: &Plan, list: &[StudyJob], opts: &Options) -> Vec<Batch> {
    let todo = |f: fn(JobKind) -> bool| -> Vec<&StudyJob> {
        list.iter()
            .filter(|j| f(j.kind) && !jobs::is_done(plan, j))
            .collect()
    };
    let tune = todo(|k| matches!(k, JobKind::Tune(_)));
    let train = todo(|k| matches!(k, JobKind::Train(_)));
    let mut out = Vec::new();
    if !tune.is_empty() {
        out.push(batch(plan, "tune", &tune, Vec::new(), opts));
    }
    if !train.is_empty() {
        let waits = !tune.is_empty()
            && train
                .iter()
                .any(|j| j.after.iter().any(|a| tune.iter().any(|t| t.index == *a)));
        let after = if waits { vec!["tune"] } else { Vec::new() };
        out.push(batch(plan, "train", &train, after, opts));
    }
    if let Some(report) = list.iter().find(|j| j.kind == JobKind::Report) {
        let after = out.iter().map(|b| b.stage).collect();
        out.push(batch(plan, "report", &[report], after, opts));
    }
    out
}

/// One stage's script.
fn batch(
    plan: &Plan,
    stage: &'static str,
    jobs: &[&StudyJob],
    after: Vec<&'static str>,
    opts: &Options,
) -> Batch {
    let indices: Vec<usize> = jobs.iter().map(|j| j.index).collect();
    let array = stage != "report";
    let logs = folder(plan).join("logs");
    let cores = jobs.iter().map(|j| j.cores).max().unwrap_or(1);
    let mem = jobs.iter().map(|j| j.memory_mib).max().unwrap_or(256);
    let expected = jobs.iter().map(|j| j.expected_s).fold(0.0, f64::max);
    let mut s = format!(
        "#!/bin/bash\n# {}: {stage} job{} {} of `helmsman study jobs` (written by `helmsman study submit`).\n",
        plan.name,
        if indices.len() == 1 { "" } else { "s" },
        jobs::ranges(&indices)
    );
    let mut opt = |k: &str, v: &str| {
        let _ = writeln!(s, "#SBATCH --{k}{}{v}", if v.is_empty() { "" } else { "=" });
    };
    opt("job-name", &format!("{}-{stage}", plan.name));
    if array {
        let throttle = opts.throttle.map_or(String::new(), |n| format!("%{n}"));
        opt("array", &format!("{}{throttle}", jobs::ranges(&indices)));
    }
    opt("ntasks", "1");
    opt("cpus-per-task", &cores.to_string());
    opt("mem", &format!("{mem}M"));
    opt(
        "time",
        &opts.time.clone().unwrap_or_else(|| time_limit(expected)),
    );
    opt("requeue", "");
    opt("open-mode", "append");
    let log = if array { "%x-%A_%a.out" } else { "%x-%j.out" };
    opt("output", &logs.join(log).display().to_string());
    if !after.is_empty() {
        opt("kill-on-invalid-dep", "yes");
    }
    if let Some(p) = &opts.partition {
        opt("partition", p);
    }
    if let Some(a) = &opts.account {
        opt("account", a);
    }
    let index = if array {
        "\"$SLURM_ARRAY_TASK_ID\"".to_owned()
    } else {
        indices.first().map_or(0, |i| *i).to_string()
    };
    let _ = write!(
        s,
        "\nset -eu\nHELMSMAN=\"${{HELMSMAN:-{}}}\"\nexec \"$HELMSMAN\" study run-job {} {index}{} --out {}\n",
        quote(&opts.binary.display().to_string()),
        quote(&if opts.study.is_empty() {
            plan.file.display().to_string()
        } else {
            opts.study.clone()
        }),
        if plan.quick { " --quick" } else { "" },
        quote(&plan.out.display().to_string()),
    );
    Batch {
        stage,
        indices,
        after,
        script: s,
    }
}

/// A time limit from an expected time: four times it plus ten minutes, `HH:MM:SS`.
#[must_use]
pub fn time_limit(expected_s: f64) -> String {
    let s = (expected_s.max(0.0) * 4.0 + 600.0).ceil() as u64;
    let m = s.div_ceil(60);
    format!("{:02}:{:02}:00", m / 60, m % 60)
}

/// A shell word: as is when plain, else single-quoted.
fn quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-:+=,@%".contains(c))
    {
        s.to_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Writes the batches' scripts into [`folder`] (and its `logs/`); returns their paths.
///
/// # Errors
/// [`Error::Write`].
pub fn write(plan: &Plan, batches: &[Batch]) -> Result<Vec<PathBuf>> {
    let dir = folder(plan);
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(write_err(&logs))?;
    let mut paths = Vec::new();
    for b in batches {
        let path = dir.join(b.file_name());
        crate::report::write_text(&path, &b.script)?;
        paths.push(path);
    }
    Ok(paths)
}

/// The `sbatch` command line of a batch, given the job ids it waits for.
#[must_use]
pub fn sbatch_args(script: &Path, after: &[&str]) -> Vec<String> {
    let mut a = vec!["--parsable".to_owned()];
    if !after.is_empty() {
        a.push(format!("--dependency=afterok:{}", after.join(":")));
    }
    a.push(script.display().to_string());
    a
}

/// The jobs of the last submission that Slurm still has queued or running.
///
/// # Errors
/// An unreadable record of the last submission.
pub fn still_queued(plan: &Plan) -> Result<Vec<String>> {
    let path = folder(plan).join(SUBMITTED_FILE);
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&path).map_err(read_err(&path))?;
    let ids: Vec<&str> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split('\t').nth(1))
        .filter(|id| !id.is_empty())
        .collect();
    if ids.is_empty() {
        return Ok(Vec::new());
    }
    let out = Command::new("squeue")
        .args(["-h", "-o", "%i", "-j", &ids.join(",")])
        .output();
    // No squeue, or jobs Slurm has forgotten: nothing is queued.
    Ok(out.map_or(Vec::new(), |o| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::to_owned)
            .collect()
    }))
}

/// Submits the written batches in order with `sbatch`, each waiting for the ones before
/// it that it must, and records them in [`SUBMITTED_FILE`].
///
/// # Errors
/// [`Error::Submit`] with `sbatch`'s message, or an unwritable record.
pub fn submit(plan: &Plan, batches: &[Batch], paths: &[PathBuf]) -> Result<Vec<Submitted>> {
    let mut done: Vec<Submitted> = Vec::new();
    for (b, path) in batches.iter().zip(paths) {
        let after: Vec<&str> = done
            .iter()
            .filter(|s| b.after.contains(&s.stage.as_str()))
            .map(|s| s.job_id.as_str())
            .collect();
        let args = sbatch_args(path, &after);
        let out = Command::new("sbatch")
            .args(&args)
            .output()
            .map_err(|e| Error::Submit {
                script: path.clone(),
                reason: format!("could not start sbatch: {e}"),
            })?;
        if !out.status.success() {
            return Err(Error::Submit {
                script: path.clone(),
                reason: String::from_utf8_lossy(&out.stderr).trim().to_owned(),
            });
        }
        let text = String::from_utf8_lossy(&out.stdout);
        let id = text.trim().split(';').next().unwrap_or("").to_owned();
        if id.is_empty() {
            return Err(Error::Submit {
                script: path.clone(),
                reason: "sbatch printed no job id".into(),
            });
        }
        done.push(Submitted {
            stage: b.stage.to_owned(),
            job_id: id,
            indices: jobs::ranges(&b.indices),
        });
        record(plan, &done)?;
    }
    Ok(done)
}

/// Writes [`SUBMITTED_FILE`].
fn record(plan: &Plan, done: &[Submitted]) -> Result<()> {
    let mut text = String::from("stage\tjob_id\tindices\n");
    for s in done {
        let _ = writeln!(text, "{}\t{}\t{}", s.stage, s.job_id, s.indices);
    }
    crate::report::write_text(&folder(plan).join(SUBMITTED_FILE), &text)
}
