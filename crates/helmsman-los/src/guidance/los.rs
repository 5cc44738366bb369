//! Plain LOS with sideslip compensation (thesis eqs. 2.43–2.45, 3.8–3.10).
//!
//! ```text
//! χ_d = γ_p + atan(−y_e / Δ)          (3.8, 3.9)
//! ψ_d = χ_d − β                       (3.10)
//! ```
//!
//! with `γ_p` the path angle at the vessel's projection on the path, `y_e` the
//! cross-track error (positive to starboard of the path direction, see
//! `helmsman-frames`), `Δ > 0` the lookahead distance and `β` the measured sideslip.

use super::{LosSetpoint, PathErrors, YawRateFeedforward};
use crate::error::{LosError, finite, positive};
use helmsman_frames::wrap_to_pi;

/// Lookahead-based LOS guidance (stateless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LosGuidance {
    lookahead: f64,
    feedforward: YawRateFeedforward,
}

impl LosGuidance {
    /// Guidance with lookahead distance `lookahead` Δ (m, > 0).
    pub fn new(lookahead: f64, feedforward: YawRateFeedforward) -> Result<Self, LosError> {
        positive("lookahead distance", lookahead, "finite and > 0 m")?;
        Ok(Self {
            lookahead,
            feedforward,
        })
    }

    /// The thesis setting: Δ = 3·L_pp with `r_d = γ̇_p`.
    pub fn thesis(length_pp: f64) -> Result<Self, LosError> {
        Self::new(3.0 * length_pp, YawRateFeedforward::PathRate)
    }

    /// Lookahead distance Δ, metres.
    #[must_use]
    pub fn lookahead(&self) -> f64 {
        self.lookahead
    }

    /// Yaw-rate feed-forward in use.
    #[must_use]
    pub fn feedforward(&self) -> YawRateFeedforward {
        self.feedforward
    }

    /// Desired course, heading and yaw rate for path errors `path` and sideslip `beta`
    /// (radians).
    pub fn setpoint(&self, path: &PathErrors, beta: f64) -> Result<LosSetpoint, LosError> {
        path.check()?;
        finite("sideslip", beta)?;
        let d = self.lookahead;
        let chi_d = wrap_to_pi(path.gamma_p + (-path.y_e / d).atan());
        let psi_d = wrap_to_pi(chi_d - beta);
        let r_d = match self.feedforward {
            YawRateFeedforward::None => 0.0,
            YawRateFeedforward::PathRate => path.gamma_p_dot,
            YawRateFeedforward::Full => {
                finite("cross-track error rate", path.y_e_dot)?;
                path.gamma_p_dot - d * path.y_e_dot / (d * d + path.y_e * path.y_e)
            }
        };
        Ok(LosSetpoint { chi_d, psi_d, r_d })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    #[test]
    fn steers_towards_the_path() {
        let g = LosGuidance::new(100.0, YawRateFeedforward::PathRate).unwrap();
        // Northbound path, vessel 100 m to starboard (east): steer 45° to port.
        let p = PathErrors {
            y_e: 100.0,
            ..Default::default()
        };
        let s = g.setpoint(&p, 0.0).unwrap();
        assert!((s.chi_d + FRAC_PI_4).abs() < 1e-12);
        // Sideslip of +0.1 rad: the bow points 0.1 rad further to port.
        let s = g.setpoint(&p, 0.1).unwrap();
        assert!((s.psi_d - (-FRAC_PI_4 - 0.1)).abs() < 1e-12);
        // Far away the correction saturates towards ±90°.
        let p = PathErrors {
            y_e: -1e9,
            gamma_p: PI / 2.0,
            ..Default::default()
        };
        let s = g.setpoint(&p, 0.0).unwrap();
        assert!((s.chi_d - PI).abs() < 1e-6);
    }

    #[test]
    fn wraps_across_pi() {
        let g = LosGuidance::new(50.0, YawRateFeedforward::None).unwrap();
        // Southbound path (γ_p = π), vessel to port (y_e < 0): steer to starboard of
        // south, i.e. past +π into negative angles.
        let p = PathErrors {
            y_e: -50.0,
            gamma_p: PI,
            ..Default::default()
        };
        let s = g.setpoint(&p, 0.0).unwrap();
        assert!((s.chi_d - (-3.0 * FRAC_PI_4)).abs() < 1e-12);
        assert!(s.psi_d > -PI && s.psi_d <= PI);
    }

    #[test]
    fn feedforward_variants() {
        let p = PathErrors {
            y_e: 30.0,
            y_e_dot: -2.0,
            gamma_p: 0.0,
            gamma_p_dot: 0.01,
        };
        let r = |ff| {
            LosGuidance::new(40.0, ff)
                .unwrap()
                .setpoint(&p, 0.0)
                .unwrap()
                .r_d
        };
        assert_eq!(r(YawRateFeedforward::None), 0.0);
        assert_eq!(r(YawRateFeedforward::PathRate), 0.01);
        // d/dt atan(−y/Δ) = −Δ ẏ / (Δ² + y²) = 80 / 2500.
        assert!((r(YawRateFeedforward::Full) - (0.01 + 80.0 / 2500.0)).abs() < 1e-15);
        // Numerical check of the derivative.
        let h = 1e-4;
        let chi = |y: f64| (-y / 40.0f64).atan();
        let num = (chi(30.0 + h * -2.0) - chi(30.0 - h * -2.0)) / (2.0 * h);
        assert!((num - 80.0 / 2500.0).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(
            LosGuidance::new(0.0, YawRateFeedforward::None),
            Err(LosError::OutOfRange {
                name: "lookahead distance",
                ..
            })
        ));
        assert!(LosGuidance::new(f64::NAN, YawRateFeedforward::None).is_err());
        let g = LosGuidance::thesis(100.0).unwrap();
        assert_eq!(g.lookahead(), 300.0);
        let p = PathErrors {
            y_e: f64::INFINITY,
            ..Default::default()
        };
        assert!(matches!(
            g.setpoint(&p, 0.0),
            Err(LosError::NonFinite {
                what: "cross-track error",
                ..
            })
        ));
    }
}
