//! Subcommands of the `helmsman` binary. Each module exposes
//! `pub fn run(args: Vec<std::ffi::OsString>) -> anyhow::Result<()>`.

pub mod evaluate;
pub mod maneuver;
pub mod nomoto;
pub mod train;
