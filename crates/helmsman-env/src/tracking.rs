//! Path geometry of an environment and the tracking rule of each shape.
//!
//! - Straight paths ([`PathShape::Straight`]): [`helmsman_path::WaypointTracker`] without an
//!   acceptance circle: the error is taken relative to the active segment k (eq. 2.42),
//!   ε = R_p(γ_k)ᵀ (p − p_k), and the segment switches to k + 1 once x_e ≥ L_k (the vessel
//!   has passed the normal line through waypoint k + 1); γ̇_p = 0 on a segment.
//! - Curved paths ([`PathShape::Curved`]): [`helmsman_path::ProjectionTracker`]: the
//!   closest point p_d(ω*) (warm-started Newton, eqs. 2.48–2.50) gives
//!   ε = R_p(γ_p(ω*))ᵀ (p − p_d) (eq. 2.56), ω̇ from the optimality condition, γ̇_p (eq. 2.55)
//!   and ε̇ (eq. 2.58).

use helmsman_frames::Vec2;
use helmsman_path::{Path, PathError, PathTracker, ProjectionOptions, SplinePath, WaypointPath};

use crate::EnvError;
use crate::config::{BuiltinPath, PathConfig, PathShape};

/// The path of an environment: its geometry plus the tracking rule of its shape.
#[derive(Debug, Clone)]
pub enum PathGeometry {
    /// Straight segments with segment switching.
    Straight(WaypointPath),
    /// Cubic spline with closest-point tracking.
    Curved(SplinePath),
}

fn path_err(e: PathError) -> EnvError {
    EnvError::Config(format!("path: {e}"))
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
    /// [`EnvError::Config`] for invalid waypoints, knots or scale.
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
                WaypointPath::new(waypoints).map_err(path_err)?,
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
                Ok(Self::Curved(
                    SplinePath::new(knots, waypoints).map_err(path_err)?,
                ))
            }
        }
    }

    /// The path as a trait object.
    #[must_use]
    pub fn path(&self) -> &dyn Path {
        match self {
            Self::Straight(p) => p,
            Self::Curved(p) => p,
        }
    }

    /// The waypoints, NED, m.
    #[must_use]
    pub fn waypoints(&self) -> &[Vec2] {
        match self {
            Self::Straight(p) => p.waypoints(),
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
    /// A fresh tracker for this geometry: segment switching (no acceptance circle) for
    /// straight paths, warm-started projection for curved ones.
    ///
    /// # Errors
    /// [`EnvError::Config`] if the tracker rejects its options.
    pub fn tracker(&self) -> Result<PathTracker, EnvError> {
        match self {
            Self::Straight(p) => PathTracker::waypoint(p.clone(), None).map_err(path_err),
            Self::Curved(p) => {
                PathTracker::projection(p.clone(), ProjectionOptions::default()).map_err(path_err)
            }
        }
    }
}
