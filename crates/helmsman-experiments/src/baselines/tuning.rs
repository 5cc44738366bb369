//! The grid search of the LOS tuning (λ, Δ) on an experiment's *training* distribution:
//! every grid point runs the fixed validation episodes that select the learned agents
//! and, for reference only, the benchmark path.

use helmsman_env::{PathFollowingEnv, VesselKind};
use helmsman_los::LosVesselConfig;
use helmsman_vessel::Current;

use super::{LosPolicy, autopilot};
use crate::config::{ExperimentConfig, TrainCurrent};
use crate::error::{Error, Result};
use crate::evaluation::{benchmark_path, eval_env, run_eval, scenario, validate_policy};
use crate::plan::training_env;

/// Default grid of the closed-loop heading pole λ, rad/s.
pub const DEFAULT_LAMBDAS: [f64; 5] = [0.05, 0.1, 0.15, 0.2, 0.3];
/// Default grid of the lookahead distance Δ in ship lengths L_pp.
pub const DEFAULT_LOOKAHEADS: [f64; 6] = [1.5, 2.0, 2.5, 3.0, 4.0, 6.0];

/// One grid point's scores.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Heading pole λ, rad/s.
    pub lambda: f64,
    /// Lookahead Δ / L_pp.
    pub lookahead_lpp: f64,
    /// Mean return over the validation episodes of the training environment.
    pub validation: f64,
    /// Cumulative Gaussian reward on the benchmark path in each evaluation condition
    /// (reference only).
    pub benchmark: Vec<f64>,
}

/// The grid of one sweep.
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    /// Heading poles λ, rad/s.
    pub lambdas: &'a [f64],
    /// Lookaheads Δ / L_pp.
    pub lookaheads: &'a [f64],
}

/// Scores every grid point for one vessel and training current. `base` supplies the
/// feed-forward, integral and identification settings; λ and Δ are replaced.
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
    grid: Grid<'_>,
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
    let mut out = Vec::with_capacity(grid.lambdas.len() * grid.lookaheads.len());
    for &lambda in grid.lambdas {
        for &lookahead_lpp in grid.lookaheads {
            let tuning = LosVesselConfig {
                lambda,
                lookahead_lpp,
                ..*base
            };
            let los = autopilot(vessel, &tuning, std::path::Path::new("(tuning grid)"))?;
            let score = validate_policy(&mut LosPolicy::new(los), &mut validation)?;
            let benchmark = conditions
                .iter()
                .map(|&c| {
                    let res = run_eval(
                        &mut bench,
                        &mut LosPolicy::new(los),
                        &scenario(cfg, c, false),
                    )?;
                    Ok(res.metrics.cumulative_gaussian_reward)
                })
                .collect::<Result<Vec<_>>>()?;
            out.push(GridPoint {
                lambda,
                lookahead_lpp,
                validation: score,
                benchmark,
            });
        }
    }
    Ok(out)
}

/// The grid point with the best validation return (the first of equals).
#[must_use]
pub fn best_by_validation(points: &[GridPoint]) -> Option<&GridPoint> {
    points
        .iter()
        .fold(None, |best: Option<&GridPoint>, p| match best {
            Some(b) if b.validation >= p.validation => Some(b),
            _ => Some(p),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_is_the_highest_validation_return_first_of_equals() {
        let g = |l, v| GridPoint {
            lambda: l,
            lookahead_lpp: 1.0,
            validation: v,
            benchmark: vec![-v],
        };
        let pts = [g(0.1, 3.0), g(0.2, 7.0), g(0.3, 7.0), g(0.4, -1.0)];
        assert_eq!(best_by_validation(&pts).unwrap().lambda, 0.2);
        assert!(best_by_validation(&[]).is_none());
    }
}
