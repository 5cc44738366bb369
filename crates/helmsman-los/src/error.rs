//! Error type of the crate.

use thiserror::Error;

/// Errors reported by identification, guidance and control.
///
/// Every variant names the offending quantity; none is a bare message.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LosError {
    /// An input quantity was NaN or infinite.
    #[error("non-finite {what} = {value}")]
    NonFinite {
        /// Name of the quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter is outside its allowed range (e.g. λ ≤ 0, Δ ≤ 0, K = 0).
    #[error("{name} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        /// Name of the parameter (as in the configuration file where it has a key).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words with units (e.g. "> 0 rad/s").
        allowed: &'static str,
    },
    /// The time and yaw-rate series of a step response differ in length.
    #[error("time has {time} samples but yaw_rate has {yaw_rate}")]
    LengthMismatch {
        /// Samples of the time series.
        time: usize,
        /// Samples of the yaw-rate series.
        yaw_rate: usize,
    },
    /// A step response is too short to fit.
    #[error("need at least {needed} samples, got {got}")]
    TooFewSamples {
        /// Samples given.
        got: usize,
        /// Samples needed.
        needed: usize,
    },
    /// Sample times do not increase strictly.
    #[error("sample times must increase strictly, but time[{index}] = {value} s does not")]
    TimeNotIncreasing {
        /// Index of the first sample that is not later than its predecessor.
        index: usize,
        /// Its time, s.
        value: f64,
    },
    /// The yaw rate of a step response never changes: nothing to fit.
    #[error("the yaw rate never leaves its first value {r0} rad/s: no step response to fit")]
    NoExcitation {
        /// The constant yaw rate, rad/s.
        r0: f64,
    },
    /// The Nomoto fit ended at parameters that are not a model.
    #[error("Nomoto fit ended at K = {k} 1/s, T = {t} s (sum of squared residuals {ssr})")]
    FitFailed {
        /// Gain reached, 1/s.
        k: f64,
        /// Time constant reached, s.
        t: f64,
        /// Sum of squared residuals there, (rad/s)².
        ssr: f64,
    },
    /// A vessel name that has no tuning table.
    #[error("unknown vessel `{name}` (known: mariner, tanker, container)")]
    UnknownVessel {
        /// The name asked for.
        name: String,
    },
    /// One vessel's table of a configuration is invalid.
    #[error("[{vessel}] table of the LOS configuration")]
    InvalidVesselConfig {
        /// The vessel table (`mariner`, `tanker`, `container`).
        vessel: &'static str,
        /// What is wrong in it.
        #[source]
        source: Box<LosError>,
    },
    /// A configuration file could not be read.
    #[error("cannot read {path}")]
    ConfigRead {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A configuration document is not valid TOML of the expected layout.
    #[error("LOS configuration does not parse")]
    ConfigParse(#[from] toml::de::Error),
}

/// Returns `Err(NonFinite)` unless `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, LosError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LosError::NonFinite { what, value })
    }
}

/// Returns `Err(OutOfRange)` unless `value` is finite and > 0.
pub(crate) fn positive(
    name: &'static str,
    value: f64,
    allowed: &'static str,
) -> Result<f64, LosError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(LosError::OutOfRange {
            name,
            value,
            allowed,
        })
    }
}
