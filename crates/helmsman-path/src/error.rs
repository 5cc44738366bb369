//! Error type of the crate.

use thiserror::Error;

/// Everything that can go wrong when building a path or tracking a vessel along it.
///
/// Every constructor and tracker update validates its input and returns one of these
/// instead of panicking or passing a NaN on.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PathError {
    /// A path needs at least two waypoints.
    #[error("a path needs at least 2 waypoints, got {got}")]
    TooFewWaypoints {
        /// Number of waypoints given.
        got: usize,
    },
    /// Waypoint `index` coincides with waypoint `index − 1` (closer than 1e-9 m).
    #[error("waypoint {index} repeats waypoint {prev}", prev = index - 1)]
    RepeatedWaypoint {
        /// Index of the second of the two coinciding waypoints.
        index: usize,
    },
    /// Knot `index` is not strictly greater than knot `index − 1`.
    #[error("path-parameter knots must increase strictly: knot {index} ({value}) <= knot {prev} ({prev_value})", prev = index - 1)]
    NonIncreasingKnots {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
        /// The value of the knot before it.
        prev_value: f64,
    },
    /// The number of knots differs from the number of waypoints.
    #[error("{knots} knots given for {waypoints} waypoints")]
    LengthMismatch {
        /// Number of knots.
        knots: usize,
        /// Number of waypoints.
        waypoints: usize,
    },
    /// A waypoint or knot is NaN or infinite.
    #[error("{what} {index} is not finite")]
    NonFiniteData {
        /// Which list the value is in (`"waypoint"` or `"knot"`).
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// A tracker input (vessel position or velocity) is NaN or infinite.
    #[error("{what} is not finite: [{}, {}]", value[0], value[1])]
    NonFiniteInput {
        /// Which input (`"position"` or `"velocity"`).
        what: &'static str,
        /// The value received.
        value: [f64; 2],
    },
    /// An option or scale factor is out of its valid range.
    #[error("invalid {name}: {value} ({reason})")]
    InvalidOption {
        /// Name of the option.
        name: &'static str,
        /// The value received.
        value: f64,
        /// What is required of it.
        reason: &'static str,
    },
    /// The path tangent p_d'(ω) vanishes, so γ_p and ω̇ are undefined there.
    #[error("path tangent vanishes at omega = {omega}; path angle undefined")]
    DegenerateTangent {
        /// Path parameter where it happened.
        omega: f64,
    },
    /// A computed quantity overflowed to a non-finite value (inputs of absurd magnitude).
    #[error("numerical overflow while computing {what}")]
    Numerical {
        /// Which quantity.
        what: &'static str,
    },
}
