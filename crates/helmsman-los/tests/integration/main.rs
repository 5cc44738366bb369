//! Integration tests of `helmsman-los`, one binary (`autotests = false`).

mod currents;
mod harness;
mod mss_reference;
mod table2;
mod vessels;
