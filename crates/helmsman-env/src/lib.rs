//! Path-following reinforcement-learning environment for marine vessels.
//!
//! **Contract draft** — the [`Env`] and [`Policy`] traits below are what learners and
//! controllers code against; `PathFollowingEnv` and the evaluation harness are in progress.

use thiserror::Error;

/// Errors raised by environments.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EnvError {
    /// The action had the wrong length.
    #[error("action has {got} components, expected {expected}")]
    ActionDimension {
        /// Length received.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// An action component was NaN or infinite.
    #[error("non-finite action[{index}] = {value}")]
    NonFiniteAction {
        /// Component index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("step called on an episode that is not running; call reset first")]
    NotRunning,
    /// A configuration value is invalid.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// Anything else the environment reports (vessel or path failures that do not
    /// end an episode cleanly).
    #[error("{0}")]
    Other(String),
}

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

/// Anything that acts in an environment: a classical autopilot, a learned actor,
/// a scripted test policy. It may read the observation, the side information or both.
pub trait Policy<I> {
    /// Returns the action for the current observation.
    fn act(&mut self, observation: &[f64], info: &I) -> Vec<f64>;
    /// Called at the start of every episode.
    fn reset(&mut self) {}
}
