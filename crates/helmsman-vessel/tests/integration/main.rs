//! The integration tests of `helmsman-vessel`, one binary: one module per
//! topic (properties, maneuvers, model guards, agreement with MSS).

mod actuator;
mod batch;
mod invariants;
mod maneuvers;
mod models;
mod reference;
