//! Scoring every row of every cell on its sets, into one typed results grid: each
//! policy is loaded once per set it is scored on and lockstep lane that runs the set's
//! episodes ([`super::score::run_on`]), and nothing is written here.

use std::path::Path;

use super::plan::{Cell, Plan, Row, RowKind};
use super::progress::Phase;
use super::score::{CellEpisodes, Controller, Set, classical, score, thesis_episode};
use super::tune::CellTuning;
use crate::error::Result;
use crate::evaluation::suite::RunScore;
use crate::tuning::law_name;

/// One seed's (or a baseline's) runs on each set.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRuns {
    /// Training seed; `None` for a baseline.
    pub seed: Option<u64>,
    /// Selection episodes.
    pub selection: Vec<RunScore>,
    /// Report starts.
    pub report: Vec<RunScore>,
    /// The thesis's single start.
    pub thesis: RunScore,
}

/// One cell's results: per row of the plan, one [`SeedRuns`] per seed.
#[derive(Debug, Clone)]
pub struct CellResults {
    /// The cell's episodes.
    pub episodes: CellEpisodes,
    /// The tuned laws.
    pub tuning: CellTuning,
    /// Indexed like [`Plan::rows`].
    pub rows: Vec<Vec<SeedRuns>>,
}

/// The results grid: one [`CellResults`] per cell of the plan.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Indexed like [`Plan::cells`].
    pub cells: Vec<CellResults>,
}

/// One controller's runs on every set.
fn runs(
    plan: &Plan,
    ci: usize,
    eps: &CellEpisodes,
    c: &Controller<'_>,
    seed: Option<u64>,
) -> Result<SeedRuns> {
    let cell = &plan.cells[ci];
    let thesis = score(plan, cell, c, Set::ThesisStart, &[thesis_episode(cell)])?;
    Ok(SeedRuns {
        seed,
        selection: score(plan, cell, c, Set::Selection, &eps.selection)?,
        report: score(plan, cell, c, Set::Report, &eps.report)?,
        thesis: thesis[0],
    })
}

/// The controllers [`evaluate_cell`] scores in cell `ci`: each fixed baseline, each law
/// `tuning` holds, each run of each arm.
#[must_use]
pub fn controllers(plan: &Plan, ci: usize, tuning: &CellTuning) -> u64 {
    plan.rows
        .iter()
        .map(|row| match &row.kind {
            RowKind::Fixed(_) => 1,
            RowKind::Tuned(law) => usize::from(tuning.laws.iter().any(|l| l.law == law_name(*law))),
            RowKind::Learned(arm) => plan.runs_of(ci, *arm).count(),
        })
        .sum::<usize>() as u64
}

/// Scores every row of cell `ci`, or reuses the scores an interrupted run of the same
/// study kept for it ([`super::scores`]); keeps them when newly scored.
///
/// # Errors
/// An autopilot or policy that cannot be built, or a failed run.
pub fn evaluate_cell(
    plan: &Plan,
    ci: usize,
    eps: CellEpisodes,
    tuning: CellTuning,
    progress: &Phase,
) -> Result<CellResults> {
    if let Some(rows) = super::scores::read(plan, ci, &tuning)? {
        progress.step("the scores kept by an interrupted run reused");
        return Ok(CellResults {
            episodes: eps,
            tuning,
            rows,
        });
    }
    let rows = score_rows(plan, ci, &eps, &tuning, progress)?;
    super::scores::write(plan, ci, &rows)?;
    Ok(CellResults {
        episodes: eps,
        tuning,
        rows,
    })
}

/// The autopilot of a baseline row in a cell: its fixed tuning, or the tuning its law
/// got in the cell (`None` for a law `tuning` does not hold, and for a learned row).
///
/// # Errors
/// The autopilot cannot be built.
pub fn baseline(
    row: &Row,
    cell: &Cell,
    tuning: &CellTuning,
) -> Result<Option<helmsman_los::LosAutopilot>> {
    let t = match &row.kind {
        RowKind::Fixed(cfg) => Some(Plan::fixed_tuning(cfg, cell)),
        RowKind::Tuned(law) => tuning
            .laws
            .iter()
            .find(|l| l.law == law_name(*law))
            .map(|l| l.tuning),
        RowKind::Learned(_) => None,
    };
    t.map(|t| classical(cell, &t, Path::new(&row.name)))
        .transpose()
}

/// Scores every row of cell `ci`, controller by controller.
fn score_rows(
    plan: &Plan,
    ci: usize,
    eps: &CellEpisodes,
    tuning: &CellTuning,
    progress: &Phase,
) -> Result<Vec<Vec<SeedRuns>>> {
    let cell = &plan.cells[ci];
    let mut rows = Vec::with_capacity(plan.rows.len());
    for row in &plan.rows {
        // A stop request ends the scoring between two controllers (exit status 130).
        if crate::interrupt::requested() {
            return Err(crate::Error::Interrupted { what: "scoring" });
        }
        let seeds = match &row.kind {
            RowKind::Fixed(_) | RowKind::Tuned(_) => match baseline(row, cell, tuning)? {
                Some(ap) => {
                    let r = runs(plan, ci, eps, &Controller::Classical(ap), None)?;
                    progress.step(&format!("{} scored", row.name));
                    vec![r]
                }
                None => Vec::new(),
            },
            RowKind::Learned(arm) => plan
                .runs_of(ci, *arm)
                .map(|j| {
                    let r = runs(plan, ci, eps, &Controller::Learned(j), Some(j.seed))?;
                    progress.step(&format!("{} seed {} scored", row.name, j.seed));
                    Ok(r)
                })
                .collect::<Result<Vec<_>>>()?,
        };
        rows.push(seeds);
    }
    Ok(rows)
}
