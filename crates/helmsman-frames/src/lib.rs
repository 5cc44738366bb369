//! Frame and angle helpers shared by the Helmsman crates.
//!
//! Conventions (see `docs/conventions.md` in the workspace):
//! - NED: x points north, y points east, heading ψ is measured from north
//!   towards east (clockwise seen from above). Angles are in radians.
//! - Body frame: x forward (surge u), y starboard (sway v), yaw rate r positive
//!   when turning to starboard.
//! - Path frame at a point of a path with path angle γ_p: x along the path
//!   (along-track error x_e), y to the right of the path direction
//!   (cross-track error y_e, positive when the vessel is to starboard of the path).
//!
//! ```
//! use helmsman_frames::{wrap_to_pi, body_to_ned, ned_to_path};
//! use std::f64::consts::PI;
//!
//! assert!((wrap_to_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
//! // Sailing east (ψ = 90°) at 1 m/s forward moves the vessel east.
//! let v = body_to_ned(PI / 2.0, [1.0, 0.0]);
//! assert!(v[0].abs() < 1e-12 && (v[1] - 1.0).abs() < 1e-12);
//! // A point 5 m east of a northbound path lies 5 m to its right (y_e = +5).
//! let e = ned_to_path(0.0, [0.0, 5.0]);
//! assert!((e[1] - 5.0).abs() < 1e-12);
//! ```

use std::f64::consts::{PI, TAU};

/// A planar vector in NED (north, east) or in a body/path frame, metres or m/s.
pub type Vec2 = [f64; 2];

/// Wraps an angle to the half-open interval (−π, π].
///
/// Non-finite input is returned unchanged (NaN stays NaN) so callers can detect it.
#[must_use]
pub fn wrap_to_pi(angle: f64) -> f64 {
    if !angle.is_finite() {
        return angle;
    }
    let mut a = angle.rem_euclid(TAU); // [0, 2π)
    if a > PI {
        a -= TAU;
    }
    a
}

/// Wraps an angle to [0, 2π).
#[must_use]
pub fn wrap_to_2pi(angle: f64) -> f64 {
    if !angle.is_finite() {
        return angle;
    }
    let a = angle.rem_euclid(TAU);
    // rem_euclid can return exactly TAU for tiny negative inputs due to rounding.
    if a >= TAU { 0.0 } else { a }
}

/// Smallest signed difference `a − b`, wrapped to (−π, π].
#[must_use]
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_to_pi(a - b)
}

/// Rotates a body-frame planar vector into NED: `R(ψ)·v` (eq. 2.26 of the thesis).
#[must_use]
pub fn body_to_ned(psi: f64, v: Vec2) -> Vec2 {
    let (s, c) = psi.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// Rotates a NED planar vector into the body frame: `R(ψ)ᵀ·v`.
#[must_use]
pub fn ned_to_body(psi: f64, v: Vec2) -> Vec2 {
    let (s, c) = psi.sin_cos();
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// Expresses a NED vector in a path-tangential frame rotated by `gamma`:
/// `R(γ)ᵀ·v`. Applied to `p − p_d` it gives `[x_e, y_e]` (eq. 2.56).
#[must_use]
pub fn ned_to_path(gamma: f64, v: Vec2) -> Vec2 {
    ned_to_body(gamma, v)
}

/// Degrees to radians (for CLI and plot edges only; the code works in radians).
#[must_use]
pub fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Euclidean norm of a planar vector.
#[must_use]
pub fn norm(v: Vec2) -> f64 {
    v[0].hypot(v[1])
}

/// [`nalgebra`] interop (default feature `nalgebra`).
///
/// [`Vec2`] is a plain `[f64; 2]`, which `nalgebra` converts to and from
/// `Vector2<f64>` with `From`/`Into`; these functions give the rotations and poses of
/// this crate's conventions as `nalgebra` types.
///
/// ```
/// use helmsman_frames::{body_to_ned, na};
/// use nalgebra::Vector2;
///
/// let psi = 0.3;
/// let v_body = Vector2::new(5.0, -1.0);
/// // R(ψ) as a `Rotation2` agrees with `body_to_ned` on arrays.
/// let v_ned: Vector2<f64> = body_to_ned(psi, v_body.into()).into();
/// assert!((na::body_to_ned_rotation(psi) * v_body - v_ned).norm() < 1e-12);
/// // A pose as an `Isometry2`: body point (10, 0) of a ship at (100, 50) heading east.
/// let iso = na::pose_isometry(100.0, 50.0, std::f64::consts::FRAC_PI_2);
/// let p = iso * nalgebra::Point2::new(10.0, 0.0);
/// assert!((p.x - 100.0).abs() < 1e-12 && (p.y - 60.0).abs() < 1e-12);
/// ```
#[cfg(feature = "nalgebra")]
pub mod na {
    use nalgebra::{Isometry2, Rotation2, Vector2};

    /// The rotation R(ψ) from the body frame to NED (as [`crate::body_to_ned`]).
    #[must_use]
    pub fn body_to_ned_rotation(psi: f64) -> Rotation2<f64> {
        Rotation2::new(psi)
    }

    /// The rotation R(γ)ᵀ from NED to a path frame of angle `gamma` (as
    /// [`crate::ned_to_path`]).
    #[must_use]
    pub fn ned_to_path_rotation(gamma: f64) -> Rotation2<f64> {
        Rotation2::new(gamma).inverse()
    }

    /// The planar pose (north, east in m, heading ψ in rad) as the isometry that maps
    /// body coordinates to NED.
    #[must_use]
    pub fn pose_isometry(north: f64, east: f64, psi: f64) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(north, east), psi)
    }

    /// North, east (m) and heading ψ wrapped to (−π, π] (rad) of an isometry from body
    /// coordinates to NED.
    #[must_use]
    pub fn isometry_pose(iso: &Isometry2<f64>) -> (f64, f64, f64) {
        let t = iso.translation.vector;
        (t.x, t.y, crate::wrap_to_pi(iso.rotation.angle()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wrap_edges() {
        assert_eq!(wrap_to_pi(PI), PI);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert!((wrap_to_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!(wrap_to_pi(f64::NAN).is_nan());
        assert_eq!(wrap_to_2pi(-1e-300), 0.0);
    }

    #[test]
    fn short_way_round() {
        // Heading 170°, desired −170°: the short way is +20°.
        let d = angle_diff(deg(-170.0), deg(170.0));
        assert!((d - deg(20.0)).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn wrap_is_in_range_and_congruent(a in -1e4f64..1e4) {
            let w = wrap_to_pi(a);
            prop_assert!(w > -PI && w <= PI);
            let k = ((a - w) / TAU).round();
            prop_assert!((a - w - k * TAU).abs() < 1e-9);
        }

        #[test]
        fn rotations_are_inverse(psi in -10.0f64..10.0, x in -1e3f64..1e3, y in -1e3f64..1e3) {
            let b = ned_to_body(psi, body_to_ned(psi, [x, y]));
            prop_assert!((b[0] - x).abs() < 1e-9 && (b[1] - y).abs() < 1e-9);
            prop_assert!((norm(body_to_ned(psi, [x, y])) - norm([x, y])).abs() < 1e-9);
        }

        #[cfg(feature = "nalgebra")]
        #[test]
        fn nalgebra_rotations_match_the_array_functions(
            psi in -10.0f64..10.0, x in -1e3f64..1e3, y in -1e3f64..1e3,
        ) {
            use ::nalgebra::Vector2;
            let v = Vector2::new(x, y);
            let a: Vector2<f64> = body_to_ned(psi, [x, y]).into();
            let b = crate::na::body_to_ned_rotation(psi) * v;
            prop_assert!((a - b).norm() < 1e-9);
            let p: Vector2<f64> = ned_to_path(psi, [x, y]).into();
            let q = crate::na::ned_to_path_rotation(psi) * v;
            prop_assert!((p - q).norm() < 1e-9);
            let iso = crate::na::pose_isometry(x, y, psi);
            let (n, e, h) = crate::na::isometry_pose(&iso);
            prop_assert!((n - x).abs() < 1e-12 && (e - y).abs() < 1e-12);
            prop_assert!(angle_diff(h, psi).abs() < 1e-9);
        }
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
