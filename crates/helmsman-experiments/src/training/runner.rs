//! Runs independent jobs (trainings) in parallel with one progress bar each.
//!
//! A job whose run folder holds a `done` marker for at least its current length is
//! skipped unless `retrain` is set, so an interrupted experiment picks up where it
//! stopped: finished trainings are reused and an unfinished one resumes from its last
//! checkpoint (the job itself handles that). The marker records the length the job ran
//! to; a job whose length was raised since (a larger episode budget) runs again and
//! continues from where it finished. Each job holds its run folder's lock
//! ([`RunDir::lock`]) while it runs, so a second process fails at once.

use anyhow::{Context, Result, anyhow};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::collections::VecDeque;
use std::sync::Mutex;

use crate::run_store::RunDir;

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

/// A unit of work with its own output folder.
pub struct Job<'a> {
    /// Short name shown beside the progress bar.
    pub name: String,
    /// Run folder; holds the `done` marker when finished.
    pub dir: RunDir,
    /// Number of progress units (e.g. episodes).
    pub len: u64,
    /// The work. It reports progress on the bar it is given.
    pub run: JobFn<'a>,
}

/// Runs `jobs` on `workers` threads. Returns the names of the jobs that ran (not
/// skipped). All jobs run even if some fail; the first failures are reported together.
pub fn run_jobs(jobs: Vec<Job<'_>>, workers: usize, retrain: bool) -> Result<Vec<String>> {
    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template(
        "{prefix:>28} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} eta {eta_precise}  {msg}",
    )
    .context("progress bar template")?
    .progress_chars("=> ");
    let mut queue = VecDeque::new();
    for job in jobs {
        let dir = job.dir.path();
        if !retrain && job.dir.is_done(job.len) {
            eprintln!("reusing finished training {} ({})", job.name, dir.display());
            continue;
        }
        if let (false, Some(Some(done))) = (retrain, job.dir.done_len()) {
            eprintln!(
                "extending finished training {} from {done} to {} ({})",
                job.name,
                job.len,
                dir.display()
            );
        }
        if retrain && dir.exists() {
            std::fs::remove_dir_all(dir)?;
        }
        queue.push_back(job);
    }
    let queue = Mutex::new(queue);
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
                    let (dir, len) = (job.dir.clone(), job.len);
                    // The run folder's lock is held from before the job until its
                    // `done` marker is written.
                    let res = dir.lock().map_err(anyhow::Error::from).and_then(|lock| {
                        (job.run)(&bar)?;
                        dir.mark_done(len)?;
                        drop(lock);
                        Ok(())
                    });
                    match res {
                        Ok(()) => {
                            bar.finish_with_message("done");
                            if let Ok(mut r) = ran.lock() {
                                r.push(name);
                            }
                        }
                        Err(e) => {
                            bar.abandon_with_message("FAILED");
                            if let Ok(mut errs) = errors.lock() {
                                errs.push(format!("{name}: {e:#}"));
                            }
                        }
                    }
                }
            });
        }
    });
    let mut errors = errors.into_inner().unwrap_or_default();
    let left = queue.into_inner().map(|q| q.len()).unwrap_or(0);
    if left > 0 {
        errors.push(format!("{left} job(s) not started: interrupted"));
    }
    if !errors.is_empty() {
        return Err(anyhow!(
            "{} job(s) failed:\n  {}",
            errors.len(),
            errors.join("\n  ")
        ));
    }
    Ok(ran.into_inner().unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn finished_jobs_are_reused_and_failures_reported() {
        let root = std::env::temp_dir().join(format!("helmsman-runner-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let count = AtomicUsize::new(0);
        let mk = |name: &str, fail: bool| Job {
            name: name.into(),
            dir: RunDir::new(root.join(name)),
            len: 3,
            run: Box::new({
                let count = &count;
                move |bar: &ProgressBar| {
                    count.fetch_add(1, Ordering::SeqCst);
                    bar.inc(1);
                    if fail { Err(anyhow!("boom")) } else { Ok(()) }
                }
            }),
        };
        let ran = run_jobs(vec![mk("a", false), mk("b", false)], 2, false).expect("run");
        assert_eq!(ran.len(), 2);
        assert!(RunDir::new(root.join("a")).is_done(3));
        assert!(
            !RunDir::new(root.join("a")).is_done(4),
            "a longer budget is not finished"
        );
        // Second time: both reused, nothing runs.
        let ran = run_jobs(vec![mk("a", false), mk("b", false)], 2, false).expect("run");
        assert!(ran.is_empty());
        assert_eq!(count.load(Ordering::SeqCst), 2);
        // A failing job is reported and leaves no marker.
        let err = run_jobs(vec![mk("c", true)], 1, false).expect_err("fails");
        assert!(err.to_string().contains("c: boom"));
        assert!(!RunDir::new(root.join("c")).is_done(1));
        // A raised length runs the job again; a marker without a length is finished.
        let mut longer = mk("a", false);
        longer.len = 5;
        let ran = run_jobs(vec![longer], 1, false).expect("run");
        assert_eq!(ran, vec!["a".to_owned()]);
        assert!(RunDir::new(root.join("a")).is_done(5));
        // A run folder locked by another writer: the job fails at once and runs nothing.
        let held = RunDir::new(root.join("d")).lock().expect("lock");
        let before = count.load(Ordering::SeqCst);
        let err = run_jobs(vec![mk("d", false)], 1, false).expect_err("locked");
        assert!(err.to_string().contains("another process"), "{err:#}");
        assert_eq!(count.load(Ordering::SeqCst), before);
        drop(held);
        let b = RunDir::new(root.join("b"));
        std::fs::write(b.file(crate::run_store::DONE_MARKER), b"finished\n").expect("legacy");
        assert!(b.is_done(1_000));
        let _ = std::fs::remove_dir_all(&root);
    }
}
