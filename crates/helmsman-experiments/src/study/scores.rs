//! The scores of a cell, kept once scored: `<results>/scores/<cell>.csv`, written through
//! a temporary file and a rename when the cell's scoring ends, so that a study stopped
//! (Ctrl-C, a kill, a lost node) during its scoring phase scores again only the cells it
//! had not finished. The file opens with the key of what it scored (the study's digest,
//! its start sets and episode settings, the cell) and a digest of its rows; a file whose
//! key or digest differs, or whose shape is not the plan's, is scored again, never
//! trusted. Numbers are written in Rust's shortest round-trip form, so reused scores are
//! bit for bit the scored ones and the report written from them is byte-identical.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::evaluate::SeedRuns;
use super::plan::{Plan, RowKind};
use super::tune::CellTuning;
use crate::error::Result;
use crate::evaluation::suite::RunScore;
use crate::tuning::law_name;

/// Folder of the score files inside a study's results folder.
pub const SCORES_DIR: &str = "scores";

/// The score file of cell `ci`.
#[must_use]
pub fn file(plan: &Plan, ci: usize) -> PathBuf {
    plan.out
        .join(SCORES_DIR)
        .join(format!("{}.csv", plan.cells[ci].slug))
}

/// The held-out score file of cell `ci` ([`super::held_out`]).
#[must_use]
pub fn held_out_file(plan: &Plan, ci: usize) -> PathBuf {
    plan.out
        .join(SCORES_DIR)
        .join(format!("{}.held-out.csv", plan.cells[ci].slug))
}

/// What a cell's scores depend on besides the trained runs (which the study's digest
/// fixes): the study, its start sets and episode settings, the cell.
fn key(plan: &Plan, ci: usize) -> String {
    super::file::digest(&format!(
        "{}|{:?}|{:?}|{}|{}",
        plan.digest, plan.sets, plan.episodes, plan.quick, plan.cells[ci].slug
    ))
}

pub(super) fn number(x: f64) -> String {
    // `{:?}` of an f64 is its shortest round-trip form (NaN and ±inf included).
    format!("{x:?}")
}

pub(super) fn score_line(
    out: &mut String,
    row: usize,
    seed: &str,
    set: &str,
    k: usize,
    s: &RunScore,
) {
    let _ = writeln!(
        out,
        "{row},{seed},{set},{k},{},{},{},{},{}",
        number(s.reward),
        number(s.mean_abs_ye),
        number(s.rudder_travel),
        number(s.hard_over_fraction),
        number(s.final_abs_ye)
    );
}

/// The body of a score file: one line per row, seed, set and start.
fn body(rows: &[Vec<SeedRuns>]) -> String {
    let mut out = String::from(
        "row,seed,set,start,reward,mean_abs_ye_m,rudder_travel_rad,hard_over_fraction,final_abs_ye_m\n",
    );
    for (ri, seeds) in rows.iter().enumerate() {
        for s in seeds {
            let seed = s.seed.map_or_else(|| "-".to_owned(), |v| v.to_string());
            for (k, r) in s.selection.iter().enumerate() {
                score_line(&mut out, ri, &seed, "selection", k, r);
            }
            for (k, r) in s.report.iter().enumerate() {
                score_line(&mut out, ri, &seed, "report", k, r);
            }
            score_line(&mut out, ri, &seed, "thesis-start", 0, &s.thesis);
        }
    }
    out
}

/// Writes the scores of cell `ci` (atomically: temporary file, fsync, rename).
///
/// # Errors
/// The file cannot be written.
pub fn write(plan: &Plan, ci: usize, rows: &[Vec<SeedRuns>]) -> Result<()> {
    let path = file(plan, ci);
    let body = body(rows);
    let text = format!(
        "# scores of {} in study {}\nkey = {}\ndigest = {}\n{body}",
        plan.cells[ci].title,
        plan.name,
        key(plan, ci),
        super::file::digest(&body)
    );
    crate::report::write_text(&path, &text)
}

pub(super) fn parse_score(fields: &[&str]) -> Option<RunScore> {
    let f = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some(RunScore {
        reward: f(4)?,
        mean_abs_ye: f(5)?,
        rudder_travel: f(6)?,
        hard_over_fraction: f(7)?,
        final_abs_ye: f(8)?,
    })
}

/// The scores of cell `ci` kept by an earlier, interrupted run of the same study, when
/// the file is there, its key and digest match and its shape is the plan's; `None`
/// otherwise (the cell is then scored again).
///
/// # Errors
/// A file that exists but cannot be read.
pub fn read(plan: &Plan, ci: usize, tuning: &CellTuning) -> Result<Option<Vec<Vec<SeedRuns>>>> {
    let path = file(plan, ci);
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(crate::error::read_err(&path))?;
    Ok(parse(plan, ci, tuning, &text))
}

fn parse(plan: &Plan, ci: usize, tuning: &CellTuning, text: &str) -> Option<Vec<Vec<SeedRuns>>> {
    let mut lines = text.splitn(4, '\n');
    let _title = lines.next()?;
    let k = lines.next()?.strip_prefix("key = ")?;
    let d = lines.next()?.strip_prefix("digest = ")?;
    let body = lines.next()?;
    if k != key(plan, ci) || d != super::file::digest(body) {
        return None;
    }
    let mut rows = expected_shape(plan, ci, tuning);
    for line in body.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let ri: usize = fields.first()?.parse().ok()?;
        let seed: Option<u64> = match *fields.get(1)? {
            "-" => None,
            s => Some(s.parse().ok()?),
        };
        let start: usize = fields.get(3)?.parse().ok()?;
        let score = parse_score(&fields)?;
        let runs = rows.get_mut(ri)?.iter_mut().find(|s| s.seed == seed)?;
        match *fields.get(2)? {
            "selection" if start == runs.selection.len() => runs.selection.push(score),
            "report" if start == runs.report.len() => runs.report.push(score),
            "thesis-start" if start == 0 => runs.thesis = score,
            _ => return None,
        }
    }
    let whole = rows
        .iter()
        .flatten()
        .all(|s| s.selection.len() == plan.sets.selection && s.report.len() == plan.sets.report);
    let listed = body
        .lines()
        .skip(1)
        .filter(|l| l.contains(",thesis-start,"))
        .count();
    (whole && listed == rows.iter().map(Vec::len).sum::<usize>()).then_some(rows)
}

/// Empty [`SeedRuns`] for every row and seed the plan scores in cell `ci`; a tuned row
/// whose law `tuning` lacks has none (as [`super::evaluate::evaluate_cell`] makes it).
fn expected_shape(plan: &Plan, ci: usize, tuning: &CellTuning) -> Vec<Vec<SeedRuns>> {
    let empty = |seed| SeedRuns {
        seed,
        selection: Vec::new(),
        report: Vec::new(),
        thesis: RunScore {
            reward: f64::NAN,
            mean_abs_ye: f64::NAN,
            rudder_travel: f64::NAN,
            hard_over_fraction: f64::NAN,
            final_abs_ye: f64::NAN,
        },
    };
    plan.rows
        .iter()
        .map(|row| match &row.kind {
            RowKind::Fixed(_) => vec![empty(None)],
            RowKind::Tuned(law) if tuning.laws.iter().any(|l| l.law == law_name(*law)) => {
                vec![empty(None)]
            }
            RowKind::Tuned(_) => Vec::new(),
            RowKind::Learned(arm) => plan
                .runs_of(ci, *arm)
                .map(|j| empty(Some(j.seed)))
                .collect(),
        })
        .collect()
}
