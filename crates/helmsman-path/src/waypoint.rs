//! Straight-line waypoint paths (thesis eqs. 2.40–2.42).

use helmsman_frames::{Vec2, ned_to_path};
use serde::{Deserialize, Serialize};

use crate::PathError;
use crate::path::{Path, PathPoint, validate_waypoints};

/// One straight segment from waypoint p_k to p_{k+1}.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Index k of the segment (it starts at waypoint k).
    pub index: usize,
    /// Start waypoint p_k in NED, m.
    pub start: Vec2,
    /// End waypoint p_{k+1} in NED, m.
    pub end: Vec2,
    /// Path angle γ_p = atan2(y_{k+1} − y_k, x_{k+1} − x_k), rad (eq. 2.40).
    pub gamma_p: f64,
    /// Segment length, m.
    pub length: f64,
    /// Cumulative arc length of the path at `start`, m (the segment's first ω).
    pub omega_start: f64,
}

impl Segment {
    /// Path-frame position ε = [x_e, y_e] = R_p(γ_p)ᵀ (p − p_k), m (eq. 2.42).
    ///
    /// x_e is the along-track distance from p_k (positive towards p_{k+1});
    /// y_e is the cross-track error, positive when p is to starboard (right) of the
    /// segment direction.
    #[must_use]
    pub fn errors(&self, p: Vec2) -> Vec2 {
        ned_to_path(self.gamma_p, [p[0] - self.start[0], p[1] - self.start[1]])
    }

    /// Unit tangent [cos γ_p, sin γ_p].
    #[must_use]
    pub fn tangent(&self) -> Vec2 {
        [
            (self.end[0] - self.start[0]) / self.length,
            (self.end[1] - self.start[1]) / self.length,
        ]
    }
}

/// A path of straight segments between waypoints, parameterised by cumulative arc
/// length ω ∈ [0, L] (m), so |p_d'(ω)| = 1 and p_d'' = 0 on every segment.
///
/// At a waypoint shared by two segments, ω belongs to the later segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "WaypointPathRepr", into = "WaypointPathRepr")]
pub struct WaypointPath {
    waypoints: Vec<Vec2>,
    /// Cumulative arc length at each waypoint (first is 0).
    cumulative: Vec<f64>,
    segments: Vec<Segment>,
}

#[derive(Serialize, Deserialize)]
struct WaypointPathRepr {
    waypoints: Vec<Vec2>,
}

impl TryFrom<WaypointPathRepr> for WaypointPath {
    type Error = PathError;
    fn try_from(r: WaypointPathRepr) -> Result<Self, PathError> {
        WaypointPath::new(r.waypoints)
    }
}

impl From<WaypointPath> for WaypointPathRepr {
    fn from(p: WaypointPath) -> Self {
        WaypointPathRepr {
            waypoints: p.waypoints,
        }
    }
}

/// Thesis Table 2 waypoints [x (north), y (east)] in m.
pub const THESIS_TABLE2: [Vec2; 5] = [
    [0.0, 600.0],
    [-3880.0, -4680.0],
    [-2248.0, -7662.0],
    [-3878.0, -10644.0],
    [-2246.0, -13626.0],
];

impl WaypointPath {
    /// Builds a path through `waypoints` (NED, m).
    ///
    /// # Errors
    /// [`PathError::TooFewWaypoints`], [`PathError::NonFiniteData`],
    /// [`PathError::RepeatedWaypoint`] (consecutive waypoints closer than 1e-9 m).
    pub fn new(waypoints: Vec<Vec2>) -> Result<Self, PathError> {
        validate_waypoints(&waypoints)?;
        let mut cumulative = Vec::with_capacity(waypoints.len());
        let mut segments = Vec::with_capacity(waypoints.len() - 1);
        let mut s = 0.0;
        cumulative.push(0.0);
        for (k, w) in waypoints.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            segments.push(Segment {
                index: k,
                start: a,
                end: b,
                gamma_p: (b[1] - a[1]).atan2(b[0] - a[0]),
                length,
                omega_start: s,
            });
            s += length;
            cumulative.push(s);
        }
        if !s.is_finite() {
            return Err(PathError::Numerical {
                what: "path length",
            });
        }
        Ok(Self {
            waypoints,
            cumulative,
            segments,
        })
    }

    /// The thesis's straight-line benchmark path (Table 2), five waypoints, four segments:
    /// (0, 600), (−3880, −4680), (−2248, −7662), (−3878, −10644), (−2246, −13626) m (x north, y east).
    #[must_use]
    pub fn thesis_table2() -> Self {
        // The constant table is valid; `new` cannot fail on it (checked by a unit test).
        match Self::new(THESIS_TABLE2.to_vec()) {
            Ok(p) => p,
            Err(_) => unreachable!("Table 2 waypoints are valid"),
        }
    }

    /// A copy with every waypoint multiplied by `factor` (about the NED origin).
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] unless `factor` is finite and > 0.
    pub fn scaled(&self, factor: f64) -> Result<Self, PathError> {
        check_scale(factor)?;
        Self::new(
            self.waypoints
                .iter()
                .map(|w| [w[0] * factor, w[1] * factor])
                .collect(),
        )
    }

    /// The waypoints, NED, m.
    #[must_use]
    pub fn waypoints(&self) -> &[Vec2] {
        &self.waypoints
    }

    /// All segments in order.
    #[must_use]
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Segment `k`, if it exists.
    #[must_use]
    pub fn segment(&self, k: usize) -> Option<&Segment> {
        self.segments.get(k)
    }

    /// Number of segments (waypoints − 1).
    #[must_use]
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Index of the segment containing arc length `omega` (clamped; a shared waypoint
    /// belongs to the later segment).
    #[must_use]
    pub fn segment_at(&self, omega: f64) -> usize {
        // number of waypoints (after the first) whose cumulative length is <= omega
        let n = self.cumulative[1..].partition_point(|&c| c <= omega);
        n.min(self.segments.len() - 1)
    }
}

pub(crate) fn check_scale(factor: f64) -> Result<(), PathError> {
    if factor.is_finite() && factor > 0.0 {
        Ok(())
    } else {
        Err(PathError::InvalidOption {
            name: "scale",
            value: factor,
            reason: "must be finite and > 0",
        })
    }
}

impl Path for WaypointPath {
    fn range(&self) -> (f64, f64) {
        (0.0, self.cumulative[self.cumulative.len() - 1])
    }

    fn length(&self) -> f64 {
        self.cumulative[self.cumulative.len() - 1]
    }

    fn eval(&self, omega: f64) -> PathPoint {
        let omega = self.clamp_parameter(omega);
        let seg = &self.segments[self.segment_at(omega)];
        let t = seg.tangent();
        let ds = omega - seg.omega_start;
        PathPoint {
            omega,
            position: [seg.start[0] + ds * t[0], seg.start[1] + ds * t[1]],
            d1: t,
            d2: [0.0, 0.0],
        }
    }

    fn gamma_p(&self, omega: f64) -> f64 {
        self.segments[self.segment_at(omega)].gamma_p
    }

    fn dgamma_domega(&self, _omega: f64) -> f64 {
        0.0
    }

    fn segment_index(&self, omega: f64) -> Option<usize> {
        Some(self.segment_at(omega))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_builds_with_expected_geometry() {
        let p = WaypointPath::thesis_table2();
        assert_eq!(p.segment_count(), 4);
        // first segment: Δ = (−3880, −5280), length = sqrt(3880² + 5280²)
        let s0 = p.segment(0).unwrap();
        assert!((s0.length - (3880.0f64.powi(2) + 5280.0f64.powi(2)).sqrt()).abs() < 1e-9);
        assert!((s0.gamma_p - (-5280.0f64).atan2(-3880.0)).abs() < 1e-15);
        assert_eq!(p.segment_at(s0.length), 1);
        assert_eq!(p.segment_at(-5.0), 0);
        assert_eq!(p.segment_at(1e9), 3);
    }
}
