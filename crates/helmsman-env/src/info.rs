//! What an episode reports at each step: [`StepInfo`], why it ended
//! ([`TerminationReason`]) and per-episode overrides ([`EpisodeOptions`]).

use std::fmt;

use helmsman_path::{PathError, PathFrame};
use helmsman_vessel::{BodyVelocity, Current, Pose, VesselError};

use crate::ssec::SsecConfig;

/// Why an episode ended as *terminated* (or, for [`TerminationReason::TimeLimit`],
/// truncated).
#[derive(Debug, Clone, PartialEq)]
pub enum TerminationReason {
    /// The step budget ran out (`truncated`, not `terminated`).
    TimeLimit,
    /// The vessel passed the end of the path (the final waypoint's normal line).
    EndOfPath,
    /// |y_e| exceeded `termination.max_cross_track`.
    OffPath {
        /// Cross-track error at termination, m.
        y_e: f64,
    },
    /// Speed over ground fell below `termination.min_speed`.
    SpeedCollapse {
        /// Speed over ground, m/s.
        speed: f64,
    },
    /// The integrated state contained NaN or infinity; the info keeps the last finite state.
    NonFiniteState {
        /// First offending raw-state index.
        index: usize,
    },
    /// The vessel model refused to evaluate (e.g. a singular speed); the info keeps the
    /// last valid state.
    VesselModel(VesselError),
    /// The path projection failed; the info keeps the last valid state.
    Tracking(PathError),
}

impl TerminationReason {
    /// True for the time limit (a truncation), false for every true end.
    #[must_use]
    pub fn is_truncation(&self) -> bool {
        matches!(self, Self::TimeLimit)
    }
}

impl fmt::Display for TerminationReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TimeLimit => write!(f, "time limit"),
            Self::EndOfPath => write!(f, "end of path reached"),
            Self::OffPath { y_e } => write!(f, "diverged: cross-track error {y_e:.1} m"),
            Self::SpeedCollapse { speed } => write!(f, "speed collapsed to {speed:.3} m/s"),
            Self::NonFiniteState { index } => write!(f, "non-finite state component {index}"),
            Self::VesselModel(e) => write!(f, "vessel model: {e}"),
            Self::Tracking(e) => write!(f, "path tracking: {e}"),
        }
    }
}

/// Side information of every observation: the full physical state and the path frame.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Steps taken in this episode.
    pub step: usize,
    /// Simulated time since reset, s.
    pub time: f64,
    /// Raw vessel state in MSS order and units (see `helmsman_vessel`).
    pub state: Vec<f64>,
    /// Pose η = (north, east, ψ), m, m, rad.
    pub pose: Pose,
    /// Absolute body velocity ν = (u, v, r), m/s, m/s, rad/s.
    pub velocity: BodyVelocity,
    /// Body acceleration (u̇, v̇, ṙ) at the current state and input, m/s², m/s², rad/s².
    pub acceleration: BodyVelocity,
    /// Speed over ground U, m/s.
    pub speed: f64,
    /// Course over ground χ = ψ + atan2(v, u), wrapped, rad.
    pub course: f64,
    /// Course rate χ̇, rad/s.
    pub course_rate: f64,
    /// Heading error ψ̃ = wrap(ψ − γ_p), rad.
    pub heading_error: f64,
    /// Course error χ̃ = wrap(χ − γ_p), rad.
    pub course_error: f64,
    /// Rudder angle δ, rad.
    pub rudder_angle: f64,
    /// Commanded rudder angle δ_c = a · rudder_limit of the last step (the model's sign
    /// convention), rad (0 after reset).
    pub rudder_command: f64,
    /// Mean rudder rate over the last step, (δ(t) − δ(t − dt))/dt, rad/s (0 after reset).
    pub rudder_rate: f64,
    /// Rudder angle limit of the vessel, rad (|action| = 1 ↦ this angle).
    pub rudder_limit: f64,
    /// Turning sense of the rudder command: +1 if a positive command (and action) turns
    /// the vessel to starboard (Mariner, Container), −1 if to port (Tanker).
    pub rudder_sign: f64,
    /// Shaft speed n, rpm (`None` for the Mariner, which has no shaft state).
    pub shaft_speed: Option<f64>,
    /// Path-frame quantities (ε = [x_e, y_e], ε̇, γ_p, γ̇_p, ω, active segment, …).
    pub path: PathFrame,
    /// Ocean current of the episode.
    pub current: Current,
    /// Steady-state error estimate ê added to the observed y_e, m (0 without SSEC).
    pub ssec_estimate: f64,
    /// Path term of the last reward (without the rudder penalty).
    pub reward_path: f64,
    /// Rudder-rate penalty of the last reward (≤ 0).
    pub reward_penalty: f64,
    /// Whether the last action was outside [−1, 1] and clipped.
    pub action_clipped: bool,
    /// Number of clipped actions in this episode so far.
    pub clipped_actions: usize,
    /// Why the episode ended (set on the final step only).
    pub termination: Option<TerminationReason>,
}

impl StepInfo {
    /// The normalised action that gives the raw rudder command `delta_c` (rad, the
    /// vessel model's own sign convention), clipped to [−1, 1]:
    /// `delta_c / rudder_limit`. For controllers that compute a rudder command in the
    /// model's convention (an autopilot identified on the model) and act through
    /// [`crate::Policy`].
    #[must_use]
    pub fn action_for_rudder(&self, delta_c: f64) -> f64 {
        (delta_c / self.rudder_limit).clamp(-1.0, 1.0)
    }

    /// The normalised action for a *starboard-positive* rudder command `delta` (rad; a
    /// positive value turns the vessel to starboard, whatever the model's convention):
    /// `rudder_sign · delta / rudder_limit`, clipped to [−1, 1].
    #[must_use]
    pub fn action_for_starboard_rudder(&self, delta: f64) -> f64 {
        (self.rudder_sign * delta / self.rudder_limit).clamp(-1.0, 1.0)
    }
}

/// Per-episode overrides for [`PathFollowingEnv::reset_with`](crate::PathFollowingEnv::reset_with)
/// (used by evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeOptions {
    /// Fixed start pose instead of the random spawn (the vessel starts in its cruise state
    /// with this pose).
    pub start: Option<Pose>,
    /// Initial absolute body velocity instead of the cruise state's (u, 0, 0).
    pub velocity: Option<BodyVelocity>,
    /// Fixed current instead of the configured one.
    pub current: Option<Current>,
    /// Step budget instead of `max_steps`.
    pub max_steps: Option<usize>,
    /// Enable steady-state error compensation for this episode.
    pub ssec: Option<SsecConfig>,
}
