//! Integral LOS (Børhaug, Pavlov & Pettersen 2008; MSS `GNC/ILOSpsi.m`).
//!
//! ```text
//! ψ_d[k]     = γ_p − atan((y_e[k] + κ y_int[k]) / Δ)
//! y_int[k+1] = y_int[k] + h Δ y_e[k] / (Δ² + (y_e[k] + κ y_int[k])²)
//! ```
//!
//! The integral of the cross-track error (m) shifts the LOS point sideways until a
//! constant drift (current, sideslip, rudder trim) is balanced with y_e = 0. The
//! saturating denominator keeps the integrator slow while y_e is large.

use super::{LosSetpoint, PathErrors, YawRateFeedforward};
use crate::error::{LosError, finite, positive};
use helmsman_frames::wrap_to_pi;

/// Integral LOS guidance with its integral state y_int.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlosGuidance {
    lookahead: f64,
    kappa: f64,
    feedforward: YawRateFeedforward,
    sideslip: bool,
    y_int: f64,
}

impl IlosGuidance {
    /// ILOS with lookahead Δ = `lookahead` (m, > 0) and integral gain κ = `kappa`
    /// (dimensionless, > 0; MSS's K_i = κ/Δ), integral state 0.
    pub fn new(
        lookahead: f64,
        kappa: f64,
        feedforward: YawRateFeedforward,
    ) -> Result<Self, LosError> {
        positive("lookahead distance", lookahead, "finite and > 0 m")?;
        positive("kappa", kappa, "finite and > 0")?;
        Ok(Self {
            lookahead,
            kappa,
            feedforward,
            sideslip: false,
            y_int: 0.0,
        })
    }

    /// Also subtracts the measured sideslip β from ψ_d (as plain LOS does), so that the
    /// state has only the rest of the drift to take up. MSS's law (the default) does not.
    #[must_use]
    pub fn with_sideslip(mut self, on: bool) -> Self {
        self.sideslip = on;
        self
    }

    /// Lookahead distance Δ, m.
    #[must_use]
    pub fn lookahead(&self) -> f64 {
        self.lookahead
    }

    /// Integral gain κ.
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Integral state y_int, m.
    #[must_use]
    pub fn integral(&self) -> f64 {
        self.y_int
    }

    /// Clears the integral state.
    pub fn reset(&mut self) {
        self.y_int = 0.0;
    }

    /// The integrator's rate ẏ_int = Δ y_e / (Δ² + (y_e + κ y_int)²), m/s.
    fn integral_rate(&self, y_e: f64) -> f64 {
        let d = self.lookahead;
        let e = y_e + self.kappa * self.y_int;
        d * y_e / (d * d + e * e)
    }

    /// Desired heading (and χ_d = ψ_d) and yaw rate from the current integral state;
    /// `beta` (rad) is the measured sideslip, used only with [`IlosGuidance::with_sideslip`].
    pub fn setpoint(&self, path: &PathErrors, beta: f64) -> Result<LosSetpoint, LosError> {
        path.check()?;
        finite("sideslip", beta)?;
        let beta = if self.sideslip { beta } else { 0.0 };
        let d = self.lookahead;
        let e = path.y_e + self.kappa * self.y_int;
        let psi_d = wrap_to_pi(path.gamma_p - (e / d).atan() - beta);
        let r_d = match self.feedforward {
            YawRateFeedforward::None => 0.0,
            YawRateFeedforward::PathRate => path.gamma_p_dot,
            YawRateFeedforward::Full => {
                finite("cross-track error rate", path.y_e_dot)?;
                let e_dot = path.y_e_dot + self.kappa * self.integral_rate(path.y_e);
                path.gamma_p_dot - d * e_dot / (d * d + e * e)
            }
        };
        Ok(LosSetpoint {
            chi_d: psi_d,
            psi_d,
            r_d,
        })
    }

    /// The setpoint from the current state, then y_int advanced by one Euler step of
    /// `dt` seconds (> 0) with this y_e.
    pub fn step(&mut self, path: &PathErrors, beta: f64, dt: f64) -> Result<LosSetpoint, LosError> {
        positive("control interval", dt, "> 0 s")?;
        let sp = self.setpoint(path, beta)?;
        self.y_int += dt * self.integral_rate(path.y_e);
        Ok(sp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two steps by hand: Δ = 100 m, κ = 0.5, h = 2 s, y_e = 50 m then 40 m.
    #[test]
    fn two_steps_by_hand() {
        let mut g = IlosGuidance::new(100.0, 0.5, YawRateFeedforward::PathRate).unwrap();
        let p = |y_e| PathErrors {
            y_e,
            gamma_p: 0.3,
            gamma_p_dot: 0.001,
            ..Default::default()
        };
        let s = g.step(&p(50.0), 0.0, 2.0).unwrap();
        assert!((s.psi_d - (0.3 - 0.5f64.atan())).abs() < 1e-15);
        assert_eq!(s.r_d, 0.001);
        // y_int = 2·100·50 / (100² + 50²) = 0.8 m.
        assert!((g.integral() - 0.8).abs() < 1e-15);
        let s = g.step(&p(40.0), 0.0, 2.0).unwrap();
        // y_e + κ y_int = 40.4 m.
        assert!((s.psi_d - (0.3 - 0.404f64.atan())).abs() < 1e-15);
        let expect = 0.8 + 2.0 * 100.0 * 40.0 / (100.0f64.powi(2) + 40.4f64.powi(2));
        assert!((g.integral() - expect).abs() < 1e-14);
        g.reset();
        assert_eq!(g.integral(), 0.0);
        // With sideslip compensation the measured β is subtracted as well.
        let s = g.with_sideslip(true).setpoint(&p(50.0), 0.1).unwrap();
        assert!((s.psi_d - (0.3 - 0.5f64.atan() - 0.1)).abs() < 1e-15);
        let s = g.setpoint(&p(50.0), 0.1).unwrap();
        assert!((s.psi_d - (0.3 - 0.5f64.atan())).abs() < 1e-15);
    }

    /// `Full` feeds forward dψ_d/dt, checked against a finite difference of the law.
    #[test]
    fn full_feedforward_is_the_derivative() {
        let mut g = IlosGuidance::new(80.0, 0.3, YawRateFeedforward::Full).unwrap();
        g.y_int = 25.0;
        let p = PathErrors {
            y_e: 30.0,
            y_e_dot: -1.5,
            gamma_p: 0.0,
            gamma_p_dot: 0.002,
        };
        let r_d = g.setpoint(&p, 0.0).unwrap().r_d;
        let h = 1e-5;
        let psi_at = |dt: f64| {
            let mut q = g;
            q.y_int += dt * g.integral_rate(p.y_e);
            let pp = PathErrors {
                y_e: p.y_e + dt * p.y_e_dot,
                gamma_p: p.gamma_p + dt * p.gamma_p_dot,
                ..p
            };
            q.setpoint(&pp, 0.0).unwrap().psi_d
        };
        let num = (psi_at(h) - psi_at(-h)) / (2.0 * h);
        assert!((num - r_d).abs() < 1e-9, "{num} vs {r_d}");
    }

    #[test]
    fn rejects_bad_input() {
        assert!(IlosGuidance::new(100.0, 0.0, YawRateFeedforward::None).is_err());
        assert!(IlosGuidance::new(-1.0, 0.1, YawRateFeedforward::None).is_err());
        let mut g = IlosGuidance::new(100.0, 0.1, YawRateFeedforward::None).unwrap();
        assert!(g.step(&PathErrors::default(), 0.0, 0.0).is_err());
        let bad = PathErrors {
            y_e: f64::NAN,
            ..Default::default()
        };
        assert!(g.step(&bad, 0.0, 1.0).is_err());
        assert_eq!(g.integral(), 0.0);
    }
}
