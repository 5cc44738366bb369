//! The integration tests of `helmsman-experiments`, in one test binary.

mod ars_training;
mod cli_fidelity;
mod cli_outputs;
mod cli_train;
mod cli_tune_los;
mod files;
mod population_training;
mod study;
