//! Errors of the bindings and their Python exception classes.
//!
//! Every Rust error reaches Python as an exception carrying the Rust message:
//! [`ConfigError`] (a `ValueError`) for a bad configuration field or argument (and for
//! a size whose memory would exceed the limit of [`helmsman_env::memory`]),
//! [`ActionError`] (a `ValueError`) for an action of the wrong shape or with a NaN or
//! infinite component, [`EpisodeError`] (a `RuntimeError`) for stepping an episode that
//! is not running, and [`HelmsmanError`] (a `RuntimeError`) for the rest.

use helmsman_env::EnvError;
use helmsman_los::LosError;
use helmsman_vessel::VesselError;
use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use thiserror::Error;

pyo3::create_exception!(
    _core,
    HelmsmanError,
    PyRuntimeError,
    "An error of the Rust core that is neither a configuration nor an action error."
);
pyo3::create_exception!(
    _core,
    ConfigError,
    PyValueError,
    "A bad configuration field, keyword or option; the message names it and its allowed values."
);
pyo3::create_exception!(
    _core,
    ActionError,
    PyValueError,
    "An action of the wrong shape or with a NaN or infinite component."
);
pyo3::create_exception!(
    _core,
    EpisodeError,
    PyRuntimeError,
    "`step` on an episode that is not running (call `reset` first)."
);

/// Errors raised by the bindings before or around the Rust core.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BindError {
    /// A keyword argument took a value outside its allowed set.
    #[error("{field} = {value:?} is not allowed; expected one of {allowed}")]
    Choice {
        /// The keyword or option.
        field: &'static str,
        /// The value received.
        value: String,
        /// The allowed values.
        allowed: &'static str,
    },
    /// A numeric argument was out of its range.
    #[error("{field} = {value} is out of range; expected {allowed}")]
    Range {
        /// The keyword or option.
        field: &'static str,
        /// The value received.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// An array had the wrong shape.
    #[error("{what} has shape {got:?}, expected {expected}")]
    Shape {
        /// Which array (`"actions"`, `"seeds"`, ...).
        what: &'static str,
        /// Its shape.
        got: Vec<usize>,
        /// The shape expected.
        expected: String,
    },
    /// An action component was NaN or infinite.
    #[error("non-finite action {value} for sub-environment {env}")]
    NonFiniteAction {
        /// Index of the sub-environment.
        env: usize,
        /// The offending value.
        value: f64,
    },
    /// The environment rejected a configuration, action or call.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The LOS autopilot could not be built or evaluated.
    #[error(transparent)]
    Los(#[from] LosError),
    /// A vessel model could not be evaluated.
    #[error(transparent)]
    Vessel(#[from] VesselError),
    /// `LosAutopilot.act` was given the info of another vessel than its own.
    #[error(
        "info[\"vessel\"] = {info:?}: this LosAutopilot was built for {autopilot:?} (its \
         tuning and Nomoto model are that vessel's); build LosAutopilot({info:?}) for this \
         environment"
    )]
    VesselMismatch {
        /// The vessel the autopilot was built for.
        autopilot: String,
        /// The vessel the info is of.
        info: String,
    },
    /// A frame could not be drawn.
    #[error("render: {message}")]
    Render {
        /// What the bitmap backend reported.
        message: String,
    },
    /// The environments asked for would take more memory than the limit allows
    /// ([`helmsman_env::memory`]); nothing was allocated.
    #[error(transparent)]
    Memory(#[from] helmsman_env::memory::MemoryError),
    /// A vector sub-environment failed.
    #[error("sub-environment {env}: {source}")]
    SubEnv {
        /// Index of the sub-environment.
        env: usize,
        /// The error.
        #[source]
        source: EnvError,
    },
}

fn env_error(e: &EnvError, msg: String) -> PyErr {
    match e {
        EnvError::ActionDimension { .. } | EnvError::NonFiniteAction { .. } => {
            ActionError::new_err(msg)
        }
        EnvError::NotRunning => EpisodeError::new_err(msg),
        EnvError::Config(_) | EnvError::Parse { .. } | EnvError::File { .. } => {
            ConfigError::new_err(msg)
        }
        _ => HelmsmanError::new_err(msg),
    }
}

impl From<BindError> for PyErr {
    fn from(e: BindError) -> Self {
        let msg = e.to_string();
        match &e {
            BindError::Choice { .. }
            | BindError::Range { .. }
            | BindError::Memory(_)
            | BindError::VesselMismatch { .. } => ConfigError::new_err(msg),
            BindError::Shape { .. } | BindError::NonFiniteAction { .. } => {
                ActionError::new_err(msg)
            }
            BindError::Env(inner) | BindError::SubEnv { source: inner, .. } => {
                env_error(inner, msg)
            }
            BindError::Los(
                LosError::OutOfRange { .. }
                | LosError::UnknownVessel { .. }
                | LosError::InvalidVesselConfig { .. }
                | LosError::ConfigRead { .. }
                | LosError::ConfigParse(_),
            ) => ConfigError::new_err(msg),
            BindError::Vessel(VesselError::Dimension { .. } | VesselError::NonFinite { .. }) => {
                ActionError::new_err(msg)
            }
            _ => HelmsmanError::new_err(msg),
        }
    }
}

/// Result of the bindings.
pub type BindResult<T> = Result<T, BindError>;
