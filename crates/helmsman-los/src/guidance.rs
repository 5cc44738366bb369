//! Path-following guidance: plain LOS with sideslip compensation (thesis eqs. 3.8–3.10),
//! integral LOS (ILOS) and adaptive LOS (ALOS), behind one interface, [`Guidance`].
//!
//! Every law turns the path-frame errors at the vessel's projection ([`PathErrors`]: y_e,
//! ẏ_e, γ_p, γ̇_p, from any tracker of `helmsman-path`, waypoint or spline) into a
//! desired course, heading and yaw rate ([`LosSetpoint`]):
//!
//! ```text
//! LOS   χ_d = γ_p − atan(y_e/Δ)                 ψ_d = χ_d − β      (β measured)
//! ILOS  ψ_d = γ_p − atan((y_e + κ y_int)/Δ)      ẏ_int = Δ y_e / (Δ² + (y_e + κ y_int)²)
//! ALOS  χ_d = γ_p − atan(y_e/Δ)                 ψ_d = χ_d − β̂
//!       β̂̇ = γ Δ y_e / √(Δ² + y_e²), projected onto |β̂| ≤ β̂_max
//! ```
//!
//! ILOS and ALOS are MSS's `GNC/ILOSpsi.m` (Børhaug, Pavlov & Pettersen 2008) and
//! `GNC/ALOSpsi.m` (Fossen 2023) with the waypoint bookkeeping left to the tracker: per
//! step the output is computed from the current state, then the state is advanced by
//! one forward-Euler step of length h with the same y_e ([`Guidance::step`]), exactly
//! as MSS orders it. ILOS's integral and ALOS's crab-angle estimate are carried across
//! segment switches (as in MSS), cleared by [`Guidance::reset`] and reported by
//! [`Guidance::state`]. Neither uses the measured sideslip: the integral / the
//! estimate take its place (`with_sideslip(true)`, config key `compensate_sideslip`,
//! subtracts it as well, leaving the state only the rest of the drift).
//!
//! # Yaw-rate feed-forward
//!
//! The desired yaw rate `r_d` handed to the heading autopilot is chosen by
//! [`YawRateFeedforward`]:
//!
//! - [`YawRateFeedforward::PathRate`] (the thesis, default): `r_d = γ̇_p`, the rate at
//!   which the path angle at the projection point turns (zero on straight segments,
//!   `κ·ṡ` on curved paths).
//! - [`YawRateFeedforward::Full`]: `r_d = ψ̇_d`, the exact time derivative of the law's
//!   ψ_d with the measured sideslip's rate neglected (LOS:
//!   `γ̇_p − Δ ẏ_e / (Δ² + y_e²)`).
//! - [`YawRateFeedforward::None`]: `r_d = 0`.

mod alos;
mod ilos;
mod los;

pub use alos::AlosGuidance;
pub use ilos::IlosGuidance;
pub use los::LosGuidance;

use crate::autopilot::HeadingSetpoint;
use crate::error::{LosError, finite};

/// What the guidance feeds forward as desired yaw rate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum YawRateFeedforward {
    /// `r_d = 0`.
    None,
    /// `r_d = γ̇_p` (thesis).
    #[default]
    PathRate,
    /// `r_d = ψ̇_d` of the law (LOS: `γ̇_p − Δ ẏ_e / (Δ² + y_e²)`).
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

impl PathErrors {
    /// Checks that y_e, γ_p and γ̇_p are finite (ẏ_e is checked where it is used).
    pub(crate) fn check(&self) -> Result<(), LosError> {
        finite("cross-track error", self.y_e)?;
        finite("path angle", self.gamma_p)?;
        finite("path-angle rate", self.gamma_p_dot)?;
        Ok(())
    }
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

/// Output of a guidance law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosSetpoint {
    /// Desired course χ_d, radians wrapped to (−π, π] (ILOS, a heading law: equal to
    /// ψ_d).
    pub chi_d: f64,
    /// Desired heading ψ_d, radians wrapped to (−π, π].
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

/// The internal state of a guidance law, as [`Guidance::state`] reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GuidanceState {
    /// ILOS integral state y_int, m (0 for the other laws).
    pub integral: f64,
    /// ALOS crab-angle estimate β̂, rad (0 for the other laws).
    pub crab_estimate: f64,
}

/// Which law a [`Guidance`] is (the `guidance` key of the configuration).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GuidanceKind {
    /// Plain LOS with measured-sideslip compensation (thesis).
    #[default]
    Los,
    /// Integral LOS.
    Ilos,
    /// Adaptive LOS.
    Alos,
}

/// One of the guidance laws, with its state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Guidance {
    /// Plain LOS (stateless).
    Los(LosGuidance),
    /// Integral LOS.
    Ilos(IlosGuidance),
    /// Adaptive LOS.
    Alos(AlosGuidance),
}

impl Guidance {
    /// Which law this is.
    #[must_use]
    pub fn kind(&self) -> GuidanceKind {
        match self {
            Self::Los(_) => GuidanceKind::Los,
            Self::Ilos(_) => GuidanceKind::Ilos,
            Self::Alos(_) => GuidanceKind::Alos,
        }
    }

    /// Lookahead distance Δ, metres.
    #[must_use]
    pub fn lookahead(&self) -> f64 {
        match self {
            Self::Los(g) => g.lookahead(),
            Self::Ilos(g) => g.lookahead(),
            Self::Alos(g) => g.lookahead(),
        }
    }

    /// Desired course, heading and yaw rate for path errors `path` and measured sideslip
    /// `beta` (rad; used by LOS, and by ILOS/ALOS with sideslip compensation on), from
    /// the current state (not advanced).
    pub fn setpoint(&self, path: &PathErrors, beta: f64) -> Result<LosSetpoint, LosError> {
        match self {
            Self::Los(g) => g.setpoint(path, beta),
            Self::Ilos(g) => g.setpoint(path, beta),
            Self::Alos(g) => g.setpoint(path, beta),
        }
    }

    /// The setpoint of [`Guidance::setpoint`], then the state advanced by `dt` seconds
    /// (> 0) with the same path errors (MSS's order).
    pub fn step(&mut self, path: &PathErrors, beta: f64, dt: f64) -> Result<LosSetpoint, LosError> {
        match self {
            Self::Los(g) => {
                crate::error::positive("control interval", dt, "> 0 s")?;
                g.setpoint(path, beta)
            }
            Self::Ilos(g) => g.step(path, beta, dt),
            Self::Alos(g) => g.step(path, beta, dt),
        }
    }

    /// Clears the state (start of an episode).
    pub fn reset(&mut self) {
        match self {
            Self::Los(_) => {}
            Self::Ilos(g) => g.reset(),
            Self::Alos(g) => g.reset(),
        }
    }

    /// The current state.
    #[must_use]
    pub fn state(&self) -> GuidanceState {
        match self {
            Self::Los(_) => GuidanceState::default(),
            Self::Ilos(g) => GuidanceState {
                integral: g.integral(),
                ..GuidanceState::default()
            },
            Self::Alos(g) => GuidanceState {
                crab_estimate: g.crab_estimate(),
                ..GuidanceState::default()
            },
        }
    }
}

impl From<LosGuidance> for Guidance {
    fn from(g: LosGuidance) -> Self {
        Self::Los(g)
    }
}

impl From<IlosGuidance> for Guidance {
    fn from(g: IlosGuidance) -> Self {
        Self::Ilos(g)
    }
}

impl From<AlosGuidance> for Guidance {
    fn from(g: AlosGuidance) -> Self {
        Self::Alos(g)
    }
}
