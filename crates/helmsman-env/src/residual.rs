//! Residual actions: the agent's normalised action is a bounded correction added to the
//! action of a base controller (residual policy learning).
//!
//! With a [`ResidualBase`] attached ([`PathFollowingEnv::with_residual_base`]), a step's
//! action `a ∈ [−1, 1]` (clipped there, as without a base) is applied as the normalised
//! rudder command
//!
//! ```text
//! u = clip(u_base + κ·a, −1, 1)
//! ```
//!
//! where `u_base` is the base controller's normalised action for the current
//! observation and info and `κ` (the authority, in units of the rudder limit) bounds the
//! correction. The zero correction is the base controller itself, so a learner whose
//! actor starts near zero starts at the base's performance. The base is reset at every
//! episode start; the observation, reward and info are those of the applied command
//! (`StepInfo::rudder_command` is the applied δ_c).
//!
//! ```
//! use helmsman_env::{Env, EnvConfig, PathFollowingEnv, Policy, ResidualBase, StepInfo};
//!
//! /// A base controller that always commands 10 % of the rudder limit.
//! struct Ten;
//! impl Policy<StepInfo> for Ten {
//!     fn act(&mut self, _: &[f64], _: &StepInfo) -> Vec<f64> { vec![0.1] }
//! }
//!
//! let env = PathFollowingEnv::new(EnvConfig::default())?;
//! let mut env = env.with_residual_base(ResidualBase::new(Box::new(Ten), 0.5)?);
//! env.reset(7)?;
//! let step = env.step(&[0.4])?; // 0.1 + 0.5 · 0.4 = 0.3 of the limit
//! assert!((step.info.rudder_command - 0.3 * step.info.rudder_limit).abs() < 1e-12);
//! # Ok::<(), helmsman_env::EnvError>(())
//! ```
//!
//! [`PathFollowingEnv::with_residual_base`]: crate::PathFollowingEnv::with_residual_base

use std::fmt;

use crate::{ConfigError, EnvError, Policy, StepInfo};

/// Largest authority κ: a correction of ±2 rudder limits can turn any base command into
/// any other.
pub const MAX_AUTHORITY: f64 = 2.0;

/// A base controller and the authority of the correction added to its action.
pub struct ResidualBase {
    policy: Box<dyn Policy<StepInfo> + Send + Sync>,
    authority: f64,
}

impl fmt::Debug for ResidualBase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ResidualBase")
            .field("authority", &self.authority)
            .finish_non_exhaustive()
    }
}

impl ResidualBase {
    /// A base controller (returning one normalised rudder action; `Send + Sync`, as the
    /// environment that holds it is) and the authority κ of the correction, in units of
    /// the rudder limit.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] (field `residual.authority`) unless
    /// 0 < κ ≤ [`MAX_AUTHORITY`].
    pub fn new(
        policy: Box<dyn Policy<StepInfo> + Send + Sync>,
        authority: f64,
    ) -> Result<Self, ConfigError> {
        ConfigError::check(
            "residual.authority",
            authority,
            authority.is_finite() && authority > 0.0 && authority <= MAX_AUTHORITY,
            "finite, > 0 and <= 2 (units of the rudder limit)",
        )?;
        Ok(Self { policy, authority })
    }

    /// The authority κ (units of the rudder limit).
    #[must_use]
    pub fn authority(&self) -> f64 {
        self.authority
    }

    /// Resets the base controller (every episode start).
    pub(crate) fn reset(&mut self) {
        self.policy.reset();
    }

    /// The applied normalised action of the correction `correction` (already finite)
    /// in the state described by `observation` and `info`.
    pub(crate) fn compose(
        &mut self,
        correction: f64,
        observation: &[f64],
        info: &StepInfo,
    ) -> Result<f64, EnvError> {
        let base = self.policy.act(observation, info);
        match base.as_slice() {
            [u] if u.is_finite() => {
                Ok((u + self.authority * correction.clamp(-1.0, 1.0)).clamp(-1.0, 1.0))
            }
            other => Err(EnvError::BaseAction {
                got: other.len(),
                value: other.first().copied().unwrap_or(f64::NAN),
            }),
        }
    }
}
