//! What a training run writes as it goes: a row of `training.csv` per episode and, at
//! every checkpoint, the greedy validation score, the best agent so far and the
//! resumable checkpoint. One [`Records`] per run, whether the run trains alone or as a
//! member of a population.

use helmsman_ddpg::DdpgAgent;
use helmsman_env::PathFollowingEnv;
use helmsman_rl::{EpisodeMetrics, TrainerState};
use std::io::Write as _;

use crate::error::{Error, Result};
use crate::evaluation::{VALIDATION_EPISODES, validate_policy};
use crate::run_store::{BestScore, METRICS_FILE, RunDir};

/// Episodes in the running mean of the returns shown in progress output.
const RECENT: usize = 10;

/// One run's record files and its validation state.
pub(super) struct Records {
    metrics: std::fs::File,
    run: RunDir,
    returns: Vec<f64>,
    validation: PathFollowingEnv,
    best: Option<f64>,
    los_score: f64,
    /// A `training.csv` write that failed (the trainer's episode hook cannot return it):
    /// the hooks ask the loop to stop and the training fails with it.
    failed: Option<Error>,
}

impl Records {
    /// The records of run `run`, appending to the already opened `metrics` file;
    /// `best` is the best validation score recorded so far
    /// ([`RunDir::best_for_resume`]), `validation` the environment of the fixed
    /// validation episodes and `los_score` the LOS baseline's return on them.
    pub(super) fn new(
        run: RunDir,
        metrics: std::fs::File,
        best: Option<f64>,
        validation: PathFollowingEnv,
        los_score: f64,
    ) -> Self {
        Self {
            failed: None,
            best,
            metrics,
            run,
            returns: Vec::new(),
            validation,
            los_score,
        }
    }

    /// The run's folder.
    pub(super) fn dir(&self) -> &RunDir {
        &self.run
    }

    /// The best validation score so far.
    pub(super) fn best(&self) -> Option<f64> {
        self.best
    }

    /// LOS's return on the validation episodes.
    pub(super) fn los_score(&self) -> f64 {
        self.los_score
    }

    /// Appends the episode's row to `training.csv`; returns the mean return of the last
    /// (up to) ten episodes of this session and how many that is.
    pub(super) fn episode(&mut self, m: &EpisodeMetrics) -> (f64, usize) {
        let written =
            writeln!(self.metrics, "{}", m.to_csv_row()).and_then(|()| self.metrics.flush());
        if self.failed.is_none() {
            self.failed = written.err().map(|source| Error::Write {
                path: self.run.file(METRICS_FILE),
                source,
            });
        }
        self.returns.push(m.episode_return);
        self.recent_mean()
    }

    /// Whether a `training.csv` write has failed.
    pub(super) fn failed(&self) -> bool {
        self.failed.is_some()
    }

    /// The failed `training.csv` write, if any.
    ///
    /// # Errors
    /// That write's error.
    pub(super) fn take_failure(&mut self) -> Result<()> {
        self.failed.take().map_or(Ok(()), Err)
    }

    /// The mean of the last (up to) ten returns and their number (NaN, 0 before any).
    pub(super) fn recent_mean(&self) -> (f64, usize) {
        let k = self.returns.len().min(RECENT);
        if k == 0 {
            return (f64::NAN, 0);
        }
        let tail = &self.returns[self.returns.len() - k..];
        (tail.iter().sum::<f64>() / k as f64, k)
    }

    /// Validates `agent`, logs the score, keeps it as `best/` if it beats the best so far
    /// and writes the resumable checkpoint last (so a resume never loses a best agent).
    /// Returns the validation score.
    ///
    /// # Errors
    /// A failing validation episode or a record or agent that cannot be written.
    pub(super) fn checkpoint(&mut self, agent: &DdpgAgent, state: &TrainerState) -> Result<f64> {
        let score = validate_policy(&mut agent.as_policy(), &mut self.validation)?;
        self.run
            .append_validation(state.episode, score, self.los_score)?;
        self.keep_best(agent, state, score)?;
        self.run
            .save_checkpoint(agent, state, "could not save the checkpoint")?;
        Ok(score)
    }

    /// Saves `agent` as the best one when `score` beats the best so far.
    fn keep_best(&mut self, agent: &DdpgAgent, state: &TrainerState, score: f64) -> Result<()> {
        if self.best.is_some_and(|b| score <= b) {
            return Ok(());
        }
        let best = BestScore {
            episode: state.episode,
            score,
        };
        self.run
            .save_best(agent, state, best, VALIDATION_EPISODES)?;
        self.best = Some(score);
        Ok(())
    }
}
