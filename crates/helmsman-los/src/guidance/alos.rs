//! Adaptive LOS (Fossen 2023; MSS `GNC/ALOSpsi.m`).
//!
//! ```text
//! ψ_d[k]     = γ_p − β̂[k] − atan(y_e[k] / Δ)
//! β̂[k+1]     = Proj( β̂[k] + h γ Δ y_e[k] / √(Δ² + y_e[k]²) )
//! ```
//!
//! β̂ estimates the crab angle β_c = χ − ψ (sideslip plus current) that the heading must
//! allow for. The projection keeps |β̂| ≤ β̂_max (Fossen's bounded update); MSS's script
//! leaves it out, which is the case of a bound never reached.

use super::{LosSetpoint, PathErrors, YawRateFeedforward};
use crate::error::{LosError, finite, positive};
use helmsman_frames::wrap_to_pi;

/// Adaptive LOS guidance with its crab-angle estimate β̂.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlosGuidance {
    lookahead: f64,
    gain: f64,
    crab_limit: f64,
    feedforward: YawRateFeedforward,
    sideslip: bool,
    beta_hat: f64,
}

impl AlosGuidance {
    /// ALOS with lookahead Δ = `lookahead` (m, > 0), adaptation gain γ = `gain`
    /// (1/(m·s), > 0) and projection bound β̂_max = `crab_limit` (rad, in (0, π/2]),
    /// estimate 0.
    pub fn new(
        lookahead: f64,
        gain: f64,
        crab_limit: f64,
        feedforward: YawRateFeedforward,
    ) -> Result<Self, LosError> {
        positive("lookahead distance", lookahead, "finite and > 0 m")?;
        positive("adaptation_gain", gain, "finite and > 0 1/(m s)")?;
        positive("crab_limit", crab_limit, "in (0, π/2] rad")?;
        if crab_limit > std::f64::consts::FRAC_PI_2 {
            return Err(LosError::OutOfRange {
                name: "crab_limit",
                value: crab_limit,
                allowed: "in (0, π/2] rad",
            });
        }
        Ok(Self {
            lookahead,
            gain,
            crab_limit,
            feedforward,
            sideslip: false,
            beta_hat: 0.0,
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

    /// Adaptation gain γ, 1/(m·s).
    #[must_use]
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Projection bound β̂_max, rad.
    #[must_use]
    pub fn crab_limit(&self) -> f64 {
        self.crab_limit
    }

    /// Crab-angle estimate β̂, rad.
    #[must_use]
    pub fn crab_estimate(&self) -> f64 {
        self.beta_hat
    }

    /// Clears the estimate.
    pub fn reset(&mut self) {
        self.beta_hat = 0.0;
    }

    /// The unprojected update rate γ Δ y_e / √(Δ² + y_e²), rad/s.
    fn raw_rate(&self, y_e: f64) -> f64 {
        let d = self.lookahead;
        self.gain * d * y_e / (d * d + y_e * y_e).sqrt()
    }

    /// The projected rate: 0 at the bound when the raw rate points outwards.
    fn projected_rate(&self, y_e: f64) -> f64 {
        let rate = self.raw_rate(y_e);
        let outwards = (self.beta_hat >= self.crab_limit && rate > 0.0)
            || (self.beta_hat <= -self.crab_limit && rate < 0.0);
        if outwards { 0.0 } else { rate }
    }

    /// Desired course χ_d = γ_p − atan(y_e/Δ), heading ψ_d = χ_d − β̂ and yaw rate from
    /// the current estimate.
    ///
    /// `beta` (rad) is the measured sideslip, used only with [`AlosGuidance::with_sideslip`].
    pub fn setpoint(&self, path: &PathErrors, beta: f64) -> Result<LosSetpoint, LosError> {
        path.check()?;
        finite("sideslip", beta)?;
        let beta = if self.sideslip { beta } else { 0.0 };
        let d = self.lookahead;
        let chi = path.gamma_p - (path.y_e / d).atan();
        let r_d = match self.feedforward {
            YawRateFeedforward::None => 0.0,
            YawRateFeedforward::PathRate => path.gamma_p_dot,
            YawRateFeedforward::Full => {
                finite("cross-track error rate", path.y_e_dot)?;
                path.gamma_p_dot
                    - d * path.y_e_dot / (d * d + path.y_e * path.y_e)
                    - self.projected_rate(path.y_e)
            }
        };
        Ok(LosSetpoint {
            chi_d: wrap_to_pi(chi),
            psi_d: wrap_to_pi(chi - self.beta_hat - beta),
            r_d,
        })
    }

    /// The setpoint from the current estimate, then β̂ advanced by one Euler step of
    /// `dt` seconds (> 0) with this y_e and projected onto [−β̂_max, β̂_max].
    pub fn step(&mut self, path: &PathErrors, beta: f64, dt: f64) -> Result<LosSetpoint, LosError> {
        positive("control interval", dt, "> 0 s")?;
        let sp = self.setpoint(path, beta)?;
        let next = self.beta_hat + dt * self.raw_rate(path.y_e);
        self.beta_hat = next.clamp(-self.crab_limit, self.crab_limit);
        Ok(sp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two steps by hand: Δ = 300 m, γ = 1e-4, h = 1 s, y_e = 400 m then −400 m.
    #[test]
    fn two_steps_by_hand() {
        let mut g = AlosGuidance::new(300.0, 1e-4, 0.5, YawRateFeedforward::PathRate).unwrap();
        let p = |y_e| PathErrors {
            y_e,
            gamma_p: -1.0,
            ..Default::default()
        };
        let s = g.step(&p(400.0), 0.0, 1.0).unwrap();
        let chi = -1.0 - (4.0f64 / 3.0).atan();
        assert!((s.chi_d - chi).abs() < 1e-15 && (s.psi_d - chi).abs() < 1e-15);
        // β̂ = 1e-4 · 300 · 400 / 500 = 0.024 rad.
        assert!((g.crab_estimate() - 0.024).abs() < 1e-15);
        let s = g.step(&p(-400.0), 0.0, 1.0).unwrap();
        let chi = -1.0 + (4.0f64 / 3.0).atan();
        assert!((s.chi_d - chi).abs() < 1e-15);
        assert!((s.psi_d - (chi - 0.024)).abs() < 1e-15);
        assert!(g.crab_estimate().abs() < 1e-15);
    }

    /// The projection holds β̂ at the bound while y_e keeps pushing, and lets it leave
    /// as soon as y_e changes sign.
    #[test]
    fn projection_bounds_the_estimate() {
        let mut g = AlosGuidance::new(100.0, 1e-3, 0.05, YawRateFeedforward::Full).unwrap();
        let p = |y_e| PathErrors {
            y_e,
            ..Default::default()
        };
        // Rate 1e-3·100·100/√(2·100²) = 0.0707 rad/s: the bound after one step.
        g.step(&p(100.0), 0.0, 1.0).unwrap();
        assert_eq!(g.crab_estimate(), 0.05);
        // At the bound and pushing outwards: no β̂ term in the feed-forward.
        let r_d = g.setpoint(&p(100.0), 0.0).unwrap().r_d;
        assert_eq!(r_d, 0.0);
        g.step(&p(100.0), 0.0, 1.0).unwrap();
        assert_eq!(g.crab_estimate(), 0.05);
        g.step(&p(-10.0), 0.0, 1.0).unwrap();
        let expect = 0.05 - 1e-3 * 100.0 * 10.0 / (100.0f64 * 100.0 + 100.0).sqrt();
        assert!((g.crab_estimate() - expect).abs() < 1e-15);
        g.reset();
        assert_eq!(g.crab_estimate(), 0.0);
    }

    #[test]
    fn rejects_bad_input() {
        let ff = YawRateFeedforward::None;
        assert!(AlosGuidance::new(100.0, 0.0, 0.3, ff).is_err());
        assert!(AlosGuidance::new(100.0, 1e-4, 0.0, ff).is_err());
        assert!(matches!(
            AlosGuidance::new(100.0, 1e-4, 2.0, ff),
            Err(LosError::OutOfRange {
                name: "crab_limit",
                ..
            })
        ));
        let mut g = AlosGuidance::new(100.0, 1e-4, 0.3, ff).unwrap();
        assert!(g.step(&PathErrors::default(), 0.0, f64::NAN).is_err());
    }
}
