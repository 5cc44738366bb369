//! Integration tests of `helmsman-rl`, one module per subject (one test binary).

mod population;
mod trainer;
