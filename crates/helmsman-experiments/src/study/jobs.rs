//! A study's plan as a list of independent jobs, for an executor that runs them apart
//! (one process each, on any machine that sees the results folder):
//!
//! ```text
//! 0 .. C          tune cell c          → tuning/<cell>.toml, tuning/<cell>-base.toml
//! C .. C + J      train run j          → runs/<run>/ (reads its cell's base tuning when
//!                                         the arm corrects the tuned baseline)
//! C + J           report (score, verdict, report; needs every tuning and run)
//! ```
//!
//! Each job names its inputs, outputs, the jobs it waits for, and its resource needs
//! (cores, a memory estimate, an expected time from its budget). [`crate::study::execute`]
//! runs one job through the same code as a local run.
//!
//! ```
//! use helmsman_experiments::study::{file, jobs, plan};
//! use helmsman_experiments::workspace::resolve;
//! let r = file::load(&resolve("configs/studies/straight-line.toml".as_ref()))?;
//! let p = plan::plan(&r, &plan::PlanOptions { quick: true, ..Default::default() })?;
//! let list = jobs::list(&p);
//! assert_eq!(list.len(), p.cells.len() + p.jobs.len() + 1);
//! assert!(matches!(list.last().map(|j| j.kind), Some(jobs::JobKind::Report)));
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use super::plan::{Plan, RowKind};
use crate::config::ResidualConfig;

/// Simulated seconds per core-second of one environment step with a classical
/// controller or a linear policy (vessel model, LOS, reward), measured on the quick
/// studies on a 2-core machine; the basis of every expected time.
pub const SIM_SECONDS_PER_CORE_SECOND: f64 = 20_000.0;
/// Simulated seconds per core-second of DDPG training (one network update per step).
pub const DDPG_SIM_SECONDS_PER_CORE_SECOND: f64 = 400.0;
/// Start-up of one process (reading the study, planning, loading), seconds.
pub const STARTUP_S: f64 = 2.0;

/// What a job does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// Tune every tuned law of one cell (index into [`Plan::cells`]).
    Tune(usize),
    /// Train one run (index into [`Plan::jobs`]).
    Train(usize),
    /// Score every row of every cell, then the verdict and the report.
    Report,
}

impl JobKind {
    /// `tune`, `train` or `report`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Tune(_) => "tune",
            Self::Train(_) => "train",
            Self::Report => "report",
        }
    }
}

/// One job of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyJob {
    /// Its index in the list (the `INDEX` of `helmsman study run-job`).
    pub index: usize,
    /// What it does.
    pub kind: JobKind,
    /// Name: the cell's slug, the run's name, or `report`.
    pub name: String,
    /// Files and folders it reads (besides the study file and the shipped configs).
    pub inputs: Vec<PathBuf>,
    /// Files and folders it writes.
    pub outputs: Vec<PathBuf>,
    /// Indices of the jobs whose outputs it reads.
    pub after: Vec<usize>,
    /// Cores it uses.
    pub cores: usize,
    /// Memory estimate, MiB.
    pub memory_mib: u64,
    /// Expected time on one machine like the measured one, s (an estimate from the
    /// budget, see [`SIM_SECONDS_PER_CORE_SECOND`]).
    pub expected_s: f64,
}

/// The jobs of a plan, in index order: tunings, trainings, the report.
#[must_use]
pub fn list(plan: &Plan) -> Vec<StudyJob> {
    let mut out = Vec::new();
    for (ci, cell) in plan.cells.iter().enumerate() {
        out.push(StudyJob {
            index: out.len(),
            kind: JobKind::Tune(ci),
            name: cell.slug.clone(),
            inputs: Vec::new(),
            outputs: vec![tuning_record(plan, ci), cell.base_file.clone()],
            after: Vec::new(),
            cores: 1,
            memory_mib: 256,
            expected_s: tune_seconds(plan),
        });
    }
    let tunings = plan.cells.len();
    for (ji, job) in plan.jobs.iter().enumerate() {
        let base = job.spec.residual.as_ref().map(|r: &ResidualConfig| &r.los);
        let ars = job.spec.ars.is_some();
        out.push(StudyJob {
            index: out.len(),
            kind: JobKind::Train(ji),
            name: job.spec.name.clone(),
            inputs: base.into_iter().cloned().collect(),
            outputs: vec![job.spec.dir.path().to_path_buf()],
            after: base.map(|_| vec![job.cell]).unwrap_or_default(),
            cores: if ars { plan.threads } else { 1 },
            memory_mib: if ars { 512 } else { 2048 },
            expected_s: train_seconds(plan, ji),
        });
    }
    let mut inputs: Vec<PathBuf> = (0..tunings).map(|c| tuning_record(plan, c)).collect();
    inputs.extend(plan.jobs.iter().map(|j| j.spec.dir.path().to_path_buf()));
    out.push(StudyJob {
        index: out.len(),
        kind: JobKind::Report,
        name: "report".into(),
        inputs,
        outputs: super::report::REPORT_FILES
            .iter()
            .chain([&super::report::MANIFEST])
            .map(|f| plan.out.join(f))
            .collect(),
        after: (0..out.len()).collect(),
        cores: plan.threads,
        memory_mib: 1024,
        expected_s: report_seconds(plan),
    });
    out
}

/// The tuning record of a cell (`tuning/<cell>.toml`).
#[must_use]
pub fn tuning_record(plan: &Plan, cell: usize) -> PathBuf {
    let c = &plan.cells[cell];
    c.base_file.with_file_name(format!("{}.toml", c.slug))
}

/// Whether a job's outputs are there: a tuning recorded for this study's digest, a
/// finished run, a report written after both.
#[must_use]
pub fn is_done(plan: &Plan, job: &StudyJob) -> bool {
    match job.kind {
        JobKind::Tune(ci) => tuning_done(plan, ci),
        JobKind::Train(ji) => {
            let s = &plan.jobs[ji].spec;
            s.dir.is_done(s.episodes)
        }
        JobKind::Report => super::report::verify(&plan.out).is_ok_and(|d| d == plan.digest),
    }
}

/// Whether a cell's tuning record belongs to this study.
fn tuning_done(plan: &Plan, cell: usize) -> bool {
    let rec = tuning_record(plan, cell);
    std::fs::read_to_string(&rec)
        .ok()
        .and_then(|t| toml::from_str::<super::tune::CellTuning>(&t).ok())
        .is_some_and(|t| t.study_digest == plan.digest)
        && plan.cells[cell].base_file.is_file()
}

/// The tunings and runs the report needs that are not there (their paths).
#[must_use]
pub fn missing(plan: &Plan) -> Vec<PathBuf> {
    list(plan)
        .iter()
        .filter(|j| j.kind != JobKind::Report && !is_done(plan, j))
        .flat_map(|j| j.outputs.first().cloned())
        .collect()
}

/// Simulated seconds of one selection episode and of one report episode.
fn episode_seconds(plan: &Plan) -> (f64, f64) {
    (
        plan.episodes.selection_time_limit,
        plan.episodes.report_time_limit,
    )
}

/// Expected seconds of a cell's tuning.
fn tune_seconds(plan: &Plan) -> f64 {
    let laws = plan
        .rows
        .iter()
        .filter(|r| matches!(r.kind, RowKind::Tuned(_)))
        .count();
    let (selection, _) = episode_seconds(plan);
    let sim = (laws * plan.search_evaluations * plan.sets.selection) as f64 * selection;
    STARTUP_S + sim / SIM_SECONDS_PER_CORE_SECOND
}

/// Expected seconds of a training run.
fn train_seconds(plan: &Plan, job: usize) -> f64 {
    let j = &plan.jobs[job];
    let env = &j.spec.env;
    let episode = env.max_steps as f64 * env.dt;
    match &j.spec.ars {
        Some(a) => {
            let fitting = (a.generations * 2 * a.directions * a.episodes) as f64;
            let checks = (a.generations / a.validate_every.max(1)) as f64;
            let validation = checks * a.validation_episodes as f64;
            let sim = (fitting + validation) * episode;
            STARTUP_S + sim / (SIM_SECONDS_PER_CORE_SECOND * plan.threads.max(1) as f64)
        }
        None => STARTUP_S + j.spec.episodes as f64 * episode / DDPG_SIM_SECONDS_PER_CORE_SECOND,
    }
}

/// Expected seconds of the report: every row of every cell on the selection and the
/// report starts and the thesis's start.
fn report_seconds(plan: &Plan) -> f64 {
    let mut sim = 0.0;
    for _ in &plan.cells {
        let (selection, report) = episode_seconds(plan);
        let runs_per_row = plan.rows.len() as f64;
        sim += runs_per_row
            * (plan.sets.selection as f64 * selection + (plan.sets.report + 1) as f64 * report);
    }
    STARTUP_S + sim / (SIM_SECONDS_PER_CORE_SECOND * plan.threads.max(1) as f64)
}

/// The longest chain of expected times through the dependencies, s: the wall time of
/// the study with as many machines as it has jobs.
#[must_use]
pub fn critical_path_s(jobs: &[StudyJob]) -> f64 {
    let mut finish = vec![0.0f64; jobs.len()];
    for j in jobs {
        let start = j.after.iter().map(|&a| finish[a]).fold(0.0, f64::max);
        finish[j.index] = start + j.expected_s;
    }
    finish.iter().copied().fold(0.0, f64::max)
}

/// The sum of expected core-seconds of every job.
#[must_use]
pub fn total_core_s(jobs: &[StudyJob]) -> f64 {
    jobs.iter().map(|j| j.expected_s * j.cores as f64).sum()
}

/// Expected wall time on `nodes` machines of `cores` cores each: the larger of the
/// critical path and the work spread evenly over every core (an estimate; it ignores
/// queueing and start-up).
#[must_use]
pub fn wall_estimate_s(jobs: &[StudyJob], nodes: usize, cores: usize) -> f64 {
    let spread = total_core_s(jobs) / (nodes.max(1) * cores.max(1)) as f64;
    critical_path_s(jobs).max(spread)
}

/// The list as an aligned table (one line per job, then the totals).
#[must_use]
pub fn table(plan: &Plan, jobs: &[StudyJob]) -> String {
    let mut s = format!(
        "{:>5}  {:<6}  {:<44}  {:>5}  {:>7}  {:>9}  {:<5}  {:<12}\n",
        "index", "kind", "name", "cores", "mem MiB", "expect s", "done", "after"
    );
    for j in jobs {
        let _ = writeln!(
            s,
            "{:>5}  {:<6}  {:<44}  {:>5}  {:>7}  {:>9.1}  {:<5}  {:<12}",
            j.index,
            j.kind.name(),
            j.name,
            j.cores,
            j.memory_mib,
            j.expected_s,
            if is_done(plan, j) { "yes" } else { "no" },
            ranges(&j.after)
        );
    }
    let _ = writeln!(
        s,
        "\n{} jobs; {:.0} core-s in all; critical path {:.0} s; results in {}",
        jobs.len(),
        total_core_s(jobs),
        critical_path_s(jobs),
        plan.out.display()
    );
    let cores = plan.threads.max(1);
    let one = wall_estimate_s(jobs, 1, cores);
    let _ = write!(
        s,
        "estimated wall time on machines of {cores} cores (from the budgets, ignoring queueing):"
    );
    for n in [1, 2, 4, 8, 16] {
        let w = wall_estimate_s(jobs, n, cores);
        let _ = write!(
            s,
            " {n}: {:.0} s ({:.1}×);",
            w,
            one / w.max(f64::MIN_POSITIVE)
        );
    }
    let _ = writeln!(
        s,
        " at most {:.1}× (the critical path)",
        one / critical_path_s(jobs).max(f64::MIN_POSITIVE)
    );
    s
}

/// The list as tab-separated values with a header (paths joined by `;`).
#[must_use]
pub fn tsv(plan: &Plan, jobs: &[StudyJob]) -> String {
    let mut s = String::from(
        "index\tkind\tname\tcores\tmemory_mib\texpected_s\tdone\tafter\tinputs\toutputs\n",
    );
    let paths = |v: &[PathBuf]| {
        v.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(";")
    };
    for j in jobs {
        let _ = writeln!(
            s,
            "{}\t{}\t{}\t{}\t{}\t{:.3}\t{}\t{}\t{}\t{}",
            j.index,
            j.kind.name(),
            j.name,
            j.cores,
            j.memory_mib,
            j.expected_s,
            is_done(plan, j),
            ranges(&j.after),
            paths(&j.inputs),
            paths(&j.outputs)
        );
    }
    s
}

/// The list as a JSON array of objects.
#[must_use]
pub fn json(plan: &Plan, jobs: &[StudyJob]) -> String {
    let strings = |v: &[PathBuf]| {
        let items: Vec<String> = v
            .iter()
            .map(|p| json_string(&p.display().to_string()))
            .collect();
        format!("[{}]", items.join(", "))
    };
    let items: Vec<String> = jobs
        .iter()
        .map(|j| {
            let after: Vec<String> = j.after.iter().map(ToString::to_string).collect();
            format!(
                "  {{\"index\": {}, \"kind\": \"{}\", \"name\": {}, \"cores\": {}, \"memory_mib\": {}, \"expected_s\": {:.3}, \"done\": {}, \"after\": [{}], \"inputs\": {}, \"outputs\": {}}}",
                j.index,
                j.kind.name(),
                json_string(&j.name),
                j.cores,
                j.memory_mib,
                j.expected_s,
                is_done(plan, j),
                after.join(", "),
                strings(&j.inputs),
                strings(&j.outputs)
            )
        })
        .collect();
    format!("[\n{}\n]\n", items.join(",\n"))
}

/// A JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Indices as Slurm writes them: `0-3,7,9-10` (empty for none).
#[must_use]
pub fn ranges(idx: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < idx.len() {
        let start = idx[i];
        let mut end = start;
        while i + 1 < idx.len() && idx[i + 1] == end + 1 {
            end += 1;
            i += 1;
        }
        parts.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}
