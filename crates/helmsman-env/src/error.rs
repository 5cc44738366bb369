//! Error types of the crate.

use std::path::PathBuf;

use helmsman_path::PathError;
use helmsman_vessel::VesselError;
use thiserror::Error;

use crate::TerminationReason;

/// Errors raised by environments, their configuration and the evaluation harness.
///
/// Each message includes its cause's, and the cause is also the error's
/// [`source`](std::error::Error::source).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EnvError {
    /// The action had the wrong length.
    #[error("action has {got} components, expected {expected}")]
    ActionDimension {
        /// Length received.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// An action component was NaN or infinite.
    #[error("non-finite action[{index}] = {value}")]
    NonFiniteAction {
        /// Component index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("step called on an episode that is not running; call reset first")]
    NotRunning,
    /// A configuration value is invalid.
    #[error("invalid configuration: {0}")]
    Config(#[from] ConfigError),
    /// A TOML document could not be parsed (syntax, unknown key, wrong type).
    #[error("invalid {what} TOML: {source}")]
    Parse {
        /// What the document describes (`"environment"`, `"scenario"`).
        what: &'static str,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// A configuration could not be written as TOML.
    #[error("could not write the configuration as TOML: {0}")]
    Serialize(#[from] toml::ser::Error),
    /// A configuration file could not be read.
    #[error("could not read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A configuration file was read but is invalid.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong with its content.
        #[source]
        source: Box<EnvError>,
    },
    /// The configured path cannot be built or tracked.
    #[error("path: {0}")]
    Path(#[from] PathError),
    /// The vessel model failed outside an episode (while probing its rudder).
    #[error("vessel {model}: {source}")]
    Vessel {
        /// Model name.
        model: &'static str,
        /// The model's error.
        #[source]
        source: VesselError,
    },
    /// The vessel model's rudder limit is not finite and > 0.
    #[error("vessel {model} has rudder limit {rudder_limit} rad; it must be finite and > 0")]
    RudderLimit {
        /// Model name.
        model: &'static str,
        /// The model's rudder limit, rad.
        rudder_limit: f64,
    },
    /// The vessel model's rudder does not turn it.
    #[error(
        "vessel {model}: the rudder does not turn the ship (rudder limit {rudder_limit} rad, \
         yaw rates {yaw_rates:?} rad/s after ±10 % of it for 20 s)"
    )]
    RudderIneffective {
        /// Model name.
        model: &'static str,
        /// The model's rudder limit, rad.
        rudder_limit: f64,
        /// Yaw rates after +10 % and −10 % of the limit, rad/s.
        yaw_rates: [f64; 2],
    },
    /// The model's cruise state or input has the wrong length.
    #[error(
        "vessel {model}: cruise state/input have lengths {state}/{input}, \
         expected {state_dim}/{input_dim}"
    )]
    CruiseDimension {
        /// Model name.
        model: &'static str,
        /// Length of the cruise state.
        state: usize,
        /// Length of the cruise input.
        input: usize,
        /// The model's state dimension.
        state_dim: usize,
        /// The model's input dimension.
        input_dim: usize,
    },
    /// The start state of an episode cannot be evaluated or tracked.
    #[error("initial state is invalid: {reason}")]
    InitialState {
        /// Why.
        reason: TerminationReason,
    },
    /// The base controller of a residual environment returned an unusable action.
    #[error(
        "the residual base controller returned {got} action component(s), the first {value}; expected one finite value"
    )]
    BaseAction {
        /// Number of components it returned.
        got: usize,
        /// Its first component (NaN when there was none).
        value: f64,
    },
}

/// A configuration value outside its allowed range, or keys that contradict each other.
/// Every variant names the key (`section.key`, as in the TOML).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A number outside its allowed range (NaN and infinities included).
    #[error("{field} = {value} is outside its allowed range: {allowed}")]
    OutOfRange {
        /// The key.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words with units.
        allowed: &'static str,
    },
    /// A count outside its allowed range.
    #[error("{field} = {value} is outside its allowed range: {allowed}")]
    Count {
        /// The key.
        field: &'static str,
        /// The count given.
        value: usize,
        /// The allowed range.
        allowed: &'static str,
    },
    /// An interval `[lo, hi]` that is not finite, not ordered or outside its bounds.
    #[error("{field} = [{lo}, {hi}] is not allowed: {allowed}")]
    Interval {
        /// The key.
        field: &'static str,
        /// Lower end given.
        lo: f64,
        /// Upper end given.
        hi: f64,
        /// What is required.
        allowed: &'static str,
    },
    /// A key that does not apply with the others.
    #[error("{field}: {reason}")]
    Conflict {
        /// The key.
        field: &'static str,
        /// Why it does not apply.
        reason: &'static str,
    },
}

impl ConfigError {
    /// `Ok` if `value` is finite and > 0, else [`ConfigError::OutOfRange`].
    pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), Self> {
        Self::check(
            field,
            value,
            value.is_finite() && value > 0.0,
            "finite and > 0",
        )
    }

    /// `Ok` if `value` is finite and ≥ 0, else [`ConfigError::OutOfRange`].
    pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), Self> {
        Self::check(
            field,
            value,
            value.is_finite() && value >= 0.0,
            "finite and >= 0",
        )
    }

    /// `Ok` if `ok`, else [`ConfigError::OutOfRange`] with `allowed`.
    pub(crate) fn check(
        field: &'static str,
        value: f64,
        ok: bool,
        allowed: &'static str,
    ) -> Result<(), Self> {
        if ok {
            Ok(())
        } else {
            Err(Self::OutOfRange {
                field,
                value,
                allowed,
            })
        }
    }
}
