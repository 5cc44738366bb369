//! Runs one job of a study's [job list](super::jobs) through the code of a local run:
//! a tuning is [`super::tune::tune_cell`], a training is the learners' `train_all` on
//! that one run (resuming from its checkpoint, under its lock), the report is
//! [`super::run`] with nothing left to train or tune. Any machine that sees the results
//! folder may run any job whose dependencies have finished, in any order, any number of
//! times: a finished job is a no-op.

use super::jobs::{self, JobKind, StudyJob};
use super::plan::Plan;
use crate::error::Error;

/// Runs job `index` of the plan; returns what it did in a line.
///
/// # Errors
/// [`Error::NoSuchJob`], [`Error::JobInput`] for a job started before the job it reads,
/// [`Error::MissingRuns`] for the report of an unfinished study, or the job's failure
/// (naming its run).
pub fn run_job(plan: &Plan, index: usize) -> anyhow::Result<String> {
    let list = jobs::list(plan);
    let Some(job) = list.get(index) else {
        return Err(Error::NoSuchJob {
            study: plan.name.clone(),
            index,
            count: list.len(),
        }
        .into());
    };
    eprintln!("{}", announce(plan, job));
    check_inputs(plan, job)?;
    // The report takes the folder whole (in `super::run`); the other jobs share it.
    let _held = match job.kind {
        JobKind::Report => None,
        JobKind::Tune(_) | JobKind::Train(_) => Some(super::hold(plan, crate::lock::Mode::Shared)?),
    };
    match job.kind {
        JobKind::Tune(ci) => {
            let cell = &plan.cells[ci];
            let eps = super::score::cell_episodes(plan, cell)?;
            super::tune::tune_cell(plan, cell, &eps, &super::progress::Phase::hidden())?;
            Ok(format!("{}: tuned {}", plan.name, cell.title))
        }
        JobKind::Train(ji) => {
            let j = &plan.jobs[ji];
            super::train_jobs(plan, [j], false).map_err(|e| {
                e.context(format!(
                    "{}: job {index}, training run {} ({}), failed",
                    plan.name,
                    j.spec.name,
                    j.spec.dir.path().display()
                ))
            })?;
            Ok(format!("{}: trained {}", plan.name, j.spec.name))
        }
        JobKind::Report => {
            let v = report(plan)?;
            Ok(format!(
                "{}\n\n{}",
                super::verdict::sentence(plan, &v),
                super::report::verdict_table(&v)
            ))
        }
    }
}

/// Scores, judges and reports a study whose tunings and runs are all finished.
///
/// # Errors
/// [`Error::MissingRuns`] naming every missing tuning and run, or a failed stage.
pub fn report(plan: &Plan) -> anyhow::Result<Vec<super::verdict::CellVerdict>> {
    let missing = jobs::missing(plan);
    if !missing.is_empty() {
        return Err(Error::MissingRuns {
            study: plan.name.clone(),
            missing,
        }
        .into());
    }
    let mut p = plan.clone();
    p.score_only = true;
    super::run(&p, false)
}

/// The job's first line in its log: which job, which attempt, where its output goes.
fn announce(plan: &Plan, job: &StudyJob) -> String {
    let attempt = std::env::var("SLURM_RESTART_COUNT")
        .ok()
        .and_then(|n| n.parse::<u64>().ok())
        .map_or(String::new(), |n| format!(", attempt {}", n + 1));
    let state = match job.kind {
        JobKind::Train(ji) => {
            let s = &plan.jobs[ji].spec;
            if s.dir.is_done(s.episodes) {
                "finished already".to_owned()
            } else if s.dir.file(crate::training::ars::STATE_FILE).is_file()
                || s.dir.has_checkpoint().unwrap_or(false)
            {
                "resuming from its checkpoint".to_owned()
            } else {
                "starting".to_owned()
            }
        }
        _ if jobs::is_done(plan, job) => "finished already".to_owned(),
        _ => "starting".to_owned(),
    };
    let out = job
        .outputs
        .first()
        .map_or(String::new(), |p| format!(" → {}", p.display()));
    format!(
        "{}: job {} ({} {}){attempt}: {state}{out}",
        plan.name,
        job.index,
        job.kind.name(),
        job.name
    )
}

/// Refuses a job whose inputs (the outputs of the jobs it waits for) are not there.
fn check_inputs(plan: &Plan, job: &StudyJob) -> Result<(), Error> {
    if job.kind == JobKind::Report {
        return Ok(()); // refused by `report`, naming everything missing
    }
    let list = jobs::list(plan);
    for &a in &job.after {
        if !jobs::is_done(plan, &list[a]) {
            return Err(Error::JobInput {
                study: plan.name.clone(),
                index: job.index,
                name: job.name.clone(),
                input: list[a].outputs.first().cloned().unwrap_or_default(),
                after: a,
            });
        }
    }
    Ok(())
}
