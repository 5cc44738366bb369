//! Path guidance geometry for marine vehicles (thesis §2.3.2).
//!
//! - [`Path`]: a planar curve p_d(ω) in NED over a path parameter ω, with p_d', p_d'',
//!   the path angle γ_p (eq. 2.53) and dγ_p/dω (eq. 2.54). Object safe.
//! - [`WaypointPath`]: straight segments between waypoints (eqs. 2.40–2.42),
//!   parameterised by arc length; [`WaypointPath::thesis_table2`].
//! - [`SplinePath`]: not-a-knot cubic spline through waypoints at given knots ω (scipy
//!   `CubicSpline` default); [`SplinePath::thesis_table3`].
//! - [`project_local`] / [`project_global`]: safeguarded Newton closest-point projection on
//!   f(ω) = |p − p_d(ω)|² (eqs. 2.48–2.50, with f'' derived directly).
//! - [`Tracker`] with [`WaypointTracker`], [`ProjectionTracker`] and the run-time choice
//!   [`PathTracker`]: turn a vessel position p and velocity ṗ into a [`PathFrame`]
//!   (ε = [x_e, y_e] eq. 2.56, ε̇ eq. 2.58, ω̇ eq. 2.52, γ̇_p eq. 2.55).
//!
//! Conventions (see `docs/conventions.md` of the workspace): NED, x north, y east, metres,
//! radians; γ_p clockwise from north; **y_e > 0 when the vessel is to starboard (right)
//! of the path direction**; x_e > 0 ahead along the path.
//!
//! ```
//! use helmsman_path::{Path, PathTracker, ProjectionOptions, SplinePath, Tracker, WaypointPath};
//!
//! // Straight-line benchmark path: a vessel 100 m east of the first waypoint.
//! let mut t = PathTracker::waypoint(WaypointPath::thesis_table2(), None)?;
//! let f = t.update([0.0, 700.0], [0.0, 0.0])?;
//! assert_eq!(f.segment, Some(0));
//! // The first segment heads south-west; a point east of its start lies to its left.
//! assert!(f.eps[1] < 0.0);
//!
//! // Curved benchmark path (Table 3), warm-started Newton projection.
//! let path = SplinePath::thesis_table3(1.0)?;
//! let on_path = path.position(1500.0);
//! let mut t = PathTracker::projection(path, ProjectionOptions::default())?;
//! let f = t.update(on_path, [0.0, 0.0])?;
//! assert!((f.omega - 1500.0).abs() < 1e-6);
//! assert!(f.eps[1].abs() < 1e-6);
//! # Ok::<(), helmsman_path::PathError>(())
//! ```

mod error;
mod frame;
#[cfg(feature = "nalgebra")]
pub mod interop;
mod path;
mod projection;
mod spline;
mod tracker;
mod waypoint;

pub use error::PathError;
pub use frame::{PathFrame, path_relative_velocity};
pub use helmsman_frames::Vec2;
pub use path::{Path, PathPoint};
pub use projection::{Projection, ProjectionOptions, project_global, project_local};
pub use spline::{SplinePath, THESIS_TABLE3_KNOTS, THESIS_TABLE3_WAYPOINTS};
pub use tracker::{PathTracker, ProjectionTracker, Tracker, WaypointTracker};
pub use waypoint::{Segment, THESIS_TABLE2, WaypointPath};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
