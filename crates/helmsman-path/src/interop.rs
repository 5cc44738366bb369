//! [`nalgebra`] views of path quantities (default feature `nalgebra`).
//!
//! Positions and velocities are plain `[f64; 2]` ([`crate::Vec2`]), which `nalgebra`
//! converts to and from `Vector2<f64>` with `From`/`Into`, so a tracker takes and gives
//! `nalgebra` vectors directly:
//!
//! ```
//! use helmsman_path::{PathTracker, Tracker, WaypointPath};
//! use nalgebra::{Point2, Vector2};
//!
//! // A northbound line; a vessel 5 m east of it (to starboard), heading north at 3 m/s.
//! let line = WaypointPath::new(vec![[0.0, 0.0], [1000.0, 0.0]])?;
//! let mut t = PathTracker::waypoint(line, None)?;
//! let (p, v) = (Vector2::new(200.0, 5.0), Vector2::new(3.0, 0.0));
//! let f = t.update(p.into(), v.into())?;
//! assert_eq!(f.error_vector(), Vector2::new(200.0, 5.0)); // (x_e, y_e)
//! // The path-frame isometry maps path coordinates back to NED.
//! let back = f.path_isometry() * Point2::from(f.error_vector());
//! assert!((back.coords - p).norm() < 1e-12);
//! # Ok::<(), helmsman_path::PathError>(())
//! ```

use nalgebra::{Isometry2, Rotation2, Vector2};

use crate::{PathFrame, PathPoint};

impl PathFrame {
    /// ε = (x_e, y_e), m.
    #[must_use]
    pub fn error_vector(&self) -> Vector2<f64> {
        Vector2::from(self.eps)
    }

    /// ε̇ = (ẋ_e, ẏ_e), m/s.
    #[must_use]
    pub fn error_rate_vector(&self) -> Vector2<f64> {
        Vector2::from(self.eps_dot)
    }

    /// R_p(γ_p): the rotation from path-frame to NED coordinates (ε = R_pᵀ (p − p_d)).
    #[must_use]
    pub fn path_rotation(&self) -> Rotation2<f64> {
        Rotation2::new(self.gamma_p)
    }

    /// The path frame as an isometry from path-frame coordinates to NED: origin p_d,
    /// x axis along γ_p.
    #[must_use]
    pub fn path_isometry(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::from(self.p_d), self.gamma_p)
    }
}

impl PathPoint {
    /// p_d(ω) in NED, m.
    #[must_use]
    pub fn position_vector(&self) -> Vector2<f64> {
        Vector2::from(self.position)
    }

    /// The unit tangent (cos γ_p, sin γ_p) in NED; zero where the tangent vanishes.
    #[must_use]
    pub fn unit_tangent(&self) -> Vector2<f64> {
        let d1 = Vector2::from(self.d1);
        let n = d1.norm();
        if n > 0.0 { d1 / n } else { Vector2::zeros() }
    }
}
