//! Augmented random search (ARS) of linear policies for Helmsman environments.
//!
//! ARS (Mania, Guy & Recht, *Simple random search of static linear policies is
//! competitive for reinforcement learning*, NeurIPS 2018) improves the parameters θ of a
//! policy `a = tanh(W·[x; 1])` from episode returns alone, without gradients of a
//! model or a critic: each generation draws N Gaussian directions δ, scores the
//! candidates θ ± ν·δ on the same episodes, and steps along the best directions' return
//! differences, scaled by the spread of their returns (V1-t).
//!
//! - [`ArsConfig`]: the hyper-parameters, every bound checked;
//! - [`LinearPolicy`]: the searched policy, a [`helmsman_env::Policy`];
//! - [`Ars`]: the search, ask/tell, with a serialisable [`ArsState`] that resumes it
//!   exactly;
//! - [`rollout`]: episode returns, and [`rollout::score_generation`], which scores a
//!   generation over several environments in threads.
//!
//! On a residual environment ([`helmsman_env::ResidualBase`]) the zero policy the search
//! starts from is the base controller itself, so the search starts at the base's return.
//!
//! # Example
//!
//! A few generations on the default path-following environment (straight line,
//! Mariner), each candidate scored on two short episodes:
//!
//! ```
//! use helmsman_ars::{Ars, ArsConfig, rollout};
//! use helmsman_env::{Env, EnvConfig, PathFollowingEnv};
//!
//! let cfg = EnvConfig { max_steps: 50, ..EnvConfig::default() };
//! let mut envs = vec![PathFollowingEnv::new(cfg.clone())?, PathFollowingEnv::new(cfg)?];
//! let (obs, act) = (envs[0].observation_space().dim(), envs[0].action_space().dim());
//! let search = ArsConfig { directions: 4, top: 2, episodes: 2, ..ArsConfig::default() };
//! let mut ars = Ars::new(search, obs, act)?;
//! for _ in 0..3 {
//!     let g = ars.ask();
//!     let returns = rollout::score_generation(&mut envs, &g, obs, act)?;
//!     let update = ars.tell(&g, &returns)?;
//!     assert!(update.mean_return.is_finite());
//! }
//! assert_eq!(ars.generation(), 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;
mod error;
mod policy;
pub mod rollout;
mod search;

pub use config::{ArsConfig, MAX_DIRECTIONS, MAX_EPISODES};
pub use error::ArsError;
pub use policy::LinearPolicy;
pub use search::{Ars, ArsState, Generation, Update};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
