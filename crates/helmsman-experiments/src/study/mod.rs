//! Studies: one file per question (`configs/studies/*.toml`), answered in one pass.
//!
//! ```text
//! file (Study, extends, [arm] + [[arms]]) ─▶ plan (cells, rows, start sets, jobs)
//!   ─▶ tune (each tuned law searched per cell on the selection episodes)
//!   ─▶ train (the arms' runs, on each cell's fitting distribution)
//!   ─▶ evaluate (one results grid: selection, report, thesis start)
//!   ─▶ verdict ─▶ held out (the chosen arm and best baseline on held-out paths)
//!   ─▶ report (study.resolved.toml, runs.csv, verdict.csv, verdict.md, held-out.csv,
//!                        and a figure study's figures: figures.md, plots/, training.csv)
//! ```
//!
//! Only [`plan`] reads the study type; every later stage takes the [`plan::Plan`].
//!
//! ```
//! use helmsman_experiments::study::{file, plan};
//! use helmsman_experiments::workspace::resolve;
//! let r = file::load(&resolve("configs/studies/straight-line.toml".as_ref()))?;
//! let p = plan::plan(&r, &plan::PlanOptions { quick: true, ..Default::default() })?;
//! assert_eq!(p.cells.len(), 2); // --quick: the Mariner in two currents
//! assert!(p.rows.iter().any(|r| r.is_baseline()) && p.rows.iter().any(|r| !r.is_baseline()));
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

pub mod evaluate;
pub mod execute;
pub mod figures;
pub mod file;
pub mod held_out;
pub mod jobs;
pub mod plan;
pub mod progress;
pub mod report;
pub mod score;
pub mod scores;
pub mod slurm;
pub mod stats;
pub mod tune;
pub mod verdict;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::error::Result;
use plan::Plan;

/// Folder of the shipped studies.
pub const STUDIES: &str = "configs/studies";

/// The shipped study of a name, workspace-relative.
#[must_use]
pub fn shipped(name: &str) -> PathBuf {
    Path::new(STUDIES).join(format!("{name}.toml"))
}

/// The names of the shipped studies, sorted.
#[must_use]
pub fn shipped_names() -> Vec<String> {
    let dir = crate::workspace::resolve(Path::new(STUDIES));
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            (p.extension()? == "toml").then_some(stem)
        })
        .collect();
    names.sort();
    names
}

/// The shipped studies `experiment all` runs: those that draw no figures (the
/// benchmark questions), sorted. A study that cannot be read is among them, so that
/// `all` reports its error.
#[must_use]
pub fn benchmark_names() -> Vec<String> {
    shipped_names()
        .into_iter()
        .filter(|n| {
            file::load(&crate::workspace::resolve(&shipped(n)))
                .map_or(true, |r| r.study.figures.is_empty())
        })
        .collect()
}

/// `f(0) … f(n − 1)` on up to `threads` threads, in index order; the first error wins.
fn par_map<T: Send>(
    n: usize,
    threads: usize,
    f: impl Fn(usize) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let next = AtomicUsize::new(0);
    let mut out: Vec<Option<Result<T>>> = (0..n).map(|_| None).collect();
    let slots = std::sync::Mutex::new(&mut out);
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, n.max(1)) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n || crate::interrupt::requested() {
                        break;
                    }
                    let r = f(i);
                    if let Ok(mut g) = slots.lock() {
                        g[i] = Some(r);
                    }
                }
            });
        }
    });
    out.into_iter()
        .map(|r| {
            r.unwrap_or(Err(crate::Error::Interrupted {
                what: "a study stage",
            }))
        })
        .collect()
}

/// Runs a planned study: tune, train, evaluate, report; returns the verdicts.
///
/// # Errors
/// Whatever stage failed, with its causes.
pub fn run(plan: &Plan, retrain: bool) -> anyhow::Result<Vec<verdict::CellVerdict>> {
    let started = Instant::now();
    let _held = hold(plan, crate::lock::Mode::Exclusive)?;
    eprintln!(
        "{}: {} cells, {} rows, {} training runs; results in {}",
        plan.name,
        plan.cells.len(),
        plan.rows.len(),
        plan.jobs.len(),
        plan.out.display()
    );
    let bars = progress::Progress::new(&plan.name);
    let tuned = par_map(plan.cells.len(), plan.threads, |ci| {
        let cell = &plan.cells[ci];
        let eps = score::cell_episodes(plan, cell)?;
        let phase = bars.phase(format!("tuning {}", cell.title), tune::laws(plan));
        let t = tune::tune_cell(plan, cell, &eps, &phase)?;
        phase.finish();
        eprintln!(
            "{}: tuned the baselines of {} ({:.0} s)",
            plan.name,
            cell.title,
            started.elapsed().as_secs_f64()
        );
        Ok((eps, t))
    })?;
    train(plan, retrain)?;
    eprintln!(
        "{}: training done ({:.0} s); scoring every row",
        plan.name,
        started.elapsed().as_secs_f64()
    );
    let tuned = std::sync::Mutex::new(tuned.into_iter().map(Some).collect::<Vec<_>>());
    let cells = par_map(plan.cells.len(), plan.threads, |ci| {
        let taken = tuned.lock().ok().and_then(|mut t| t[ci].take());
        let Some((eps, t)) = taken else {
            return Err(crate::Error::Interrupted { what: "scoring" });
        };
        let phase = bars.phase(
            format!("scoring {}", plan.cells[ci].title),
            evaluate::controllers(plan, ci, &t),
        );
        let r = evaluate::evaluate_cell(plan, ci, eps, t, &phase)?;
        phase.finish();
        eprintln!(
            "{}: scored {} ({:.0} s)",
            plan.name,
            plan.cells[ci].title,
            started.elapsed().as_secs_f64()
        );
        Ok(r)
    })?;
    let grid = evaluate::Grid { cells };
    let v = verdict::verdicts(plan, &grid);
    // Generalisation, after the verdict and never read by it.
    let held = par_map(plan.cells.len(), plan.threads, |ci| {
        let Some(cv) = verdict::of_cell(&v, &plan.cells[ci]) else {
            return Ok(None);
        };
        let phase = bars.phase(
            format!("held-out paths of {}", plan.cells[ci].title),
            held_out::controllers(plan, ci, cv),
        );
        let h = held_out::score_cell(plan, &grid, ci, cv, &phase)?;
        phase.finish();
        Ok(h)
    })?;
    report::write(plan, &grid, &v, &held)?;
    eprintln!(
        "{}: wrote {} ({:.1} min)",
        plan.name,
        plan.out.join("verdict.md").display(),
        started.elapsed().as_secs_f64() / 60.0
    );
    Ok(v)
}

/// Creates the study's results folder and takes its lock ([`crate::lock`]): exclusive
/// for a whole study or its report, shared for one job of an array, so that jobs of
/// one array run side by side and nothing else beside a whole study.
///
/// # Errors
/// [`crate::Error::Locked`] while another study holds the folder, or
/// [`crate::Error::Write`].
pub(crate) fn hold(plan: &Plan, mode: crate::lock::Mode) -> crate::Result<crate::lock::Lock> {
    let out = &plan.out;
    std::fs::create_dir_all(out).map_err(crate::error::write_err(out))?;
    crate::lock::try_lock(out, mode)
        .map_err(crate::error::write_err(out))?
        .ok_or_else(|| crate::Error::Locked {
            run: out.clone(),
            pid: None,
        })
}

/// Trains every job of the plan that is not finished.
fn train(plan: &Plan, retrain: bool) -> anyhow::Result<()> {
    if plan.score_only {
        let missing: Vec<String> = plan
            .jobs
            .iter()
            .filter(|j| !j.spec.dir.is_done(j.spec.episodes))
            .map(|j| j.spec.dir.path().display().to_string())
            .collect();
        if !missing.is_empty() {
            anyhow::bail!(
                "re-scoring needs every run finished; run the study without --report-seed first. Not finished: {}",
                missing.join(", ")
            );
        }
        // The runs re-scored are those the plan asks for: the one agreement check of
        // every reuse (their base files read from the results folder re-scored).
        let (ars, ddpg): (Vec<_>, Vec<_>) = plan.jobs.iter().partition(|j| j.spec.ars.is_some());
        crate::run_store::check_reusable(
            crate::training::ars::Asked::runs(ars.iter().map(|j| &j.spec), true),
            false,
        )?;
        crate::training::check_specs(ddpg.iter().map(|j| &j.spec), false)?;
        return Ok(());
    }
    train_jobs(plan, plan.jobs.iter(), retrain)
}

/// Trains the given jobs of the plan that are not finished: the random-search runs one
/// after the other (each on the plan's threads), the DDPG runs on the plan's threads.
fn train_jobs<'a>(
    plan: &Plan,
    jobs: impl IntoIterator<Item = &'a plan::Job>,
    retrain: bool,
) -> anyhow::Result<()> {
    let (ars, ddpg): (Vec<_>, Vec<_>) = jobs.into_iter().partition(|j| j.spec.ars.is_some());
    if !ars.is_empty() {
        crate::training::ars::train_all(ars.iter().map(|j| &j.spec), plan.threads, retrain)?;
    }
    if !ddpg.is_empty() {
        crate::training::train_all(
            ddpg.iter().map(|j| &j.spec),
            crate::training::Schedule {
                parallel: plan.threads,
                population: 1,
            },
            retrain,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod jobs_tests;
#[cfg(test)]
mod proptests;
#[cfg(test)]
mod tests;
