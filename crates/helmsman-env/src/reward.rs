//! Reward functions of thesis §3.2.2 (eqs. 3.12–3.16).
//!
//! Every path term carries the heading condition |ψ̃| < π/2 (ψ̃ = ψ − γ_p wrapped to
//! (−π, π]); a vessel pointing against the path direction gets the term's "bad" value 0.
//! The rudder-rate penalty −c·δ̇² is added on top regardless of heading (eq. 3.16).
//!
//! Units: y_e, b and σ in metres, ψ̃ in radians, δ̇ in **rad/s**. With the thesis's weight
//! c = 20 and the Mariner's rate limit of 5°/s (0.087 rad/s) the penalty is at most
//! 20·0.087² ≈ 0.15 per step, a fraction of the path reward's maximum of 1; in °/s the same
//! weight would give penalties of several hundred per step, which does not match the
//! reward totals the thesis reports, so rad/s is the unit used here.

use crate::ConfigError;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Which path term the reward uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardKind {
    /// Eq. 3.12: 1 if |y_e| < b and |ψ̃| < π/2, else 0.
    Boundary,
    /// Eq. 3.14 (centred on the path, Fig. 21): a·exp(−y_e²/(2σ²)) if |ψ̃| < π/2, else 0.
    #[default]
    Gaussian,
}

/// Reward configuration (TOML table `[reward]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// Path term: `"gaussian"` (default) or `"boundary"`.
    pub kind: RewardKind,
    /// Boundary half-width b in metres (default 10).
    pub boundary: f64,
    /// Gaussian standard deviation σ in metres (default 10).
    pub sigma: f64,
    /// Amplitude a of the path term (default 1).
    pub amplitude: f64,
    /// Rudder-rate penalty weight c (per (rad/s)²); 0 disables the penalty (default 0,
    /// the thesis's final setup uses 20).
    pub rudder_rate_weight: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            kind: RewardKind::Gaussian,
            boundary: 10.0,
            sigma: 10.0,
            amplitude: 1.0,
            rudder_rate_weight: 0.0,
        }
    }
}

impl RewardConfig {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the first invalid key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::positive("reward.boundary", self.boundary)?;
        ConfigError::positive("reward.sigma", self.sigma)?;
        let a = self.amplitude;
        ConfigError::check("reward.amplitude", a, a.is_finite(), "finite")?;
        ConfigError::non_negative("reward.rudder_rate_weight", self.rudder_rate_weight)
    }

    /// The path term (without the rudder penalty) for cross-track error `y_e` (m) and
    /// heading error `psi_tilde` (rad, any range: it is wrapped).
    #[must_use]
    pub fn path_term(&self, y_e: f64, psi_tilde: f64) -> f64 {
        match self.kind {
            RewardKind::Boundary => boundary_reward(y_e, psi_tilde, self.boundary),
            RewardKind::Gaussian => gaussian_reward(y_e, psi_tilde, self.sigma, self.amplitude),
        }
    }

    /// The rudder-rate penalty −c·δ̇² for `delta_dot` in rad/s (≤ 0).
    #[must_use]
    pub fn rudder_penalty(&self, delta_dot: f64) -> f64 {
        rudder_rate_penalty(delta_dot, self.rudder_rate_weight)
    }

    /// Total reward: path term plus rudder-rate penalty (eq. 3.16 for the Gaussian kind).
    #[must_use]
    pub fn reward(&self, y_e: f64, psi_tilde: f64, delta_dot: f64) -> f64 {
        self.path_term(y_e, psi_tilde) + self.rudder_penalty(delta_dot)
    }
}

/// True when the vessel points along the path direction: |wrap(ψ̃)| < π/2.
#[must_use]
pub fn heading_ok(psi_tilde: f64) -> bool {
    helmsman_frames::wrap_to_pi(psi_tilde).abs() < FRAC_PI_2
}

/// Boundary reward, eq. 3.12: 1 if |y_e| < b and |ψ̃| < π/2, else 0.
#[must_use]
pub fn boundary_reward(y_e: f64, psi_tilde: f64, b: f64) -> f64 {
    if y_e.abs() < b && heading_ok(psi_tilde) {
        1.0
    } else {
        0.0
    }
}

/// Gaussian reward centred on the path, eq. 3.14 with μ = 0 (Fig. 21):
/// a·exp(−y_e²/(2σ²)) if |ψ̃| < π/2, else 0.
#[must_use]
pub fn gaussian_reward(y_e: f64, psi_tilde: f64, sigma: f64, amplitude: f64) -> f64 {
    if heading_ok(psi_tilde) {
        amplitude * (-(y_e * y_e) / (2.0 * sigma * sigma)).exp()
    } else {
        0.0
    }
}

/// Rudder-rate penalty of eq. 3.16: −c·δ̇² with δ̇ in rad/s.
#[must_use]
pub fn rudder_rate_penalty(delta_dot: f64, c: f64) -> f64 {
    -c * delta_dot * delta_dot
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn boundary_hand_values() {
        assert_eq!(boundary_reward(0.0, 0.0, 10.0), 1.0);
        assert_eq!(boundary_reward(9.99, 1.5, 10.0), 1.0);
        assert_eq!(boundary_reward(-9.99, -1.5, 10.0), 1.0);
        assert_eq!(boundary_reward(10.0, 0.0, 10.0), 0.0);
        assert_eq!(boundary_reward(0.0, FRAC_PI_2, 10.0), 0.0);
        assert_eq!(boundary_reward(0.0, PI, 10.0), 0.0);
        // Wrapped: 2π − 0.1 is a heading error of −0.1 rad.
        assert_eq!(boundary_reward(0.0, 2.0 * PI - 0.1, 10.0), 1.0);
    }

    #[test]
    fn gaussian_hand_values() {
        assert_eq!(gaussian_reward(0.0, 0.0, 10.0, 1.0), 1.0);
        // One σ off the path: e^{−1/2}.
        let one_sigma = gaussian_reward(10.0, 0.3, 10.0, 1.0);
        assert!((one_sigma - 0.606_530_659_712_633_4).abs() < 1e-15);
        // Two σ: e^{−2}; symmetric.
        let two = gaussian_reward(-20.0, -0.3, 10.0, 1.0);
        assert!((two - 0.135_335_283_236_612_7).abs() < 1e-15);
        assert_eq!(gaussian_reward(0.0, 1.6, 10.0, 1.0), 0.0);
        assert!((gaussian_reward(0.0, 0.0, 10.0, 2.5) - 2.5).abs() < 1e-15);
    }

    proptest::proptest! {
        #[test]
        fn gaussian_is_symmetric_bounded_and_decreasing(
            y in -500.0f64..500.0,
            dy in 0.0f64..100.0,
            psi in -10.0f64..10.0,
            sigma in 0.5f64..50.0,
        ) {
            let ok = heading_ok(psi);
            let g = gaussian_reward(y, psi, sigma, 1.0);
            proptest::prop_assert_eq!(g, gaussian_reward(-y, psi, sigma, 1.0));
            proptest::prop_assert!((0.0..=1.0).contains(&g));
            let farther = gaussian_reward(y.abs() + dy, psi, sigma, 1.0);
            proptest::prop_assert!(farther <= g);
            if !ok {
                proptest::prop_assert_eq!(g, 0.0);
            } else if y.abs() < 30.0 * sigma {
                proptest::prop_assert!(g > 0.0);
            }
            let b = boundary_reward(y, psi, 10.0);
            proptest::prop_assert_eq!(b, if ok && y.abs() < 10.0 { 1.0 } else { 0.0 });
            // ψ̃ and ψ̃ + 2π are the same heading.
            proptest::prop_assert_eq!(ok, heading_ok(psi + 2.0 * PI));
        }
    }

    #[test]
    fn penalty_and_composition() {
        let cfg = RewardConfig {
            rudder_rate_weight: 20.0,
            ..RewardConfig::default()
        };
        // 5°/s, the Mariner's rate limit.
        let rate = 5f64.to_radians();
        let p = cfg.rudder_penalty(rate);
        assert!((p + 20.0 * rate * rate).abs() < 1e-15);
        assert!((p + 0.152_308_709_893_354_3).abs() < 1e-12);
        let r = cfg.reward(10.0, 0.0, rate);
        assert!((r - (0.606_530_659_712_633_4 - 0.152_308_709_893_354_3)).abs() < 1e-12);
        // Against the path: the penalty still applies, the path term is 0.
        assert!((cfg.reward(0.0, PI, rate) - p).abs() < 1e-15);
        let b = RewardConfig {
            kind: RewardKind::Boundary,
            ..cfg.clone()
        };
        assert!((b.reward(5.0, 0.1, 0.0) - 1.0).abs() < 1e-15);
        assert!(cfg.validate().is_ok());
        assert!(
            RewardConfig {
                sigma: 0.0,
                ..cfg.clone()
            }
            .validate()
            .is_err()
        );
        assert!(
            RewardConfig {
                rudder_rate_weight: -1.0,
                ..cfg
            }
            .validate()
            .is_err()
        );
    }
}
