//! The packaging stage of `cargo xtask test`: every publishable crate must package on
//! its own, as it would be uploaded, so that its manifest, README and sources stand
//! without the repository around them.
//!
//! `cargo package` of several workspace crates at once resolves the unpublished
//! siblings from the packages it has just built (a local registry under
//! `target/package/`), so crates that depend on each other package together.
//!
//! Two steps, kept cheap:
//! - the libtorch-free library crates ([`VERIFIED`]) are packaged **with** the
//!   verification build (each `.crate` unpacked and compiled alone, which catches a file
//!   the package leaves out, e.g. an `include_str!` of a path outside the crate). The
//!   verification reuses `target/package/` between runs, so after the first run it
//!   compiles only what changed;
//! - the crates that link libtorch ([`UNVERIFIED`]) are packaged without it: a
//!   verification build of `tch` would compile libtorch's C++ bindings once more. Their
//!   sources are compiled by the workspace build of the steps before.

use anyhow::Result;
use std::path::Path;
use std::process::{Command, ExitCode};

/// The library crates packaged and verified.
pub const VERIFIED: &[&str] = &[
    "helmsman-frames",
    "helmsman-vessel",
    "helmsman-path",
    "helmsman-los",
    "helmsman-env",
    "helmsman-rl",
    "helmsman-ars",
    "helmsman-plot",
];

/// The crates that link libtorch, packaged without the verification build (they need
/// the verified crates as their local siblings, so those are packaged with them).
pub const UNVERIFIED: &[&str] = &["helmsman-ddpg", "helmsman-experiments"];

fn package(root: &Path, crates: &[&str], verify: bool) -> Command {
    let mut c = Command::new(super::cargo_bin());
    c.current_dir(root)
        .args(["package", "--quiet", "--allow-dirty"]);
    if !verify {
        c.arg("--no-verify");
    }
    for name in crates {
        c.args(["--package", name]);
    }
    c
}

/// Runs both steps; stops at the first failure.
pub fn check(root: &Path) -> Result<ExitCode> {
    super::step(&format!(
        "cargo package (verified): {}",
        VERIFIED.join(", ")
    ));
    let code = super::status(package(root, VERIFIED, true))?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: a library crate does not package on its own (see above)");
        return Ok(code);
    }
    super::step(&format!(
        "cargo package --no-verify: {} (with their siblings)",
        UNVERIFIED.join(", ")
    ));
    let all: Vec<&str> = VERIFIED.iter().chain(UNVERIFIED).copied().collect();
    let code = super::status(package(root, &all, false))?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: a crate that links libtorch does not package (see above)");
    }
    Ok(code)
}
