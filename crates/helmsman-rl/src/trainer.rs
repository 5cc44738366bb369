//! The generic training loop over any [`Env`].

use helmsman_env::{Env, EnvError, Policy};
use serde::{Deserialize, Serialize};

use crate::agent::{Agent, UpdateStats};
use crate::explore::ActionSource;
use crate::replay::Transition;
use crate::rng::mix_seed;

/// Training-loop settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainerConfig {
    /// Episodes to run (default 1000).
    pub episodes: u64,
    /// Step limit per episode; reaching it truncates the episode (bootstrapped). 0 leaves
    /// the limit to the environment (default 0).
    pub max_steps_per_episode: u64,
    /// Environment steps before the first update (default 1000).
    pub warmup_steps: u64,
    /// Updates per environment step once warm (default 1).
    pub updates_per_step: u32,
    /// Seed for the per-episode reset seeds (default 0).
    pub seed: u64,
    /// Call the checkpoint hook every this many episodes; 0 never (default 0).
    pub checkpoint_every: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            episodes: 1000,
            max_steps_per_episode: 0,
            warmup_steps: 1000,
            updates_per_step: 1,
            seed: 0,
            checkpoint_every: 0,
        }
    }
}

/// Counters of a training run; save them with a checkpoint to resume at an episode boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TrainerState {
    /// Episodes completed.
    pub episode: u64,
    /// Environment steps taken.
    pub total_steps: u64,
    /// Updates performed.
    pub total_updates: u64,
}

/// Per-episode training record; flat, so it writes as one CSV row (see [`EpisodeMetrics::CSV_HEADER`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Episode index (0-based).
    pub episode: u64,
    /// Seed passed to `Env::reset`.
    pub reset_seed: u64,
    /// Undiscounted sum of rewards.
    pub episode_return: f64,
    /// Steps taken.
    pub length: u64,
    /// Ended by a true termination.
    pub terminated: bool,
    /// Ended by a time limit.
    pub truncated: bool,
    /// Steps whose action was the guide blend.
    pub guided_steps: u64,
    /// Environment steps so far (all episodes).
    pub total_steps: u64,
    /// Updates in this episode.
    pub updates: u64,
    /// Mean critic loss over this episode's updates (NaN without updates).
    pub mean_critic_loss: f64,
    /// Mean actor loss over this episode's updates (NaN without updates).
    pub mean_actor_loss: f64,
    /// Mean Q over this episode's updates (NaN without updates).
    pub mean_q: f64,
}

impl EpisodeMetrics {
    /// The record of episode `episode` (reset with `reset_seed`) before its first step:
    /// counters zero, loss means NaN until an update is made.
    #[must_use]
    pub fn start(episode: u64, reset_seed: u64) -> Self {
        Self {
            episode,
            reset_seed,
            episode_return: 0.0,
            length: 0,
            terminated: false,
            truncated: false,
            guided_steps: 0,
            total_steps: 0,
            updates: 0,
            mean_critic_loss: f64::NAN,
            mean_actor_loss: f64::NAN,
            mean_q: f64::NAN,
        }
    }

    /// Sets the loss means from the sums over the episode's `updates` (left NaN without
    /// updates).
    pub fn set_means(&mut self, sums: &UpdateStats) {
        if self.updates > 0 {
            let n = self.updates as f64;
            self.mean_critic_loss = sums.critic_loss / n;
            self.mean_actor_loss = sums.actor_loss / n;
            self.mean_q = sums.mean_q / n;
        }
    }

    /// Column names matching [`EpisodeMetrics::to_csv_row`] and the serde field order.
    pub const CSV_HEADER: &'static str = "episode,reset_seed,episode_return,length,terminated,truncated,guided_steps,total_steps,updates,mean_critic_loss,mean_actor_loss,mean_q";

    /// One CSV row (no newline).
    #[must_use]
    pub fn to_csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            self.episode,
            self.reset_seed,
            self.episode_return,
            self.length,
            self.terminated,
            self.truncated,
            self.guided_steps,
            self.total_steps,
            self.updates,
            self.mean_critic_loss,
            self.mean_actor_loss,
            self.mean_q
        )
    }
}

/// Progress reported after every environment step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepProgress {
    /// Current episode index.
    pub episode: u64,
    /// Step within the episode (1-based).
    pub step: u64,
    /// Environment steps so far.
    pub total_steps: u64,
    /// Reward of this step.
    pub reward: f64,
}

/// Hooks the loop calls; every method has a do-nothing default.
pub trait TrainHooks<A> {
    /// After every environment step (for progress bars).
    fn on_step(&mut self, _progress: &StepProgress) {}
    /// After every episode.
    fn on_episode(&mut self, _metrics: &EpisodeMetrics) {}
    /// Every `checkpoint_every` episodes, with the agent and the counters to save.
    ///
    /// # Errors
    /// A message; the loop stops with [`TrainError::Hook`].
    fn on_checkpoint(&mut self, _agent: &A, _state: &TrainerState) -> Result<(), String> {
        Ok(())
    }
    /// After every episode (and its checkpoint, when one was due) but the last: `true`
    /// ends the loop with [`TrainError::Stopped`], at an episode boundary, so the agent
    /// and the counters can be saved and resumed exactly (e.g. on Ctrl-C).
    fn stop_requested(&mut self) -> bool {
        false
    }
}

/// Hooks that do nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHooks;
impl<A> TrainHooks<A> for NoHooks {}

/// A guide policy built from a closure `(observation, info) -> action`.
pub struct FnPolicy<F>(pub F);
impl<I, F: FnMut(&[f64], &I) -> Vec<f64>> Policy<I> for FnPolicy<F> {
    fn act(&mut self, observation: &[f64], info: &I) -> Vec<f64> {
        (self.0)(observation, info)
    }
}

/// Why training stopped early.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The environment failed.
    #[error("environment error in episode {episode}, step {step}: {source}")]
    Env {
        /// Episode index.
        episode: u64,
        /// Step within the episode.
        step: u64,
        /// The error.
        source: EnvError,
    },
    /// The agent failed.
    #[error("agent error in episode {episode}, step {step}: {source}")]
    Agent {
        /// Episode index.
        episode: u64,
        /// Step within the episode.
        step: u64,
        /// The error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A hook failed.
    #[error("hook failed after episode {episode}: {message}")]
    Hook {
        /// Episode index.
        episode: u64,
        /// The message.
        message: String,
    },
    /// The hooks asked the loop to stop ([`TrainHooks::stop_requested`]); the counters
    /// hold the `episode` episodes completed.
    #[error("training stopped on request after {episode} episodes")]
    Stopped {
        /// Episodes completed.
        episode: u64,
    },
    /// The configuration is invalid.
    #[error(
        "invalid trainer configuration: {field} = {value} is out of range (allowed: {allowed})"
    )]
    Config {
        /// The parameter.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A population training got another number of member runs than its learner has
    /// members (or none).
    #[error("{runs} member runs for a learner of {members} members (at least one of each needed)")]
    MemberCount {
        /// Member runs given.
        runs: usize,
        /// Members of the learner.
        members: usize,
    },
    /// A member of a population training differs from member 0 in a setting all share.
    #[error(
        "population member {member} has {field} = {found}, member 0 has {expected}; the members must share it"
    )]
    MemberMismatch {
        /// The member.
        member: usize,
        /// The setting (`episodes`, `updates_per_step`, `checkpoint_every`, the episode
        /// reached).
        field: &'static str,
        /// Member 0's value.
        expected: u64,
        /// The member's value.
        found: u64,
    },
}

/// The reset seed of episode `episode` under `config.seed`.
#[must_use]
pub fn episode_seed(seed: u64, episode: u64) -> u64 {
    mix_seed(seed, episode.wrapping_add(0xE915_0DE0))
}

/// Runs training episodes `state.episode .. config.episodes`, updating `state` as it goes,
/// so a run restored from a checkpoint (agent + `state`) continues exactly.
///
/// Each episode: `env.reset(episode_seed(config.seed, episode))`, `agent.begin_episode()`,
/// `guide.reset()`; then per step: the guide's action (if any) → `agent.explore` →
/// `env.step` → `agent.observe` → once `total_steps ≥ warmup_steps` and `agent.ready()`,
/// `updates_per_step` calls of `agent.update`. An episode ends when the environment
/// terminates or truncates it, or at `max_steps_per_episode` (a truncation).
///
/// # Errors
/// [`TrainError`] naming where it failed, or [`TrainError::Stopped`] when the hooks
/// asked to stop; `state` then holds the completed episodes.
pub fn train<E, A, H>(
    env: &mut E,
    agent: &mut A,
    mut guide: Option<&mut dyn Policy<E::Info>>,
    config: &TrainerConfig,
    state: &mut TrainerState,
    hooks: &mut H,
) -> Result<Vec<EpisodeMetrics>, TrainError>
where
    E: Env,
    A: Agent,
    H: TrainHooks<A>,
{
    let mut all = Vec::new();
    while state.episode < config.episodes {
        let episode = state.episode;
        let agent_err = |step: u64, e: A::Error| TrainError::Agent {
            episode,
            step,
            source: Box::new(e),
        };
        let reset_seed = episode_seed(config.seed, episode);
        let (mut obs, mut info) = env.reset(reset_seed).map_err(|source| TrainError::Env {
            episode,
            step: 0,
            source,
        })?;
        agent.begin_episode();
        if let Some(g) = guide.as_deref_mut() {
            g.reset();
        }
        let mut m = EpisodeMetrics::start(episode, reset_seed);
        let mut sums = UpdateStats::default();
        loop {
            let step = m.length + 1;
            let guide_action = guide.as_deref_mut().map(|g| g.act(&obs, &info));
            let (action, source) = agent
                .explore(&obs, guide_action.as_deref())
                .map_err(|e| agent_err(step, e))?;
            let out = env.step(&action).map_err(|source| TrainError::Env {
                episode,
                step,
                source,
            })?;
            let limit = config.max_steps_per_episode > 0 && step >= config.max_steps_per_episode;
            let truncated = out.truncated || (limit && !out.terminated);
            agent
                .observe(Transition {
                    obs: &obs,
                    action: &action,
                    reward: out.reward,
                    next_obs: &out.observation,
                    terminated: out.terminated,
                    truncated,
                    demonstration: source == ActionSource::Guided,
                })
                .map_err(|e| agent_err(step, e))?;
            state.total_steps += 1;
            m.length = step;
            m.episode_return += out.reward;
            if source == ActionSource::Guided {
                m.guided_steps += 1;
            }
            if state.total_steps >= config.warmup_steps && agent.ready() {
                for _ in 0..config.updates_per_step {
                    let s = agent.update().map_err(|e| agent_err(step, e))?;
                    sums.critic_loss += s.critic_loss;
                    sums.actor_loss += s.actor_loss;
                    sums.mean_q += s.mean_q;
                    m.updates += 1;
                    state.total_updates += 1;
                }
            }
            hooks.on_step(&StepProgress {
                episode,
                step,
                total_steps: state.total_steps,
                reward: out.reward,
            });
            if out.terminated || truncated {
                m.terminated = out.terminated;
                m.truncated = truncated;
                break;
            }
            obs = out.observation;
            info = out.info;
        }
        m.set_means(&sums);
        m.total_steps = state.total_steps;
        state.episode += 1;
        hooks.on_episode(&m);
        if config.checkpoint_every > 0 && state.episode % config.checkpoint_every == 0 {
            hooks
                .on_checkpoint(agent, state)
                .map_err(|message| TrainError::Hook { episode, message })?;
        }
        all.push(m);
        if state.episode < config.episodes && hooks.stop_requested() {
            return Err(TrainError::Stopped {
                episode: state.episode,
            });
        }
    }
    Ok(all)
}
