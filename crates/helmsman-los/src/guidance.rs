//! Line-of-sight guidance with sideslip compensation (thesis eqs. 2.43–2.45, 3.8–3.10).
//!
//! ```text
//! χ_d = γ_p + atan(−y_e / Δ)          (3.8, 3.9)
//! ψ_d = χ_d − β                       (3.10)
//! ```
//!
//! with `γ_p` the path angle at the vessel's projection on the path, `y_e` the
//! cross-track error (positive to starboard of the path direction, see
//! `helmsman-frames`), `Δ > 0` the lookahead distance and `β` the sideslip angle.
//!
//! # Yaw-rate feed-forward
//!
//! The desired yaw rate `r_d` handed to the heading autopilot is chosen by
//! [`YawRateFeedforward`]:
//!
//! - [`YawRateFeedforward::PathRate`] (the thesis, default): `r_d = γ̇_p`, the rate at
//!   which the path angle at the projection point turns (zero on straight segments,
//!   `κ·ṡ` on curved paths).
//! - [`YawRateFeedforward::Full`]: `r_d = χ̇_d = γ̇_p − Δ ẏ_e / (Δ² + y_e²)`, the exact
//!   time derivative of eq. 3.8 (the sideslip rate β̇ is neglected).
//! - [`YawRateFeedforward::None`]: `r_d = 0`.
//!
//! The desired yaw acceleration is always passed as 0 (eq. 3.4 has no such term).

use crate::autopilot::HeadingSetpoint;
use crate::error::{LosError, finite};
use helmsman_frames::wrap_to_pi;

/// What the guidance feeds forward as desired yaw rate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum YawRateFeedforward {
    /// `r_d = 0`.
    None,
    /// `r_d = γ̇_p` (thesis).
    #[default]
    PathRate,
    /// `r_d = γ̇_p − Δ ẏ_e / (Δ² + y_e²)`.
    Full,
}

/// Path-frame quantities the guidance needs, at the vessel's projection on the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathErrors {
    /// Cross-track error y_e in metres (positive: vessel to starboard of the path).
    pub y_e: f64,
    /// Its time derivative ẏ_e in m/s (only used by [`YawRateFeedforward::Full`]).
    pub y_e_dot: f64,
    /// Path angle γ_p in radians (NED, clockwise from north).
    pub gamma_p: f64,
    /// Path-angle rate γ̇_p in rad/s (0 on straight lines).
    pub gamma_p_dot: f64,
}

impl From<&helmsman_path::PathFrame> for PathErrors {
    /// Takes y_e = `eps[1]`, ẏ_e = `eps_dot[1]`, γ_p and γ̇_p = dγ_p/dω·ω̇ from a tracker's
    /// frame.
    fn from(f: &helmsman_path::PathFrame) -> Self {
        Self {
            y_e: f.eps[1],
            y_e_dot: f.eps_dot[1],
            gamma_p: f.gamma_p,
            gamma_p_dot: f.gamma_p_dot,
        }
    }
}

/// Output of the guidance law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosSetpoint {
    /// Desired course χ_d, radians wrapped to (−π, π].
    pub chi_d: f64,
    /// Desired heading ψ_d = χ_d − β, radians wrapped to (−π, π].
    pub psi_d: f64,
    /// Desired yaw rate r_d, rad/s (see [`YawRateFeedforward`]).
    pub r_d: f64,
}

impl LosSetpoint {
    /// The setpoint for the heading autopilot (ṙ_d = 0).
    #[must_use]
    pub fn heading(&self) -> HeadingSetpoint {
        HeadingSetpoint {
            psi: self.psi_d,
            r: self.r_d,
            r_dot: 0.0,
        }
    }
}

/// Lookahead-based LOS guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LosGuidance {
    lookahead: f64,
    feedforward: YawRateFeedforward,
}

impl LosGuidance {
    /// Guidance with lookahead distance `lookahead` Δ (m, > 0).
    pub fn new(lookahead: f64, feedforward: YawRateFeedforward) -> Result<Self, LosError> {
        finite("lookahead distance", lookahead)?;
        if lookahead <= 0.0 {
            return Err(LosError::InvalidParameter(format!(
                "lookahead distance must be positive, got {lookahead} m"
            )));
        }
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
        finite("cross-track error", path.y_e)?;
        finite("path angle", path.gamma_p)?;
        finite("path-angle rate", path.gamma_p_dot)?;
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
        assert!(LosGuidance::new(0.0, YawRateFeedforward::None).is_err());
        assert!(LosGuidance::new(f64::NAN, YawRateFeedforward::None).is_err());
        let g = LosGuidance::thesis(100.0).unwrap();
        assert_eq!(g.lookahead(), 300.0);
        let p = PathErrors {
            y_e: f64::INFINITY,
            ..Default::default()
        };
        assert!(g.setpoint(&p, 0.0).is_err());
    }
}
