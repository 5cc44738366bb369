//! The baselines' effort: every tuned law of a cell is searched over its gains on the
//! cell's selection episodes, the same episodes that choose among the learned arms.
//!
//! The search is a compass (pattern) search in the logarithms of the law's continuous
//! gains — heading pole λ, lookahead Δ / L_pp, ILOS's κ, ALOS's adaptation ratio R
//! (γ = R · U/(4Δ²), see [`crate::tuning::adaptation_gain`]) — plus, for
//! ILOS and ALOS, whether they also subtract the measured sideslip. It starts at the
//! shipped tuning, polls ± one step on each coordinate (taking the first improvement),
//! halves the step when no poll improves, and stops at its evaluation budget or when
//! the step is below a factor 1.05. Deterministic: no random numbers.
//!
//! ```
//! use helmsman_experiments::study::tune::compass_search;
//! // Maximise −(x − 1)² − (y + 2)² from the origin: the search walks to (1, −2).
//! let f = |x: &[f64], _: bool| Ok(-(x[0] - 1.0).powi(2) - (x[1] + 2.0).powi(2));
//! let found = compass_search(&[0.0, 0.0], &[(-5.0, 5.0); 2], None, 400, f)?;
//! assert!((found.x[0] - 1.0).abs() < 0.05 && (found.x[1] + 2.0).abs() < 0.05);
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use helmsman_los::{GuidanceKind, LosConfig, LosVesselConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

use super::plan::{Cell, Plan, RowKind};
use super::progress::Phase;
use super::score::{CellEpisodes, Controller, Set, classical, mean_reward, score};
use crate::baselines::{los_config, vessel_tuning};
use crate::error::{Error, Result, read_err};
use crate::tuning::{adaptation_gain, identified, law_name, vessel_scale};
use crate::workspace::LOS_CONFIG;

/// Initial step of the search, in natural-log units (a factor 2).
const FIRST_STEP: f64 = std::f64::consts::LN_2;
/// The search stops below this step (a factor 1.05).
const LAST_STEP: f64 = 0.048_790_164_169_432;

/// Where a search ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The best point.
    pub x: Vec<f64>,
    /// Its flag (sideslip compensation), where the search has one.
    pub flag: Option<bool>,
    /// Its score.
    pub score: f64,
    /// Evaluations used.
    pub evaluations: usize,
}

/// Maximises `f(x, flag)` by compass search from `x0` inside `bounds` (per coordinate,
/// `(low, high)`), toggling `flag` (when `Some`) as one more poll direction, with at
/// most `budget` evaluations.
///
/// # Errors
/// The first error of `f`.
pub fn compass_search(
    x0: &[f64],
    bounds: &[(f64, f64)],
    flag: Option<bool>,
    budget: usize,
    mut f: impl FnMut(&[f64], bool) -> Result<f64>,
) -> Result<Found> {
    let clamp = |x: &mut [f64]| {
        for (v, (lo, hi)) in x.iter_mut().zip(bounds) {
            *v = v.clamp(*lo, *hi);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut best = Found {
        score: f(&x, flag.unwrap_or(false))?,
        x,
        flag,
        evaluations: 1,
    };
    let mut step = FIRST_STEP;
    while best.evaluations < budget && step >= LAST_STEP {
        let mut improved = false;
        for c in 0..best.x.len() {
            for sign in [1.0, -1.0] {
                if best.evaluations >= budget {
                    return Ok(best);
                }
                let mut y = best.x.clone();
                y[c] += sign * step;
                clamp(&mut y);
                if y == best.x {
                    continue;
                }
                let s = f(&y, best.flag.unwrap_or(false))?;
                best.evaluations += 1;
                if s > best.score {
                    (best.x, best.score, improved) = (y, s, true);
                    break;
                }
            }
        }
        if let Some(b) = best.flag
            && best.evaluations < budget
        {
            let s = f(&best.x, !b)?;
            best.evaluations += 1;
            if s > best.score {
                (best.flag, best.score, improved) = (Some(!b), s, true);
            }
        }
        if !improved {
            step /= 2.0;
        }
    }
    Ok(best)
}

/// The tuned result of one law in one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawTuning {
    /// `los`, `ilos` or `alos`.
    pub law: String,
    /// The tuning found, with the Nomoto model identified on the vessel.
    pub tuning: LosVesselConfig,
    /// Its mean cumulative Gaussian reward on the selection episodes.
    pub selection_mean: f64,
    /// Search evaluations used.
    pub evaluations: usize,
    /// Selection episodes run by the search (evaluations × episodes).
    pub episodes: u64,
}

/// Every tuned law of one cell, as recorded in `tuning/<cell>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellTuning {
    /// Digest of the study the tuning belongs to.
    pub study_digest: String,
    /// One entry per tuned law, in the study's order.
    pub laws: Vec<LawTuning>,
}

impl CellTuning {
    /// The index of the law with the best selection mean (the first of equals).
    #[must_use]
    pub fn best(&self) -> Option<usize> {
        (0..self.laws.len()).reduce(|a, b| {
            if self.laws[b].selection_mean > self.laws[a].selection_mean {
                b
            } else {
                a
            }
        })
    }
}

/// The log-space coordinates, bounds and flag of a law's search from `t`.
fn coordinates(t: &LosVesselConfig, ratio: f64) -> (Vec<f64>, Vec<(f64, f64)>, Option<bool>) {
    let mut x = vec![t.lambda.ln(), t.lookahead_lpp.ln()];
    let mut b = vec![(0.01f64.ln(), 1.0f64.ln()), (0.5f64.ln(), 20.0f64.ln())];
    let flag = match t.guidance {
        GuidanceKind::Los => None,
        GuidanceKind::Ilos => {
            x.push(t.kappa.ln());
            b.push((0.05f64.ln(), 50.0f64.ln()));
            Some(t.compensate_sideslip)
        }
        GuidanceKind::Alos => {
            x.push(ratio.ln());
            b.push((0.01f64.ln(), 100.0f64.ln()));
            Some(t.compensate_sideslip)
        }
    };
    (x, b, flag)
}

/// The tuning at a point of [`coordinates`].
fn at(base: &LosVesselConfig, cell: &Cell, x: &[f64], flag: Option<bool>) -> LosVesselConfig {
    let mut t = LosVesselConfig {
        lambda: x[0].exp(),
        lookahead_lpp: x[1].exp(),
        ..*base
    };
    if let Some(f) = flag {
        t.compensate_sideslip = f;
    }
    match t.guidance {
        GuidanceKind::Los => {}
        GuidanceKind::Ilos => t.kappa = x[2].exp(),
        GuidanceKind::Alos => {
            t.adaptation_gain =
                adaptation_gain(x[2].exp(), vessel_scale(cell.vessel), t.lookahead_lpp);
        }
    }
    t
}

/// Searches one law in one cell.
fn tune_law(plan: &Plan, cell: &Cell, eps: &CellEpisodes, law: GuidanceKind) -> Result<LawTuning> {
    let shipped = vessel_tuning(&los_config(Path::new(LOS_CONFIG))?, cell.vessel);
    let start = LosVesselConfig {
        guidance: law,
        ..shipped
    };
    // The Nomoto model is identified once, not at every evaluation.
    let fast = identified(cell.vessel, &start)?;
    let (x0, bounds, flag) = coordinates(&start, 1.0);
    let source = Path::new("(baseline search)");
    let found = compass_search(&x0, &bounds, flag, plan.search_evaluations, |x, f| {
        let ap = classical(cell, &at(&fast, cell, x, flag.map(|_| f)), source)?;
        let runs = score(
            plan,
            cell,
            &Controller::Classical(ap),
            Set::Selection,
            &eps.selection,
        )?;
        Ok(mean_reward(&runs))
    })?;
    Ok(LawTuning {
        law: law_name(law).to_owned(),
        // With the identified Nomoto model: the same autopilot, built without simulating
        // the step response again wherever the tuning is used.
        tuning: at(&fast, cell, &found.x, found.flag),
        selection_mean: found.score,
        evaluations: found.evaluations,
        episodes: (found.evaluations * eps.selection.len()) as u64,
    })
}

/// The tuned laws of a cell: read back from `tuning/<cell>.toml` when it belongs to this
/// study, else searched and written, with the best law's tuning as the cell's base file
/// (layout of `configs/los.toml`).
///
/// # Errors
/// A failed search or an unwritable file.
pub fn tune_cell(
    plan: &Plan,
    cell: &Cell,
    eps: &CellEpisodes,
    progress: &Phase,
) -> Result<CellTuning> {
    let record = cell.base_file.with_file_name(format!("{}.toml", cell.slug));
    if let Some(t) = read_record(&record)?
        && t.study_digest == plan.digest
    {
        return Ok(t);
    }
    if plan.score_only {
        return Err(Error::NotFinished { run: record });
    }
    let mut laws = Vec::new();
    for row in &plan.rows {
        if let RowKind::Tuned(law) = row.kind {
            if crate::interrupt::requested() {
                return Err(Error::Interrupted { what: "tuning" });
            }
            let t = tune_law(plan, cell, eps, law)?;
            progress.step(&format!(
                "{} tuned ({} candidates, selection mean {:.1})",
                t.law, t.evaluations, t.selection_mean
            ));
            laws.push(t);
        }
    }
    let t = CellTuning {
        study_digest: plan.digest.clone(),
        laws,
    };
    write_base(cell, &t)?;
    let text = toml::to_string(&t).map_err(|source| Error::TomlWrite {
        what: "cell tuning",
        source,
    })?;
    crate::report::write_text(&record, &text)?;
    Ok(t)
}

/// The laws a cell's tuning searches: the plan's tuned rows.
#[must_use]
pub fn laws(plan: &Plan) -> u64 {
    plan.rows
        .iter()
        .filter(|r| matches!(r.kind, RowKind::Tuned(_)))
        .count() as u64
}

/// The cell's base file: the shipped tunings with the best law's in the vessel's table.
fn write_base(cell: &Cell, t: &CellTuning) -> Result<()> {
    let Some(best) = t.best() else {
        return Ok(());
    };
    let mut cfg: LosConfig = los_config(Path::new(LOS_CONFIG))?;
    let tuning = t.laws[best].tuning;
    match cell.vessel {
        helmsman_env::VesselKind::Mariner => cfg.mariner = tuning,
        helmsman_env::VesselKind::Tanker => cfg.tanker = tuning,
        helmsman_env::VesselKind::Container => cfg.container = tuning,
    }
    let text = toml::to_string(&cfg).map_err(|source| Error::TomlWrite {
        what: "base tuning",
        source,
    })?;
    crate::report::write_text(&cell.base_file, &text)
}

/// A cell's tuning record, if one is there.
fn read_record(path: &Path) -> Result<Option<CellTuning>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(read_err(path))?;
    // A record that does not parse is searched again and rewritten.
    Ok(toml::from_str(&text).ok())
}
