//! Subcommands of the `helmsman` binary. Each module exposes
//! `pub fn run(args: Vec<std::ffi::OsString>) -> anyhow::Result<()>`.

pub mod evaluate;
pub mod maneuver;
pub mod nomoto;
pub mod train;
pub mod tune_los;

use anyhow::{Context, bail};

/// The next option value as a finite number; `name` (e.g. `--dt`) goes into the error.
pub(crate) fn number(parser: &mut lexopt::Parser, name: &str) -> anyhow::Result<f64> {
    let v = parser.value()?;
    let s = v
        .to_str()
        .with_context(|| format!("{name}: not valid UTF-8"))?;
    let x: f64 = s
        .parse()
        .with_context(|| format!("{name}: `{s}` is not a number"))?;
    if !x.is_finite() {
        bail!("{name}: `{s}` is not finite");
    }
    Ok(x)
}
