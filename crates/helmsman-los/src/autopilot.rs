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
//!
//! # Optional integral action (not in the thesis)
//!
//! [`HeadingAutopilot::with_integral`] adds `−(T/K) K_i z` with `ż = ψ̃` and places all
//! three poles of `s³ + K_d s² + K_p s + K_i = (s + λ)³`: `K_p = 3λ²`, `K_d = 3λ`,
//! `K_i = λ³`. It removes the steady heading error that a PD autopilot needs to hold a
//! rudder trim (and hence the small steady cross-track offset of the LOS loop). The
//! integrator state lives in the caller ([`crate::LosAutopilot::step`] keeps it, with
//! conditional integration as anti-windup); off by default.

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
    integral: bool,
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
            integral: false,
        })
    }

    /// Turns integral action on or off (see the module docs; changes K_p and K_d).
    #[must_use]
    pub fn with_integral(mut self, on: bool) -> Self {
        self.integral = on;
        self
    }

    /// Whether integral action is on.
    #[must_use]
    pub fn has_integral(&self) -> bool {
        self.integral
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

    /// Proportional gain K_p, 1/s²: λ² (eq. 3.7), or 3λ² with integral action.
    #[must_use]
    pub fn kp(&self) -> f64 {
        let l2 = self.lambda * self.lambda;
        if self.integral { 3.0 * l2 } else { l2 }
    }

    /// Derivative gain K_d, 1/s: 2λ (eq. 3.7), or 3λ with integral action.
    #[must_use]
    pub fn kd(&self) -> f64 {
        if self.integral {
            3.0 * self.lambda
        } else {
            2.0 * self.lambda
        }
    }

    /// Integral gain K_i, 1/s³: 0, or λ³ with integral action.
    #[must_use]
    pub fn ki(&self) -> f64 {
        if self.integral {
            self.lambda.powi(3)
        } else {
            0.0
        }
    }

    /// Rudder command before saturation, radians. Inputs: heading `psi` (rad), yaw
    /// rate `r` (rad/s) and the setpoint (integrator state taken as 0).
    pub fn command_unsaturated(
        &self,
        psi: f64,
        r: f64,
        setpoint: &HeadingSetpoint,
    ) -> Result<f64, LosError> {
        self.command_with_integral_unsaturated(psi, r, setpoint, 0.0)
    }

    /// As [`HeadingAutopilot::command_unsaturated`] with integrator state `z = ∫ψ̃ dt`
    /// (rad·s; ignored without integral action).
    pub fn command_with_integral_unsaturated(
        &self,
        psi: f64,
        r: f64,
        setpoint: &HeadingSetpoint,
        z: f64,
    ) -> Result<f64, LosError> {
        finite("heading integrator", z)?;
        finite("heading", psi)?;
        finite("yaw rate", r)?;
        finite("desired heading", setpoint.psi)?;
        finite("desired yaw rate", setpoint.r)?;
        finite("desired yaw acceleration", setpoint.r_dot)?;
        let psi_err = wrap_to_pi(psi - setpoint.psi);
        let r_err = r - setpoint.r;
        let NomotoModel { k, t } = self.nomoto;
        Ok(
            t / k * (setpoint.r_dot - self.kp() * psi_err - self.kd() * r_err - self.ki() * z)
                + r / k,
        )
    }

    /// The wrapped heading error ψ̃ = wrap(ψ − ψ_d) to (−π, π], radians.
    #[must_use]
    pub fn heading_error(psi: f64, psi_d: f64) -> f64 {
        wrap_to_pi(psi - psi_d)
    }

    /// Whether integrating a heading error `psi_err` would drive an already saturated
    /// unsaturated command `u` further into saturation (conditional-integration
    /// anti-windup: the integrator is frozen then).
    #[must_use]
    pub fn integration_winds_up(&self, u: f64, psi_err: f64) -> bool {
        let NomotoModel { k, t } = self.nomoto;
        let du = -t / k * self.ki() * psi_err; // effect of ż = ψ̃ on u
        (u > self.rudder_limit && du > 0.0) || (u < -self.rudder_limit && du < 0.0)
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

    /// With a constant rudder bias d (δ = δ_c + d), PD keeps the steady heading error
    /// ψ̃ = K d / (T λ²), while PID drives it to zero.
    #[test]
    fn integral_action_removes_the_trim_error() {
        let m = NomotoModel::new(0.08, 20.0).unwrap();
        let lambda = 0.1;
        let bias = 0.02;
        for integral in [false, true] {
            let a = HeadingAutopilot::new(m, lambda, f64::INFINITY)
                .unwrap()
                .with_integral(integral);
            assert_eq!(a.ki() > 0.0, integral);
            let sp = HeadingSetpoint::default();
            let (mut psi, mut r, mut z) = (0.0_f64, 0.0_f64, 0.0_f64);
            let dt = 0.01;
            for _ in 0..(60.0 / lambda / dt) as usize {
                // Explicit Euler is enough for a steady-state check.
                let d = a.command_with_integral_unsaturated(psi, r, &sp, z).unwrap() + bias;
                let rd = m.yaw_acceleration(r, d);
                z += dt * HeadingAutopilot::heading_error(psi, sp.psi);
                psi += dt * r;
                r += dt * rd;
            }
            // PD: ṙ = −K_p ψ̃ − K_d r + K d / T → ψ̃ = K d / (T K_p).
            let pd_err = 0.08 * bias / (20.0 * lambda * lambda);
            if integral {
                assert!(psi.abs() < 1e-6, "{psi}");
            } else {
                assert!((psi - pd_err).abs() < 1e-6, "{psi} vs {pd_err}");
            }
        }
    }

    #[test]
    fn anti_windup_direction() {
        let a = HeadingAutopilot::new(NomotoModel::new(0.08, 20.0).unwrap(), 0.1, 0.5)
            .unwrap()
            .with_integral(true);
        // ψ̃ > 0 pushes u negative: winds up only when already below −limit.
        assert!(a.integration_winds_up(-0.6, 0.1));
        assert!(!a.integration_winds_up(0.6, 0.1));
        assert!(!a.integration_winds_up(-0.4, 0.1));
        assert!(a.integration_winds_up(0.6, -0.1));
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
