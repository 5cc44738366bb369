//! The interface between a learner and the [`crate::trainer`] loop.

use serde::{Deserialize, Serialize};

use crate::explore::ActionSource;
use crate::replay::Transition;

/// Diagnostics of one learning update.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Critic (TD) loss.
    pub critic_loss: f64,
    /// Actor loss (for DDPG: −mean Q(x, π(x))).
    pub actor_loss: f64,
    /// Mean Q over the batch.
    pub mean_q: f64,
}

/// An off-policy learner that acts on observation vectors and learns from transitions.
///
/// All actions are in the environment's physical units; observations are what the
/// environment returns. The learner never sees anything but these vectors.
pub trait Agent {
    /// The learner's error type.
    type Error: std::error::Error + Send + Sync + 'static;

    /// The deterministic (greedy) action π(x).
    ///
    /// # Errors
    /// Wrong observation length, non-finite values or backend failures.
    fn act(&mut self, obs: &[f64]) -> Result<Vec<f64>, Self::Error>;

    /// The exploration action for `obs`: with a guide action (physical units) the agent
    /// may blend it in (thesis eq. 3.21), otherwise π(x) plus noise. Also says which.
    ///
    /// # Errors
    /// As [`Agent::act`].
    fn explore(
        &mut self,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), Self::Error>;

    /// Called at the start of every training episode (resets the noise process).
    fn begin_episode(&mut self);

    /// Stores a transition (actions in physical units).
    ///
    /// # Errors
    /// Wrong lengths or non-finite values.
    fn observe(&mut self, transition: Transition<'_>) -> Result<(), Self::Error>;

    /// Whether enough experience is stored for [`Agent::update`].
    fn ready(&self) -> bool;

    /// One learning update from a sampled minibatch.
    ///
    /// # Errors
    /// Not ready, or backend failures (including a non-finite loss).
    fn update(&mut self) -> Result<UpdateStats, Self::Error>;
}
