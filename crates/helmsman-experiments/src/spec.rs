//! One training run as every learner takes it ([`TrainSpec`]), and the readers of the
//! environment and agent files it is built from. A study's plan
//! ([`crate::study::plan`]) makes the specs; [`crate::training`] trains them.

use helmsman_ddpg::{DdpgConfig, TransferMapping};
use helmsman_env::EnvConfig;
use std::path::Path;

use crate::config::{GuideConfig, ResidualConfig};
use crate::error::{Error, Result};
use crate::run_store::RunDir;

/// Everything that defines one training run.
#[derive(Debug, Clone)]
pub struct TrainSpec {
    /// Run name (also the progress-bar label).
    pub name: String,
    /// Run folder.
    pub dir: RunDir,
    /// Training environment.
    pub env: EnvConfig,
    /// Agent hyper-parameters (seed included).
    pub agent: DdpgConfig,
    /// Episodes.
    pub episodes: u64,
    /// Checkpoint period in episodes.
    pub checkpoint_every: u64,
    /// Seed of the episode resets.
    pub seed: u64,
    /// LOS guidance for guided training.
    pub guide: Option<GuideConfig>,
    /// Residual learning on a base LOS autopilot (`None`: end to end).
    pub residual: Option<ResidualConfig>,
    /// Start from this finished run's agent, mapping inputs (transfer learning).
    pub init_from: Option<(RunDir, TransferMapping)>,
    /// Train by augmented random search with these settings instead of the agent
    /// (`learner = "ars"`); `episodes` is then the budget in generations.
    pub ars: Option<crate::config::ArsTraining>,
}

/// Reads an environment config file.
///
/// # Errors
/// [`Error::Env`].
pub fn load_env(path: &Path) -> Result<EnvConfig> {
    EnvConfig::from_file(path).map_err(|source| Error::Env {
        path: path.to_path_buf(),
        source: Box::new(source),
    })
}

/// Reads an agent config file.
///
/// # Errors
/// [`Error::Read`], or [`Error::Agent`] for an invalid config.
pub fn load_agent(path: &Path) -> Result<DdpgConfig> {
    let text = std::fs::read_to_string(path).map_err(crate::error::read_err(path))?;
    DdpgConfig::from_toml_str(&text).map_err(|source| Error::Agent {
        what: "invalid agent config",
        path: path.to_path_buf(),
        source,
    })
}
