//! The plan of an experiment: which experiment ([`ExperimentKind`]), and the typed
//! training jobs its config asks for (vessel × setup × training current × seed).
//!
//! ```
//! use helmsman_experiments::plan::ExperimentKind;
//! let k = ExperimentKind::from_name("curved").unwrap();
//! assert_eq!(k.name(), "curved");
//! assert!(ExperimentKind::from_name("spiral").is_none());
//! ```

use helmsman_ddpg::{DdpgConfig, TransferMapping};
use helmsman_env::{CurrentConfig, CurrentMode, EnvConfig, VesselKind};
use std::path::{Path, PathBuf};

use crate::config::{ExperimentConfig, GuideConfig, ResidualConfig, TrainCurrent, Variant};
use crate::error::{Error, Result};
use crate::run_store::RunDir;
use crate::workspace::{EXPERIMENT_CONFIGS, resolve};

/// The experiments, in the order of the thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExperimentKind {
    /// Table 4, Figs. 28–33.
    StraightLine,
    /// Table 5, Figs. 34–40.
    Curved,
}

impl ExperimentKind {
    /// Every experiment.
    pub const ALL: [Self; 2] = [Self::StraightLine, Self::Curved];

    /// Name on the command line and of the config file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::StraightLine => "straight-line",
            Self::Curved => "curved",
        }
    }

    /// What it reproduces.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Self::StraightLine => "Table 4, Figs. 28–33: LOS vs DRL on the straight-line path",
            Self::Curved => "Table 5, Figs. 34–40: transfer to the curved path",
        }
    }

    /// The experiment of a name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Its shipped config file, workspace-relative.
    #[must_use]
    pub fn config_file(self) -> PathBuf {
        Path::new(EXPERIMENT_CONFIGS).join(format!("{}.toml", self.name()))
    }
}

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

/// One training job of an experiment, with where it sits in the experiment's layout.
#[derive(Debug, Clone)]
pub struct Job {
    /// Vessel.
    pub vessel: VesselKind,
    /// Index of its observation variant (`train.variants`) or arm (`arms`).
    pub setup: usize,
    /// Training current (benchmark experiments; arms train in their env file's).
    pub current: Option<TrainCurrent>,
    /// Seed.
    pub seed: u64,
    /// A from-scratch baseline of a transfer experiment.
    pub scratch: bool,
    /// The run.
    pub spec: TrainSpec,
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

/// The training environment of one vessel, observation variant and training current.
///
/// # Errors
/// The variant's environment file cannot be read.
pub fn training_env(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    variant: &Variant,
    current: TrainCurrent,
) -> Result<EnvConfig> {
    let mut env = load_env(&resolve(&variant.env))?;
    env.vessel = vessel;
    env.max_steps = cfg.train.budget_for(vessel).steps_per_episode;
    env.observation.normalize = cfg.train.normalize_observations;
    if vessel == VesselKind::Tanker && env.path.builtin.is_some() {
        env.path.scale = cfg.evaluate.tanker_path_scale;
    }
    env.current = match current {
        TrainCurrent::None => CurrentConfig::default(),
        TrainCurrent::Random => CurrentConfig {
            mode: CurrentMode::Random,
            speed_range: [
                cfg.train.random_current_min_speed,
                cfg.train.random_current_max_speed,
            ],
            ..CurrentConfig::default()
        },
    };
    // The overrides are checked as the file was: before any run trains.
    env.validate().map_err(|source| Error::Env {
        path: resolve(&variant.env),
        source: Box::new(source),
    })?;
    Ok(env)
}

/// Which training current serves an evaluation condition of current speed `speed`.
#[must_use]
pub fn current_for(cfg: &ExperimentConfig, speed: f64) -> TrainCurrent {
    let want = if speed > 0.0 {
        TrainCurrent::Random
    } else {
        TrainCurrent::None
    };
    if cfg.train.currents.contains(&want) {
        want
    } else {
        cfg.train.currents[0]
    }
}

/// The experiment's agent with a run's seed and thread count.
fn agent_for(cfg: &ExperimentConfig, base: &DdpgConfig, seed: u64) -> DdpgConfig {
    DdpgConfig {
        seed,
        threads: cfg.threads_per_training,
        ..base.clone()
    }
}

/// A run's spec with the experiment's budget of `vessel`.
fn spec(
    cfg: &ExperimentConfig,
    out: &Path,
    name: String,
    env: EnvConfig,
    agent: DdpgConfig,
    seed: u64,
) -> TrainSpec {
    let budget = cfg.train.budget_for(env.vessel);
    let ars = (cfg.train.learner == crate::config::Learner::Ars).then(|| cfg.train.ars.clone());
    TrainSpec {
        dir: RunDir::new(out.join("runs").join(&name)),
        name,
        env,
        agent,
        episodes: ars.as_ref().map_or(budget.episodes, |a| a.generations) as u64,
        checkpoint_every: budget.checkpoint_every as u64,
        seed,
        guide: None,
        residual: cfg.train.residual.clone(),
        init_from: None,
        ars,
    }
}

fn run_name(
    vessel: VesselKind,
    variant: &str,
    current: TrainCurrent,
    seed: u64,
    scratch: bool,
) -> String {
    format!(
        "{}-{variant}-{}{}-s{seed}",
        vessel.name(),
        current.name(),
        if scratch { "-scratch" } else { "" }
    )
}

/// The jobs of a benchmark experiment (`straight-line`, `curved`): every vessel ×
/// observation variant × training current × seed, plus from-scratch twins of the
/// transferred runs of `train.scratch_baseline`'s vessels.
///
/// # Errors
/// An unreadable agent or environment file, or a transfer source that has not finished.
pub fn benchmark_jobs(cfg: &ExperimentConfig, out: &Path) -> Result<Vec<Job>> {
    let agent_base = load_agent(&resolve(&cfg.train.agent))?;
    let mut jobs = Vec::new();
    for &vessel in &cfg.vessels {
        for (vi, variant) in cfg.train.variants.iter().enumerate() {
            for &current in &cfg.train.currents {
                let env = training_env(cfg, vessel, variant, current)?;
                for &seed in &cfg.seeds {
                    let scratch_too = cfg.train.transfer_from.is_some()
                        && cfg.train.scratch_baseline.contains(&vessel);
                    for scratch in [false, true].into_iter().filter(|s| !s || scratch_too) {
                        let name = run_name(vessel, &variant.name, current, seed, scratch);
                        let mut spec = spec(
                            cfg,
                            out,
                            name,
                            env.clone(),
                            agent_for(cfg, &agent_base, seed),
                            seed,
                        );
                        if !scratch {
                            spec.init_from =
                                transfer_source(cfg, vessel, &variant.name, current, seed, &env)?;
                        }
                        spec.guide = cfg
                            .train
                            .guide
                            .vessels
                            .contains(&vessel)
                            .then(|| cfg.train.guide.clone());
                        jobs.push(Job {
                            vessel,
                            setup: vi,
                            current: Some(current),
                            seed,
                            scratch,
                            spec,
                        });
                    }
                }
            }
        }
    }
    Ok(jobs)
}

/// The finished run a transferred run starts from (`train.transfer_from`), with the
/// mapping of its observation onto the new one; `None` without transfer.
fn transfer_source(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    variant: &str,
    current: TrainCurrent,
    seed: u64,
    env: &EnvConfig,
) -> Result<Option<(RunDir, TransferMapping)>> {
    let Some(from) = &cfg.train.transfer_from else {
        return Ok(None);
    };
    let name = run_name(vessel, variant, current, seed, false);
    let src = RunDir::new(resolve(from).join("runs").join(name));
    let mapping = TransferMapping::append(source_obs_dim(&src)?, env.observation.dim());
    Ok(Some((src, mapping)))
}

/// Observation width of a finished source run (for transfer), from its recorded env.
fn source_obs_dim(src: &RunDir) -> Result<usize> {
    let env = src.finished_env().map_err(|e| Error::TransferSource {
        run: src.path().to_path_buf(),
        source: Box::new(e),
    })?;
    Ok(env.observation.dim())
}
