//! Training: one run (with checkpoints, resume, validation and best-agent selection),
//! populations of runs trained in one stacked learner (`population`), and
//! [`train_all`], which every experiment uses to check the reuse rules of the run store
//! and train what is not trained yet.

pub mod ars;
#[cfg(feature = "ddpg")]
mod ddpg;
#[cfg(not(feature = "ddpg"))]
mod no_ddpg;
#[cfg(feature = "ddpg")]
mod population;
#[cfg(feature = "ddpg")]
mod records;
pub mod runner;
#[cfg(feature = "ddpg")]
mod setup;

use helmsman_env::{Policy, StepInfo};
use std::path::PathBuf;

use crate::baselines::residual::OrZero;
use crate::error::{Error, Result};
use crate::run_store::RunDir;

#[cfg(feature = "ddpg")]
use ddpg::load_agent_policy;
#[cfg(feature = "ddpg")]
pub use ddpg::{check_specs, run_training, train_all};
#[cfg(not(feature = "ddpg"))]
use no_ddpg::load_agent_policy;
#[cfg(not(feature = "ddpg"))]
pub use no_ddpg::{check_specs, run_training, train_all};

/// Why a training run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainingError {
    /// A run-store, config or LOS step failed.
    #[error(transparent)]
    Store(#[from] Error),
    /// A checkpoint was trained with another agent configuration.
    #[error(
        "cannot resume {}: it was trained with another agent configuration ({diff}); \
         start it again (delete the folder; in an experiment, `--retrain`), or choose \
         another output folder",
        run.display()
    )]
    AnotherAgent {
        /// The checkpoint folder.
        run: PathBuf,
        /// The first differing setting.
        diff: String,
    },
    /// A run's records disagree with what it is asked to be (the reuse rules of
    /// [`crate::run_store`]); nothing was written.
    #[error(
        "cannot resume {}: {diff}; start it again (delete the folder; in an experiment, \
         `--retrain`), or choose another output folder",
        run.display()
    )]
    Refused {
        /// The run folder.
        run: PathBuf,
        /// The difference.
        diff: String,
    },
    /// A stop was requested ([`crate::interrupt`]): the resumable checkpoint of the
    /// episode reached and the records are written.
    #[error(
        "training {} interrupted after episode {episode}: its checkpoint is written; run \
         the same command again to resume",
        run.display()
    )]
    Interrupted {
        /// The run folder (the first member's, for a population).
        run: PathBuf,
        /// Episodes completed (and checkpointed).
        episode: u64,
    },
    /// The trainer loop stopped.
    #[error("training {}", run.display())]
    Trainer {
        /// The run folder.
        run: PathBuf,
        /// The trainer's error.
        #[source]
        source: Box<helmsman_rl::TrainError>,
    },
    /// The trainer loop of a population stopped.
    #[error("training the population of {runs}")]
    Population {
        /// The members' run names.
        runs: String,
        /// The trainer's error (naming the member).
        #[source]
        source: Box<helmsman_rl::TrainError>,
    },
}

/// The exit status of `helmsman` when a command needs DDPG on libtorch and the binary
/// was built without it ([`needs_ddpg`]): `cargo xtask` then provisions libtorch and
/// runs the command again in the full build.
pub const NEEDS_DDPG_EXIT_STATUS: u8 = 3;

/// Set (to anything) by a caller that answers [`NEEDS_DDPG_EXIT_STATUS`] by running the
/// command again in the full build (`cargo xtask` does): the refusal is then printed as
/// a note, not as an error.
pub const RERUN_WITH_DDPG: &str = "HELMSMAN_RERUN_WITH_DDPG";

/// Whether `err` (or one of its causes) is [`Error::NeedsDdpg`]: the command would train
/// or load a DDPG network in a build without the `ddpg` feature; nothing was written.
#[must_use]
pub fn needs_ddpg(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        matches!(e.downcast_ref::<Error>(), Some(Error::NeedsDdpg { .. }))
            || matches!(
                e.downcast_ref::<TrainingError>(),
                Some(TrainingError::Store(Error::NeedsDdpg { .. }))
            )
    })
}

/// `Ok` in a build with DDPG; else [`Error::NeedsDdpg`] for `what` (`helmsman train`),
/// for a caller to refuse before it writes anything.
///
/// # Errors
/// [`Error::NeedsDdpg`] in a build without the `ddpg` feature.
pub fn require_ddpg(what: &str) -> Result<()> {
    if cfg!(feature = "ddpg") {
        Ok(())
    } else {
        Err(Error::NeedsDdpg { what: what.into() })
    }
}

/// How [`train_all`] schedules the runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Jobs (single runs or populations) trained at once.
    pub parallel: usize,
    /// Most runs in one population; 1 trains every run alone.
    pub population: usize,
}

/// The policy a finished run hands on ([`RunDir::selection`]): its agent's greedy
/// policy (or a random-search run's linear policy), or a residual run's base alone.
pub type LearnedPolicy = OrZero<Box<dyn Policy<StepInfo> + Send>>;

/// The policy of a finished run ([`RunDir::selection`]): its selected agent's greedy
/// policy, or the zero correction for a residual run none of whose checkpoints beat
/// its base on the validation episodes.
///
/// # Errors
/// [`Error::Agent`] when the agent cannot be loaded, a record that fails
/// [`RunDir::verify_finished`], or an unreadable record.
pub fn load_policy(run: &RunDir, obs_dim: usize) -> Result<LearnedPolicy> {
    // First, so that a random-search policy added to a DDPG run is refused, not loaded.
    run.verify_finished()?;
    if let Some(h) = ars::load(run, obs_dim)? {
        return Ok(OrZero::Policy(Box::new(h.policy)));
    }
    load_agent_policy(run, obs_dim)
}
