//! Steady-state error compensation (thesis §4.1.3, eqs. 4.1–4.3).
//!
//! The estimate ê integrates the true cross-track error, ê ← ê + dt·k_i·y_e (eq. 4.2), and
//! the policy observes y_e + ê in place of y_e (eq. 4.3): it steers towards a virtual path
//! offset so that its own steady-state bias puts the vessel on the real path.
//!
//! Anti-windup (both rules configurable):
//! 1. *conditional integration*: ê only integrates while |y_e| ≤ `band` and
//!    |ẏ_e| ≤ `rate_band` — the vessel is near the path and not approaching or leaving it
//!    quickly, so approach transients do not wind the integrator up while a slowly varying
//!    steady-state error is still integrated;
//! 2. *clamp*: after each update ê is clamped to [−`limit`, `limit`].
//!
//! Use it at evaluation, on a trained policy (`EpisodeOptions::ssec`), or in training only
//! with a learner whose episodes carry no action noise, such as random search over
//! deterministic candidates ([`crate::PathFollowingEnv::with_reset_ssec`]): with
//! exploration noise the noise would be integrated too.

use crate::ConfigError;
use serde::{Deserialize, Serialize};

/// SSEC parameters (TOML table `[ssec]` of an evaluation scenario).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SsecConfig {
    /// Integral gain k_i in 1/s (default 0.01).
    pub k_i: f64,
    /// Clamp on |ê| in m (default 150).
    pub limit: f64,
    /// Integrate only while |y_e| ≤ band, in m (default 150).
    pub band: f64,
    /// Integrate only while |ẏ_e| ≤ rate_band, in m/s (default 0.5).
    pub rate_band: f64,
}

impl Default for SsecConfig {
    fn default() -> Self {
        Self {
            k_i: 0.01,
            limit: 150.0,
            band: 150.0,
            rate_band: 0.5,
        }
    }
}

impl SsecConfig {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the first invalid key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::non_negative("ssec.k_i", self.k_i)?;
        ConfigError::non_negative("ssec.limit", self.limit)?;
        let unbounded = ">= 0 m (may be infinite)";
        ConfigError::check("ssec.band", self.band, self.band >= 0.0, unbounded)?;
        let ok = self.rate_band >= 0.0;
        ConfigError::check(
            "ssec.rate_band",
            self.rate_band,
            ok,
            ">= 0 m/s (may be infinite)",
        )
    }
}

/// The running estimate ê of the steady-state cross-track error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ssec {
    /// Parameters.
    pub config: SsecConfig,
    estimate: f64,
}

impl Ssec {
    /// A fresh estimator with ê = 0.
    #[must_use]
    pub fn new(config: SsecConfig) -> Self {
        Self {
            config,
            estimate: 0.0,
        }
    }

    /// Current estimate ê in m.
    #[must_use]
    pub fn estimate(&self) -> f64 {
        self.estimate
    }

    /// Resets ê to 0 (start of an episode).
    pub fn reset(&mut self) {
        self.estimate = 0.0;
    }

    /// One update with the true cross-track error `y_e` (m) and its rate `y_e_dot`
    /// (m/s) over `dt` (s); returns ê. Non-finite input leaves ê unchanged.
    pub fn update(&mut self, y_e: f64, y_e_dot: f64, dt: f64) -> f64 {
        if y_e.is_finite()
            && y_e.abs() <= self.config.band
            && y_e_dot.abs() <= self.config.rate_band
        {
            let l = self.config.limit;
            self.estimate = (self.estimate + dt * self.config.k_i * y_e).clamp(-l, l);
        }
        self.estimate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_clamps_and_gates() {
        let mut s = Ssec::new(SsecConfig {
            k_i: 0.1,
            limit: 2.0,
            band: 20.0,
            rate_band: 1.0,
        });
        assert_eq!(s.update(10.0, 0.0, 1.0), 1.0);
        assert_eq!(s.update(5.0, -1.0, 0.5), 1.25);
        // Outside the bands: frozen.
        assert_eq!(s.update(30.0, 0.0, 1.0), 1.25);
        assert_eq!(s.update(10.0, 1.5, 1.0), 1.25);
        assert_eq!(s.update(f64::NAN, 0.0, 1.0), 1.25);
        assert_eq!(s.update(1.0, f64::NAN, 1.0), 1.25);
        // Clamp.
        assert_eq!(s.update(20.0, 0.0, 1.0), 2.0);
        assert_eq!(s.update(-20.0, 0.0, 1.0), 0.0);
        assert_eq!(s.update(-20.0, 0.0, 2.0), -2.0);
        s.reset();
        assert_eq!(s.estimate(), 0.0);
        assert!(SsecConfig::default().validate().is_ok());
        assert!(
            SsecConfig {
                k_i: f64::NAN,
                ..SsecConfig::default()
            }
            .validate()
            .is_err()
        );
    }
}
