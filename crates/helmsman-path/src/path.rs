//! The [`Path`] trait: a planar curve p_d(ω) in NED over a path parameter ω.

use std::sync::Arc;

use helmsman_frames::Vec2;
use serde::{Deserialize, Serialize};

/// Position and first two derivatives of a path at one parameter value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathPoint {
    /// Path parameter ω (unit of the path's parameter; metres of arc length for
    /// [`crate::WaypointPath`]).
    pub omega: f64,
    /// Position p_d(ω) in NED, m.
    pub position: Vec2,
    /// First derivative p_d'(ω), m per unit ω.
    pub d1: Vec2,
    /// Second derivative p_d''(ω), m per unit ω².
    pub d2: Vec2,
}

impl PathPoint {
    /// Path angle γ_p = atan2(y_d', x_d') in NED, rad, in (−π, π] (eq. 2.53).
    /// Returns 0 where the tangent vanishes.
    #[must_use]
    pub fn gamma_p(&self) -> f64 {
        self.d1[1].atan2(self.d1[0])
    }

    /// dγ_p/dω = (x'y'' − y'x'')/(x'² + y'²), rad per unit ω (eq. 2.54).
    /// Positive when the path turns to starboard (clockwise seen from above).
    /// Returns 0 where the tangent vanishes.
    #[must_use]
    pub fn dgamma_domega(&self) -> f64 {
        let s2 = self.d1[0] * self.d1[0] + self.d1[1] * self.d1[1];
        if s2 > 0.0 {
            (self.d1[0] * self.d2[1] - self.d1[1] * self.d2[0]) / s2
        } else {
            0.0
        }
    }

    /// |p_d'(ω)|, m per unit ω: the speed along the path per unit ω̇.
    #[must_use]
    pub fn speed(&self) -> f64 {
        self.d1[0].hypot(self.d1[1])
    }
}

/// A planar path p_d(ω) = [x_d(ω), y_d(ω)] in NED (x north, y east, metres),
/// parameterised by ω over the closed interval [`Path::range`].
///
/// Evaluations outside the range clamp ω to it (the path does not extrapolate).
/// ω must be finite: a NaN ω gives NaN results (the trackers never pass one).
///
/// The trait is object safe, so `Box<dyn Path>` works; implementors are `Send + Sync`.
pub trait Path: Send + Sync + std::fmt::Debug {
    /// Parameter range `(ω_min, ω_max)`, with ω_min < ω_max.
    fn range(&self) -> (f64, f64);

    /// Total arc length of the path, m.
    fn length(&self) -> f64;

    /// Position, first and second derivative at ω (clamped to the range).
    fn eval(&self, omega: f64) -> PathPoint;

    /// Position p_d(ω) in NED, m.
    fn position(&self, omega: f64) -> Vec2 {
        self.eval(omega).position
    }

    /// First derivative p_d'(ω), m per unit ω.
    fn derivative(&self, omega: f64) -> Vec2 {
        self.eval(omega).d1
    }

    /// Second derivative p_d''(ω), m per unit ω².
    fn second_derivative(&self, omega: f64) -> Vec2 {
        self.eval(omega).d2
    }

    /// Path angle γ_p(ω) = atan2(y_d'(ω), x_d'(ω)), rad (eq. 2.53).
    fn gamma_p(&self, omega: f64) -> f64 {
        self.eval(omega).gamma_p()
    }

    /// dγ_p/dω, rad per unit ω (eq. 2.54); positive for a starboard turn.
    fn dgamma_domega(&self, omega: f64) -> f64 {
        self.eval(omega).dgamma_domega()
    }

    /// Index of the straight segment containing ω, for piecewise paths; `None` otherwise.
    fn segment_index(&self, omega: f64) -> Option<usize> {
        let _ = omega;
        None
    }

    /// ω clamped to [`Path::range`].
    fn clamp_parameter(&self, omega: f64) -> f64 {
        let (lo, hi) = self.range();
        omega.clamp(lo, hi)
    }
}

macro_rules! forward_path {
    ($($t:ty),*) => {$(
        impl<P: Path + ?Sized> Path for $t {
            fn range(&self) -> (f64, f64) { (**self).range() }
            fn length(&self) -> f64 { (**self).length() }
            fn eval(&self, omega: f64) -> PathPoint { (**self).eval(omega) }
            fn position(&self, omega: f64) -> Vec2 { (**self).position(omega) }
            fn derivative(&self, omega: f64) -> Vec2 { (**self).derivative(omega) }
            fn second_derivative(&self, omega: f64) -> Vec2 { (**self).second_derivative(omega) }
            fn gamma_p(&self, omega: f64) -> f64 { (**self).gamma_p(omega) }
            fn dgamma_domega(&self, omega: f64) -> f64 { (**self).dgamma_domega(omega) }
            fn segment_index(&self, omega: f64) -> Option<usize> { (**self).segment_index(omega) }
            fn clamp_parameter(&self, omega: f64) -> f64 { (**self).clamp_parameter(omega) }
        }
    )*};
}

forward_path!(Box<P>, Arc<P>, &P);

/// Checks a waypoint list: at least two, all finite, no two consecutive ones closer than 1e-9 m.
pub(crate) fn validate_waypoints(waypoints: &[Vec2]) -> Result<(), crate::PathError> {
    use crate::PathError;
    if waypoints.len() < 2 {
        return Err(PathError::TooFewWaypoints {
            got: waypoints.len(),
        });
    }
    for (i, w) in waypoints.iter().enumerate() {
        if !(w[0].is_finite() && w[1].is_finite()) {
            return Err(PathError::NonFiniteData {
                what: "waypoint",
                index: i,
            });
        }
    }
    for i in 1..waypoints.len() {
        let (a, b) = (waypoints[i - 1], waypoints[i]);
        let d = (b[0] - a[0]).hypot(b[1] - a[1]);
        if !d.is_finite() {
            return Err(PathError::Numerical {
                what: "waypoint spacing",
            });
        }
        if d <= REPEAT_TOLERANCE {
            return Err(PathError::RepeatedWaypoint { index: i });
        }
    }
    Ok(())
}

/// Two consecutive waypoints closer than this (m) count as repeated.
pub(crate) const REPEAT_TOLERANCE: f64 = 1e-9;
