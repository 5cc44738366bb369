//! Subcommands of the `helmsman` binary, one module each. Each exposes
//! `pub fn run(args: Vec<std::ffi::OsString>) -> anyhow::Result<()>`; [`Command`] names
//! them for the binary's single dispatch.

pub mod bounds;
pub mod evaluate;
pub mod experiment;
pub mod fidelity;
pub mod maneuver;
pub mod nomoto;
pub mod study;
pub mod train;
pub mod tune_los;
pub mod verdict;

use anyhow::{Context, bail};

/// A subcommand of the `helmsman` binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `maneuver`.
    Maneuver,
    /// `nomoto`.
    Nomoto,
    /// `experiment`.
    Experiment,
    /// `train`.
    Train,
    /// `evaluate`.
    Evaluate,
    /// `tune-los`.
    TuneLos,
    /// `verdict`.
    Verdict,
    /// `fidelity`.
    Fidelity,
    /// `study`.
    Study,
    /// `help`, `-h`, `--help`.
    Help,
}

impl Command {
    /// The subcommand of a name.
    ///
    /// ```
    /// use helmsman_experiments::cmd::Command;
    /// assert_eq!(Command::from_name("tune-los"), Some(Command::TuneLos));
    /// assert_eq!(Command::from_name("fly"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "maneuver" => Self::Maneuver,
            "nomoto" => Self::Nomoto,
            "experiment" => Self::Experiment,
            "train" => Self::Train,
            "evaluate" => Self::Evaluate,
            "tune-los" => Self::TuneLos,
            "verdict" => Self::Verdict,
            "fidelity" => Self::Fidelity,
            "study" => Self::Study,
            "-h" | "--help" | "help" => Self::Help,
            _ => return None,
        })
    }
}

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

/// The next option value as a whole number; `name` goes into the error.
pub(crate) fn count(parser: &mut lexopt::Parser, name: &str) -> anyhow::Result<u64> {
    let v = parser.value()?;
    let s = v
        .to_str()
        .with_context(|| format!("{name}: not valid UTF-8"))?;
    s.parse()
        .with_context(|| format!("{name}: `{s}` is not a whole number ≥ 0"))
}

/// Refuses an `--out` folder that is an existing file, before any work is done (the OS
/// error alone would say only "File exists").
pub(crate) fn output_folder(path: &std::path::Path) -> anyhow::Result<()> {
    output_file(path)?;
    if path.exists() && !path.is_dir() {
        bail!(
            "--out {}: an existing file, not a folder; give a folder to write into",
            path.display()
        );
    }
    Ok(())
}

/// Refuses an empty `--out` (which would write into the working folder, or fail with
/// the operating system's word only).
pub(crate) fn output_file(path: &std::path::Path) -> anyhow::Result<()> {
    if path.as_os_str().is_empty() {
        bail!("--out \"\": give a path to write to");
    }
    Ok(())
}
