//! The packaging stage of `cargo xtask test`: every publishable crate must package on
//! its own, as it would be uploaded, so that its manifest, README and sources stand
//! without the repository around them.
//!
//! `cargo package` of several workspace crates at once resolves the unpublished
//! siblings from the packages it has just built (a local registry under
//! `target/package/`), so crates that depend on each other package together.
//!
//! Every crate is packaged **with** the verification build (each `.crate` unpacked and
//! compiled alone, which catches a file the package leaves out, e.g. an `include_str!`
//! of a path outside the crate), with `--no-default-features`: the crates that link
//! libtorch (`helmsman-ddpg`'s `torch`, `helmsman-experiments`' `ddpg`) are then verified
//! in their build without it, so the verification never compiles libtorch's C++
//! bindings again; their full build is compiled by the workspace build of the steps
//! before. The verification reuses `target/package/` between runs, so after the first
//! run it compiles only what changed.

use anyhow::Result;
use std::path::Path;
use std::process::ExitCode;

/// The crates packaged and verified: every crate of the workspace but the Python
/// bindings (built by maturin) and xtask.
pub const CRATES: &[&str] = &[
    "helmsman-frames",
    "helmsman-vessel",
    "helmsman-path",
    "helmsman-los",
    "helmsman-env",
    "helmsman-rl",
    "helmsman-ars",
    "helmsman-plot",
    "helmsman-ddpg",
    "helmsman-experiments",
];

/// Packages and verifies [`CRATES`] together (unpublished siblings resolve from the
/// packages just built), without default features.
pub fn check(root: &Path) -> Result<ExitCode> {
    super::step(&format!(
        "cargo package --no-default-features (verified): {}",
        CRATES.join(", ")
    ));
    let mut c = super::cargo_plain(root);
    c.args([
        "package",
        "--quiet",
        "--allow-dirty",
        "--no-default-features",
    ]);
    for name in CRATES {
        c.args(["--package", name]);
    }
    let code = super::status(c)?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: a crate does not package on its own (see above)");
    }
    Ok(code)
}
