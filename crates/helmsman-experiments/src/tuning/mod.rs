//! What the searches over the LOS, ILOS and ALOS tunings share: the grids of
//! `helmsman tune-los` and their choice ([`grid`]), its tuned files ([`mod@file`]), a
//! vessel's scale and the Nomoto model identified once. The studies' own search is
//! [`crate::study::tune`].
//! [`grid`] holds the grids and the choice, [`mod@file`] the tuned files.

pub mod file;
pub mod grid;

pub use grid::{
    DEFAULT_ADAPTATION_RATIOS, DEFAULT_KAPPAS, DEFAULT_LAMBDAS, DEFAULT_LOOKAHEADS,
    DEFAULT_SIDESLIP, Grid, GridPoint, Tuning, VesselScale, adaptation_gain, best_over_currents,
    law_name, law_title, parse_law,
};

use helmsman_env::{VesselKind, vessel_model};
use helmsman_los::LosVesselConfig;
use std::path::Path;

use crate::baselines::identification::identify;
use crate::error::{Error, Result};

/// Where tuning errors say the tuning came from.
pub(crate) const GRID: &str = "(tuning grid)";

/// The length and cruise speed of a vessel model (U: the surge speed of its cruise
/// state).
#[must_use]
pub fn vessel_scale(vessel: VesselKind) -> VesselScale {
    let model = vessel_model(vessel);
    VesselScale {
        length: model.length(),
        cruise_speed: model.velocity(&model.cruise_state()).u,
    }
}

/// `base` with its Nomoto model identified once (unless it gives one), so that the grid
/// points do not repeat the identification; the autopilots are the same.
///
/// # Errors
/// [`Error::Baseline`] when the identification fails.
pub fn identified(vessel: VesselKind, base: &LosVesselConfig) -> Result<LosVesselConfig> {
    if base.nomoto.is_some() {
        return Ok(*base);
    }
    let model = vessel_model(vessel);
    let fit = identify(model.as_ref(), &base.identification).map_err(|source| Error::Baseline {
        vessel: vessel.name(),
        file: Path::new(GRID).to_path_buf(),
        source: Box::new(source),
    })?;
    Ok(LosVesselConfig {
        nomoto: Some(fit.fit.model),
        ..*base
    })
}
