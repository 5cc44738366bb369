//! The grid search of the LOS, ILOS and ALOS tunings on an experiment's *training*
//! distribution (`helmsman tune-los`): every grid point runs the fixed validation
//! episodes that select the learned agents and, for reference only, the benchmark path.
//! [`grid`] holds the grids and the choice, [`mod@file`] the tuned files.

pub mod file;
pub mod grid;

pub use grid::{
    DEFAULT_ADAPTATION_RATIOS, DEFAULT_KAPPAS, DEFAULT_LAMBDAS, DEFAULT_LOOKAHEADS,
    DEFAULT_SIDESLIP, Grid, GridPoint, Tuning, VesselScale, adaptation_gain, best_over_currents,
    law_name, law_title, parse_law,
};

use helmsman_env::{PathFollowingEnv, VesselKind, vessel_model};
use helmsman_los::LosVesselConfig;
use helmsman_vessel::Current;
use std::path::Path;

use crate::baselines::identification::identify;
use crate::baselines::{LosPolicy, autopilot};
use crate::config::{ExperimentConfig, TrainCurrent};
use crate::error::{Error, Result};
use crate::evaluation::{benchmark_path, eval_env, run_eval, scenario, validate_policy};
use crate::plan::training_env;

/// Where tuning errors say the tuning came from.
const GRID: &str = "(tuning grid)";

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

/// Scores every point for one vessel and training current: `base` supplies everything
/// but the point's law, λ, Δ and gain. The cascade runs as the experiments run it
/// ([`LosPolicy::for_env`]: ILOS and ALOS advance their state every control interval
/// and start each episode cleared).
///
/// # Errors
/// The experiment has no variant, an environment cannot be built, or a LOS autopilot
/// or an episode fails.
pub fn sweep(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    current: TrainCurrent,
    conditions: &[Current],
    base: &LosVesselConfig,
    points: &[Tuning],
) -> Result<Vec<GridPoint>> {
    let variant = cfg
        .train
        .variants
        .first()
        .ok_or_else(|| Error::OutOfRange {
            field: "train.variants".into(),
            value: "[]".into(),
            allowed: "at least one observation variant",
        })?;
    let env_cfg = training_env(cfg, vessel, variant, current)?;
    let mut validation = PathFollowingEnv::new(env_cfg.clone()).map_err(|source| Error::Env {
        path: variant.env.clone(),
        source: Box::new(source),
    })?;
    let mut bench = eval_env(&env_cfg, &benchmark_path(cfg, vessel))?;
    let (dt, scale) = (env_cfg.dt, vessel_scale(vessel));
    let mut out = Vec::with_capacity(points.len());
    for &at in points {
        let los = autopilot(vessel, &at.config(base, scale), Path::new(GRID))?;
        let score = validate_policy(&mut LosPolicy::for_env(los, dt), &mut validation)?;
        let benchmark = conditions
            .iter()
            .map(|&c| {
                let mut policy = LosPolicy::for_env(los, dt);
                let res = run_eval(&mut bench, &mut policy, &scenario(cfg, c, false))?;
                Ok(res.metrics.cumulative_gaussian_reward)
            })
            .collect::<Result<Vec<_>>>()?;
        out.push(GridPoint {
            at,
            validation: score,
            benchmark,
        });
    }
    Ok(out)
}
