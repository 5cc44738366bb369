//! Everything a run needs before its first step, and what it saves after its last: the
//! checks of its records, the agent it starts from (checkpoint, transfer source or
//! fresh), its environment, guide, validation baseline and record files.

use helmsman_ddpg::{DdpgAgent, DdpgConfig, LoadOptions};
use helmsman_env::{Env, PathFollowingEnv};
use helmsman_los::LosAutopilot;
use helmsman_rl::{GuideConfig as RlGuide, Schedule, ScheduleUnit, TrainerConfig, TrainerState};
use std::path::PathBuf;

use super::TrainingError;
use super::records::Records;
use crate::baselines::residual::{OrZero, base_on, with_residual};
use crate::baselines::{LosPolicy, autopilot, los_tuning};
use crate::error::{Error, Result};
use crate::evaluation::validate_policy;
use crate::run_store::{Expected, ResidualRecord, learner_config_difference};
use crate::spec::TrainSpec;
use crate::workspace::LOS_CONFIG;

/// A run ready to train: its environment, agent, counters, records and guide.
pub(super) struct Prepared<'a> {
    pub(super) spec: &'a TrainSpec,
    pub(super) env: PathFollowingEnv,
    pub(super) state: TrainerState,
    pub(super) records: Records,
    /// The guide of a guided run.
    pub(super) guide: Option<Guide>,
    pub(super) trainer: TrainerConfig,
}

/// The guide of a guided run: the LOS autopilot, or for a residual run its base itself
/// (the zero correction), so that the guided episodes demonstrate the base.
pub(super) type Guide = OrZero<LosPolicy>;

/// The LOS tuning file of a run's validation reference and guide: a residual run's base
/// (its guide is the base alone), else the guide's, else the baseline's.
fn reference_file(spec: &TrainSpec) -> PathBuf {
    match (&spec.residual, &spec.guide) {
        (Some(r), _) => r.los.clone(),
        (None, Some(g)) => g.los.clone(),
        (None, None) => PathBuf::from(LOS_CONFIG),
    }
}

/// The LOS tunings a spec's run records, read once from [`reference_file`]: its
/// validation reference, which is also a guided run's guide (a residual run's base), and
/// a residual run's record of its base and authority.
pub(super) struct Tunings {
    file: PathBuf,
    reference: helmsman_los::LosVesselConfig,
    residual: Option<ResidualRecord>,
}

impl Tunings {
    /// Reads the spec's reference tuning.
    ///
    /// # Errors
    /// An unreadable LOS tuning file.
    pub(super) fn read(spec: &TrainSpec) -> Result<Self> {
        let file = reference_file(spec);
        let reference = los_tuning(&file, spec.env.vessel)?;
        let residual = spec.residual.as_ref().map(|r| ResidualRecord {
            authority: r.authority,
            base: reference,
        });
        Ok(Self {
            file,
            reference,
            residual,
        })
    }

    /// The records the spec's run must agree with.
    pub(super) fn expected<'a>(&'a self, spec: &'a TrainSpec) -> Expected<'a> {
        Expected {
            agent: &spec.agent,
            env: &spec.env,
            guide: spec.guide.as_ref().map(|_| &self.reference),
            transfer_from: spec.init_from.as_ref().map(|(d, _)| d),
            residual: self.residual.as_ref(),
        }
    }
}

/// The agent configuration of a run: the spec's, with its guide's schedule.
pub(super) fn agent_config(spec: &TrainSpec) -> DdpgConfig {
    let mut cfg = spec.agent.clone();
    if let Some(g) = &spec.guide {
        let ramp = (g.decay_fraction * spec.episodes as f64).round() as u64;
        cfg.guide = Some(RlGuide {
            omega: g.weight,
            probability: if ramp == 0 {
                Schedule::Constant {
                    value: g.probability,
                }
            } else {
                Schedule::Linear {
                    start: g.probability,
                    end: 0.0,
                    steps: ramp,
                }
            },
            unit: ScheduleUnit::Episode,
            noise: g.noise,
        });
    }
    cfg
}

/// The run's environment: its actions corrections to the residual base for a residual
/// run.
pub(super) fn new_env(spec: &TrainSpec) -> Result<PathFollowingEnv> {
    with_residual(plain_env(spec)?, spec.residual.as_ref())
}

/// The run's environment, for a residual run with its base acting by `base`, the
/// autopilot of the run's residual tuning (built once per run: each build identifies a
/// Nomoto model).
fn env_on(spec: &TrainSpec, base: LosAutopilot) -> Result<PathFollowingEnv> {
    let env = plain_env(spec)?;
    let Some(r) = &spec.residual else {
        return Ok(env);
    };
    let policy = LosPolicy::for_env(base, spec.env.dt);
    Ok(env.with_residual_base(base_on(policy, r.authority, &r.los)?))
}

/// The width of a run's observations (a residual base changes the actions only).
pub(super) fn observation_dim(spec: &TrainSpec) -> Result<usize> {
    Ok(plain_env(spec)?.observation_space().dim())
}

/// The run's environment without a residual base (the baselines' view of it).
fn plain_env(spec: &TrainSpec) -> Result<PathFollowingEnv> {
    PathFollowingEnv::new(spec.env.clone()).map_err(|source| Error::Env {
        path: spec.dir.path().to_path_buf(),
        source: Box::new(source),
    })
}

/// The agent and trainer state a run starts from: its checkpoint (resume), a finished
/// run's agent (transfer, recorded in the run folder), or a fresh agent. `say` prints a
/// line of progress output.
fn start_agent(
    spec: &TrainSpec,
    cfg: &DdpgConfig,
    env: &PathFollowingEnv,
    say: &dyn Fn(String),
) -> Result<(DdpgAgent, TrainerState), TrainingError> {
    let obs_dim = env.observation_space().dim();
    let action_space = env.action_space().clone();
    let run = &spec.dir;
    let agent_err = |what, path: PathBuf| move |source| Error::Agent { what, path, source };
    if run.has_checkpoint()? {
        let ckpt = run.checkpoint_dir();
        let opts = LoadOptions {
            threads: Some(cfg.threads),
            expect_obs_dim: Some(obs_dim),
            expect_action_space: Some(action_space),
            ..LoadOptions::default()
        };
        let (a, s) = DdpgAgent::load_checkpoint(&ckpt, &opts)
            .map_err(agent_err("cannot resume", ckpt.clone()))?;
        if let Some(diff) = learner_config_difference(a.config(), cfg) {
            return Err(TrainingError::AnotherAgent { run: ckpt, diff });
        }
        say(format!(
            "{}: resuming from episode {}",
            spec.name,
            s.map_or(0, |s| s.episode)
        ));
        return Ok((a, s.unwrap_or_default()));
    }
    let agent = match &spec.init_from {
        Some((from, mapping)) => {
            let a = DdpgAgent::from_checkpoint_transfer(
                &from.selected_agent_dir()?,
                cfg.clone(),
                obs_dim,
                &action_space,
                mapping,
            )
            .map_err(agent_err("cannot transfer from", from.path().to_path_buf()))?;
            run.write_transfer_source(from)?;
            a
        }
        None => DdpgAgent::new(cfg.clone(), obs_dim, &action_space).map_err(agent_err(
            "cannot create the agent of",
            run.path().to_path_buf(),
        ))?,
    };
    Ok((agent, TrainerState::default()))
}

/// Checks a run's records against its spec (a refused resume changes nothing) and the
/// memory of its group of `members` runs trained together (refused above the memory
/// limit before anything is allocated, [`DdpgConfig::check_memory`]), then writes the
/// records a run keeps from its first episode on and builds what it trains with. The
/// caller holds the run folder's lock.
///
/// # Errors
/// A refused resume, an unreadable LOS tuning, a record that cannot be written, or an
/// agent that cannot be loaded or created.
pub(super) fn prepare<'a>(
    spec: &'a TrainSpec,
    members: usize,
    say: &dyn Fn(String),
) -> Result<(Prepared<'a>, DdpgAgent), TrainingError> {
    let run = &spec.dir;
    let agent_cfg = agent_config(spec);
    // The guide's tuning (the baseline's when not guided): the LOS reference of the
    // validation log, and the guide of a guided run, recorded in the run folder. A
    // residual run's reference is its base, and its guide the base alone.
    let kind = spec.env.vessel;
    let tunings = Tunings::read(spec)?;
    let (los_file, tuning) = (&tunings.file, tunings.reference);
    let los_ap = autopilot(kind, &tuning, los_file)?;
    let env = env_on(spec, los_ap)?;
    if let Some(diff) = run.reuse_refusal(&tunings.expected(spec))? {
        return Err(TrainingError::Refused {
            run: run.path().to_path_buf(),
            diff,
        });
    }
    agent_cfg
        .check_memory(
            env.observation_space().dim(),
            env.action_space().dim(),
            members,
        )
        .map_err(|source| Error::Agent {
            what: "cannot create the agent of",
            path: run.path().to_path_buf(),
            source,
        })?;
    let resumed = run.has_checkpoint()?;
    // The environment is recorded before the first episode, so that an interrupted run
    // is held to it as strictly as a finished one (see `check_reusable`).
    run.create()?;
    if !resumed {
        // What an interrupted first checkpoint wrote is written again.
        run.clear_first_checkpoint()?;
        run.write_env(&spec.env)?;
    }
    let (agent, state) = start_agent(spec, &agent_cfg, &env, say)?;
    // Checked before the training log is rewritten: a damaged best record stops here.
    let best = run.best_for_resume(state.episode)?;
    if let Some(note) = agent.device_note() {
        say(format!("{}: {note}", spec.name));
    }
    let metrics = run.open_metrics(state.episode)?;
    // A resumed run keeps the records its checkpoint's digest covers (they agree with
    // the spec, checked above; rewritten, their comment could name the file another way).
    if !resumed {
        if spec.guide.is_some() {
            run.write_guide(los_file, kind, &tuning)?;
        }
        if let (Some(r), Some(rec)) = (&spec.residual, &tunings.residual) {
            run.write_residual(&r.los, kind, rec)?;
        }
    }
    let los_score = match &spec.residual {
        // The base as it acts in the residual environment (stepped, its states kept).
        Some(_) => validate_policy(&mut Guide::ZeroCorrection, &mut env_on(spec, los_ap)?)?,
        None => validate_policy(&mut LosPolicy::new(los_ap), &mut plain_env(spec)?)?,
    };
    let validation = env_on(spec, los_ap)?;
    let records = Records::new(run.clone(), metrics, best, validation, los_score);
    let trainer = TrainerConfig {
        episodes: spec.episodes,
        max_steps_per_episode: spec.env.max_steps as u64,
        warmup_steps: agent_cfg.min_replay.max(agent_cfg.batch_size) as u64,
        updates_per_step: 1,
        seed: spec.seed,
        checkpoint_every: spec.checkpoint_every,
    };
    let prepared = Prepared {
        spec,
        env,
        state,
        records,
        guide: spec.guide.as_ref().map(|_| match spec.residual {
            Some(_) => OrZero::ZeroCorrection,
            None => OrZero::Policy(LosPolicy::new(los_ap)),
        }),
        trainer,
    };
    Ok((prepared, agent))
}

/// Saves a finished run's agent in `final/`.
///
/// # Errors
/// [`Error::Agent`] when it cannot be written.
pub(super) fn save_final(spec: &TrainSpec, agent: &DdpgAgent, state: &TrainerState) -> Result<()> {
    spec.dir.save_final(agent, state, spec.episodes)
}
