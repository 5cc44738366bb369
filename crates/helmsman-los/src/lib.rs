//! The classical path-following baseline of the thesis (§3.1): first-order Nomoto
//! identification, a pole-placed PD heading autopilot and line-of-sight (LOS) guidance
//! with sideslip compensation, cascaded into one [`LosAutopilot`].
//!
//! - [`nomoto`]: the model `T ṙ + r = K δ`, its least-squares fit to a rudder step
//!   response ([`nomoto::fit_step_response`]) and the step experiment on a vessel model
//!   ([`nomoto::identify`]).
//! - [`autopilot`]: `δ_c = (T/K)(−λ² ψ̃ − 2λ r̃) + r/K`, saturated (eqs. 3.4, 3.7).
//! - [`guidance`]: `χ_d = γ_p + atan(−y_e/Δ)`, `ψ_d = χ_d − β` (eqs. 3.8–3.10).
//! - [`config`]: per-vessel tuning (λ, Δ, feed-forward) read from TOML.
//! - [`closed_loop`]: simulation of a vessel under the autopilot along a path tracker,
//!   and convergence figures.
//!
//! [`LosAutopilot::from_config`] builds the whole cascade for a vessel model (identifying
//! K and T from a 5° step unless the config fixes them); [`LosAutopilot::command`] maps
//! a small plain [`LosInput`] (ψ, r, β and the path errors y_e, ẏ_e, γ_p, γ̇_p) to the
//! saturated rudder command in radians.
//!
//! Angles are in radians, rates in rad/s, lengths in metres, time in seconds.
//!
//! ```
//! use helmsman_los::{
//!     HeadingAutopilot, LosAutopilot, LosGuidance, LosInput, NomotoModel, PathErrors,
//! };
//! // A vessel with K = 0.08 1/s, T = 20 s, L_pp = 160 m and a 35° rudder.
//! let nomoto = NomotoModel::new(0.08, 20.0)?;
//! let autopilot = HeadingAutopilot::new(nomoto, 0.05, 35f64.to_radians())?;
//! let los = LosAutopilot::new(LosGuidance::thesis(160.0)?, autopilot);
//! // On a northbound line, 100 m to starboard of it, heading north, no sideslip.
//! let input = LosInput {
//!     psi: 0.0,
//!     r: 0.0,
//!     beta: 0.0,
//!     path: PathErrors { y_e: 100.0, ..Default::default() },
//! };
//! let out = los.command(&input)?;
//! assert!(out.setpoint.chi_d < 0.0); // steer to port, towards the line
//! assert!(out.rudder < 0.0 && out.rudder.abs() <= 35f64.to_radians());
//! # Ok::<(), helmsman_los::LosError>(())
//! ```

pub mod autopilot;
pub mod closed_loop;
pub mod config;
mod error;
pub mod guidance;
pub mod nomoto;

pub use autopilot::{HeadingAutopilot, HeadingSetpoint};
pub use config::{IdentificationConfig, LosConfig, LosVesselConfig};
pub use error::LosError;
pub use guidance::{LosGuidance, LosSetpoint, PathErrors, YawRateFeedforward};
pub use nomoto::{NomotoFit, NomotoModel, StepResponse};

use helmsman_vessel::VesselModel;

/// Inputs of the LOS autopilot: the vessel's heading, yaw rate and sideslip, and the
/// path-frame errors at its projection on the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosInput {
    /// Heading ψ, radians.
    pub psi: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Sideslip β = atan2(v, u), radians.
    pub beta: f64,
    /// Path-frame quantities (y_e, ẏ_e, γ_p, γ̇_p).
    pub path: PathErrors,
}

impl LosInput {
    /// Reads ψ, r and β from a raw vessel state `x` (β is the model's
    /// [`VesselModel::sideslip`], from the ground-relative velocity).
    #[must_use]
    pub fn from_vessel(model: &dyn VesselModel, x: &[f64], path: PathErrors) -> Self {
        Self {
            psi: model.pose(x).psi,
            r: model.velocity(x).r,
            beta: model.sideslip(x),
            path,
        }
    }
}

/// The rudder command with the intermediate guidance quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosOutput {
    /// Rudder command δ_c, radians, saturated at the vessel's limit.
    pub rudder: f64,
    /// The guidance setpoint (χ_d, ψ_d, r_d) it was computed from.
    pub setpoint: LosSetpoint,
}

/// LOS guidance cascaded with the PD heading autopilot: path errors in, rudder out.
///
/// [`LosAutopilot::command`] is a pure function of its input (the thesis's PD loop).
/// With integral action enabled ([`HeadingAutopilot::with_integral`], config key
/// `integral`), call [`LosAutopilot::step`] once per control interval instead: it also
/// advances the heading-error integrator (frozen while it would wind the saturated
/// rudder up further), and [`LosAutopilot::reset`] clears it between episodes. Without
/// integral action `step` returns exactly what `command` returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LosAutopilot {
    guidance: LosGuidance,
    autopilot: HeadingAutopilot,
    integral: f64,
}

impl LosAutopilot {
    /// Combines a guidance law and a heading autopilot.
    #[must_use]
    pub fn new(guidance: LosGuidance, autopilot: HeadingAutopilot) -> Self {
        Self {
            guidance,
            autopilot,
            integral: 0.0,
        }
    }

    /// Builds the autopilot for `model` from a per-vessel configuration: the Nomoto
    /// model is taken from `config.nomoto` or, when absent, identified by a step
    /// response from the cruise state ([`nomoto::identify`]); Δ = `lookahead_lpp`·L_pp;
    /// the rudder limit is the model's.
    pub fn from_config(
        model: &dyn VesselModel,
        config: &LosVesselConfig,
    ) -> Result<Self, LosError> {
        config.validate()?;
        let nomoto = match config.nomoto {
            Some(m) => m,
            None => nomoto::identify(model, &config.identification)?.fit.model,
        };
        let autopilot = HeadingAutopilot::new(nomoto, config.lambda, model.rudder_limit())?
            .with_integral(config.integral);
        let guidance = LosGuidance::new(config.lookahead_lpp * model.length(), config.feedforward)?;
        Ok(Self::new(guidance, autopilot))
    }

    /// The guidance law.
    #[must_use]
    pub fn guidance(&self) -> &LosGuidance {
        &self.guidance
    }

    /// The heading autopilot.
    #[must_use]
    pub fn autopilot(&self) -> &HeadingAutopilot {
        &self.autopilot
    }

    /// Rudder command and setpoint for the current input, using (not advancing) the
    /// integrator state.
    pub fn command(&self, input: &LosInput) -> Result<LosOutput, LosError> {
        let (out, _) = self.evaluate(input)?;
        Ok(out)
    }

    /// Rudder command for a control interval of `dt` seconds starting now; advances the
    /// heading-error integrator when integral action is on.
    pub fn step(&mut self, input: &LosInput, dt: f64) -> Result<LosOutput, LosError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(LosError::InvalidParameter(format!(
                "control interval must be finite and > 0 s, got {dt}"
            )));
        }
        let (out, u) = self.evaluate(input)?;
        if self.autopilot.has_integral() {
            let e = HeadingAutopilot::heading_error(input.psi, out.setpoint.psi_d);
            if !self.autopilot.integration_winds_up(u, e) {
                self.integral += e * dt;
            }
        }
        Ok(out)
    }

    /// Clears the integrator (start of an episode).
    pub fn reset(&mut self) {
        self.integral = 0.0;
    }

    /// Integrator state z = ∫ψ̃ dt, rad·s (0 without integral action).
    #[must_use]
    pub fn integral_state(&self) -> f64 {
        self.integral
    }

    fn evaluate(&self, input: &LosInput) -> Result<(LosOutput, f64), LosError> {
        let setpoint = self.guidance.setpoint(&input.path, input.beta)?;
        let u = self.autopilot.command_with_integral_unsaturated(
            input.psi,
            input.r,
            &setpoint.heading(),
            self.integral,
        )?;
        let lim = self.autopilot.rudder_limit();
        Ok((
            LosOutput {
                rudder: u.clamp(-lim, lim),
                setpoint,
            },
            u,
        ))
    }

    /// Rudder command δ_c only, radians.
    pub fn rudder(&self, input: &LosInput) -> Result<f64, LosError> {
        Ok(self.command(input)?.rudder)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(psi: f64) -> LosInput {
        LosInput {
            psi,
            r: 0.0,
            beta: 0.0,
            path: PathErrors::default(),
        }
    }

    #[test]
    fn step_matches_command_and_integrates_only_when_enabled() {
        let m = NomotoModel::new(0.08, 20.0).unwrap();
        let g = LosGuidance::thesis(100.0).unwrap();
        let mut pd = LosAutopilot::new(g, HeadingAutopilot::new(m, 0.1, 0.6).unwrap());
        let a = pd.command(&input(0.01)).unwrap();
        let b = pd.step(&input(0.01), 0.5).unwrap();
        assert_eq!(a, b);
        assert_eq!(pd.integral_state(), 0.0);

        let ap = HeadingAutopilot::new(m, 0.1, 0.6)
            .unwrap()
            .with_integral(true);
        let mut pid = LosAutopilot::new(g, ap);
        pid.step(&input(0.01), 0.5).unwrap();
        assert!((pid.integral_state() - 0.005).abs() < 1e-15);
        // The next command includes −(T/K) K_i z.
        let with_z = pid.command(&input(0.01)).unwrap().rudder;
        let expect = 20.0 / 0.08 * (-3.0 * 0.01 * 0.01 - 0.001 * 0.005);
        assert!((with_z - expect).abs() < 1e-12, "{with_z} vs {expect}");
        // Saturated in the direction the integrator would push: frozen.
        pid.step(&input(0.5), 0.5).unwrap();
        assert!((pid.integral_state() - 0.005).abs() < 1e-15);
        pid.reset();
        assert_eq!(pid.integral_state(), 0.0);
        assert!(pid.step(&input(0.0), 0.0).is_err());
        assert!(pid.step(&input(f64::NAN), 0.1).is_err());
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
