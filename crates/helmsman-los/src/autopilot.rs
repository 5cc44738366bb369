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
//! # Integral action and the actuator (not in the thesis)
//!
//! [`HeadingAutopilot::with_integral`] adds `−(T/K) K_i z`, `ż = ψ̃`, with MSS's PID
//! pole placement (Fossen 2021, §15.3.4; MSS `CRAFT/SHIP/SIMmariner.m`): with ω_n = λ
//! and ζ = 1 the proportional and derivative gains stay those of the PD law and the
//! integral time is T_i = 10/ω_n, so `K_i = λ³/10` (in MSS's form
//! `δ = (T/K)ṙ_d + r_d/K − K_p(ψ̃ + T_d r̃ + z/T_i)`, `K_p = (T/K)ω_n²`,
//! `T_d = (T/(K K_p))(2ζω_n − 1/T)`). It removes the steady heading error that a PD
//! autopilot needs to hold a rudder trim or to balance a yaw moment.
//!
//! [`HeadingAutopilot::step`] is the stateful law for one control interval of length
//! h. It respects both actuator limits: the command is clamped to the window the
//! rudder can reach within h from the previous command,
//! `[max(−δ_max, δ_prev − δ̇_max h), min(δ_max, δ_prev + δ̇_max h)]`, and the integrator
//! is frozen while the unclamped command lies outside that window on the side the
//! error pushes it further (conditional integration), and never holds more than the
//! whole rudder by itself (|(T/K) K_i z| ≤ δ_max). The state ([`AutopilotState`]) is
//! the caller's; [`HeadingAutopilot::command`] stays the memoryless law of eq. 3.4.

use crate::error::{LosError, finite, positive};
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

/// The state of the autopilot between control intervals ([`HeadingAutopilot::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AutopilotState {
    /// Heading-error integral z = ∫ψ̃ dt, rad·s (stays 0 without integral action).
    pub integral: f64,
    /// The rudder command of the previous interval, rad (the rate limit's reference).
    pub last_command: f64,
}

/// The PD heading autopilot of eq. 3.4 with gains from eq. 3.7, optionally with
/// integral action and the rudder's rate limit (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingAutopilot {
    nomoto: NomotoModel,
    lambda: f64,
    rudder_limit: f64,
    rate_limit: f64,
    integral: bool,
}

impl HeadingAutopilot {
    /// Builds the autopilot for a Nomoto model, closed-loop pole `−lambda` (rad/s, > 0)
    /// and rudder saturation `rudder_limit` (rad, > 0; `f64::INFINITY` for none). No
    /// rate limit, no integral action.
    pub fn new(nomoto: NomotoModel, lambda: f64, rudder_limit: f64) -> Result<Self, LosError> {
        nomoto.validate()?;
        positive("lambda", lambda, "finite and > 0 rad/s")?;
        if rudder_limit.is_nan() || rudder_limit <= 0.0 {
            return Err(LosError::OutOfRange {
                name: "rudder limit",
                value: rudder_limit,
                allowed: "> 0 rad (infinite for none)",
            });
        }
        Ok(Self {
            nomoto,
            lambda,
            rudder_limit,
            rate_limit: f64::INFINITY,
            integral: false,
        })
    }

    /// Sets the rudder's rate limit δ̇_max (rad/s, > 0; `f64::INFINITY` for none), which
    /// [`HeadingAutopilot::step`] respects.
    pub fn with_rate_limit(mut self, rate_limit: f64) -> Result<Self, LosError> {
        if rate_limit.is_nan() || rate_limit <= 0.0 {
            return Err(LosError::OutOfRange {
                name: "rudder rate limit",
                value: rate_limit,
                allowed: "> 0 rad/s (infinite for none)",
            });
        }
        self.rate_limit = rate_limit;
        Ok(self)
    }

    /// Turns integral action on or off (MSS pole placement, K_i = λ³/10; K_p and K_d
    /// unchanged).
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

    /// Closed-loop pole location λ (= ω_n), rad/s.
    #[must_use]
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Rudder saturation, radians.
    #[must_use]
    pub fn rudder_limit(&self) -> f64 {
        self.rudder_limit
    }

    /// Rudder rate limit, rad/s (infinite when none is set).
    #[must_use]
    pub fn rate_limit(&self) -> f64 {
        self.rate_limit
    }

    /// Proportional gain K_p = λ², 1/s² (eq. 3.7).
    #[must_use]
    pub fn kp(&self) -> f64 {
        self.lambda * self.lambda
    }

    /// Derivative gain K_d = 2λ, 1/s (eq. 3.7).
    #[must_use]
    pub fn kd(&self) -> f64 {
        2.0 * self.lambda
    }

    /// Integral gain K_i, 1/s³: 0, or λ³/10 with integral action (T_i = 10/λ).
    #[must_use]
    pub fn ki(&self) -> f64 {
        if self.integral {
            self.lambda.powi(3) / 10.0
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

    /// The rudder commands reachable within `dt` seconds from the previous command
    /// `last` (rad): `[max(−δ_max, last − δ̇_max dt), min(δ_max, last + δ̇_max dt)]`.
    #[must_use]
    pub fn reachable(&self, last: f64, dt: f64) -> (f64, f64) {
        let lim = self.rudder_limit;
        let step = self.rate_limit * dt;
        let lo = (last - step).clamp(-lim, lim);
        let hi = (last + step).clamp(-lim, lim);
        (lo, hi)
    }

    /// Whether integrating a heading error `psi_err` would drive an unclamped command
    /// `u` further outside the window `[lo, hi]` (conditional-integration anti-windup:
    /// the integrator is frozen then).
    #[must_use]
    pub fn integration_winds_up(&self, u: f64, lo: f64, hi: f64, psi_err: f64) -> bool {
        let NomotoModel { k, t } = self.nomoto;
        let du = -t / k * self.ki() * psi_err; // effect of ż = ψ̃ on u
        (u > hi && du > 0.0) || (u < lo && du < 0.0)
    }

    /// The largest |z| whose integral term alone stays within the rudder limit, rad·s.
    fn integral_bound(&self) -> f64 {
        let NomotoModel { k, t } = self.nomoto;
        self.rudder_limit / (t / k * self.ki()).abs()
    }

    /// The rudder command for one control interval of `dt` seconds (> 0) that respects
    /// the angle and rate limits; advances `state` (integrator, last command).
    pub fn step(
        &self,
        state: &mut AutopilotState,
        psi: f64,
        r: f64,
        setpoint: &HeadingSetpoint,
        dt: f64,
    ) -> Result<f64, LosError> {
        positive("control interval", dt, "> 0 s")?;
        finite("previous rudder command", state.last_command)?;
        let u = self.command_with_integral_unsaturated(psi, r, setpoint, state.integral)?;
        let (lo, hi) = self.reachable(state.last_command, dt);
        let delta = u.clamp(lo, hi);
        if self.integral {
            let e = Self::heading_error(psi, setpoint.psi);
            if !self.integration_winds_up(u, lo, hi, e) {
                let bound = self.integral_bound();
                state.integral = (state.integral + e * dt).clamp(-bound, bound);
            }
        }
        state.last_command = delta;
        Ok(delta)
    }

    /// Rudder command δ_c in radians, saturated to ±[`HeadingAutopilot::rudder_limit`]
    /// (memoryless: no integrator, no rate limit).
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
        assert!(matches!(
            HeadingAutopilot::new(NomotoModel { k: 0.1, t: 1.0 }, 0.0, 0.5),
            Err(LosError::OutOfRange { name: "lambda", .. })
        ));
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
            for _ in 0..(200.0 / lambda / dt) as usize {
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

    /// K = 0.08 1/s, T = 20 s (T/K = 250), λ = 0.1 rad/s (K_p = 0.01, K_d = 0.2,
    /// K_i = 1e-4), δ_max = 0.5 rad, δ̇_max = 0.05 rad/s, h = 1 s.
    fn pid() -> HeadingAutopilot {
        HeadingAutopilot::new(NomotoModel::new(0.08, 20.0).unwrap(), 0.1, 0.5)
            .unwrap()
            .with_rate_limit(0.05)
            .unwrap()
            .with_integral(true)
    }

    const SP: HeadingSetpoint = HeadingSetpoint {
        psi: 0.0,
        r: 0.0,
        r_dot: 0.0,
    };

    #[test]
    fn pid_gains_are_mss_pole_placement() {
        let a = pid();
        assert!((a.kp() - 0.01).abs() < 1e-15 && (a.kd() - 0.2).abs() < 1e-15);
        assert!((a.ki() - 1e-4).abs() < 1e-18);
        // MSS: K_p,MSS = (T/K) ω_n² = 2.5, T_d = T/(K K_p,MSS)(2ω_n − 1/T) = 15 s,
        // T_i = 10/ω_n = 100 s; ours in MSS's terms: (T/K)K_p, (T/K)K_d − 1/K, (T/K)K_i.
        let kp_mss = 250.0 * 0.01;
        assert!((250.0 * a.kd() - 1.0 / 0.08 - kp_mss * 15.0).abs() < 1e-12);
        assert!((250.0 * a.ki() - kp_mss / 100.0).abs() < 1e-15);
    }

    /// Linear range: the command is the PID law and the integrator takes ψ̃ h.
    #[test]
    fn step_in_the_linear_range_integrates() {
        let a = pid();
        let mut s = AutopilotState::default();
        let d = a.step(&mut s, 0.001, 0.0, &SP, 1.0).unwrap();
        assert!((d + 0.0025).abs() < 1e-15, "{d}"); // 250 · (−0.01 · 0.001)
        assert!((s.integral - 0.001).abs() < 1e-18);
        assert_eq!(s.last_command, d);
    }

    /// The rate limit binds before the angle limit: the command moves 0.05 rad per
    /// second and the integrator is frozen, since ψ̃ > 0 pushes u further down.
    #[test]
    fn rate_limit_clamps_and_freezes_the_integrator() {
        let a = pid();
        let mut s = AutopilotState::default();
        // u = 250 · (−0.01 · 0.1) = −0.25, window [−0.05, 0.05].
        assert_eq!(a.step(&mut s, 0.1, 0.0, &SP, 1.0).unwrap(), -0.05);
        assert_eq!(s.integral, 0.0);
        // From −0.05 the window is [−0.1, 0]; half a second later [−0.075, −0.025].
        let mut half = s;
        assert_eq!(a.step(&mut s, 0.1, 0.0, &SP, 1.0).unwrap(), -0.1);
        assert!((a.step(&mut half, 0.1, 0.0, &SP, 0.5).unwrap() + 0.075).abs() < 1e-15);
        assert_eq!(s.integral, 0.0);
        // Without a rate limit the same error is inside the angle limit: it integrates.
        let free = HeadingAutopilot::new(a.nomoto(), 0.1, 0.5)
            .unwrap()
            .with_integral(true);
        let mut f = AutopilotState::default();
        assert!((free.step(&mut f, 0.1, 0.0, &SP, 1.0).unwrap() + 0.25).abs() < 1e-15);
        assert!((f.integral - 0.1).abs() < 1e-15);
    }

    /// At the angle limit, pushed further: frozen; the window stays inside ±δ_max.
    #[test]
    fn angle_limit_freezes_the_integrator() {
        let a = pid();
        let mut s = AutopilotState {
            integral: 2.0,
            last_command: -0.5,
        };
        assert_eq!(a.step(&mut s, 1.0, 0.0, &SP, 1.0).unwrap(), -0.5);
        assert_eq!(s.integral, 2.0);
        assert_eq!(a.reachable(-0.5, 1.0), (-0.5, -0.45));
    }

    /// Clamped, but ψ̃ pulls u back into the window: integration goes on.
    #[test]
    fn integrates_when_the_error_unwinds() {
        let a = pid();
        let mut s = AutopilotState::default();
        // ψ̃ = 0.1, r = −0.02: u = 250 · (−0.001 + 0.004) − 0.25 = 0.5 > 0.05 = hi,
        // while ż = ψ̃ > 0 lowers u.
        assert_eq!(a.step(&mut s, 0.1, -0.02, &SP, 1.0).unwrap(), 0.05);
        assert!((s.integral - 0.1).abs() < 1e-15);
    }

    /// The integral term alone never exceeds the rudder: |z| ≤ δ_max / |(T/K) K_i| = 20.
    #[test]
    fn integral_is_bounded_by_the_rudder() {
        let a = HeadingAutopilot::new(NomotoModel::new(0.08, 20.0).unwrap(), 0.1, 0.5)
            .unwrap()
            .with_integral(true);
        let mut s = AutopilotState {
            integral: 19.9999,
            last_command: 0.0,
        };
        // ψ̃ = 0.01, r = −0.01: u = 250 · (−1e-4 + 0.002 − 1e-4 · 19.9999) − 0.125
        // = −0.15 (inside), so z would reach 20.0099: held at 20.
        let d = a.step(&mut s, 0.01, -0.01, &SP, 1.0).unwrap();
        assert!((d + 0.149_997_5).abs() < 1e-12, "{d}");
        assert!((s.integral - 20.0).abs() < 1e-12, "{}", s.integral);
    }

    #[test]
    fn step_rejects_bad_input() {
        let a = pid();
        let mut s = AutopilotState::default();
        assert!(a.step(&mut s, 0.0, 0.0, &SP, 0.0).is_err());
        assert!(a.step(&mut s, f64::NAN, 0.0, &SP, 1.0).is_err());
        assert!(a.with_rate_limit(0.0).is_err());
        assert_eq!(s, AutopilotState::default());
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
