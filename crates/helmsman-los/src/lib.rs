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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LosAutopilot {
    guidance: LosGuidance,
    autopilot: HeadingAutopilot,
}

impl LosAutopilot {
    /// Combines a guidance law and a heading autopilot.
    #[must_use]
    pub fn new(guidance: LosGuidance, autopilot: HeadingAutopilot) -> Self {
        Self {
            guidance,
            autopilot,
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
        let autopilot = HeadingAutopilot::new(nomoto, config.lambda, model.rudder_limit())?;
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

    /// Rudder command and setpoint for one time step.
    pub fn command(&self, input: &LosInput) -> Result<LosOutput, LosError> {
        let setpoint = self.guidance.setpoint(&input.path, input.beta)?;
        let rudder = self
            .autopilot
            .command(input.psi, input.r, &setpoint.heading())?;
        Ok(LosOutput { rudder, setpoint })
    }

    /// Rudder command δ_c only, radians.
    pub fn rudder(&self, input: &LosInput) -> Result<f64, LosError> {
        Ok(self.command(input)?.rudder)
    }
}
