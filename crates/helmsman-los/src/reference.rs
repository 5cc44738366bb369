//! A heading reference the vessel can follow: between the guidance law and the
//! autopilot, it turns the commanded heading ψ_c into a smooth reference (ψ_r, r_r,
//! ṙ_r) whose yaw rate and acceleration stay within shares of what the rudder can
//! give on the Nomoto model,
//!
//! ```text
//! |r_r| ≤ r_max = η_r |K| δ_max,      |ṙ_r| ≤ a_max = η_a |K| δ_max / T,
//! ```
//!
//! so the autopilot's feed-forward `(T/K) ṙ_r + r_r/K` needs at most (η_r + η_a) δ_max
//! and its feedback works on small errors inside its linear range instead of
//! saturating on every step of ψ_c (a waypoint switch, a large cross-track error).
//! Each interval of length h the desired rate is
//!
//! ```text
//! r_c = clamp(r_ff + sign(e) min(ω |e|, b(|e|)), ±r_max),   e = wrap(ψ_c − ψ_r)
//! b(x) = √((a_max h/2)² + 2 a_max x) − a_max h/2
//! ```
//!
//! (b brakes in time to stop at ψ_c: the time-optimal switching curve of a double
//! integrator, √(2 a_max x), corrected for braking one interval late), the reference rate moves towards it by at
//! most a_max·h, and ψ_r integrates it (trapezoidal). r_ff is the guidance's yaw-rate
//! feed-forward (γ̇_p on curved paths).

use crate::autopilot::HeadingSetpoint;
use crate::error::{LosError, finite, positive};
use crate::nomoto::NomotoModel;
use helmsman_frames::wrap_to_pi;

/// Limits and gain of the heading reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReference {
    max_rate: f64,
    max_accel: f64,
    gain: f64,
}

/// The reference's state: heading ψ_r (rad) and yaw rate r_r (rad/s); `None` until
/// the first step, which starts it at the vessel's heading and yaw rate.
pub type ReferenceState = Option<(f64, f64)>;

impl HeadingReference {
    /// A reference with yaw-rate limit `max_rate` (rad/s, > 0), yaw-acceleration limit
    /// `max_accel` (rad/s², > 0) and gain ω = `gain` (1/s, > 0), capped at
    /// a_max/r_max so that the linear approach ṙ = −ω r never needs more than a_max.
    pub fn new(max_rate: f64, max_accel: f64, gain: f64) -> Result<Self, LosError> {
        positive("reference max yaw rate", max_rate, "finite and > 0 rad/s")?;
        positive(
            "reference max yaw acceleration",
            max_accel,
            "finite and > 0 rad/s²",
        )?;
        positive("reference gain", gain, "finite and > 0 1/s")?;
        Ok(Self {
            max_rate,
            max_accel,
            gain: gain.min(max_accel / max_rate),
        })
    }

    /// The limits from the actuator: r_max = `rate_share`·|K|δ_max and
    /// a_max = `accel_share`·|K|δ_max/T (shares in (0, 1]), gain ω = λ/2 of the
    /// autopilot's pole λ.
    pub fn for_actuator(
        nomoto: NomotoModel,
        rudder_limit: f64,
        lambda: f64,
        rate_share: f64,
        accel_share: f64,
    ) -> Result<Self, LosError> {
        for (name, v) in [
            ("reference_rate_share", rate_share),
            ("reference_accel_share", accel_share),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(LosError::OutOfRange {
                    name,
                    value: v,
                    allowed: "in (0, 1]",
                });
            }
        }
        positive("rudder limit", rudder_limit, "finite and > 0 rad")?;
        let turn = nomoto.k.abs() * rudder_limit;
        Self::new(
            rate_share * turn,
            accel_share * turn / nomoto.t,
            0.5 * lambda,
        )
    }

    /// Yaw-rate limit r_max, rad/s.
    #[must_use]
    pub fn max_rate(&self) -> f64 {
        self.max_rate
    }

    /// Yaw-acceleration limit a_max, rad/s².
    #[must_use]
    pub fn max_accel(&self) -> f64 {
        self.max_accel
    }

    /// The reference for this interval (ψ_r, r_r, ṙ_r), then the state advanced by `dt`
    /// (> 0) towards the commanded heading `psi_c` (rad) with feed-forward rate `r_ff`
    /// (rad/s). An empty state starts at the vessel's heading `psi` and yaw rate `r`.
    pub fn step(
        &self,
        state: &mut ReferenceState,
        psi_c: f64,
        r_ff: f64,
        psi: f64,
        r: f64,
        dt: f64,
    ) -> Result<HeadingSetpoint, LosError> {
        positive("control interval", dt, "> 0 s")?;
        for (what, v) in [
            ("commanded heading", psi_c),
            ("feed-forward yaw rate", r_ff),
            ("heading", psi),
            ("yaw rate", r),
        ] {
            finite(what, v)?;
        }
        let (psi_r, r_r) = state.unwrap_or((psi, r.clamp(-self.max_rate, self.max_rate)));
        let e = wrap_to_pi(psi_c - psi_r);
        // The fastest rate from which braking at a_max (one interval late) stops within |e|.
        let half = 0.5 * self.max_accel * dt;
        let brake = (half * half + 2.0 * self.max_accel * e.abs()).sqrt() - half;
        let shaped = (self.gain * e.abs()).min(brake);
        let r_c = (r_ff + shaped.copysign(e)).clamp(-self.max_rate, self.max_rate);
        let a = ((r_c - r_r) / dt).clamp(-self.max_accel, self.max_accel);
        let r_next = r_r + a * dt;
        *state = Some((wrap_to_pi(psi_r + 0.5 * dt * (r_r + r_next)), r_next));
        Ok(HeadingSetpoint {
            psi: psi_r,
            r: r_r,
            r_dot: a,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn limits_follow_the_actuator() {
        let m = NomotoModel::new(-0.0686, 100.0).unwrap();
        let h = HeadingReference::for_actuator(m, 0.1745, 0.04, 0.5, 0.25).unwrap();
        assert!((h.max_rate() - 0.5 * 0.0686 * 0.1745).abs() < 1e-15);
        assert!((h.max_accel() - 0.25 * 0.0686 * 0.1745 / 100.0).abs() < 1e-15);
        assert!(HeadingReference::for_actuator(m, 0.1745, 0.04, 0.0, 0.25).is_err());
        assert!(HeadingReference::for_actuator(m, 0.1745, 0.04, 0.5, 1.5).is_err());
    }

    /// A 90° step: bumpless start, the limits hold, the reference arrives without
    /// overshoot and stops there.
    #[test]
    fn turns_within_the_limits_and_stops_without_overshoot() {
        let h = HeadingReference::new(0.01, 1e-4, 0.02).unwrap();
        let mut st = None;
        let target = std::f64::consts::FRAC_PI_2;
        let first = h.step(&mut st, target, 0.0, 0.1, 0.0, 1.0).unwrap();
        assert_eq!((first.psi, first.r), (0.1, 0.0));
        let mut last = first;
        for _ in 0..2000 {
            let sp = h.step(&mut st, target, 0.0, 0.0, 0.0, 1.0).unwrap();
            assert!(sp.r.abs() <= 0.01 + 1e-15 && sp.r_dot.abs() <= 1e-4 + 1e-15);
            assert!(sp.psi <= target + 1e-9, "overshoot to {}", sp.psi);
            last = sp;
        }
        assert!((last.psi - target).abs() < 1e-6 && last.r.abs() < 1e-6);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Whatever the commands, the reference's rate and acceleration stay within the
        /// limits.
        #[test]
        fn never_exceeds_the_limits(cmds in proptest::collection::vec(-3.2f64..3.2, 1..200),
                                    ff in -0.05f64..0.05, dt in 0.1f64..2.0) {
            let h = HeadingReference::new(0.01, 2e-4, 0.05).unwrap();
            let mut st = None;
            for c in cmds {
                let sp = h.step(&mut st, c, ff, 0.0, 0.5, dt).unwrap();
                prop_assert!(sp.r.abs() <= 0.01 + 1e-12);
                prop_assert!(sp.r_dot.abs() <= 2e-4 + 1e-12);
            }
        }
    }
}
