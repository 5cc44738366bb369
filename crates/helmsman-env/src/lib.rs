//! Path-following reinforcement-learning environment for marine vessels (thesis
//! §3.2.2–3.2.4, §4.1.3), shaped like Gymnasium, and the evaluation harness that scores
//! every controller on identical episodes.
//!
//! - [`Env`] / [`Policy`]: the contract learners and controllers code against.
//! - [`PathFollowingEnv`]: an MSS vessel ([`helmsman_vessel`]), a path
//!   ([`helmsman_path`]), a reward ([`reward`]), an observation layout ([`observation`]),
//!   random spawns and currents, all from one [`EnvConfig`] (TOML, `configs/envs/`).
//! - [`BatchEnv`]: N [`PathFollowingEnv`] episodes in lockstep, their vessels stepped
//!   together in SIMD lanes ([`helmsman_vessel::VesselBatch`]), bit for bit as alone.
//! - [`evaluate`]: runs a policy on a fixed [`EvalScenario`] (benchmark path, fixed
//!   start, current, time limit, optional SSEC) and returns the trajectory and
//!   [`EvalMetrics`]; [`evaluate_batch`] runs many scenarios in lockstep on a
//!   [`BatchEnv`], one policy per sub-environment, with [`evaluate`]'s results bit for bit.
//! - [`ssec`]: steady-state error compensation (eqs. 4.1–4.3).
//!
//! # Action
//!
//! One component `a ∈ [−1, 1]`: the rudder command δ_c = a · δ_max in the vessel model's
//! own convention, with δ_max the rudder limit
//! ([`helmsman_vessel::VesselModel::rudder_limit`]: Mariner 40°, Tanker 10°, Container
//! 10°). A positive command turns the Mariner and the container ship to starboard and the
//! tanker to port (as in MSS); [`StepInfo::rudder_sign`] / [`PathFollowingEnv::rudder_sign`]
//! give that sense (+1 / −1) and [`StepInfo::action_for_starboard_rudder`] maps a
//! starboard-positive angle to an action for any vessel. The shaft
//! is held at the cruise rpm of the model. A non-finite
//! component is an error ([`EnvError::NonFiniteAction`]); a value outside [−1, 1] is
//! clipped, flagged in [`StepInfo::action_clipped`] and counted in
//! [`StepInfo::clipped_actions`].
//!
//! # Observation layouts
//!
//! Units: m, m/s, rad, rad/s; angles wrapped to (−π, π]; u is the absolute surge speed.
//! ψ̃ = ψ − γ_p, χ = ψ + atan2(v, u) (course over ground), χ̃ = χ − γ_p,
//! χ̇ = r + (u v̇ − v u̇)/(u² + v²).
//!
//! | index | straight-minimal (3.17) | straight-extended (3.18) | curved-minimal (3.19) | curved-extended (3.20) |
//! |-------|-------------------------|--------------------------|-----------------------|------------------------|
//! | 0     | y_e                     | y_e                      | y_e                   | y_e                    |
//! | 1     | ẏ_e                     | ẏ_e                      | ẏ_e                   | ẏ_e                    |
//! | 2     | ψ̃                       | χ̃                        | ψ̃                     | χ̃                      |
//! | 3     | r                       | χ̇                        | r − γ̇_p               | χ̇ − γ̇_p                |
//! | 4     | u                       | ψ̃                        | u                     | ψ̃                      |
//! | 5     | v                       | r                        | v                     | r − γ̇_p                |
//! | 6     |                         | u                        | r                     | u                      |
//! | 7     |                         | v                        |                       | v                      |
//! | 8     |                         |                          |                       | r                      |
//!
//! Transfer straight → curved: on a straight path γ̇_p = 0, so the curved layout's first
//! 6 (minimal) or 8 (extended) components *equal* the straight layout's, index by index;
//! the curved layout only appends r. A straight-trained network transfers by keeping its
//! input weights for indices 0..6 (0..8) and adding a zero-initialised input column for
//! the last index.
//!
//! With `observation.normalize = true` every component is divided by the scale of its
//! kind ([`observation::ObservationScales`]: distance 100 m, distance rate 5 m/s, angle
//! π rad, angular rate 0.05 rad/s, speed 10 m/s by default). The observation space bounds
//! angles to ±π (normalised: ±1) and leaves the rest unbounded (±∞); nothing is clipped.
//! With SSEC the component 0 is y_e + ê (eq. 4.3).
//!
//! # Reward
//!
//! [`reward::RewardConfig`]: Gaussian a·exp(−y_e²/(2σ²)) (σ = 10 m) or boundary
//! (|y_e| < b = 10 m), both 0 unless |ψ̃| < π/2, plus −c·δ̇² with δ̇ the mean rudder rate
//! over the step in rad/s (c = 20 in the thesis's final runs; 0 by default).
//!
//! # Episodes
//!
//! `reset(seed)` draws, from a ChaCha8 generator seeded with `seed`, in this order: the
//! spawn fraction along the path, the cross-track offset, the heading offset (see
//! [`config::SpawnConfig`]) and, in random-current mode, the current speed and
//! direction. Same seed ⇒ bitwise-identical episode. `dt = 1 s`, 1000 steps (defaults).
//! An episode is *terminated* at the end of the path, when |y_e| exceeds
//! `termination.max_cross_track` (3000 m), when the speed over ground drops below
//! `termination.min_speed` (0.5 m/s), on a non-finite state or a vessel-model error (the
//! info keeps the last finite state and [`StepInfo::termination`] says why); it is
//! *truncated* after the step budget.
//!
//! # Example
//!
//! ```
//! use helmsman_env::{Env, EnvConfig, PathFollowingEnv};
//!
//! let mut env = PathFollowingEnv::new(EnvConfig::default())?; // Mariner, straight line
//! let (obs, info) = env.reset(7)?;
//! assert_eq!(obs.len(), 6);
//! assert!(info.path.eps[1].abs() <= 1000.0); // spawned within 1000 m of the path
//! let mut total = 0.0;
//! for _ in 0..50 {
//!     // Steer towards the path direction (starboard-positive rudder angle, rad).
//!     let info = env.last_info().unwrap();
//!     let a = info.action_for_starboard_rudder(-1.4 * info.heading_error);
//!     let step = env.step(&[a])?;
//!     total += step.reward;
//!     if step.terminated || step.truncated {
//!         break;
//!     }
//! }
//! assert!(total.is_finite());
//! # Ok::<(), helmsman_env::EnvError>(())
//! ```

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The workspace README's Rust example ("A first program"), which uses this crate alone.
/// Only in doctests and only inside the repository: the file is not part of the package.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct WorkspaceReadmeDoctests;

mod batch;
pub mod config;
mod env;
mod error;
mod eval;
pub mod exact;
mod info;
pub mod memory;
pub mod observation;
pub mod residual;
pub mod reward;
pub mod ssec;
mod tracking;

pub use batch::{BatchEnv, BatchSteps};
pub use config::{
    BuiltinPath, CurrentConfig, CurrentMode, EnvConfig, MAX_CURRENT_SPEED, MAX_INTEGRATION_STEP,
    MAX_STEPS, PathConfig, PathShape, SpawnConfig, TerminationConfig, VesselKind,
    check_current_speed, check_max_steps,
};
pub use env::{PathFollowingEnv, vessel_model, vessel_model_with};
pub use error::{ConfigError, EnvError};
pub use eval::{
    EvalMetrics, EvalResult, EvalScenario, MAX_TIME_LIMIT, SATURATION_LEVEL, StartPose,
    TrajectorySample, evaluate, evaluate_batch, evaluate_config,
};
pub use info::{EpisodeOptions, StepInfo, TerminationReason};
pub use observation::{Kinematics, ObservationConfig, ObservationLayout, ObservationScales};
pub use residual::ResidualBase;
pub use reward::{RewardConfig, RewardKind};
pub use ssec::{Ssec, SsecConfig};
pub use tracking::PathGeometry;

/// A box-shaped space: per-component lower and upper bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
}

impl BoxSpace {
    /// Number of components.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.low.len()
    }
}

/// The result of one environment step.
#[derive(Debug, Clone, PartialEq)]
pub struct Step<I> {
    /// Observation after the step.
    pub observation: Vec<f64>,
    /// Reward for the transition.
    pub reward: f64,
    /// A true end of the episode (diverged, end of path): do not bootstrap.
    pub terminated: bool,
    /// Cut off by the time limit: bootstrap through it.
    pub truncated: bool,
    /// Side information (full physical state, path-frame quantities, ...).
    pub info: I,
}

/// A Gymnasium-shaped episodic environment.
pub trait Env {
    /// Side information returned with every observation.
    type Info;
    /// Observation space.
    fn observation_space(&self) -> &BoxSpace;
    /// Action space.
    fn action_space(&self) -> &BoxSpace;
    /// Starts a new episode from `seed`; the same seed gives the same episode.
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, Self::Info), EnvError>;
    /// Applies `action` for one time step.
    fn step(&mut self, action: &[f64]) -> Result<Step<Self::Info>, EnvError>;
}

/// A [`Policy`] from a closure `FnMut(&[f64], &I) -> Vec<f64>` (scripted test policies,
/// quick adapters).
///
/// ```
/// use helmsman_env::{FnPolicy, Policy};
/// let mut p = FnPolicy(|obs: &[f64], _info: &()| vec![-obs[0]]);
/// assert_eq!(p.act(&[0.5], &()), vec![-0.5]);
/// ```
pub struct FnPolicy<F>(pub F);

impl<I, F: FnMut(&[f64], &I) -> Vec<f64>> Policy<I> for FnPolicy<F> {
    fn act(&mut self, observation: &[f64], info: &I) -> Vec<f64> {
        (self.0)(observation, info)
    }
}

/// Anything that acts in an environment: a classical autopilot, a learned actor,
/// a scripted test policy. It may read the observation, the side information or both.
pub trait Policy<I> {
    /// Returns the action for the current observation.
    fn act(&mut self, observation: &[f64], info: &I) -> Vec<f64>;
    /// Called at the start of every episode.
    fn reset(&mut self) {}
}

/// A boxed policy acts as the policy it holds.
impl<I, P: Policy<I> + ?Sized> Policy<I> for Box<P> {
    fn act(&mut self, observation: &[f64], info: &I) -> Vec<f64> {
        (**self).act(observation, info)
    }

    fn reset(&mut self) {
        (**self).reset();
    }
}
