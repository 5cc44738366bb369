//! Pole-placed PD heading autopilot (thesis eqs. 3.4–3.7).
//!
//! With the heading error `ψ̃ = wrap(ψ − ψ_d)` and yaw-rate error `r̃ = r − r_d`, the
//! rudder command is
//!
//! ```text
//! δ_c = (T/K) [ ṙ_d − K_p ψ̃ − K_d r̃ ] + r / K,      K_p = λ²,  K_d = 2λ
//! ```
//!
//! On the Nomoto model `T ṙ + r = K δ` this gives the error dynamics
//! `ψ̃̈ + 2λ ψ̃̇ + λ² ψ̃ = 0` (eq. 3.5): both poles at `−λ`, critically damped.
//! Eq. 3.4 of the thesis is the case `ṙ_d = 0`; the feed-forward of `ṙ_d` is kept as
//! an input so a caller with a smooth yaw-rate reference can use it (the LOS guidance
//! of this crate passes `ṙ_d = 0`). The command is finally saturated at the vessel's
//! rudder limit.

use crate::error::{LosError, finite};
use crate::nomoto::NomotoModel;
use helmsman_frames::wrap_to_pi;

/// Desired heading, yaw rate and yaw acceleration for the autopilot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadingSetpoint {
    /// Desired heading ψ_d, radians (any value; the error is wrapped).
    pub psi: f64,
    /// Desired yaw rate r_d, rad/s.
    pub r: f64,
    /// Desired yaw acceleration ṙ_d, rad/s² (0 in eq. 3.4).
    pub r_dot: f64,
}

/// The PD heading autopilot of eq. 3.4 with gains from eq. 3.7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingAutopilot {
    nomoto: NomotoModel,
    lambda: f64,
    rudder_limit: f64,
}

impl HeadingAutopilot {
    /// Builds the autopilot for a Nomoto model, closed-loop pole `−lambda` (rad/s, > 0)
    /// and rudder saturation `rudder_limit` (rad, > 0; `f64::INFINITY` for none).
    pub fn new(nomoto: NomotoModel, lambda: f64, rudder_limit: f64) -> Result<Self, LosError> {
        nomoto.validate()?;
        finite("lambda", lambda)?;
        if lambda <= 0.0 {
            return Err(LosError::InvalidParameter(format!(
                "lambda must be positive, got {lambda}"
            )));
        }
        if rudder_limit.is_nan() || rudder_limit <= 0.0 {
            return Err(LosError::InvalidParameter(format!(
                "rudder limit must be positive, got {rudder_limit}"
            )));
        }
        Ok(Self {
            nomoto,
            lambda,
            rudder_limit,
        })
    }

    /// The Nomoto model the gains are computed from.
    #[must_use]
    pub fn nomoto(&self) -> NomotoModel {
        self.nomoto
    }

    /// Closed-loop pole location λ, rad/s.
    #[must_use]
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Rudder saturation, radians.
    #[must_use]
    pub fn rudder_limit(&self) -> f64 {
        self.rudder_limit
    }

    /// Proportional gain K_p = λ², 1/s².
    #[must_use]
    pub fn kp(&self) -> f64 {
        self.lambda * self.lambda
    }

    /// Derivative gain K_d = 2λ, 1/s.
    #[must_use]
    pub fn kd(&self) -> f64 {
        2.0 * self.lambda
    }

    /// Rudder command before saturation, radians. Inputs: heading `psi` (rad), yaw
    /// rate `r` (rad/s) and the setpoint.
    pub fn command_unsaturated(
        &self,
        psi: f64,
        r: f64,
        setpoint: &HeadingSetpoint,
    ) -> Result<f64, LosError> {
        finite("heading", psi)?;
        finite("yaw rate", r)?;
        finite("desired heading", setpoint.psi)?;
        finite("desired yaw rate", setpoint.r)?;
        finite("desired yaw acceleration", setpoint.r_dot)?;
        let psi_err = wrap_to_pi(psi - setpoint.psi);
        let r_err = r - setpoint.r;
        let NomotoModel { k, t } = self.nomoto;
        Ok(t / k * (setpoint.r_dot - self.kp() * psi_err - self.kd() * r_err) + r / k)
    }

    /// Rudder command δ_c in radians, saturated to ±[`HeadingAutopilot::rudder_limit`].
    pub fn command(&self, psi: f64, r: f64, setpoint: &HeadingSetpoint) -> Result<f64, LosError> {
        let d = self.command_unsaturated(psi, r, setpoint)?;
        Ok(d.clamp(-self.rudder_limit, self.rudder_limit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn ap() -> HeadingAutopilot {
        HeadingAutopilot::new(NomotoModel::new(0.08, 20.0).unwrap(), 0.1, f64::INFINITY).unwrap()
    }

    #[test]
    fn gains_follow_eq_3_7() {
        let a = ap();
        assert!((a.kp() - 0.01).abs() < 1e-15);
        assert!((a.kd() - 0.2).abs() < 1e-15);
        // δ = (T/K)(−K_p ψ̃) at rest: ψ̃ = 0.1 → −(20/0.08)·0.01·0.1 = −0.25.
        let d = a.command(0.1, 0.0, &HeadingSetpoint::default()).unwrap();
        assert!((d + 0.25).abs() < 1e-12);
        // Pure rate: r = 0.01, r_d = 0 → (T/K)(−0.2·0.01) + 0.01/0.08 = −0.5 + 0.125.
        let d = a.command(0.0, 0.01, &HeadingSetpoint::default()).unwrap();
        assert!((d + 0.375).abs() < 1e-12);
    }

    #[test]
    fn heading_error_goes_the_short_way_across_pi() {
        let a = ap();
        // Heading 179°, desired −179°: the short way is +2° (turn to starboard),
        // so ψ̃ = −2° and the rudder is positive for K > 0.
        let sp = HeadingSetpoint {
            psi: (-179f64).to_radians(),
            ..Default::default()
        };
        let d = a.command(179f64.to_radians(), 0.0, &sp).unwrap();
        let expect = 20.0 / 0.08 * 0.01 * 2f64.to_radians();
        assert!((d - expect).abs() < 1e-12, "{d} vs {expect}");
        // And the mirror case, −179° to 179°: turn to port.
        let sp = HeadingSetpoint {
            psi: 179f64.to_radians(),
            ..Default::default()
        };
        let d = a.command((-179f64).to_radians(), 0.0, &sp).unwrap();
        assert!((d + expect).abs() < 1e-12);
        // Headings given unwrapped (several turns) give the same command.
        let sp = HeadingSetpoint {
            psi: (-179f64).to_radians() + 6.0 * PI,
            ..Default::default()
        };
        let d2 = a.command(179f64.to_radians() - 4.0 * PI, 0.0, &sp).unwrap();
        assert!((d2 - expect).abs() < 1e-9);
    }

    #[test]
    fn negative_gain_flips_the_rudder() {
        let a = HeadingAutopilot::new(NomotoModel::new(-0.07, 100.0).unwrap(), 0.05, 0.6).unwrap();
        let d = a.command(0.01, 0.0, &HeadingSetpoint::default()).unwrap();
        assert!(d > 0.0);
    }

    #[test]
    fn saturates_and_rejects_bad_input() {
        let a = HeadingAutopilot::new(NomotoModel::new(0.08, 20.0).unwrap(), 0.1, 0.5).unwrap();
        assert_eq!(
            a.command(3.0, 0.0, &HeadingSetpoint::default()).unwrap(),
            -0.5
        );
        assert_eq!(
            a.command(-3.0, 0.0, &HeadingSetpoint::default()).unwrap(),
            0.5
        );
        assert!(
            a.command(f64::NAN, 0.0, &HeadingSetpoint::default())
                .is_err()
        );
        assert!(HeadingAutopilot::new(NomotoModel { k: 0.1, t: 1.0 }, 0.0, 0.5).is_err());
        assert!(HeadingAutopilot::new(NomotoModel { k: 0.1, t: 1.0 }, 0.1, 0.0).is_err());
    }

    /// Eq. 3.5 on the Nomoto model: ψ̃(t) = (ψ̃₀ + (r̃₀ + λ ψ̃₀) t) e^{−λt}.
    #[test]
    fn critically_damped_on_the_nomoto_model() {
        for &(k, t, lambda) in &[
            (0.0846, 19.0, 0.08),
            (-0.0676, 98.57, 0.03),
            (0.0826, 30.5, 0.05),
        ] {
            let m = NomotoModel::new(k, t).unwrap();
            let a = HeadingAutopilot::new(m, lambda, f64::INFINITY).unwrap();
            let sp = HeadingSetpoint {
                psi: 0.3,
                ..Default::default()
            };
            let (mut psi, mut r) = (0.0_f64, 0.002_f64);
            let (e0, r0) = (psi - sp.psi, r);
            let dt = 0.05;
            let f = |psi: f64, r: f64| {
                let d = a.command(psi, r, &sp).unwrap();
                (r, m.yaw_acceleration(r, d))
            };
            let mut max_err = 0.0_f64;
            for i in 1..=(12.0 / lambda / dt) as usize {
                let (k1p, k1r) = f(psi, r);
                let (k2p, k2r) = f(psi + 0.5 * dt * k1p, r + 0.5 * dt * k1r);
                let (k3p, k3r) = f(psi + 0.5 * dt * k2p, r + 0.5 * dt * k2r);
                let (k4p, k4r) = f(psi + dt * k3p, r + dt * k3r);
                psi += dt / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
                r += dt / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
                let tt = i as f64 * dt;
                let exact = (e0 + (r0 + lambda * e0) * tt) * (-lambda * tt).exp();
                let exact_r = (r0 - lambda * (r0 + lambda * e0) * tt) * (-lambda * tt).exp();
                max_err = max_err.max((psi - sp.psi - exact).abs());
                assert!((r - exact_r).abs() < 1e-8, "k={k} t={tt}");
                // Critically damped: no overshoot past the setpoint from this start.
                assert!(psi <= sp.psi + 1e-9);
            }
            assert!(max_err < 1e-8, "k={k}: {max_err}");
            assert!((psi - sp.psi).abs() < 1e-3);
        }
    }
}
