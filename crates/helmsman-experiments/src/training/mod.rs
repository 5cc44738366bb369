//! Training: one run (with checkpoints, resume, validation and best-agent selection)
//! and [`train_all`], which every experiment uses to check the reuse rules of the run
//! store and train what is not trained yet, in parallel.

pub mod runner;

use helmsman_ddpg::{DdpgAgent, DdpgConfig, GreedyPolicy, LoadOptions};
use helmsman_env::{Env, PathFollowingEnv, Policy, StepInfo};
use helmsman_los::LosVesselConfig;
use helmsman_rl::{
    EpisodeMetrics, GuideConfig as RlGuide, Schedule, ScheduleUnit, TrainHooks, TrainerConfig,
    TrainerState, train,
};
use indicatif::ProgressBar;
use std::io::Write as _;
use std::path::PathBuf;

use crate::baselines::{LosPolicy, autopilot, los_tuning};
use crate::config::GuideConfig;
use crate::error::{Error, Result};
use crate::evaluation::{VALIDATION_EPISODES, validate_policy};
use crate::plan::TrainSpec;
use crate::run_store::{
    BEST_DIR, BestScore, Expected, FINAL_DIR, METRICS_FILE, RunDir, check_reusable,
    learner_config_difference,
};
use crate::workspace::LOS_CONFIG;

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
         pass --retrain to start it again, or choose another output folder",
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
        "cannot resume {}: {diff}; start it again (`--retrain`, or delete the folder) \
         or choose another output folder",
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
        /// The run folder.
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
}

/// The LOS tuning file of a run's guide, or of the baseline for an unguided run.
fn guide_file(guide: Option<&GuideConfig>) -> PathBuf {
    guide.map_or_else(|| PathBuf::from(LOS_CONFIG), |g| g.los.clone())
}

/// The records a spec's run must agree with, given its guide tuning.
fn expected<'a>(spec: &'a TrainSpec, guide: Option<&'a LosVesselConfig>) -> Expected<'a> {
    Expected {
        agent: &spec.agent,
        env: &spec.env,
        guide,
        transfer_from: spec.init_from.as_ref().map(|(d, _)| d),
    }
}

/// Checks the reuse rules of every spec's run (see [`crate::run_store`]).
///
/// # Errors
/// [`Error::Refused`] listing every run that may not be reused, or an unreadable record.
pub fn check_specs<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    retrain: bool,
) -> Result<()> {
    let specs: Vec<&TrainSpec> = specs.into_iter().collect();
    let guides = specs
        .iter()
        .map(|s| {
            s.guide
                .as_ref()
                .map(|g| los_tuning(&g.los, s.env.vessel))
                .transpose()
        })
        .collect::<Result<Vec<_>>>()?;
    check_reusable(
        specs
            .iter()
            .zip(&guides)
            .map(|(s, g)| (&s.dir, expected(s, g.as_ref()))),
        retrain,
    )
}

/// Checks the reuse rules of every run, then trains (or resumes, or continues) those
/// that have not reached their budget, `parallel` at a time; finished ones are reused.
///
/// # Errors
/// A refused reuse (before anything trains), or the failures of the runs that failed.
pub fn train_all<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    parallel: usize,
    retrain: bool,
) -> anyhow::Result<()> {
    let specs: Vec<&TrainSpec> = specs.into_iter().collect();
    check_specs(specs.iter().copied(), retrain)?;
    let jobs = specs
        .into_iter()
        .map(|s| runner::Job {
            name: s.name.clone(),
            dir: s.dir.clone(),
            len: s.episodes,
            // The runner holds the run folder's lock around the job.
            run: Box::new(move |bar| Ok(train_locked(s, bar)?)),
        })
        .collect();
    runner::run_jobs(jobs, parallel, retrain)?;
    Ok(())
}

struct Hooks<'a> {
    bar: &'a ProgressBar,
    metrics: std::fs::File,
    run: RunDir,
    last_returns: Vec<f64>,
    validation: PathFollowingEnv,
    best: Option<f64>,
    los_score: f64,
    /// A record write that failed (the trainer's episode hook cannot return it): the
    /// loop is stopped and the training fails with it.
    failed: Option<Error>,
}

impl Hooks<'_> {
    /// Saves `agent` as the best one when `score` beats the best so far.
    fn keep_best(&mut self, agent: &DdpgAgent, state: &TrainerState, score: f64) -> Result<()> {
        if self.best.is_some_and(|b| score <= b) {
            return Ok(());
        }
        let dir = self.run.file(BEST_DIR);
        agent
            .save_checkpoint(&dir, false, Some(state))
            .map_err(|source| Error::Agent {
                what: "could not save the best agent in",
                path: dir,
                source,
            })?;
        let best = BestScore {
            episode: state.episode,
            score,
        };
        self.run.write_best_score(best, VALIDATION_EPISODES)?;
        self.best = Some(score);
        Ok(())
    }

    fn checkpoint(&mut self, agent: &DdpgAgent, state: &TrainerState) -> Result<()> {
        let score = validate_policy(&mut agent.as_policy(), &mut self.validation)?;
        self.run
            .append_validation(state.episode, score, self.los_score)?;
        if self.bar.is_hidden() {
            eprintln!(
                "{}: validation return {score:.0} after episode {} (best so far {:.0}; LOS {:.0})",
                self.bar.prefix(),
                state.episode,
                self.best.map_or(score, |b| b.max(score)),
                self.los_score
            );
        }
        self.keep_best(agent, state, score)?;
        self.bar.set_message(format!(
            "validation {score:.0} (best {:.0})",
            self.best.unwrap_or(score)
        ));
        // The resumable checkpoint is written last, so a resume never loses a best agent.
        let dir = self.run.checkpoint_dir();
        agent
            .save_checkpoint(&dir, true, Some(state))
            .map_err(|source| Error::Agent {
                what: "could not save the checkpoint",
                path: dir,
                source,
            })
    }
}

impl TrainHooks<DdpgAgent> for Hooks<'_> {
    fn on_episode(&mut self, m: &EpisodeMetrics) {
        let written =
            writeln!(self.metrics, "{}", m.to_csv_row()).and_then(|()| self.metrics.flush());
        if self.failed.is_none() {
            self.failed = written.err().map(|source| Error::Write {
                path: self.run.file(METRICS_FILE),
                source,
            });
        }
        self.last_returns.push(m.episode_return);
        let k = self.last_returns.len().min(10);
        let mean: f64 = self.last_returns[self.last_returns.len() - k..]
            .iter()
            .sum::<f64>()
            / k as f64;
        self.bar.set_position(m.episode + 1);
        if self.bar.is_hidden() && (m.episode + 1).is_multiple_of(10) {
            // No terminal (a log file, CI): a line every ten episodes instead of a bar.
            eprintln!(
                "{}: episode {} of {}, mean return of the last {k}: {mean:.0}",
                self.bar.prefix(),
                m.episode + 1,
                self.bar.length().unwrap_or(0)
            );
        }
        self.bar.set_message(format!(
            "return {:.0} (mean of last {k}: {mean:.0})",
            m.episode_return
        ));
    }

    fn on_checkpoint(&mut self, agent: &DdpgAgent, state: &TrainerState) -> Result<(), String> {
        // The trainer's hook interface carries a message; keep the whole chain in it.
        self.checkpoint(agent, state)
            .map_err(|e| format!("{:#}", anyhow::Error::from(e)))
    }

    fn stop_requested(&mut self) -> bool {
        self.failed.is_some() || crate::interrupt::requested()
    }
}

/// Saves the resumable checkpoint of a training stopped on request at `state` (no
/// validation, so the records stay those of an uninterrupted run).
fn save_interrupted(run: &RunDir, agent: &DdpgAgent, state: &TrainerState) -> TrainingError {
    let dir = run.checkpoint_dir();
    match agent.save_checkpoint(&dir, true, Some(state)) {
        Ok(()) => TrainingError::Interrupted {
            run: run.path().to_path_buf(),
            episode: state.episode,
        },
        Err(source) => Error::Agent {
            what: "could not save the checkpoint of the interrupted training in",
            path: dir,
            source,
        }
        .into(),
    }
}

/// The agent configuration of a run: the spec's, with its guide's schedule.
fn agent_config(spec: &TrainSpec) -> DdpgConfig {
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

fn new_env(spec: &TrainSpec) -> Result<PathFollowingEnv> {
    PathFollowingEnv::new(spec.env.clone()).map_err(|source| Error::Env {
        path: spec.dir.path().to_path_buf(),
        source: Box::new(source),
    })
}

/// The agent and trainer state a run starts from: its checkpoint (resume), a finished
/// run's agent (transfer, recorded in the run folder), or a fresh agent.
fn start_agent(
    spec: &TrainSpec,
    cfg: &DdpgConfig,
    env: &PathFollowingEnv,
    bar: &ProgressBar,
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
        runner::note(
            bar,
            format!(
                "{}: resuming from episode {}",
                spec.name,
                s.map_or(0, |s| s.episode)
            ),
        );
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

/// Runs (or resumes) one training under the run folder's lock; writes the run's records,
/// `checkpoint/`, `best/`, `final/` and `training.csv`.
///
/// # Errors
/// Another process holds the lock, a record cannot be written, a refused resume, or a
/// failing trainer.
pub fn run_training(spec: &TrainSpec, bar: &ProgressBar) -> Result<(), TrainingError> {
    let _lock = spec.dir.lock()?;
    train_locked(spec, bar)
}

/// [`run_training`] for a caller that holds the run folder's lock.
fn train_locked(spec: &TrainSpec, bar: &ProgressBar) -> Result<(), TrainingError> {
    let run = &spec.dir;
    let mut env = new_env(spec)?;
    let agent_cfg = agent_config(spec);
    // The guide's tuning (the baseline's when not guided): the LOS reference of the
    // validation log, and the guide of a guided run, recorded in the run folder.
    let kind = spec.env.vessel;
    let los_file = guide_file(spec.guide.as_ref());
    let tuning = los_tuning(&los_file, kind)?;
    // The records are verified before any of them is rewritten: a refused resume
    // changes nothing.
    let guide = spec.guide.as_ref().map(|_| &tuning);
    if let Some(diff) = run.reuse_refusal(&expected(spec, guide))? {
        return Err(TrainingError::Refused {
            run: run.path().to_path_buf(),
            diff,
        });
    }
    // The environment is recorded before the first episode, so that an interrupted run
    // is held to it as strictly as a finished one (see `check_reusable`).
    run.create()?;
    run.write_env(&spec.env)?;
    let (mut agent, mut state) = start_agent(spec, &agent_cfg, &env, bar)?;
    // Checked before the training log is rewritten: a damaged best record stops here.
    let best = run.best_for_resume(state.episode)?;
    if let Some(note) = agent.device_note() {
        runner::note(bar, format!("{}: {note}", spec.name));
    }
    bar.set_position(state.episode);
    let metrics = run.open_metrics(state.episode)?;
    if spec.guide.is_some() {
        run.write_guide(&los_file, kind, &tuning)?;
    }
    let los_ap = autopilot(kind, &tuning, &los_file)?;
    let mut validation = new_env(spec)?;
    let los_score = validate_policy(&mut LosPolicy::new(los_ap), &mut validation)?;
    let mut hooks = Hooks {
        bar,
        metrics,
        run: run.clone(),
        last_returns: Vec::new(),
        validation,
        best,
        los_score,
        failed: None,
    };
    let trainer = TrainerConfig {
        episodes: spec.episodes,
        max_steps_per_episode: spec.env.max_steps as u64,
        warmup_steps: agent_cfg.min_replay.max(agent_cfg.batch_size) as u64,
        updates_per_step: 1,
        seed: spec.seed,
        checkpoint_every: spec.checkpoint_every,
    };
    let mut los = spec.guide.as_ref().map(|_| LosPolicy::new(los_ap));
    let guide: Option<&mut dyn Policy<StepInfo>> =
        los.as_mut().map(|l| l as &mut dyn Policy<StepInfo>);
    let trained = train(
        &mut env, &mut agent, guide, &trainer, &mut state, &mut hooks,
    );
    if let Some(e) = hooks.failed.take() {
        return Err(e.into());
    }
    match trained {
        Ok(_) => {}
        Err(helmsman_rl::TrainError::Stopped { .. }) => {
            return Err(save_interrupted(run, &agent, &state));
        }
        Err(source) => {
            return Err(TrainingError::Trainer {
                run: run.path().to_path_buf(),
                source: Box::new(source),
            });
        }
    }
    let dir = run.file(FINAL_DIR);
    agent
        .save_checkpoint(&dir, false, Some(&state))
        .map_err(|source| Error::Agent {
            what: "could not save the final agent in",
            path: dir,
            source,
        })?;
    Ok(())
}

/// The greedy policy of a finished run (its [`RunDir::selected_agent_dir`]).
///
/// # Errors
/// [`Error::Agent`] when it cannot be loaded.
pub fn load_policy(run: &RunDir, obs_dim: usize) -> Result<GreedyPolicy> {
    let opts = LoadOptions {
        threads: Some(1),
        expect_obs_dim: Some(obs_dim),
        ..LoadOptions::default()
    };
    let (agent, _) =
        DdpgAgent::load_checkpoint(&run.selected_agent_dir()?, &opts).map_err(|source| {
            Error::Agent {
                what: "cannot load the trained policy in",
                path: run.path().to_path_buf(),
                source,
            }
        })?;
    Ok(agent.into_policy())
}
