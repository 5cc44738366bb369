//! Integration tests of `helmsman-ddpg`, one module per subject (one test binary).

mod checkpoint;
mod libtorch_smoke;
mod lqr;
mod population;
mod update;
