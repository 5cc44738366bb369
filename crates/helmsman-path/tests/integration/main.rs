//! The integration tests of `helmsman-path`, one binary: one module per
//! topic.

mod config;
mod errors;
mod properties;
mod spline_reference;
mod tracking;
