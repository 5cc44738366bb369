//! DDPG (Lillicrap et al. 2016; thesis §2.2.4, §3.2.1) on libtorch via `tch`.
//!
//! - [`DdpgConfig`]: every hyper-parameter, thesis values as defaults
//!   (`configs/agents/ddpg-thesis.toml`);
//! - [`DdpgAgent`]: actor obs → 400 → 300 → action (ReLU, tanh scaled to the bounds) and
//!   critic with the action entering the second layer; Lillicrap initialisation; Adam whose
//!   moments this crate owns ([`adam::Adam`]); targets `y = r + γ·(1 − terminated)·Q'(x', π'(x'))`
//!   (truncated transitions bootstrap); soft target updates with rate τ. It implements
//!   [`helmsman_rl::Agent`], so [`helmsman_rl::train`] drives it over any environment;
//! - [`checkpoint`]: exact-resume checkpoints written atomically, with a TOML sidecar;
//! - [`transfer`]: start from a checkpoint with a different observation layout.
//!
//! # Features
//! - `torch` (default): the agent, its networks and populations on libtorch (`tch`).
//!   Without it ([`DdpgConfig`], the checkpoint sidecars and their records,
//!   [`checkpoint::write_atomic`], [`TransferMapping`]) a program can read, check and
//!   describe saved runs without linking libtorch.
//!
//! # Example
//!
//! Train on a one-dimensional integrator for a few episodes, then act greedily.
//!
//! ```
//! # #[cfg(feature = "torch")] {
//! use helmsman_ddpg::{DdpgAgent, DdpgConfig};
//! use helmsman_env::{BoxSpace, Env, EnvError, Step};
//! use helmsman_rl::{train, NoHooks, TrainerConfig, TrainerState};
//!
//! struct Integrator { x: f64, space_x: BoxSpace, space_u: BoxSpace }
//! impl Env for Integrator {
//!     type Info = ();
//!     fn observation_space(&self) -> &BoxSpace { &self.space_x }
//!     fn action_space(&self) -> &BoxSpace { &self.space_u }
//!     fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, ()), EnvError> {
//!         self.x = if seed % 2 == 0 { 1.0 } else { -1.0 };
//!         Ok((vec![self.x], ()))
//!     }
//!     fn step(&mut self, u: &[f64]) -> Result<Step<()>, EnvError> {
//!         self.x += 0.5 * u[0];
//!         Ok(Step { observation: vec![self.x], reward: -self.x * self.x,
//!                   terminated: false, truncated: false, info: () })
//!     }
//! }
//!
//! let mut env = Integrator { x: 0.0,
//!     space_x: BoxSpace { low: vec![-5.0], high: vec![5.0] },
//!     space_u: BoxSpace { low: vec![-1.0], high: vec![1.0] } };
//! let config = DdpgConfig { actor_hidden: [16, 16], critic_hidden: [16, 16],
//!                           replay_capacity: 1000, batch_size: 16, min_replay: 16,
//!                           ..DdpgConfig::default() };
//! let mut agent = DdpgAgent::new(config, 1, env.action_space()).unwrap();
//! let trainer = TrainerConfig { episodes: 3, max_steps_per_episode: 20, warmup_steps: 16,
//!                               ..TrainerConfig::default() };
//! let mut state = TrainerState::default();
//! let metrics = train(&mut env, &mut agent, None, &trainer, &mut state, &mut NoHooks).unwrap();
//! assert_eq!(metrics.len(), 3);
//! assert!(metrics.iter().all(|m| m.truncated && m.length == 20));
//! assert!(agent.updates() > 0);
//! let u = agent.act(&[0.3]).unwrap();
//! assert!((-1.0..=1.0).contains(&u[0]));
//! # }
//! ```

#[cfg(feature = "torch")]
pub mod adam;
#[cfg(feature = "torch")]
pub mod agent;
pub mod checkpoint;
pub mod config;
#[cfg(feature = "torch")]
pub mod net;
#[cfg(feature = "torch")]
pub mod population;
#[cfg(feature = "torch")]
pub mod rows;
#[cfg(feature = "torch")]
pub mod stacked;
pub mod transfer;

#[cfg(feature = "torch")]
pub use agent::{ActorPolicy, BorrowedPolicy, DdpgAgent, GreedyPolicy, resolve_device};
pub use checkpoint::{CHECKPOINT_SCHEMA_VERSION, LoadOptions};
pub use config::{DdpgConfig, DeviceRequest, Td3Config};
#[cfg(feature = "torch")]
pub use population::Population;
pub use transfer::TransferMapping;

use std::path::PathBuf;

/// Errors of the DDPG learner.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DdpgError {
    /// A configuration value or construction argument is outside its allowed range.
    #[error("invalid DDPG configuration: {field} = {value} is out of range (allowed: {allowed})")]
    OutOfRange {
        /// The key or argument.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// The agent (or population) would take more memory than the limit allows
    /// ([`helmsman_env::memory`]); nothing was allocated.
    #[error("invalid DDPG configuration: {0}")]
    Memory(#[from] helmsman_env::memory::MemoryError),
    /// The replay buffer cannot hold one minibatch.
    #[error(
        "invalid DDPG configuration: replay_capacity = {capacity} is out of range (allowed: >= batch_size = {batch_size})"
    )]
    ReplayCapacity {
        /// The replay capacity given (transitions).
        capacity: usize,
        /// The minibatch size given (transitions).
        batch_size: usize,
    },
    /// The seed does not fit a TOML integer.
    #[error(
        "invalid DDPG configuration: seed = {seed} is out of range (allowed: 0 to 2^63 - 1, TOML integers are signed 64-bit)"
    )]
    Seed {
        /// The seed given.
        seed: u64,
    },
    /// A configuration document is not valid TOML or has unknown or mistyped keys.
    #[error("invalid DDPG configuration: {source}")]
    Parse {
        /// The parser's error (it names the key and position), boxed to keep
        /// [`DdpgError`] small.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A section of the configuration (noise, guide) is invalid.
    #[error("invalid DDPG configuration: {section}: {source}")]
    Section {
        /// The section.
        section: &'static str,
        /// Its error.
        #[source]
        source: helmsman_rl::RlError,
    },
    /// The action space's bounds have different lengths or none.
    #[error(
        "invalid DDPG configuration: action space bounds have lengths {low} and {high} (equal and at least 1 needed)"
    )]
    ActionBoundsLength {
        /// Lower bounds given.
        low: usize,
        /// Upper bounds given.
        high: usize,
    },
    /// One action bound is not finite or not increasing.
    #[error(
        "invalid DDPG configuration: action bound {index} must be finite with low < high, got [{low}, {high}]"
    )]
    ActionBound {
        /// The action component.
        index: usize,
        /// Its lower bound.
        low: f64,
        /// Its upper bound.
        high: f64,
    },
    /// A minibatch does not fit the agent or has inconsistent lengths.
    #[error(
        "invalid DDPG configuration: batch of {rows} rows with widths ({obs_dim}, {action_dim}) does not fit the agent ({agent_obs_dim}, {agent_action_dim}) or has inconsistent lengths"
    )]
    BatchMismatch {
        /// Rows of the batch.
        rows: usize,
        /// The batch's observation width.
        obs_dim: usize,
        /// The batch's action width.
        action_dim: usize,
        /// The agent's observation width.
        agent_obs_dim: usize,
        /// The agent's action width.
        agent_action_dim: usize,
    },
    /// From the replay buffer, noise or exploration (dimensions, non-finite values).
    #[error(transparent)]
    Rl(#[from] helmsman_rl::RlError),
    /// `update` called before enough transitions are stored.
    #[error("not enough experience for an update: {have} transitions stored, {need} needed")]
    NotReady {
        /// Stored.
        have: usize,
        /// Needed.
        need: usize,
    },
    /// A loss became NaN or infinite.
    #[error("training diverged: {what} is {value}")]
    Diverged {
        /// Which loss.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Reading or writing a file failed.
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint sidecar could not be serialised.
    #[error("cannot serialise {}: {source}", path.display())]
    Serialize {
        /// The file it was meant for.
        path: PathBuf,
        /// The serialiser's error, boxed to keep [`DdpgError`] small.
        #[source]
        source: Box<toml::ser::Error>,
    },
    /// A checkpoint file is malformed, truncated or fails its checksum.
    #[error("corrupt checkpoint file {}: {reason}", file.display())]
    CheckpointCorrupt {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A checkpoint folder holds data files but has lost its sidecar (not an interrupted
    /// first save): loading it, or starting it again from scratch, would be silently
    /// wrong.
    #[error(
        "checkpoint {} is missing although the folder holds {}: it was deleted or lost; \
         restore it, or delete the folder to start this agent again",
        sidecar.display(),
        data.display()
    )]
    MissingSidecar {
        /// The sidecar that should be there.
        sidecar: PathBuf,
        /// A data file (or generation folder) found without it.
        data: PathBuf,
    },
    /// A checkpoint's TOML sidecar cannot be parsed.
    #[error("corrupt checkpoint file {}: {source}", file.display())]
    CorruptSidecar {
        /// The sidecar file.
        file: PathBuf,
        /// The parser's error, boxed to keep [`DdpgError`] small.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A state stored in a checkpoint (exploration, replay buffer) cannot be restored.
    #[error("corrupt checkpoint file {} ({what}): {source}", file.display())]
    CorruptState {
        /// The file holding it.
        file: PathBuf,
        /// Which state.
        what: &'static str,
        /// Why it cannot be restored, boxed to keep [`DdpgError`] small.
        #[source]
        source: Box<helmsman_rl::RlError>,
    },
    /// A checkpoint does not match what is expected of it.
    #[error("checkpoint mismatch in {what}: expected {expected}, found {found}")]
    CheckpointMismatch {
        /// What does not match.
        what: String,
        /// What was expected.
        expected: String,
        /// What the checkpoint holds.
        found: String,
    },
    /// A transfer mapping has another number of entries than the new observation.
    #[error("invalid transfer: mapping has {entries} entries for {inputs} new inputs")]
    TransferInputs {
        /// Entries of the mapping.
        entries: usize,
        /// Inputs of the new observation.
        inputs: usize,
    },
    /// A transfer mapping names an input the checkpoint does not have.
    #[error(
        "invalid transfer: new input {input} maps to old input {old}, but the checkpoint has {old_inputs} inputs"
    )]
    TransferSource {
        /// The new input.
        input: usize,
        /// The old input it names.
        old: usize,
        /// Inputs of the checkpoint.
        old_inputs: usize,
    },
    /// The new action space has another dimension than the checkpoint's.
    #[error("invalid transfer: action dimension {dim} differs from the checkpoint's {saved}")]
    TransferActions {
        /// The new action dimension.
        dim: usize,
        /// The checkpoint's.
        saved: usize,
    },
    /// The new hidden layer widths differ from the checkpoint's.
    #[error(
        "invalid transfer: hidden widths actor {actor:?} / critic {critic:?} differ from the checkpoint's {saved_actor:?} / {saved_critic:?}"
    )]
    TransferHidden {
        /// The new actor widths.
        actor: [usize; 2],
        /// The new critic widths.
        critic: [usize; 2],
        /// The checkpoint's actor widths.
        saved_actor: [usize; 2],
        /// The checkpoint's critic widths.
        saved_critic: [usize; 2],
    },
    /// Agents that cannot train as one population: they differ in something the stacked
    /// networks share.
    #[error(
        "population member {member} has {field} = {found}, member 0 has {expected}; the members of a population must share it"
    )]
    PopulationMismatch {
        /// The member that differs from member 0.
        member: usize,
        /// What differs (a configuration key, a dimension, a counter).
        field: &'static str,
        /// Member 0's value.
        expected: String,
        /// The member's value.
        found: String,
    },
    /// A per-member argument of a population has the wrong number of entries.
    #[error("{what} has {got} entries for a population of {expected}")]
    PopulationSize {
        /// Which argument.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Members in the population (at least 1).
        expected: usize,
    },
    /// A population member's minibatch does not fit the population.
    #[error(
        "minibatch of population member {member}: {rows} rows of widths ({obs_dim}, {action_dim}) with consistent lengths needed, got {got_rows} rows of ({got_obs_dim}, {got_action_dim}) or inconsistent lengths"
    )]
    BatchShape {
        /// The member.
        member: usize,
        /// Rows every member's minibatch must have (member 0's; at least 1).
        rows: usize,
        /// The population's observation width.
        obs_dim: usize,
        /// The population's action width.
        action_dim: usize,
        /// The member's rows.
        got_rows: usize,
        /// The member's observation width.
        got_obs_dim: usize,
        /// The member's action width.
        got_action_dim: usize,
    },
    /// A libtorch call failed: an allocation beyond what the process may still take
    /// (libtorch's message names the bytes asked for), or an operation libtorch refuses
    /// (a shape, a device). It comes back through `tch`'s fallible calls instead of
    /// aborting the process. A failure inside an update can leave the networks partly
    /// stepped: the agent is then to be dropped, and its last checkpoint is intact.
    #[cfg(feature = "torch")]
    #[error("libtorch failed while {step}: {source}")]
    Torch {
        /// The step that failed, in words ("building the critic", "the critic update").
        step: &'static str,
        /// libtorch's error, boxed to keep [`DdpgError`] small.
        #[source]
        source: Box<tch::TchError>,
    },
    /// An error of one member of a population.
    #[error("population member {member}: {source}")]
    Member {
        /// The member's index.
        member: usize,
        /// What went wrong.
        #[source]
        source: Box<DdpgError>,
    },
}

impl DdpgError {
    /// This error, attributed to population member `member`.
    #[must_use]
    pub fn in_member(self, member: usize) -> Self {
        Self::Member {
            member,
            source: Box::new(self),
        }
    }
}

/// Attributes a failed libtorch call to the step it belongs to ([`DdpgError::Torch`]).
#[cfg(feature = "torch")]
pub(crate) trait TorchStep<T> {
    /// The result, its error as [`DdpgError::Torch`] naming `step`.
    fn at(self, step: &'static str) -> Result<T, DdpgError>;
}

#[cfg(feature = "torch")]
impl<T> TorchStep<T> for Result<T, tch::TchError> {
    fn at(self, step: &'static str) -> Result<T, DdpgError> {
        self.map_err(|e| DdpgError::Torch {
            step,
            source: Box::new(e),
        })
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
