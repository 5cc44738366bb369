//! Runs independent jobs (trainings, alone or as populations) in parallel with one
//! progress bar each.
//!
//! [`pending`] sets aside the runs whose folder holds a `done` marker for at least their
//! current length (unless `retrain` is set), so an interrupted experiment picks up where
//! it stopped: finished trainings are reused and an unfinished one resumes from its last
//! checkpoint (the job itself handles that). The marker records the length the run
//! reached; a run whose length was raised since (a larger episode budget) runs again and
//! continues from where it finished. Each job holds the locks of its run folders
//! ([`RunDir::lock`]) while it runs, so a second process fails at once, and writes their
//! `done` markers when it succeeds.

use anyhow::{Context, Result, anyhow};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::collections::VecDeque;
use std::sync::Mutex;

use crate::run_store::{RunDir, RunLock};

/// Prints a note above the progress bar, or as a plain line on stderr when the bar is
/// hidden (stderr is not a terminal: a log file, CI), where the bar would drop it.
pub fn note(bar: &ProgressBar, msg: impl Into<String>) {
    let msg = msg.into();
    if bar.is_hidden() {
        eprintln!("{msg}");
    } else {
        bar.println(msg);
    }
}

/// The work of a job: it reports progress on the bar it is given.
pub type JobFn<'a> = Box<dyn FnOnce(&ProgressBar) -> Result<()> + Send + 'a>;

/// Puts `bar` at `pos`, the episodes (or generations) a resumed run restored, and starts
/// its ETA afresh there: the estimate then counts only what this process trains, not the
/// restored work as if done in no time.
pub fn resume_at(bar: &ProgressBar, pos: u64) {
    bar.set_position(pos);
    bar.tick();
    bar.reset_eta();
}

/// A unit of work writing one or more run folders.
pub struct Job<'a> {
    /// Short name shown beside the progress bar.
    pub name: String,
    /// Run folders; each holds the `done` marker when the job has finished.
    pub dirs: Vec<RunDir>,
    /// Number of progress units (e.g. episodes).
    pub len: u64,
    /// The work. It reports progress on the bar it is given.
    pub run: JobFn<'a>,
}

/// The items whose run folder (`dir(item)`) has not finished a budget of `len(item)`
/// episodes, in order; with `retrain` all of them, their folders removed first. Prints
/// which runs are reused and which are extended.
///
/// # Errors
/// A folder that cannot be removed.
pub fn pending<T>(
    items: Vec<T>,
    retrain: bool,
    name: impl Fn(&T) -> &str,
    dir: impl Fn(&T) -> &RunDir,
    len: impl Fn(&T) -> u64,
) -> Result<Vec<T>> {
    let mut out = Vec::new();
    for item in items {
        let (d, n) = (dir(&item), len(&item));
        let path = d.path();
        if retrain {
            if path.exists() {
                std::fs::remove_dir_all(path)
                    .with_context(|| format!("cannot remove {}", path.display()))?;
            }
        } else if d.is_done(n) {
            eprintln!(
                "reusing finished training {} ({})",
                name(&item),
                path.display()
            );
            continue;
        } else if let Some(Some(done)) = d.done_len() {
            eprintln!(
                "extending finished training {} from {done} to {n} ({})",
                name(&item),
                path.display()
            );
        }
        out.push(item);
    }
    Ok(out)
}

/// Locks every folder, runs the job and marks every folder done.
fn run_one(job: Job<'_>, bar: &ProgressBar) -> Result<()> {
    let locks = job
        .dirs
        .iter()
        .map(RunDir::lock)
        .collect::<std::result::Result<Vec<RunLock>, _>>()?;
    (job.run)(bar)?;
    for d in &job.dirs {
        d.mark_done(job.len)?;
    }
    drop(locks);
    Ok(())
}

/// Runs `jobs` on `workers` threads (see [`pending`] for the jobs to give it), their
/// progress counted in `unit` (`episodes`, `generations`). Returns the names of the jobs
/// that succeeded. All jobs run even if some fail; the failures are reported together.
pub fn run_jobs(jobs: Vec<Job<'_>>, workers: usize, unit: &str) -> Result<Vec<String>> {
    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template(&format!(
        "{{prefix:>28}} [{{bar:30}}] {{pos}}/{{len}} {unit}  {{elapsed_precise}} eta {{eta_precise}}  {{msg}}"
    ))
    .context("progress bar template")?
    .progress_chars("=> ");
    let queue = Mutex::new(jobs.into_iter().collect::<VecDeque<_>>());
    let errors = Mutex::new(Vec::new());
    let ran = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..workers.max(1) {
            s.spawn(|| {
                // After a stop request, no further job starts.
                while !crate::interrupt::requested() {
                    let job = queue.lock().map(|mut q| q.pop_front()).ok().flatten();
                    let Some(job) = job else { break };
                    let bar = multi.add(ProgressBar::new(job.len));
                    bar.set_style(style.clone());
                    bar.set_prefix(job.name.clone());
                    let name = job.name.clone();
                    match run_one(job, &bar) {
                        Ok(()) => {
                            bar.finish_with_message("done");
                            if let Ok(mut r) = ran.lock() {
                                r.push(name);
                            }
                        }
                        Err(e) => {
                            let stopped = is_interrupted(&e);
                            bar.abandon_with_message(if stopped { "stopped" } else { "FAILED" });
                            if let Ok(mut errs) = errors.lock() {
                                let text =
                                    format!("{name}: {}", crate::chain::describe(e.as_ref()));
                                errs.push((stopped, text));
                            }
                        }
                    }
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap_or_default();
    let left = queue.into_inner().map(|q| q.len()).unwrap_or(0);
    match outcome(errors, left) {
        Some(message) => Err(anyhow!(message)),
        None => Ok(ran.into_inner().unwrap_or_default()),
    }
}

/// Whether a job's error is a stop on request (its checkpoint written), not a failure.
fn is_interrupted(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<super::TrainingError>(),
            Some(super::TrainingError::Interrupted { .. })
        )
    })
}

/// The message of a set of jobs that did not all finish: `errors` as `(stopped on
/// request, text)`, `left` the jobs never started. Failures come first and are called
/// so; jobs that only stopped on request (checkpoints written) and jobs not started are
/// reported as an interruption to resume, not as failures. `None` when all finished.
fn outcome(errors: Vec<(bool, String)>, left: usize) -> Option<String> {
    let (stopped, failed): (Vec<_>, Vec<_>) = errors.into_iter().partition(|e| e.0);
    let lines =
        |v: Vec<(bool, String)>| v.into_iter().map(|e| e.1).collect::<Vec<_>>().join("\n  ");
    let interrupted = (!stopped.is_empty() || left > 0).then(|| {
        format!(
            "interrupted: {} job(s) stopped with their checkpoints written, {left} not \
             started; run the same command again to resume",
            stopped.len()
        )
    });
    match (failed.is_empty(), interrupted) {
        (true, None) => None,
        (true, Some(i)) if stopped.is_empty() => Some(i),
        (true, Some(i)) => Some(format!("{i}:\n  {}", lines(stopped))),
        (false, i) => {
            let mut m = format!("{} job(s) failed:\n  {}", failed.len(), lines(failed));
            if let Some(i) = i {
                m.push_str(&format!("\n{i}"));
            }
            Some(m)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The jobs of `names` that are pending, one folder each.
    fn jobs<'a>(
        root: &std::path::Path,
        names: &[(&str, u64, bool)],
        count: &'a AtomicUsize,
        retrain: bool,
    ) -> Vec<Job<'a>> {
        let items: Vec<(String, RunDir, u64, bool)> = names
            .iter()
            .map(|&(n, len, fail)| (n.to_owned(), RunDir::new(root.join(n)), len, fail))
            .collect();
        pending(items, retrain, |i| &i.0, |i| &i.1, |i| i.2)
            .expect("pending")
            .into_iter()
            .map(|(name, dir, len, fail)| Job {
                name,
                dirs: vec![dir],
                len,
                run: Box::new(move |bar: &ProgressBar| {
                    count.fetch_add(1, Ordering::SeqCst);
                    bar.inc(1);
                    if fail { Err(anyhow!("boom")) } else { Ok(()) }
                }),
            })
            .collect()
    }

    #[test]
    fn finished_jobs_are_reused_and_failures_reported() {
        let root = std::env::temp_dir().join(format!("helmsman-runner-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let count = AtomicUsize::new(0);
        let ab = [("a", 3, false), ("b", 3, false)];
        let ran = run_jobs(jobs(&root, &ab, &count, false), 2, "episodes").expect("run");
        assert_eq!(ran.len(), 2);
        assert!(RunDir::new(root.join("a")).is_done(3));
        assert!(
            !RunDir::new(root.join("a")).is_done(4),
            "a longer budget is not finished"
        );
        // Second time: both reused, nothing runs.
        assert!(jobs(&root, &ab, &count, false).is_empty());
        assert_eq!(count.load(Ordering::SeqCst), 2);
        // A failing job is reported and leaves no marker.
        let err = run_jobs(jobs(&root, &[("c", 1, true)], &count, false), 1, "episodes")
            .expect_err("fails");
        assert!(err.to_string().contains("c: boom"));
        assert!(!RunDir::new(root.join("c")).is_done(1));
        // A raised length runs the job again; a marker without a length is finished.
        let ran = run_jobs(
            jobs(&root, &[("a", 5, false)], &count, false),
            1,
            "episodes",
        )
        .expect("run");
        assert_eq!(ran, vec!["a".to_owned()]);
        assert!(RunDir::new(root.join("a")).is_done(5));
        // Retraining removes the folder first and runs even a finished job.
        std::fs::write(root.join("a").join("stale"), b"x").expect("stale file");
        let ran =
            run_jobs(jobs(&root, &[("a", 5, false)], &count, true), 1, "episodes").expect("run");
        assert_eq!(ran, vec!["a".to_owned()]);
        assert!(!root.join("a").join("stale").exists());
        // A run folder locked by another writer: the job fails at once and runs nothing.
        let held = RunDir::new(root.join("d")).lock().expect("lock");
        let before = count.load(Ordering::SeqCst);
        let err = run_jobs(
            jobs(&root, &[("d", 1, false)], &count, false),
            1,
            "episodes",
        )
        .expect_err("locked");
        assert!(err.to_string().contains("another process"), "{err:#}");
        assert_eq!(count.load(Ordering::SeqCst), before);
        drop(held);
        let b = RunDir::new(root.join("b"));
        std::fs::write(b.file(crate::run_store::DONE_MARKER), b"finished\n").expect("legacy");
        assert!(b.is_done(1_000));
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_stop_on_request_is_reported_as_an_interruption_not_a_failure() {
        assert_eq!(outcome(Vec::new(), 0), None);
        let stopped = |n: &str| {
            (
                true,
                format!("{n}: training {n} interrupted after episode 4"),
            )
        };
        let m = outcome(vec![stopped("a"), stopped("b")], 1).expect("a message");
        assert!(
            m.starts_with(
                "interrupted: 2 job(s) stopped with their checkpoints written, 1 not started"
            ),
            "{m}"
        );
        assert!(!m.contains("failed"), "{m}");
        let m = outcome(Vec::new(), 3).expect("a message");
        assert!(m.contains("0 job(s) stopped") && m.contains("3 not"), "{m}");
        let m = outcome(vec![stopped("a"), (false, "c: boom".into())], 0).expect("a message");
        assert!(
            m.starts_with("1 job(s) failed:\n  c: boom\ninterrupted: 1 job(s)"),
            "{m}"
        );
        // Through the runner: a job that stops on request is not a failure.
        let root =
            std::env::temp_dir().join(format!("helmsman-runner-stop-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let dir = RunDir::new(root.join("s"));
        let job = Job {
            name: "s".into(),
            dirs: vec![dir.clone()],
            len: 5,
            run: Box::new(|_bar: &ProgressBar| {
                Err(super::super::TrainingError::Interrupted {
                    run: "s".into(),
                    episode: 4,
                }
                .into())
            }),
        };
        let err = run_jobs(vec![job], 1, "episodes").expect_err("stopped");
        let text = err.to_string();
        assert!(text.starts_with("interrupted: 1 job(s) stopped"), "{text}");
        assert!(!dir.is_done(5), "a stopped job is not finished");
        let _ = std::fs::remove_dir_all(&root);
    }

    /// A job of several folders locks and marks every one of them.
    #[test]
    fn a_job_of_several_runs_marks_all_and_fails_on_any_lock() {
        let root = std::env::temp_dir().join(format!("helmsman-runner-pop-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let dirs: Vec<RunDir> = ["x", "y"]
            .iter()
            .map(|n| RunDir::new(root.join(n)))
            .collect();
        let job = |dirs: Vec<RunDir>| Job {
            name: "x+y".into(),
            dirs,
            len: 2,
            run: Box::new(|_: &ProgressBar| Ok(())),
        };
        let held = dirs[1].lock().expect("lock");
        assert!(run_jobs(vec![job(dirs.clone())], 1, "episodes").is_err());
        assert!(
            !dirs[0].is_done(2),
            "nothing is marked when one folder is locked"
        );
        drop(held);
        run_jobs(vec![job(dirs.clone())], 1, "episodes").expect("run");
        assert!(dirs.iter().all(|d| d.is_done(2)));
        let _ = std::fs::remove_dir_all(&root);
    }
}
