//! Error type of the crate.

use helmsman_path::PathError;
use helmsman_vessel::VesselError;
use thiserror::Error;

/// Errors reported by identification, guidance and control.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LosError {
    /// An input quantity was NaN or infinite.
    #[error("non-finite {what} = {value}")]
    NonFinite {
        /// Name of the quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter is outside its valid range (e.g. λ ≤ 0, Δ ≤ 0, K = 0).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// A time series cannot be fitted (too short, unequal lengths, time not increasing,
    /// no excitation).
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// The Nomoto fit did not reach a usable optimum.
    #[error("Nomoto fit failed: {0}")]
    FitFailed(String),
    /// The vessel model or stepper failed.
    #[error("vessel: {0}")]
    Vessel(#[from] VesselError),
    /// The path tracker failed.
    #[error("path: {0}")]
    Path(#[from] PathError),
    /// A configuration could not be read or is invalid.
    #[error("configuration: {0}")]
    Config(String),
}

/// Returns `Err(NonFinite)` unless `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, LosError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LosError::NonFinite { what, value })
    }
}
