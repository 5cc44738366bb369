//! Runs independent jobs (trainings) in parallel with one progress bar each.
//!
//! A job whose output folder holds a `done` marker for at least its current length is
//! skipped unless `retrain` is set, so an interrupted experiment picks up where it
//! stopped: finished trainings are reused and an unfinished one resumes from its last
//! checkpoint (the job itself handles that). The marker records the length the job ran
//! to; a job whose length was raised since (a larger episode budget) runs again and
//! continues from where it finished.

use anyhow::{Result, anyhow};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Name of the marker file written when a job has finished.
pub const DONE_MARKER: &str = "done";

/// The work of a job: it reports progress on the bar it is given.
pub type JobFn<'a> = Box<dyn FnOnce(&ProgressBar) -> Result<()> + Send + 'a>;

/// A unit of work with its own output folder.
pub struct Job<'a> {
    /// Short name shown beside the progress bar.
    pub name: String,
    /// Output folder; holds the `done` marker when finished.
    pub dir: PathBuf,
    /// Number of progress units (e.g. episodes).
    pub len: u64,
    /// The work. It reports progress on the bar it is given.
    pub run: JobFn<'a>,
}

/// The length a finished job in `dir` ran to: `Some(None)` for a marker that records
/// no length, `None` when the job has not finished.
fn finished_len(dir: &Path) -> Option<Option<u64>> {
    let text = std::fs::read_to_string(dir.join(DONE_MARKER)).ok()?;
    Some(
        text.lines()
            .find_map(|l| l.strip_prefix("len = "))
            .and_then(|v| v.trim().parse().ok()),
    )
}

/// Whether the job in `dir` has finished before with at least `len` progress units. A
/// marker without a recorded length counts as finished for any length.
#[must_use]
pub fn is_done(dir: &Path, len: u64) -> bool {
    finished_len(dir).is_some_and(|done| done.is_none_or(|d| d >= len))
}

/// Runs `jobs` on `workers` threads. Returns the names of the jobs that ran (not
/// skipped). All jobs run even if some fail; the first failures are reported together.
pub fn run_jobs(jobs: Vec<Job<'_>>, workers: usize, retrain: bool) -> Result<Vec<String>> {
    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template(
        "{prefix:>28} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} eta {eta_precise}  {msg}",
    )
    .map_err(|e| anyhow!("progress template: {e}"))?
    .progress_chars("=> ");
    let mut queue = VecDeque::new();
    for job in jobs {
        if !retrain && is_done(&job.dir, job.len) {
            eprintln!(
                "reusing finished training {} ({})",
                job.name,
                job.dir.display()
            );
            continue;
        }
        if let (false, Some(Some(done))) = (retrain, finished_len(&job.dir)) {
            eprintln!(
                "extending finished training {} from {done} to {} ({})",
                job.name,
                job.len,
                job.dir.display()
            );
        }
        if retrain && job.dir.exists() {
            std::fs::remove_dir_all(&job.dir)?;
        }
        queue.push_back(job);
    }
    let queue = Mutex::new(queue);
    let errors = Mutex::new(Vec::new());
    let ran = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..workers.max(1) {
            s.spawn(|| {
                loop {
                    let job = queue.lock().map(|mut q| q.pop_front()).ok().flatten();
                    let Some(job) = job else { break };
                    let bar = multi.add(ProgressBar::new(job.len));
                    bar.set_style(style.clone());
                    bar.set_prefix(job.name.clone());
                    let name = job.name.clone();
                    let dir = job.dir.clone();
                    let marker = format!("finished\nlen = {}\n", job.len);
                    let res = std::fs::create_dir_all(&dir)
                        .map_err(anyhow::Error::from)
                        .and_then(|()| (job.run)(&bar))
                        .and_then(|()| {
                            std::fs::write(dir.join(DONE_MARKER), marker.as_bytes())?;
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
    let errors = errors.into_inner().unwrap_or_default();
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
            dir: root.join(name),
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
        assert!(is_done(&root.join("a"), 3));
        assert!(
            !is_done(&root.join("a"), 4),
            "a longer budget is not finished"
        );
        // Second time: both reused, nothing runs.
        let ran = run_jobs(vec![mk("a", false), mk("b", false)], 2, false).expect("run");
        assert!(ran.is_empty());
        assert_eq!(count.load(Ordering::SeqCst), 2);
        // A failing job is reported and leaves no marker.
        let err = run_jobs(vec![mk("c", true)], 1, false).expect_err("fails");
        assert!(err.to_string().contains("c: boom"));
        assert!(!is_done(&root.join("c"), 1));
        // A raised length runs the job again; a marker without a length is finished.
        let mut longer = mk("a", false);
        longer.len = 5;
        let ran = run_jobs(vec![longer], 1, false).expect("run");
        assert_eq!(ran, vec!["a".to_owned()]);
        assert!(is_done(&root.join("a"), 5));
        std::fs::write(root.join("b").join(DONE_MARKER), b"finished\n").expect("legacy");
        assert!(is_done(&root.join("b"), 1_000));
        let _ = std::fs::remove_dir_all(&root);
    }
}
