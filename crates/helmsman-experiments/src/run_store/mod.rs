//! The run store: one folder per training run, the record files in it and the rules by
//! which a run is reused, continued or resumed.
//!
//! A run folder holds `env.toml` (the environment, written before the first episode),
//! `guide-los.toml` (a guided run's LOS tuning), `residual.toml` (a residual run's base
//! autopilot and authority), `transfer-source.toml` (a transferred
//! run's source agent), `training.csv`, `validation.csv`, `best-score.toml`, the agent
//! folders `checkpoint/`, `best/` and `final/`, and the `done` marker with the episode
//! budget the run reached. [`RunDir`] owns the names and formats of these files; nothing
//! else in the crate builds their paths.
//!
//! ```
//! use helmsman_experiments::run_store::RunDir;
//! let run = RunDir::new(std::env::temp_dir().join("helmsman-doc-never-trained"));
//! assert!(!run.is_finished() && !run.has_checkpoint().unwrap() && !run.is_done(1));
//! ```

#[cfg(feature = "ddpg")]
use helmsman_ddpg::DdpgAgent;
use helmsman_ddpg::checkpoint::{Presence, SIDECAR_FILE};
use helmsman_env::{EnvConfig, VesselKind};
use helmsman_los::LosVesselConfig;
use helmsman_rl::EpisodeMetrics;
#[cfg(feature = "ddpg")]
use helmsman_rl::TrainerState;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, read_err, write_err};

mod digest;
mod reuse;
pub use crate::error::Refusal;
pub use digest::RECORDS_SCHEMA_VERSION;

/// What a residual run acts on: its base autopilot's tuning and the authority of the
/// learned correction (`residual.toml`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualRecord {
    /// Authority κ, units of the rudder limit.
    pub authority: f64,
    /// The base autopilot's tuning (one vessel's table of a `configs/los.toml` file).
    pub base: LosVesselConfig,
}
pub use reuse::{
    Agreement, Difference, Expected, check_reusable, learner_config_difference, setting_differences,
};

/// A random-search run: what the run is (resumed only with the same record).
pub const ARS_RUN_FILE: &str = "ars-run.toml";
/// A random-search run: its resumable state.
pub const ARS_STATE_FILE: &str = "ars-state.toml";
/// A random-search run: its validation log.
pub const ARS_LOG_FILE: &str = "ars-validation.csv";
/// A random-search run: the parameters a finished run hands on.
pub const ARS_POLICY_FILE: &str = "ars-policy.toml";
/// Folder (inside a run folder) holding the resumable training checkpoint.
pub const CHECKPOINT_DIR: &str = "checkpoint";
/// Folder (inside a run folder) holding the final trained agent.
pub const FINAL_DIR: &str = "final";
/// Folder (inside a run folder) holding the agent that scored best on the validation
/// episodes at a checkpoint; evaluations use it when present.
pub const BEST_DIR: &str = "best";
/// Validation score of the agent in [`BEST_DIR`] (TOML: `episode`, `score`).
pub const BEST_SCORE_FILE: &str = "best-score.toml";
/// Greedy validation return at every checkpoint of a run (CSV: `episode,score,los_score`).
pub const VALIDATION_FILE: &str = "validation.csv";
/// Per-episode training metrics of a run.
pub const METRICS_FILE: &str = "training.csv";
/// The LOS tuning a guided run was trained with (TOML of one vessel's table of
/// `configs/los.toml`), written before its first episode.
pub const GUIDE_LOS_FILE: &str = "guide-los.toml";
/// The base autopilot and authority of a residual run ([`ResidualRecord`] as TOML),
/// written before its first episode.
pub const RESIDUAL_FILE: &str = "residual.toml";
/// The environment a run was trained in (an env TOML), written before its first episode.
pub const ENV_FILE: &str = "env.toml";
/// File in a transferred run's folder naming the agent it started from.
pub const TRANSFER_SOURCE_FILE: &str = "transfer-source.toml";
/// Marker written when a run has finished, with the episode budget it reached.
pub const DONE_MARKER: &str = "done";
/// The file naming the process id of the one process training the run (the lock itself
/// is held on the run folder, see [`RunDir::lock`]).
pub const LOCK_FILE: &str = "lock";

/// The exclusive lock on a run folder; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct RunLock {
    _held: crate::lock::Lock,
}

/// The best validation score so far, as recorded in [`BEST_SCORE_FILE`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BestScore {
    /// Episode count at the checkpoint.
    pub episode: u64,
    /// Mean greedy validation return.
    pub score: f64,
}

/// The policy a finished run hands on for evaluation ([`RunDir::selection`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Selection {
    /// The agent in this folder: `best/`, or `final/` when no best was saved.
    Agent(PathBuf),
    /// A residual run none of whose checkpoints scored above its base on the validation
    /// episodes: the base alone, a correction of zero.
    Base {
        /// The base's validation return.
        base_score: f64,
        /// The best checkpoint's, which did not beat it.
        best: Option<BestScore>,
    },
}

/// One training run's folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// The run in folder `root` (nothing is read or created).
    #[must_use]
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    /// The run folder.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// A file or folder inside the run folder.
    #[must_use]
    pub fn file(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// The resumable checkpoint folder.
    #[must_use]
    pub fn checkpoint_dir(&self) -> PathBuf {
        self.file(CHECKPOINT_DIR)
    }

    /// Whether a resumable checkpoint exists: `false` for none, or for the files of a
    /// first save that was interrupted (the run starts again, as it would have).
    ///
    /// # Errors
    /// [`Error::Agent`] for a checkpoint folder whose sidecar was lost (never a silent
    /// fresh start), or an unreadable folder; [`Error::Record`] for a `checkpoint` that
    /// is not a folder.
    pub fn has_checkpoint(&self) -> Result<bool> {
        let dir = self.checkpoint_dir();
        if dir.exists() && !dir.is_dir() {
            return Err(Error::Record {
                path: dir,
                reason: "is not a folder (a run's checkpoint is one); move it away and \
                         restore the checkpoint, or train the run again (delete the run folder; \
                         in an experiment, `--retrain`)"
                    .to_owned(),
            });
        }
        agent_present(&dir)
    }

    /// Whether the final agent has been written.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.file(FINAL_DIR).join(SIDECAR_FILE).is_file()
    }

    /// Creates the run folder.
    ///
    /// # Errors
    /// [`Error::Write`].
    pub fn create(&self) -> Result<()> {
        std::fs::create_dir_all(&self.root).map_err(write_err(&self.root))
    }

    /// Takes the run folder's exclusive lock (creating the folder), so that one process
    /// at a time writes the run. The lock is the operating system's advisory lock on the
    /// run folder itself (`flock` on the open folder, held for the life of the returned
    /// [`RunLock`], released by the kernel when the process ends), not the presence of a
    /// file: deleting the [`LOCK_FILE`] (which only names the holder's process id) lets
    /// no second writer in. A second writer fails at once. Holding the lock, it removes
    /// the temporary files that interrupted writes left in the run folder and its agent
    /// folders, and the data files that an interrupted save left beside a checkpoint's
    /// sidecar without it naming them.
    ///
    /// # Errors
    /// [`Error::Locked`] naming the holder's process id, or [`Error::Write`].
    pub fn lock(&self) -> Result<RunLock> {
        self.create()?;
        let path = self.file(LOCK_FILE);
        let Some(held) = crate::lock::try_lock(&self.root, crate::lock::Mode::Exclusive)
            .map_err(write_err(&self.root))?
        else {
            return Err(Error::Locked {
                run: self.root.clone(),
                pid: crate::lock::holder_pid(&path),
            });
        };
        // Informational only (the lock is the folder's): written in place, outside the
        // crash points of the records' atomic writes.
        std::fs::write(&path, format!("{}\n", std::process::id())).map_err(write_err(&path))?;
        for dir in [
            self.root.clone(),
            self.checkpoint_dir(),
            self.file(BEST_DIR),
            self.file(FINAL_DIR),
        ] {
            helmsman_ddpg::checkpoint::remove_stale_temp_files(&dir, true);
            helmsman_ddpg::checkpoint::remove_unreferenced_data_files(&dir);
        }
        Ok(RunLock { _held: held })
    }

    /// Writes `text` to the record file `name` atomically (temporary file, fsync, rename),
    /// so that a kill leaves the old record or the new one, never an empty one.
    ///
    /// # Errors
    /// [`Error::Write`].
    pub fn write_record(&self, name: &str, text: &str) -> Result<()> {
        let path = self.file(name);
        helmsman_ddpg::checkpoint::write_atomic(&path, text.as_bytes()).map_err(|e| Error::Agent {
            what: "could not write",
            path,
            source: e,
        })
    }

    /// The text of record `name`, or `None` when the run has no such record.
    fn read_record(&self, name: &str) -> Result<Option<String>> {
        let path = self.file(name);
        if !path.is_file() {
            return Ok(None);
        }
        std::fs::read_to_string(&path)
            .map(Some)
            .map_err(read_err(&path))
    }

    /// Record `name` parsed as TOML, or `None` when absent.
    fn read_toml<T: serde::de::DeserializeOwned>(&self, name: &str) -> Result<Option<T>> {
        let Some(text) = self.read_record(name)? else {
            return Ok(None);
        };
        toml::from_str(&text)
            .map(Some)
            .map_err(|source| Error::Toml {
                path: self.file(name),
                source,
            })
    }

    /// The environment the run recorded when it started, or `None`.
    ///
    /// # Errors
    /// An unreadable or invalid record.
    pub fn recorded_env(&self) -> Result<Option<EnvConfig>> {
        let path = self.file(ENV_FILE);
        if !path.is_file() {
            return Ok(None);
        }
        EnvConfig::from_file(&path)
            .map(Some)
            .map_err(|source| Error::Env {
                path,
                source: Box::new(source),
            })
    }

    /// Records the environment (before the first episode).
    ///
    /// # Errors
    /// The environment cannot be written, or the file not.
    pub fn write_env(&self, env: &EnvConfig) -> Result<()> {
        let text = env.to_toml_string().map_err(|source| Error::Env {
            path: self.file(ENV_FILE),
            source: Box::new(source),
        })?;
        self.write_record(ENV_FILE, &text)
    }

    /// The environment of a finished training run: its recorded `env.toml`, once
    /// `final/` has been written (a run still training, or interrupted, has none).
    ///
    /// # Errors
    /// [`Error::NotFinished`], a record that fails [`RunDir::verify_finished`], or an
    /// unreadable record.
    pub fn finished_env(&self) -> Result<EnvConfig> {
        let not_finished = || Error::NotFinished {
            run: self.root.clone(),
        };
        if !self.is_finished() {
            return Err(not_finished());
        }
        self.verify_finished()?;
        self.recorded_env()?.ok_or_else(not_finished)
    }

    /// The guide tuning the run records, or `None`.
    ///
    /// # Errors
    /// An unreadable or invalid record.
    pub fn recorded_guide(&self) -> Result<Option<LosVesselConfig>> {
        self.read_toml(GUIDE_LOS_FILE)
    }

    /// The residual base recorded in the run folder (`None` for an end-to-end run).
    ///
    /// # Errors
    /// An unreadable or malformed record.
    pub fn recorded_residual(&self) -> Result<Option<ResidualRecord>> {
        self.read_toml(RESIDUAL_FILE)
    }

    /// Records a residual run's base autopilot (read from `file`) and authority.
    ///
    /// # Errors
    /// The record cannot be written as TOML, or the file not.
    pub fn write_residual(
        &self,
        file: &Path,
        kind: VesselKind,
        rec: &ResidualRecord,
    ) -> Result<()> {
        let head = "Residual base autopilot and the authority of the learned correction";
        self.write_toml_record(RESIDUAL_FILE, "residual base", head, (file, kind), rec)
    }

    /// Records the guide's tuning, read from `file`.
    ///
    /// # Errors
    /// The tuning cannot be written as TOML, or the file not.
    pub fn write_guide(
        &self,
        file: &Path,
        kind: VesselKind,
        tuning: &LosVesselConfig,
    ) -> Result<()> {
        let head = "LOS tuning of the guide";
        self.write_toml_record(GUIDE_LOS_FILE, "guide tuning", head, (file, kind), tuning)
    }

    /// Writes `value` as the TOML record `name`, under a comment line `head` that names
    /// the source file and vessel; `what` names the value in errors.
    fn write_toml_record(
        &self,
        name: &str,
        what: &'static str,
        head: &str,
        (file, kind): (&Path, VesselKind),
        value: &impl serde::Serialize,
    ) -> Result<()> {
        let body = toml::to_string(value).map_err(|source| Error::TomlWrite { what, source })?;
        let text = format!("# {head} ({}, {})\n{body}", file.display(), kind.name());
        self.write_record(name, &text)
    }

    /// The agent folder the run hands on: `best/` (the best validation return) when
    /// saved, else `final/`.
    ///
    /// # Errors
    /// [`Error::Agent`] for a `best/` whose sidecar was lost, [`Error::Record`] for a
    /// `best-score.toml` without the agent in `best/` (the final agent is never used in
    /// place of a best one that went missing), or a record of a finished run that fails
    /// [`RunDir::verify_finished`].
    pub fn selected_agent_dir(&self) -> Result<PathBuf> {
        self.verify_finished()?;
        self.agent_dir()
    }

    /// [`RunDir::selected_agent_dir`] without checking the records.
    fn agent_dir(&self) -> Result<PathBuf> {
        let best = self.file(BEST_DIR);
        if agent_present(&best)? {
            return Ok(best);
        }
        if self.file(BEST_SCORE_FILE).is_file() {
            return Err(Error::Record {
                path: self.file(BEST_SCORE_FILE),
                reason: format!(
                    "it records a best agent, but {} holds none; restore it, or start the run again",
                    best.display()
                ),
            });
        }
        Ok(self.file(FINAL_DIR))
    }

    /// The policy the run hands on: for a residual run the zero correction (its base
    /// alone) when no checkpoint's validation return exceeded the base's on the same
    /// episodes — the base is the candidate of episode 0, selected like every
    /// checkpoint on the training distribution — else [`RunDir::selected_agent_dir`].
    ///
    /// # Errors
    /// As [`RunDir::selected_agent_dir`], [`RunDir::best_score`] and
    /// [`RunDir::recorded_residual`].
    pub fn selection(&self) -> Result<Selection> {
        self.verify_finished()?;
        if self.recorded_residual()?.is_some() {
            let best = self.best_score()?;
            match (self.validation_los_score(), best) {
                (Some(base_score), _) if best.is_none_or(|b| b.score <= base_score) => {
                    return Ok(Selection::Base { base_score, best });
                }
                // A best agent without the base's score to compare it with: the log was
                // lost or damaged, and the best agent is not handed on unchecked.
                (None, Some(_)) => {
                    return Err(Error::Record {
                        path: self.file(VALIDATION_FILE),
                        reason: "it holds no readable base score, which the residual run's \
                                 selection compares its best agent with; restore it, or \
                                 start the run again"
                            .to_owned(),
                    });
                }
                _ => {}
            }
        }
        Ok(Selection::Agent(self.agent_dir()?))
    }

    /// The identity of the agent the run hands on: the name of its tensor file, which
    /// carries a hash of the parameters (`tensors-<hash>.bin`).
    ///
    /// # Errors
    /// An unreadable folder, or [`Error::NoAgent`].
    pub fn agent_identity(&self) -> Result<String> {
        let dir = self.selected_agent_dir()?;
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .map_err(read_err(&dir))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| n.starts_with("tensors-"))
            .collect();
        names.sort();
        names.pop().ok_or(Error::NoAgent { dir })
    }

    /// Records the agent of `source` this run starts from (transfer learning).
    ///
    /// # Errors
    /// The source has no agent, or the file cannot be written.
    pub fn write_transfer_source(&self, source: &RunDir) -> Result<()> {
        let mut rec = toml::Table::new();
        rec.insert("run".into(), source.root.display().to_string().into());
        rec.insert("agent".into(), source.agent_identity()?.into());
        let text = toml::to_string(&rec).map_err(|source| Error::TomlWrite {
            what: "transfer source",
            source,
        })?;
        self.write_record(TRANSFER_SOURCE_FILE, &text)
    }

    /// Per-episode returns of `training.csv`.
    ///
    /// # Errors
    /// [`Error::Read`] when the run has no training log, or a record of a finished run
    /// that fails [`RunDir::verify_finished`].
    pub fn returns(&self) -> Result<Vec<f64>> {
        self.verify_finished()?;
        let p = self.file(METRICS_FILE);
        let text = std::fs::read_to_string(&p).map_err(read_err(&p))?;
        Ok(text
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(2).and_then(|r| r.parse().ok()))
            .collect())
    }

    /// Keeps the metrics rows of episodes before `episodes` (those after the last
    /// checkpoint are run again on resume), rewritten atomically, and returns the file
    /// opened for appending.
    ///
    /// # Errors
    /// The file cannot be written or opened.
    pub fn open_metrics(&self, episodes: u64) -> Result<std::fs::File> {
        let path = self.file(METRICS_FILE);
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        let mut text = String::from(EpisodeMetrics::CSV_HEADER);
        text.push('\n');
        for l in rows_before(&old, episodes) {
            text.push_str(l);
            text.push('\n');
        }
        self.write_record(METRICS_FILE, &text)?;
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(write_err(&path))
    }

    /// Appends `episode,score,los_score` to the validation log (`los_score`: LOS on the
    /// same episodes, for reference), replacing rows of the same or later episodes (a
    /// resumed run validates those checkpoints again).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn append_validation(&self, episode: u64, score: f64, los: f64) -> Result<()> {
        let old = std::fs::read_to_string(self.file(VALIDATION_FILE)).unwrap_or_default();
        let mut text = String::from("episode,score,los_score\n");
        for l in rows_before(&old, episode) {
            text.push_str(l);
            text.push('\n');
        }
        let _ = writeln!(text, "{episode},{score},{los}");
        self.write_record(VALIDATION_FILE, &text)
    }

    /// LOS's validation return recorded beside the agent's (the same at every checkpoint).
    #[must_use]
    pub fn validation_los_score(&self) -> Option<f64> {
        std::fs::read_to_string(self.file(VALIDATION_FILE))
            .ok()?
            .lines()
            .nth(1)
            .and_then(|l| l.split(',').nth(2))
            .and_then(|v| v.trim().parse().ok())
    }

    /// The best validation score recorded so far, or `None` when none is.
    ///
    /// # Errors
    /// [`Error::Toml`] or [`Error::Record`] for a damaged `best-score.toml` (a score that
    /// cannot be read is never taken as none, which would let any agent replace the
    /// best one).
    pub fn best_score(&self) -> Result<Option<BestScore>> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Record {
            episode: u64,
            score: f64,
        }
        let Some(r) = self.read_toml::<Record>(BEST_SCORE_FILE)? else {
            return Ok(None);
        };
        if !r.score.is_finite() {
            return Err(Error::Record {
                path: self.file(BEST_SCORE_FILE),
                reason: format!("score = {} is not finite", r.score),
            });
        }
        Ok(Some(BestScore {
            episode: r.episode,
            score: r.score,
        }))
    }

    /// The best validation score a training resumed from the checkpoint of episode
    /// `checkpoint_episode` compares new agents against, checked against `best/`: the
    /// episode of `best-score.toml` must be that of the agent in `best/`, unless that
    /// agent was saved after the checkpoint (a kill between the two writes; those
    /// episodes run again and rewrite both).
    ///
    /// # Errors
    /// A damaged record ([`RunDir::best_score`]), a lost `best/` sidecar, or
    /// [`Error::Record`] when the record and `best/` disagree.
    pub fn best_for_resume(&self, checkpoint_episode: u64) -> Result<Option<f64>> {
        let score = self.best_score()?;
        let dir = self.file(BEST_DIR);
        let mismatch = |reason: String| Error::Record {
            path: self.file(BEST_SCORE_FILE),
            reason,
        };
        if !agent_present(&dir)? {
            return match score {
                Some(b) => Err(mismatch(format!(
                    "it records the best agent of episode {}, but {} holds none",
                    b.episode,
                    dir.display()
                ))),
                None => Ok(None),
            };
        }
        let saved = helmsman_ddpg::checkpoint::saved_trainer(&dir)
            .map_err(|source| Error::Agent {
                what: "cannot read the best agent in",
                path: dir.clone(),
                source,
            })?
            .map_or(0, |t| t.episode);
        let agrees = score.is_some_and(|b| b.episode == saved);
        if agrees || saved > checkpoint_episode {
            return Ok(score.map(|b| b.score));
        }
        Err(mismatch(format!(
            "it records {}, but {} holds the agent of episode {saved}; restore the record, \
             or start the run again",
            score.map_or_else(
                || "no best agent".to_owned(),
                |b| format!("episode {}", b.episode)
            ),
            dir.display()
        )))
    }

    /// Records the best validation score (`validation_episodes`: how many episodes it
    /// is the mean of).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_best_score(&self, best: BestScore, validation_episodes: u64) -> Result<()> {
        self.write_record(BEST_SCORE_FILE, &best_score_text(best, validation_episodes))
    }

    #[cfg(feature = "ddpg")]
    /// Saves `agent` as the run's resumable checkpoint (with its replay buffer) and the
    /// digest of the run's records with it, in one atomic save.
    ///
    /// # Errors
    /// An unreadable record, or [`Error::Agent`] when the agent cannot be written.
    pub fn save_checkpoint(
        &self,
        agent: &DdpgAgent,
        state: &TrainerState,
        what: &'static str,
    ) -> Result<()> {
        let records = self.records_table(None)?;
        save_agent(agent, &self.checkpoint_dir(), true, state, &records, what)
    }

    #[cfg(feature = "ddpg")]
    /// Saves `agent` as the run's best agent, with the digest of the `best-score.toml`
    /// that is then written for `best` (`validation_episodes`: how many episodes the
    /// score is the mean of).
    ///
    /// # Errors
    /// As [`RunDir::save_checkpoint`], or the score that cannot be written.
    pub fn save_best(
        &self,
        agent: &DdpgAgent,
        state: &TrainerState,
        best: BestScore,
        validation_episodes: u64,
    ) -> Result<()> {
        let text = best_score_text(best, validation_episodes);
        let mut files = toml::Table::new();
        files.insert(
            BEST_SCORE_FILE.into(),
            digest::entry(text.as_bytes()).into(),
        );
        let mut records = toml::Table::new();
        records.insert("schema_version".into(), RECORDS_SCHEMA_VERSION.into());
        records.insert("files".into(), files.into());
        let what = "could not save the best agent in";
        save_agent(agent, &self.file(BEST_DIR), false, state, &records, what)?;
        self.write_record(BEST_SCORE_FILE, &text)
    }

    #[cfg(feature = "ddpg")]
    /// Saves `agent` as the run's final agent after a budget of `budget` episodes, with
    /// the digest of every record of the finished run (see [`RunDir::verify_finished`]).
    ///
    /// # Errors
    /// As [`RunDir::save_checkpoint`].
    pub fn save_final(&self, agent: &DdpgAgent, state: &TrainerState, budget: u64) -> Result<()> {
        let records = self.records_table(Some(budget))?;
        let what = "could not save the final agent in";
        save_agent(agent, &self.file(FINAL_DIR), false, state, &records, what)
    }

    /// The budget a finished run reached: `Some(None)` for a marker that records none,
    /// `None` when the run has not finished.
    #[must_use]
    pub fn done_len(&self) -> Option<Option<u64>> {
        let text = std::fs::read_to_string(self.file(DONE_MARKER)).ok()?;
        Some(
            text.lines()
                .find_map(|l| l.strip_prefix("len = "))
                .and_then(|v| v.trim().parse().ok()),
        )
    }

    /// Whether the run has finished with a budget of at least `len` episodes. A marker
    /// without a recorded budget counts as finished for any budget.
    #[must_use]
    pub fn is_done(&self, len: u64) -> bool {
        self.done_len()
            .is_some_and(|done| done.is_none_or(|d| d >= len))
    }

    /// Removes what the writes of a first checkpoint that did not complete left (the
    /// validation log, the best agent and its score), so that a run starting again
    /// compares no agent with a best one of the training that was cut. Called only on a
    /// fresh start that [`RunDir::reuse_refusal`] allowed (which refuses a run whose
    /// records show a checkpoint completed, see [`RunDir::lost_checkpoint`]).
    ///
    /// # Errors
    /// A record that cannot be removed.
    pub fn clear_first_checkpoint(&self) -> Result<()> {
        for name in [VALIDATION_FILE, BEST_SCORE_FILE] {
            let path = self.file(name);
            if path.is_file() {
                std::fs::remove_file(&path).map_err(write_err(&path))?;
            }
        }
        let best = self.file(BEST_DIR);
        if best.is_dir() {
            std::fs::remove_dir_all(&best).map_err(write_err(&best))?;
        }
        Ok(())
    }

    /// Writes the `done` marker for a budget of `len` episodes.
    ///
    /// # Errors
    /// The marker cannot be written.
    pub fn mark_done(&self, len: u64) -> Result<()> {
        self.write_record(DONE_MARKER, &done_text(len))
    }
}

/// The text of the `done` marker for a budget of `len` episodes.
fn done_text(len: u64) -> String {
    format!("finished\nlen = {len}\n")
}

/// The text of `best-score.toml` for `best`, the mean of `validation_episodes` episodes.
fn best_score_text(best: BestScore, validation_episodes: u64) -> String {
    format!(
        "# Best greedy validation return so far ({validation_episodes} fixed episodes).\nepisode = {}\nscore = {}\n",
        best.episode, best.score
    )
}

#[cfg(feature = "ddpg")]
/// Saves `agent` into agent folder `dir` with `records` in its sidecar.
fn save_agent(
    agent: &DdpgAgent,
    dir: &Path,
    replay: bool,
    state: &TrainerState,
    records: &toml::Table,
    what: &'static str,
) -> Result<()> {
    agent
        .save_checkpoint_with(dir, replay, Some(state), Some(records))
        .map_err(|source| Error::Agent {
            what,
            path: dir.to_path_buf(),
            source,
        })
}

/// Whether the agent folder `dir` holds a saved agent (see
/// [`helmsman_ddpg::checkpoint::presence`]).
fn agent_present(dir: &Path) -> Result<bool> {
    helmsman_ddpg::checkpoint::presence(dir)
        .map(|p| p == Presence::Saved)
        .map_err(|source| Error::Agent {
            what: "cannot use the agent folder",
            path: dir.to_path_buf(),
            source,
        })
}

/// The CSV rows (header skipped) whose first field is an episode before `episode`.
fn rows_before(text: &str, episode: u64) -> impl Iterator<Item = &str> {
    text.lines().skip(1).filter(move |l| {
        l.split(',')
            .next()
            .and_then(|e| e.parse::<u64>().ok())
            .is_some_and(|e| e < episode)
    })
}

// Its tests save agents: they need the `ddpg` feature.
#[cfg(all(test, feature = "ddpg"))]
mod tests;
