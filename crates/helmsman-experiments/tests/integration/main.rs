//! The integration tests of `helmsman-experiments`, in one test binary.

mod cli_train;
mod quick_experiment;
