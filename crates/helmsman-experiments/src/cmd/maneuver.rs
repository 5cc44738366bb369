//! `helmsman maneuver` (in progress).

use std::ffi::OsString;

/// Runs the subcommand with its arguments (after the subcommand name).
pub fn run(_args: Vec<OsString>) -> anyhow::Result<()> {
    anyhow::bail!("`helmsman maneuver` is not implemented yet")
}
