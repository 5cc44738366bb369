//! The training loop of a population: `P` environments stepped side by side, one update
//! of every member per step.
//!
//! Member `i` has its own environment, guide, [`TrainerConfig`] (reset seeds, step limit,
//! warm-up) and [`TrainerState`]; the learner is one [`PopulationAgent`] (for example a
//! population of stacked networks, or a `Vec` of independent [`Agent`]s). Episodes are
//! synchronised: every member begins episode `k` at the same step, and a member whose
//! episode ends first waits — it takes no steps, its learner keeps updating — until all
//! have ended theirs. So all members are at an episode boundary together, where the
//! checkpoint hook runs, and a run restored from a checkpoint (learner and states)
//! continues exactly. With one member the loop is [`crate::train`]'s.

use helmsman_env::{Env, Policy};

use crate::agent::{Agent, UpdateStats};
use crate::explore::ActionSource;
use crate::replay::Transition;
use crate::trainer::{
    EpisodeMetrics, StepProgress, TrainError, TrainerConfig, TrainerState, episode_seed,
};

/// What a population learner offers [`train_population`]: the [`Agent`] methods, per member,
/// and one update of all members at once.
pub trait PopulationAgent {
    /// The learner's error type.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Members.
    fn members(&self) -> usize;

    /// Member `member`'s exploration action (as [`Agent::explore`]).
    ///
    /// # Errors
    /// As [`Agent::explore`].
    fn explore(
        &mut self,
        member: usize,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), Self::Error>;

    /// Starts a training episode of `member` (as [`Agent::begin_episode`]).
    ///
    /// # Errors
    /// An index past the end.
    fn begin_episode(&mut self, member: usize) -> Result<(), Self::Error>;

    /// Stores a transition of `member` (as [`Agent::observe`]).
    ///
    /// # Errors
    /// As [`Agent::observe`].
    fn observe(&mut self, member: usize, transition: Transition<'_>) -> Result<(), Self::Error>;

    /// Whether every member can be updated.
    fn ready(&self) -> bool;

    /// One update of every member; the statistics in member order.
    ///
    /// # Errors
    /// As [`Agent::update`].
    fn update(&mut self) -> Result<Vec<UpdateStats>, Self::Error>;
}

/// Independent agents as a population: each updated on its own.
impl<A: Agent> PopulationAgent for Vec<A> {
    type Error = A::Error;
    fn members(&self) -> usize {
        self.len()
    }
    fn explore(
        &mut self,
        member: usize,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), A::Error> {
        self[member].explore(obs, guide)
    }
    fn begin_episode(&mut self, member: usize) -> Result<(), A::Error> {
        self[member].begin_episode();
        Ok(())
    }
    fn observe(&mut self, member: usize, t: Transition<'_>) -> Result<(), A::Error> {
        self[member].observe(t)
    }
    fn ready(&self) -> bool {
        self.iter().all(Agent::ready)
    }
    fn update(&mut self) -> Result<Vec<UpdateStats>, A::Error> {
        self.iter_mut().map(Agent::update).collect()
    }
}

/// One member's share of a population training: environment, optional guide, settings
/// and counters.
pub struct MemberRun<'a, E: Env> {
    /// The member's environment.
    pub env: &'a mut E,
    /// The member's guide policy, if guided.
    pub guide: Option<&'a mut dyn Policy<E::Info>>,
    /// The member's settings; `episodes`, `updates_per_step` and `checkpoint_every` must
    /// be the same for all members.
    pub config: TrainerConfig,
    /// The member's counters (restored from a checkpoint to resume).
    pub state: TrainerState,
}

/// Hooks [`train_population`] calls; every method has a do-nothing default.
pub trait PopulationHooks<A> {
    /// After every environment step of a member.
    fn on_step(&mut self, _member: usize, _progress: &StepProgress) {}
    /// After every episode of a member (all members end an episode together).
    fn on_episode(&mut self, _member: usize, _metrics: &EpisodeMetrics) {}
    /// Every `checkpoint_every` episodes, with the learner and every member's counters.
    ///
    /// # Errors
    /// A message; the loop stops with [`TrainError::Hook`].
    fn on_checkpoint(&mut self, _agent: &A, _states: &[TrainerState]) -> Result<(), String> {
        Ok(())
    }
    /// After every episode of all members (and its checkpoint) but the last: `true` ends
    /// the loop with [`TrainError::Stopped`] at that episode boundary.
    fn stop_requested(&mut self) -> bool {
        false
    }
}

impl<A> PopulationHooks<A> for crate::trainer::NoHooks {}

/// A member's episode in progress.
struct Episode<I> {
    obs: Vec<f64>,
    info: I,
    metrics: EpisodeMetrics,
    sums: UpdateStats,
    done: bool,
}

fn check_configs<E: Env>(runs: &[MemberRun<'_, E>], members: usize) -> Result<(), TrainError> {
    if runs.len() != members || runs.is_empty() {
        return Err(TrainError::MemberCount {
            runs: runs.len(),
            members,
        });
    }
    let c0 = &runs[0].config;
    for (i, r) in runs.iter().enumerate().skip(1) {
        for (key, a, b) in [
            ("episodes", c0.episodes, r.config.episodes),
            (
                "updates_per_step",
                u64::from(c0.updates_per_step),
                u64::from(r.config.updates_per_step),
            ),
            (
                "checkpoint_every",
                c0.checkpoint_every,
                r.config.checkpoint_every,
            ),
            ("episode reached", runs[0].state.episode, r.state.episode),
        ] {
            if a != b {
                return Err(TrainError::MemberMismatch {
                    member: i,
                    field: key,
                    expected: a,
                    found: b,
                });
            }
        }
    }
    Ok(())
}

fn begin<E: Env, A: PopulationAgent>(
    i: usize,
    run: &mut MemberRun<'_, E>,
    agent: &mut A,
) -> Result<Episode<E::Info>, TrainError> {
    let episode = run.state.episode;
    let reset_seed = episode_seed(run.config.seed, episode);
    let (obs, info) = run
        .env
        .reset(reset_seed)
        .map_err(|source| TrainError::Env {
            episode,
            step: 0,
            source,
        })?;
    agent
        .begin_episode(i)
        .map_err(|e| agent_error(i, episode, 0, e))?;
    if let Some(g) = run.guide.as_deref_mut() {
        g.reset();
    }
    Ok(Episode {
        obs,
        info,
        metrics: EpisodeMetrics::start(episode, reset_seed),
        sums: UpdateStats::default(),
        done: false,
    })
}

fn agent_error<E: std::error::Error + Send + Sync + 'static>(
    member: usize,
    episode: u64,
    step: u64,
    e: E,
) -> TrainError {
    TrainError::Agent {
        episode,
        step,
        source: Box::new(MemberError {
            member,
            source: Box::new(e),
        }),
    }
}

/// An error of one member's learner.
#[derive(Debug, thiserror::Error)]
#[error("population member {member}: {source}")]
pub struct MemberError {
    /// The member.
    pub member: usize,
    /// What went wrong.
    #[source]
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

/// One environment step of member `i`.
fn step<E: Env, A: PopulationAgent, H: PopulationHooks<A>>(
    i: usize,
    run: &mut MemberRun<'_, E>,
    ep: &mut Episode<E::Info>,
    agent: &mut A,
    hooks: &mut H,
) -> Result<(), TrainError> {
    let episode = run.state.episode;
    let step = ep.metrics.length + 1;
    let guide_action = run.guide.as_deref_mut().map(|g| g.act(&ep.obs, &ep.info));
    let (action, source) = agent
        .explore(i, &ep.obs, guide_action.as_deref())
        .map_err(|e| agent_error(i, episode, step, e))?;
    let out = run.env.step(&action).map_err(|source| TrainError::Env {
        episode,
        step,
        source,
    })?;
    let limit = run.config.max_steps_per_episode > 0 && step >= run.config.max_steps_per_episode;
    let truncated = out.truncated || (limit && !out.terminated);
    agent
        .observe(
            i,
            Transition {
                obs: &ep.obs,
                action: &action,
                reward: out.reward,
                next_obs: &out.observation,
                terminated: out.terminated,
                truncated,
                demonstration: source == ActionSource::Guided,
            },
        )
        .map_err(|e| agent_error(i, episode, step, e))?;
    run.state.total_steps += 1;
    let m = &mut ep.metrics;
    m.length = step;
    m.episode_return += out.reward;
    m.guided_steps += u64::from(source == ActionSource::Guided);
    hooks.on_step(
        i,
        &StepProgress {
            episode,
            step,
            total_steps: run.state.total_steps,
            reward: out.reward,
        },
    );
    if out.terminated || truncated {
        m.terminated = out.terminated;
        m.truncated = truncated;
        ep.done = true;
    } else {
        ep.obs = out.observation;
        ep.info = out.info;
    }
    Ok(())
}

/// The population updates of one step, once every member is warm and the learner ready.
fn learn<E: Env, A: PopulationAgent>(
    runs: &mut [MemberRun<'_, E>],
    eps: &mut [Episode<E::Info>],
    agent: &mut A,
) -> Result<(), TrainError> {
    let warm = runs
        .iter()
        .all(|r| r.state.total_steps >= r.config.warmup_steps);
    if !(warm && agent.ready()) {
        return Ok(());
    }
    for _ in 0..runs[0].config.updates_per_step {
        let stats = agent
            .update()
            .map_err(|e| agent_error(0, runs[0].state.episode, eps[0].metrics.length, e))?;
        for ((s, ep), run) in stats.iter().zip(eps.iter_mut()).zip(runs.iter_mut()) {
            ep.sums.critic_loss += s.critic_loss;
            ep.sums.actor_loss += s.actor_loss;
            ep.sums.mean_q += s.mean_q;
            ep.metrics.updates += 1;
            run.state.total_updates += 1;
        }
    }
    Ok(())
}

/// Runs synchronised training episodes `state.episode .. config.episodes` of every member
/// (see the module docs), updating the members' states as it goes; returns every
/// member's episode records.
///
/// Per step, every member whose episode has not ended takes a step as in
/// [`crate::train`] (guide action → explore → environment step → observe); then, once
/// every member has taken its `warmup_steps` and the learner is ready, it makes
/// `updates_per_step` updates of all members. Each member's [`EpisodeMetrics`] counts the
/// updates made while its episode lasted (waiting included).
///
/// # Errors
/// [`TrainError::MemberCount`] when the runs do not match the learner,
/// [`TrainError::MemberMismatch`] when they differ in `episodes`, `updates_per_step`,
/// `checkpoint_every` or the episode reached; otherwise as
/// [`crate::train`], a learner's error wrapped in [`MemberError`] naming the member (for
/// an update, member 0 stands for the population).
pub fn train_population<E, A, H>(
    runs: &mut [MemberRun<'_, E>],
    agent: &mut A,
    hooks: &mut H,
) -> Result<Vec<Vec<EpisodeMetrics>>, TrainError>
where
    E: Env,
    A: PopulationAgent,
    H: PopulationHooks<A>,
{
    check_configs(runs, agent.members())?;
    let mut all: Vec<Vec<EpisodeMetrics>> = runs.iter().map(|_| Vec::new()).collect();
    while runs[0].state.episode < runs[0].config.episodes {
        let mut eps = runs
            .iter_mut()
            .enumerate()
            .map(|(i, r)| begin(i, r, agent))
            .collect::<Result<Vec<_>, _>>()?;
        while eps.iter().any(|e| !e.done) {
            for (i, (run, ep)) in runs.iter_mut().zip(eps.iter_mut()).enumerate() {
                if !ep.done {
                    step(i, run, ep, agent, hooks)?;
                }
            }
            learn(runs, &mut eps, agent)?;
        }
        for (i, (run, ep)) in runs.iter_mut().zip(eps).enumerate() {
            let mut m = ep.metrics;
            m.set_means(&ep.sums);
            m.total_steps = run.state.total_steps;
            run.state.episode += 1;
            hooks.on_episode(i, &m);
            all[i].push(m);
        }
        let (episode, every) = (runs[0].state.episode, runs[0].config.checkpoint_every);
        if every > 0 && episode % every == 0 {
            let states: Vec<TrainerState> = runs.iter().map(|r| r.state).collect();
            hooks
                .on_checkpoint(agent, &states)
                .map_err(|message| TrainError::Hook {
                    episode: episode - 1,
                    message,
                })?;
        }
        if episode < runs[0].config.episodes && hooks.stop_requested() {
            return Err(TrainError::Stopped { episode });
        }
    }
    Ok(all)
}
