//! The classical path-following baselines: first-order Nomoto identification from a
//! rudder step response, a pole-placed PD (optionally PID) heading autopilot that
//! respects the rudder's angle and rate limits, and line-of-sight guidance — plain LOS
//! with sideslip compensation (thesis §3.1), integral LOS and adaptive LOS (MSS's
//! `ILOSpsi.m`, `ALOSpsi.m`) — cascaded into one [`LosAutopilot`].
//!
//! - [`nomoto`]: the model `T ṙ + r = K δ` and its least-squares fit to a recorded
//!   rudder step response ([`nomoto::fit_step_response`]).
//! - [`autopilot`]: `δ_c = (T/K)(−λ² ψ̃ − 2λ r̃) + r/K` (eqs. 3.4, 3.7), optionally with
//!   MSS's integral action and anti-windup.
//! - [`guidance`]: LOS, ILOS and ALOS behind one [`Guidance`] enum, their states
//!   resettable and reported.
//! - [`config`]: per-vessel tuning (law, λ, Δ, gains, feed-forward) read from TOML.
//!
//! The crate knows no vessel model: [`LosAutopilot::from_config`] takes the Nomoto
//! model (from `config.nomoto` or from a step response the caller recorded) and the
//! vessel's length and rudder limits ([`VesselParams`]). [`LosAutopilot::command`] maps
//! a small plain [`LosInput`] (ψ, r, β and the path errors y_e, ẏ_e, γ_p, γ̇_p) to the
//! saturated rudder command in radians; [`LosAutopilot::step`] does the same for one
//! control interval and advances the states.
//!
//! Angles are in radians, rates in rad/s, lengths in metres, time in seconds.
//!
//! ```
//! use helmsman_los::{
//!     HeadingAutopilot, IlosGuidance, LosAutopilot, LosGuidance, LosInput, NomotoModel,
//!     PathErrors, YawRateFeedforward,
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
//!
//! // Integral LOS, stepped once per second: its integral grows with y_e.
//! let ilos = IlosGuidance::new(480.0, 0.5, YawRateFeedforward::PathRate)?;
//! let mut los = LosAutopilot::new(ilos, autopilot);
//! los.step(&input, 1.0)?;
//! assert!(los.state().guidance.integral > 0.0);
//! # Ok::<(), helmsman_los::LosError>(())
//! ```

pub mod autopilot;
mod cascade;
pub mod config;
mod error;
pub mod guidance;
pub mod nomoto;
pub mod reference;

pub use autopilot::{AutopilotState, HeadingAutopilot, HeadingSetpoint};
pub use cascade::{CascadeState, LosAutopilot, LosInput, LosOutput, VesselParams};
pub use config::{IdentificationConfig, LosConfig, LosVesselConfig, MAX_LAMBDA, MAX_LOOKAHEAD_LPP};
pub use error::LosError;
pub use guidance::{
    AlosGuidance, Guidance, GuidanceKind, GuidanceState, IlosGuidance, LosGuidance, LosSetpoint,
    PathErrors, YawRateFeedforward,
};
pub use nomoto::{NomotoFit, NomotoModel, StepResponse};
pub use reference::HeadingReference;

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
