//! The integration tests of `helmsman-env`, one binary: `common` holds the
//! scripted test vessel, the others one topic each.

mod batch;
mod common;
mod episodes;
mod eval_batch;
mod observations;
mod residual;
