//! Libtorch-free reinforcement-learning building blocks for Helmsman.
//!
//! - [`replay::ReplayBuffer`]: preallocated `f32` ring buffer, uniform sampling over every
//!   stored slot, seeded and serialisable for checkpoints;
//! - [`noise`]: Ornstein–Uhlenbeck and Gaussian exploration noise (seedable, state serialisable);
//! - [`explore`]: guided training by policy blending (thesis eq. 3.21) with a decaying
//!   probability schedule;
//! - [`agent::Agent`]: what a learner offers the loop (act, explore, observe, update);
//! - [`trainer::train`]: the episode loop over any [`helmsman_env::Env`], with per-episode
//!   [`trainer::EpisodeMetrics`] (CSV-friendly), progress and checkpoint hooks;
//! - [`population::train_population`]: the same loop over `P` environments side by side
//!   for a [`population::PopulationAgent`] (one update of every member per step).
//!
//! The learner sees observation and action vectors only.
//!
//! # Example
//!
//! ```
//! use helmsman_rl::replay::{ReplayBuffer, Transition};
//! use helmsman_rl::explore::{blend, Exploration, GuideConfig, Schedule, ScheduleUnit};
//! use helmsman_rl::noise::NoiseConfig;
//!
//! let mut buffer = ReplayBuffer::new(1000, 2, 1, 42).unwrap();
//! buffer.push(Transition {
//!     obs: &[0.1, -0.2], action: &[0.5], reward: -1.0, next_obs: &[0.2, -0.1],
//!     terminated: false, truncated: true, demonstration: false,
//! }).unwrap();
//! let batch = buffer.sample(8).unwrap();
//! assert_eq!(batch.obs.len(), 8 * 2);
//! assert!(batch.terminated.iter().all(|&t| t == 0.0));
//!
//! // Eq. 3.21: (1 − ω)·π(x) + ω·π_guide(x)
//! assert_eq!(blend(&[0.2], &[0.6], 0.5).unwrap(), vec![0.4]);
//!
//! // Guided with probability 1 in the first episode, decaying linearly to 0 over 100 episodes.
//! let guide = GuideConfig {
//!     omega: 0.5,
//!     probability: Schedule::Linear { start: 1.0, end: 0.0, steps: 100 },
//!     unit: ScheduleUnit::Episode,
//!     noise: false,
//! };
//! let mut explore = Exploration::new(NoiseConfig::default(), Some(guide), 1, 7).unwrap();
//! explore.begin_episode();
//! let (action, _source) = explore.apply(&[0.2], Some(&[0.6])).unwrap();
//! assert!((action[0] - 0.4).abs() < 1e-12);
//! ```

pub mod agent;
pub mod explore;
pub mod noise;
pub mod population;
pub mod replay;
pub mod rng;
pub mod trainer;

pub use agent::{Agent, UpdateStats};
pub use explore::{
    ActionSource, Exploration, ExplorationState, GuideConfig, Schedule, ScheduleUnit,
};
pub use noise::{Noise, NoiseConfig, NoiseState};
pub use population::{MemberError, MemberRun, PopulationAgent, PopulationHooks, train_population};
pub use replay::{Batch, ReplayBuffer, StoredTransition, Transition};
pub use rng::RngState;
pub use trainer::{
    EpisodeMetrics, FnPolicy, NoHooks, StepProgress, TrainError, TrainHooks, TrainerConfig,
    TrainerState, train,
};

/// Errors of the RL building blocks.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RlError {
    /// A vector had the wrong length.
    #[error("{what} has {got} components, expected {expected}")]
    Dimension {
        /// What was wrong.
        what: &'static str,
        /// Length received.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// A value was NaN or infinite (or overflowed `f32`).
    #[error("non-finite {what}[{index}] = {value}")]
    NonFinite {
        /// What was wrong.
        what: &'static str,
        /// Component index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Sampling from an empty buffer.
    #[error("cannot sample from an empty replay buffer")]
    EmptyBuffer,
    /// A configuration value is outside its allowed range.
    #[error("invalid configuration: {field} = {value} is out of range (allowed: {allowed})")]
    OutOfRange {
        /// The parameter.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A configuration is invalid for a reason other than one value's range.
    #[error("invalid configuration: {field}: {reason}")]
    Invalid {
        /// The parameter.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// A serialised state is malformed or corrupt.
    #[error("bad serialised data: {what}: {reason}")]
    Format {
        /// What was being read.
        what: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The allocator refused the storage (an address-space or memory limit): nothing was
    /// allocated.
    #[error(
        "cannot allocate {what}: {bytes} bytes refused by the allocator (a memory or address-space limit)"
    )]
    OutOfMemory {
        /// What was being allocated.
        what: &'static str,
        /// Bytes asked for.
        bytes: usize,
    },
    /// A replay buffer file's header does not describe a consistent ring.
    #[error(
        "bad serialised data: replay buffer: inconsistent header (capacity {capacity}, len {len}, next {next})"
    )]
    ReplayHeader {
        /// Stored capacity.
        capacity: usize,
        /// Stored number of transitions.
        len: usize,
        /// Stored ring position.
        next: usize,
    },
    /// A replay buffer file holds an undefined flag byte.
    #[error("bad serialised data: replay buffer: bad flag byte {byte} at slot {slot}")]
    ReplayFlag {
        /// The slot.
        slot: usize,
        /// The byte found (at most 7 is defined).
        byte: u8,
    },
    /// A serialised RNG state is malformed.
    #[error("bad serialised data: bad RNG state {state:?}: {reason}")]
    RngState {
        /// The text given.
        state: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// Reading or writing failed.
    #[error("I/O error: {source}")]
    Io {
        /// The OS error.
        #[from]
        source: std::io::Error,
    },
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
