//! The integration tests of `helmsman-env`, one binary: `common` holds the
//! scripted test vessel, the others one topic each.

mod batch;
mod eval_batch;
mod common;
mod episodes;
mod observations;
mod residual;
