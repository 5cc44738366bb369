//! A build without the `ddpg` feature (no libtorch): DDPG runs can be neither trained nor
//! loaded, and every entry point that would need one says so before anything is written.

use indicatif::ProgressBar;

use super::{LearnedPolicy, Schedule, TrainingError};
use crate::error::{Error, Result};
use crate::run_store::RunDir;
use crate::spec::TrainSpec;

/// The refusal of DDPG specs: [`Error::NeedsDdpg`] naming the first, when there is any.
fn refuse<'a>(specs: impl IntoIterator<Item = &'a TrainSpec>) -> Result<()> {
    let names: Vec<&str> = specs.into_iter().map(|s| s.name.as_str()).collect();
    match names.as_slice() {
        [] => Ok(()),
        [one] => Err(Error::NeedsDdpg {
            what: format!("the training run {one}"),
        }),
        [first, rest @ ..] => Err(Error::NeedsDdpg {
            what: format!("the training runs {first} (and {} more)", rest.len()),
        }),
    }
}

/// Without DDPG: refuses any DDPG spec.
///
/// # Errors
/// [`Error::NeedsDdpg`] when `specs` is not empty.
pub fn check_specs<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    _retrain: bool,
) -> Result<()> {
    refuse(specs)
}

/// Without DDPG: refuses any DDPG spec (nothing is written).
///
/// # Errors
/// [`Error::NeedsDdpg`] when `specs` is not empty.
pub fn train_all<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    _schedule: Schedule,
    _retrain: bool,
) -> anyhow::Result<()> {
    Ok(refuse(specs)?)
}

/// Without DDPG: refuses the run (nothing is written).
///
/// # Errors
/// Always [`Error::NeedsDdpg`].
pub fn run_training(spec: &TrainSpec, _bar: &ProgressBar) -> Result<(), TrainingError> {
    Ok(refuse([spec])?)
}

/// Without DDPG: refuses to load a DDPG run's agent.
///
/// # Errors
/// Always [`Error::NeedsDdpg`].
pub(super) fn load_agent_policy(run: &RunDir, _obs_dim: usize) -> Result<LearnedPolicy> {
    Err(Error::NeedsDdpg {
        what: format!(
            "loading the trained DDPG policy of {}",
            run.path().display()
        ),
    })
}
