//! A simulation whose vessel state diverged: where, how, and what was simulated before.

use crate::VesselError;
use crate::maneuver::Trajectory;

/// Roll beyond this is a capsize, rad (90°: the vessel lies on its side). A maneuver
/// stops there: the model's roll equations mean nothing beyond it, and within a few
/// steps its state is no longer finite.
pub const CAPSIZE_ROLL: f64 = std::f64::consts::FRAC_PI_2;

/// Speed over ground beyond which a state counts as diverged, m/s (no modelled vessel
/// reaches a tenth of it; an integration step beyond the stable one does).
pub const MAX_PLAUSIBLE_SPEED: f64 = 100.0;

/// A maneuver whose vessel state diverged (a capsize, or a step the integrator cannot
/// take), with the trajectory up to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Model name.
    pub model: &'static str,
    /// Time of the last state simulated (the capsized or implausible one, or the last
    /// finite one before a step that failed), s.
    pub time: f64,
    /// Roll angle φ of that state, rad (models with roll).
    pub roll: Option<f64>,
    /// What failed: a roll beyond [`CAPSIZE_ROLL`], an implausible speed, a non-finite
    /// derivative or state, or a state outside the model's domain.
    pub cause: VesselError,
    /// The samples so far, the state at `time` as the final row.
    pub trajectory: Trajectory,
}

impl Divergence {
    /// Whether the roll angle of the last finite state was beyond [`CAPSIZE_ROLL`].
    #[must_use]
    pub fn capsized(&self) -> bool {
        self.roll.is_some_and(|phi| phi.abs() > CAPSIZE_ROLL)
    }
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: the vessel state diverged at t = {:.1} s",
            self.model, self.time
        )?;
        match self.roll {
            Some(phi) if self.capsized() => {
                write!(f, " (capsized: roll φ = {:.1}°)", phi.to_degrees())?;
            }
            Some(phi) => write!(f, " (roll φ = {:.1}°)", phi.to_degrees())?,
            None => {}
        }
        write!(f, ": {}", self.cause)
    }
}
