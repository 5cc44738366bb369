//! Path geometry of an environment and the tracking rule of each shape.
//!
//! - Straight paths ([`PathShape::Straight`]): [`helmsman_path::WaypointTracker`]: the
//!   error is taken relative to the active segment k (eq. 2.42), ε = R_p(γ_k)ᵀ (p − p_k),
//!   and the segment switches to k + 1 once x_e ≥ L_k (the vessel has passed the normal
//!   line through waypoint k + 1) or, with `path.acceptance_radius` = R set, once the
//!   vessel is within R of waypoint k + 1; γ̇_p = 0 on a segment.
//! - Curved paths ([`PathShape::Curved`]): [`helmsman_path::ProjectionTracker`]: the
//!   closest point p_d(ω*) (warm-started Newton, eqs. 2.48–2.50) gives
//!   ε = R_p(γ_p(ω*))ᵀ (p − p_d) (eq. 2.56), ω̇ from the optimality condition, γ̇_p (eq. 2.55)
//!   and ε̇ (eq. 2.58).

use helmsman_frames::Vec2;
use helmsman_path::{Path, PathTracker, ProjectionOptions, SplinePath, WaypointPath};

use crate::EnvError;
use crate::config::{BuiltinPath, PathConfig, PathShape};

/// The path of an environment: its geometry plus the tracking rule of its shape.
#[derive(Debug, Clone)]
pub enum PathGeometry {
    /// Straight segments with segment switching, and the optional circle-of-acceptance
    /// radius (m).
    Straight(WaypointPath, Option<f64>),
    /// Cubic spline with closest-point tracking.
    Curved(SplinePath),
}

fn chord_knots(w: &[Vec2]) -> Vec<f64> {
    let mut k = Vec::with_capacity(w.len());
    let mut s = 0.0;
    k.push(0.0);
    for p in w.windows(2) {
        s += (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]);
        k.push(s);
    }
    k
}

impl PathGeometry {
    /// Builds the path of a configuration.
    ///
    /// # Errors
    /// [`EnvError::Path`] for invalid waypoints, knots or scale.
    pub fn from_config(c: &PathConfig) -> Result<Self, EnvError> {
        let s = c.scale;
        let waypoints: Vec<Vec2> = match c.builtin {
            Some(BuiltinPath::Table2) => helmsman_path::THESIS_TABLE2.to_vec(),
            Some(BuiltinPath::Table3) => helmsman_path::THESIS_TABLE3_WAYPOINTS.to_vec(),
            None => c.waypoints.clone(),
        };
        let waypoints: Vec<Vec2> = waypoints.iter().map(|w| [w[0] * s, w[1] * s]).collect();
        match c.shape {
            PathShape::Straight => Ok(Self::Straight(
                WaypointPath::new(waypoints)?,
                c.acceptance_radius,
            )),
            PathShape::Curved => {
                let knots = match (&c.knots, c.builtin) {
                    (Some(k), _) => k.iter().map(|k| k * s).collect(),
                    (None, Some(BuiltinPath::Table3)) => helmsman_path::THESIS_TABLE3_KNOTS
                        .iter()
                        .map(|k| k * s)
                        .collect(),
                    (None, _) => chord_knots(&waypoints),
                };
                Ok(Self::Curved(SplinePath::new(knots, waypoints)?))
            }
        }
    }

    /// The path as a trait object.
    #[must_use]
    pub fn path(&self) -> &dyn Path {
        match self {
            Self::Straight(p, _) => p,
            Self::Curved(p) => p,
        }
    }

    /// The waypoints, NED, m.
    #[must_use]
    pub fn waypoints(&self) -> &[Vec2] {
        match self {
            Self::Straight(p, _) => p.waypoints(),
            Self::Curved(p) => p.waypoints(),
        }
    }

    /// The final waypoint, NED, m.
    #[must_use]
    pub fn end(&self) -> Vec2 {
        let w = self.waypoints();
        w[w.len() - 1]
    }
}

impl PathGeometry {
    /// A fresh tracker for this geometry: segment switching (with the configured
    /// acceptance circle, if any) for straight paths, warm-started projection for curved
    /// ones.
    ///
    /// # Errors
    /// [`EnvError::Path`] if the tracker rejects its options.
    pub fn tracker(&self) -> Result<PathTracker, EnvError> {
        Ok(match self {
            Self::Straight(p, radius) => PathTracker::waypoint(p.clone(), *radius)?,
            Self::Curved(p) => PathTracker::projection(p.clone(), ProjectionOptions::default())?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use helmsman_path::Tracker as _;

    /// An L-shaped path: 1 km north, then 1 km east.
    fn corner(radius: Option<f64>) -> PathTracker {
        let cfg = PathConfig {
            waypoints: vec![[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0]],
            acceptance_radius: radius,
            ..PathConfig::default()
        };
        PathGeometry::from_config(&cfg).unwrap().tracker().unwrap()
    }

    #[test]
    fn acceptance_circle_switches_before_the_normal_line() {
        // 150 m short of the corner, 20 m west of the first leg.
        let p = [850.0, -20.0];
        let mut plain = corner(None);
        let f = plain.update(p, [5.0, 0.0]).unwrap();
        // Still on leg 1: y_e is the 20 m to port of a northbound leg (negative: west).
        assert!((f.eps[1] + 20.0).abs() < 1e-9, "{:?}", f.eps);
        let mut early = corner(Some(200.0));
        let f = early.update(p, [5.0, 0.0]).unwrap();
        // Distance to the corner is hypot(150, 20) ≈ 151 m < 200 m: leg 2 (eastbound,
        // starting at the corner); the vessel is 150 m south of it: y_e = +150 m.
        assert!((f.eps[1] - 150.0).abs() < 1e-9, "{:?}", f.eps);
        assert!((f.gamma_p - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The path counts as finished within R of the final waypoint.
        let f = early.update([1000.0, 850.0], [0.0, 5.0]).unwrap();
        assert!(f.finished);
    }
}
