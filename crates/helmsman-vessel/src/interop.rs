//! [`nalgebra`] conversions (default feature `nalgebra`): a [`Pose`] is η = (x, y, ψ)
//! or the body-to-NED `Isometry2`, a [`BodyVelocity`] is ν = (u, v, r).
//!
//! ```
//! use helmsman_vessel::{BodyVelocity, Mariner, Pose, VesselModel};
//! use nalgebra::{Isometry2, Point2, Vector3};
//!
//! let ship = Mariner::new();
//! let x = ship.cruise_state();
//! let nu: Vector3<f64> = ship.velocity(&x).into(); // (u, v, r)
//! assert_eq!(nu, Vector3::new(Mariner::NOMINAL_SPEED, 0.0, 0.0));
//! // The bow, 80 m ahead of a ship at (100 m N, 50 m E) heading east, in NED.
//! let pose = Pose { north: 100.0, east: 50.0, psi: std::f64::consts::FRAC_PI_2 };
//! let iso: Isometry2<f64> = pose.into();
//! let bow = iso * Point2::new(80.0, 0.0);
//! assert!((bow.x - 100.0).abs() < 1e-12 && (bow.y - 130.0).abs() < 1e-12);
//! assert_eq!(BodyVelocity::from(nu), ship.velocity(&x));
//! ```

use nalgebra::{Isometry2, Vector2, Vector3};

use crate::{BodyVelocity, Current, Pose};

impl From<Pose> for Vector3<f64> {
    /// η = (north, east, ψ).
    fn from(p: Pose) -> Self {
        Vector3::new(p.north, p.east, p.psi)
    }
}

impl From<Vector3<f64>> for Pose {
    /// From η = (north, east, ψ).
    fn from(v: Vector3<f64>) -> Self {
        Pose {
            north: v.x,
            east: v.y,
            psi: v.z,
        }
    }
}

impl From<Pose> for Isometry2<f64> {
    /// The map from body coordinates (forward, starboard) to NED.
    fn from(p: Pose) -> Self {
        Isometry2::new(Vector2::new(p.north, p.east), p.psi)
    }
}

impl From<Isometry2<f64>> for Pose {
    /// From a body-to-NED isometry; ψ in (−π, π].
    fn from(iso: Isometry2<f64>) -> Self {
        let t = iso.translation.vector;
        Pose {
            north: t.x,
            east: t.y,
            psi: helmsman_frames::wrap_to_pi(iso.rotation.angle()),
        }
    }
}

impl From<BodyVelocity> for Vector3<f64> {
    /// ν = (u, v, r).
    fn from(nu: BodyVelocity) -> Self {
        Vector3::new(nu.u, nu.v, nu.r)
    }
}

impl From<Vector3<f64>> for BodyVelocity {
    /// From ν = (u, v, r).
    fn from(v: Vector3<f64>) -> Self {
        BodyVelocity {
            u: v.x,
            v: v.y,
            r: v.z,
        }
    }
}

impl Current {
    /// The current's velocity in NED, (north, east) in m/s, as a `Vector2`.
    #[must_use]
    pub fn ned_vector(&self) -> Vector2<f64> {
        Vector2::from(self.ned())
    }
}
