//! Training many runs as one population ([`helmsman_ddpg::Population`]): their
//! networks stacked so that one batched update trains all of them, each run keeping its
//! own seed, replay buffer, exploration, guide, environment and record files.
//!
//! Runs may share a population when they train for the same episodes of the same
//! length with the same checkpoint period, observation width and agent configuration
//! but for the seed ([`population_key`]). Their checkpoints stay single-agent
//! checkpoints in each run's own folder (a member exported with
//! [`helmsman_ddpg::Population::member_agent`]), so a run is reused, resumed,
//! evaluated and transferred exactly like one trained alone, and members that resume
//! from the same checkpoint episode are stacked again as they were.

use helmsman_ddpg::{DdpgAgent, Population};
use helmsman_env::{Policy, StepInfo};
use helmsman_rl::{EpisodeMetrics, MemberRun, PopulationHooks, TrainerState, train_population};
use indicatif::ProgressBar;

use super::TrainingError;
use super::records::Records;
use super::setup::{Prepared, save_final};
use crate::error::{Error, Result};
use crate::run_store::RunDir;
use crate::spec::TrainSpec;

/// What runs must share to be stacked into one population: the budget (episodes, steps
/// per episode, checkpoint period), the observation width and the agent configuration
/// with its seed set aside. The guide may differ; members at different checkpoint
/// episodes are split again when they resume ([`train_group`]).
///
/// # Errors
/// The run's environment cannot be built.
pub(super) fn population_key(spec: &TrainSpec) -> Result<String> {
    let obs_dim = super::setup::observation_dim(spec)?;
    let agent = helmsman_ddpg::DdpgConfig {
        seed: 0,
        ..super::setup::agent_config(spec)
    };
    // the guide's schedule depends on the budget only, which the key already holds
    let agent = helmsman_ddpg::DdpgConfig {
        guide: None,
        ..agent
    };
    Ok(format!(
        "episodes {} × {} steps, checkpoint every {}, {obs_dim} observations, {agent:?}",
        spec.episodes, spec.env.max_steps, spec.checkpoint_every
    ))
}

/// The progress output of a population: one bar, a summary line per checkpoint.
struct Hooks<'a> {
    bar: &'a ProgressBar,
    records: Vec<Records>,
}

impl Hooks<'_> {
    /// Mean over members of their running mean returns.
    fn mean_recent(&self) -> (f64, usize) {
        let v: Vec<(f64, usize)> = self.records.iter().map(Records::recent_mean).collect();
        let k = v.iter().map(|x| x.1).min().unwrap_or(0);
        (v.iter().map(|x| x.0).sum::<f64>() / v.len() as f64, k)
    }

    fn checkpoint(&mut self, pop: &Population, states: &[TrainerState]) -> Result<()> {
        let mut scores = Vec::with_capacity(states.len());
        for (i, (rec, state)) in self.records.iter_mut().zip(states).enumerate() {
            let agent = member(pop, i, rec.dir())?;
            scores.push(rec.checkpoint(&agent, state)?);
        }
        let n = scores.len() as f64;
        let mean = scores.iter().sum::<f64>() / n;
        let ratio = self
            .records
            .iter()
            .zip(&scores)
            .map(|(r, s)| s / r.los_score())
            .sum::<f64>()
            / n;
        let episode = states.first().map_or(0, |s| s.episode);
        let line = format!(
            "{}: validation after episode {episode}: mean {mean:.0} over {} members ({:.0} % of their LOS on average)",
            self.bar.prefix(),
            scores.len(),
            100.0 * ratio
        );
        if self.bar.is_hidden() {
            eprintln!("{line}");
        }
        self.bar.set_message(format!(
            "validation mean {mean:.0} ({:.0} % of LOS)",
            100.0 * ratio
        ));
        Ok(())
    }
}

impl PopulationHooks<Population> for Hooks<'_> {
    fn on_episode(&mut self, member: usize, m: &EpisodeMetrics) {
        // a run's twin (see `train_part`) has no records
        let Some(records) = self.records.get_mut(member) else {
            return;
        };
        records.episode(m);
        if member + 1 < self.records.len() {
            return;
        }
        // every member ends an episode together: report once, after the last
        let (mean, k) = self.mean_recent();
        self.bar.set_position(m.episode + 1);
        if self.bar.is_hidden() && (m.episode + 1).is_multiple_of(10) {
            eprintln!(
                "{}: episode {} of {}, mean return of the last {k} over {} members: {mean:.0}",
                self.bar.prefix(),
                m.episode + 1,
                self.bar.length().unwrap_or(0),
                self.records.len()
            );
        }
        self.bar
            .set_message(format!("mean return of last {k}: {mean:.0}"));
    }

    fn on_checkpoint(&mut self, pop: &Population, states: &[TrainerState]) -> Result<(), String> {
        self.checkpoint(pop, states)
            .map_err(|e| crate::chain::describe(&e))
    }

    fn stop_requested(&mut self) -> bool {
        self.records.iter().any(Records::failed) || crate::interrupt::requested()
    }
}

/// Exports member `i` of `pop` (the run in `dir`) as a single agent.
fn member(pop: &Population, i: usize, dir: &RunDir) -> Result<DdpgAgent> {
    pop.member_agent(i).map_err(|source| Error::Agent {
        what: "cannot export the population member",
        path: dir.path().to_path_buf(),
        source,
    })
}

/// The names of some runs, for messages.
fn names(runs: &[Prepared<'_>]) -> String {
    runs.iter()
        .map(|r| r.spec.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs that resume at the same point: `at` = (episode, updates).
struct Part<'a> {
    at: (u64, u64),
    runs: Vec<(Prepared<'a>, DdpgAgent)>,
}

/// Trains runs that share a [`population_key`] as populations: the runs that start at
/// the same episode with the same update count form one population (all of them, on a
/// fresh start), trained in turn. Each run ends bitwise where it would have ended had
/// the whole group trained as one population from start to finish.
///
/// # Errors
/// Agents that cannot be stacked, a failing trainer, or a record or agent that cannot be
/// written.
pub(super) fn train_group(
    runs: Vec<(Prepared<'_>, DdpgAgent)>,
    bar: &ProgressBar,
) -> Result<(), TrainingError> {
    let mut parts: Vec<Part<'_>> = Vec::new();
    for (p, a) in runs {
        let at = (p.state.episode, a.updates());
        match parts.iter_mut().find(|part| part.at == at) {
            Some(part) => part.runs.push((p, a)),
            None => parts.push(Part {
                at,
                runs: vec![(p, a)],
            }),
        }
    }
    for Part {
        at: (episode, _),
        runs: part,
    } in parts
    {
        super::runner::resume_at(bar, episode);
        // A part of one (a member that a kill between two checkpoints left ahead or
        // behind) still trains as a population: a member computes the same bits in a
        // population of any size, the single-agent learner only to reassociation.
        train_part(part, bar)?;
    }
    Ok(())
}

/// One population from start to finish.
fn train_part(
    part: Vec<(Prepared<'_>, DdpgAgent)>,
    bar: &ProgressBar,
) -> Result<(), TrainingError> {
    let (runs, agents): (Vec<Prepared<'_>>, Vec<DdpgAgent>) = part.into_iter().unzip();
    let names = names(&runs);
    let stack = |agents| {
        Population::from_agents(agents).map_err(|source| Error::Agent {
            what: "cannot stack into one population the runs",
            path: names.clone().into(),
            source,
        })
    };
    let mut pop = stack(agents)?;
    let (mut specs, mut envs, mut guides, mut records, mut starts) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in runs {
        specs.push(r.spec);
        envs.push(r.env);
        guides.push(r.guide);
        records.push(r.records);
        starts.push((r.trainer, r.state));
    }
    if specs.len() == 1 {
        // One run trains beside a twin of itself that records nothing: libtorch's
        // batched products sum in another order for a batch of one, and the run must
        // compute the bits it would compute in any population.
        let twin = member(&pop, 0, &specs[0].dir)?;
        pop = stack(vec![member(&pop, 0, &specs[0].dir)?, twin])?;
        envs.push(super::setup::new_env(specs[0])?);
        guides.push(guides[0].clone());
        starts.push(starts[0].clone());
    }
    let mut members: Vec<MemberRun<'_, _>> = envs
        .iter_mut()
        .zip(guides.iter_mut())
        .zip(starts)
        .map(|((env, guide), (config, state))| MemberRun {
            env,
            guide: guide.as_mut().map(|l| l as &mut dyn Policy<StepInfo>),
            config,
            state,
        })
        .collect();
    let mut hooks = Hooks { bar, records };
    let trained = train_population(&mut members, &mut pop, &mut hooks);
    for r in &mut hooks.records {
        r.take_failure()?;
    }
    let states: Vec<TrainerState> = members.iter().map(|m| m.state).collect();
    match trained {
        Ok(_) => {}
        Err(helmsman_rl::TrainError::Stopped { .. }) => {
            for (i, (spec, state)) in specs.iter().zip(&states).enumerate() {
                super::ddpg::save_interrupted(&spec.dir, &member(&pop, i, &spec.dir)?, state)?;
            }
            return Err(TrainingError::Interrupted {
                run: specs[0].dir.path().to_path_buf(),
                episode: states[0].episode,
            });
        }
        Err(source) => {
            return Err(TrainingError::Population {
                runs: names,
                source: Box::new(source),
            });
        }
    }
    for (i, (spec, state)) in specs.iter().zip(&states).enumerate() {
        save_final(spec, &member(&pop, i, &spec.dir)?, state)?;
    }
    Ok(())
}
