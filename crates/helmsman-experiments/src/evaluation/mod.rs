//! Evaluation: the fixed validation episodes that select agents and tunings, the
//! evaluation environment and runs.
//! [`suite`] runs every controller from many seeded starts and [`verdict`] holds its
//! statistics (paired 95 % intervals, win / tie / loss); [`combine`] merges the suites of
//! several runs for one verdict over all of them, and [`chosen`] reads back the rows an
//! earlier verdict chose.
//!
//! ```
//! use helmsman_experiments::evaluation::{eval_env, validate_policy};
//! use helmsman_env::{EnvConfig, PathConfig, Policy, StepInfo};
//! struct Amidships;
//! impl Policy<StepInfo> for Amidships {
//!     fn act(&mut self, _: &[f64], _: &StepInfo) -> Vec<f64> {
//!         vec![0.0]
//!     }
//! }
//! let mut env = eval_env(&EnvConfig::default(), &PathConfig::table2(1.0))?;
//! let mean = validate_policy(&mut Amidships, &mut env)?;
//! assert!(mean.is_finite());
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use helmsman_env::{
    CurrentConfig, Env, EnvConfig, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy,
    StepInfo, evaluate,
};
use std::path::PathBuf;

use crate::error::{Error, Result};

pub mod chosen;
pub mod combine;
pub mod suite;
pub mod verdict;

pub use crate::config::VALIDATION_EPISODES;
/// Seeds of the validation episodes start here (training episodes use other seeds).
const VALIDATION_SEED: u64 = 0x5EED_0000_0000;
/// The first validation episode's seed, for planners that keep other sets apart.
pub const VALIDATION_SEED_BASE: u64 = VALIDATION_SEED;
/// Cross-track error (m) beyond which an evaluation run counts as diverged.
pub const EVAL_MAX_CROSS_TRACK: f64 = 10_000.0;

/// Mean return of `policy` over the fixed validation episodes of `env` (its random
/// spawns and currents drawn from fixed seeds).
///
/// # Errors
/// [`Error::Episode`] when an episode fails.
pub fn validate_policy(
    policy: &mut dyn Policy<StepInfo>,
    env: &mut PathFollowingEnv,
) -> Result<f64> {
    validate_over(policy, env, VALIDATION_EPISODES)
}

/// Mean return of `policy` over the first `episodes` fixed validation episodes of `env`
/// (the first [`VALIDATION_EPISODES`] are [`validate_policy`]'s; 0 for none).
///
/// # Errors
/// [`Error::Episode`] when an episode fails.
pub fn validate_over(
    policy: &mut dyn Policy<StepInfo>,
    env: &mut PathFollowingEnv,
    episodes: u64,
) -> Result<f64> {
    if episodes == 0 {
        return Ok(0.0);
    }
    let fail = |source| Error::Episode {
        what: "validation",
        source: Box::new(source),
    };
    let mut total = 0.0;
    for k in 0..episodes {
        policy.reset();
        let (mut obs, mut info) = env.reset(VALIDATION_SEED + k).map_err(fail)?;
        loop {
            let a = policy.act(&obs, &info);
            let s = env.step(&a).map_err(fail)?;
            total += s.reward;
            if s.terminated || s.truncated {
                break;
            }
            obs = s.observation;
            info = s.info;
        }
    }
    Ok(total / episodes as f64)
}

/// An evaluation environment: the training config of a controller with the benchmark
/// path put in place of the training path.
///
/// # Errors
/// [`Error::Env`] for an environment that cannot be built.
pub fn eval_env(base: &EnvConfig, path: &PathConfig) -> Result<PathFollowingEnv> {
    let mut cfg = base.clone();
    cfg.path = path.clone();
    cfg.current = CurrentConfig::default();
    // The training threshold (three spawn radii) would end a benchmark run while a slow
    // vessel is still turning towards a path that starts 1 km away (the tanker on the ×2
    // spline); an evaluation only ends early for a vessel that is truly lost.
    cfg.termination.max_cross_track = cfg.termination.max_cross_track.max(EVAL_MAX_CROSS_TRACK);
    PathFollowingEnv::new(cfg).map_err(|source| Error::Env {
        path: PathBuf::from("(evaluation environment)"),
        source: Box::new(source),
    })
}

/// The evaluation environment of a learned run: [`eval_env`] with the run's residual
/// base attached when it has one.
///
/// # Errors
/// As [`eval_env`], and an unusable residual base.
pub fn learned_env(spec: &crate::spec::TrainSpec, path: &PathConfig) -> Result<PathFollowingEnv> {
    crate::baselines::residual::with_residual(eval_env(&spec.env, path)?, spec.residual.as_ref())
}

/// Runs one evaluation.
///
/// # Errors
/// [`Error::Episode`].
pub fn run_eval(
    env: &mut PathFollowingEnv,
    policy: &mut dyn Policy<StepInfo>,
    sc: &EvalScenario,
) -> Result<EvalResult> {
    evaluate(env, policy, sc).map_err(|source| Error::Episode {
        what: "evaluation",
        source: Box::new(source),
    })
}
