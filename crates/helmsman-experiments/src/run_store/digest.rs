//! The digest of a run's records, saved with every agent the run saves and checked by
//! every reader.
//!
//! Every save of an agent ([`RunDir::save_checkpoint`], [`RunDir::save_best`],
//! [`RunDir::save_final`]) puts a `[records]` table into the agent's sidecar, where the
//! sidecar's own digest covers it and the sidecar's rename commits it together with the
//! agent: `schema_version`, and for each record file present the FNV-1a 64 hash and the
//! length of its bytes (`"fnv1a64:<16 hex digits>:<bytes>"`). The files are `env.toml`,
//! `guide-los.toml`, `residual.toml`, `transfer-source.toml`, `best-score.toml`,
//! `best/checkpoint.toml`, `validation.csv` and `training.csv`; `final/` adds the
//! episode budget and the entry of the `done` marker the run then writes for it (the
//! marker is written after `final/`, so its bytes are recorded as they will be). A
//! finished run's folder must hold none of a random-search run's records.
//!
//! - **Finished runs** ([`RunDir::verify_finished`], run by every reader of a finished
//!   run: evaluation, transfer, reports, a study's scoring): every file must be exactly
//!   as `final/` recorded it, present when recorded and absent when not; the `done`
//!   marker exactly as recorded, or absent (a kill between `final/` and the marker).
//!   Records saved before the marker's entry was kept bound its budget by `final/`'s.
//! - **Resumed and continued runs** ([`RunDir::verify_for_resume`], run by the one
//!   agreement check before anything is written): the files as `checkpoint/` recorded
//!   them, but for what a kill between the writes of one checkpoint leaves: the two
//!   logs may hold rows after the recorded bytes (a resume drops them), and a best agent
//!   saved after the checkpoint may stand in `best/` with the score its own sidecar
//!   recorded.
//!
//! A record that does not match is an [`Error::Record`] naming the file, never a default.
//! A sidecar without records, or of a lower schema, is refused (schemas only go forward).

use helmsman_ddpg::checkpoint::{SIDECAR_FILE, saved_records, saved_trainer};
use helmsman_rl::replay::{FNV_OFFSET, fnv1a};
use std::path::{Path, PathBuf};

use super::{
    BEST_DIR, BEST_SCORE_FILE, DONE_MARKER, ENV_FILE, FINAL_DIR, GUIDE_LOS_FILE, METRICS_FILE,
    RESIDUAL_FILE, RunDir, TRANSFER_SOURCE_FILE, VALIDATION_FILE,
};
use crate::error::{Error, Result, read_err};

/// Version of the `[records]` table written; a lower or a higher one is refused.
pub const RECORDS_SCHEMA_VERSION: i64 = 1;

/// The key of the table of file digests.
const FILES: &str = "files";
/// The key of the episode budget in `final/`'s records.
const BUDGET: &str = "budget";

/// The record files rewritten whole, by their name in the records.
const WHOLE: [&str; 5] = [
    ENV_FILE,
    GUIDE_LOS_FILE,
    RESIDUAL_FILE,
    TRANSFER_SOURCE_FILE,
    BEST_SCORE_FILE,
];
/// The logs, to which a training appends between saves.
const LOGS: [&str; 2] = [METRICS_FILE, VALIDATION_FILE];
/// The records of a random-search run, never in a DDPG run's folder: one added would
/// make its readers take the run for a random-search run.
const SEARCH: [&str; 4] = [
    super::ARS_RUN_FILE,
    super::ARS_STATE_FILE,
    super::ARS_LOG_FILE,
    super::ARS_POLICY_FILE,
];

/// The name of `best/`'s sidecar in the records.
fn best_sidecar() -> String {
    format!("{BEST_DIR}/{SIDECAR_FILE}")
}

/// The digest entry of `bytes`.
pub(super) fn entry(bytes: &[u8]) -> String {
    format!("fnv1a64:{:016x}:{}", fnv1a(FNV_OFFSET, bytes), bytes.len())
}

/// The length an entry records, if it parses.
fn entry_len(entry: &str) -> Option<usize> {
    entry.rsplit(':').next()?.parse().ok()
}

/// How strictly a file is compared with its entry.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Match {
    /// The same bytes.
    Exact,
    /// The recorded bytes, possibly followed by more (a log after a checkpoint).
    Prefix,
}

impl RunDir {
    /// The `[records]` table of the run's files as they are now (`budget`: `final/`'s).
    #[cfg_attr(not(feature = "ddpg"), allow(dead_code))]
    ///
    /// # Errors
    /// An unreadable record file.
    pub(super) fn records_table(&self, budget: Option<u64>) -> Result<toml::Table> {
        let mut files = toml::Table::new();
        let names = WHOLE
            .iter()
            .chain(LOGS.iter())
            .map(|n| (*n).to_owned())
            .chain(std::iter::once(best_sidecar()));
        for name in names {
            let path = self.file(&name);
            if path.is_file() {
                let bytes = std::fs::read(&path).map_err(read_err(&path))?;
                files.insert(name, entry(&bytes).into());
            }
        }
        let mut t = toml::Table::new();
        t.insert("schema_version".into(), RECORDS_SCHEMA_VERSION.into());
        if let Some(b) = budget {
            t.insert(BUDGET.into(), i64::try_from(b).unwrap_or(i64::MAX).into());
            files.insert(
                DONE_MARKER.into(),
                entry(super::done_text(b).as_bytes()).into(),
            );
        }
        t.insert(FILES.into(), files.into());
        Ok(t)
    }

    /// The records saved in the sidecar of agent folder `dir`, their schema checked.
    fn saved_table(&self, dir: &Path) -> Result<toml::Table> {
        let side = dir.join(SIDECAR_FILE);
        let refuse = |reason: String| Error::Record {
            path: side.clone(),
            reason,
        };
        let t = saved_records(dir)
            .map_err(|source| Error::Agent {
                what: "cannot read the records saved with the agent in",
                path: dir.to_path_buf(),
                source,
            })?
            .ok_or_else(|| {
                refuse(
                    "it records no digest of the run's files (saved by an earlier version); \
                     train the run again"
                        .to_owned(),
                )
            })?;
        match t.get("schema_version").and_then(toml::Value::as_integer) {
            Some(RECORDS_SCHEMA_VERSION) => Ok(t),
            v => Err(refuse(format!(
                "its records have schema_version {}, this version reads {RECORDS_SCHEMA_VERSION} \
                 (schemas only go forward); train the run again",
                v.map_or_else(|| "none".to_owned(), |v| v.to_string())
            ))),
        }
    }

    /// Checks a finished run's records against the digests saved with its final agent:
    /// every record file as `final/` recorded it, and a `done` marker with a budget no
    /// larger than the one trained. A run whose final agent is not written is not checked
    /// (its readers refuse it as unfinished).
    ///
    /// # Errors
    /// [`Error::Record`] naming the file that is missing, added, edited or damaged, or a
    /// final agent without records; [`Error::Agent`] for an unreadable sidecar.
    pub fn verify_finished(&self) -> Result<()> {
        if !self.is_finished() {
            return Ok(());
        }
        let t = self.saved_table(&self.file(FINAL_DIR))?;
        let files = file_table(&t);
        for name in WHOLE.iter().chain(LOGS.iter()) {
            self.check_file(name, files.get(*name), Match::Exact, FINAL_DIR)?;
        }
        self.check_file(
            &best_sidecar(),
            files.get(&best_sidecar()),
            Match::Exact,
            FINAL_DIR,
        )?;
        for name in SEARCH {
            self.check_file(name, None, Match::Exact, FINAL_DIR)?;
        }
        let budget = t.get(BUDGET).and_then(toml::Value::as_integer);
        match files.get(DONE_MARKER) {
            // Absent: a kill between `final/` and the marker (the run is not done).
            Some(_) if !self.file(DONE_MARKER).exists() => Ok(()),
            Some(recorded) => self.check_done(budget).and_then(|()| {
                self.check_file(DONE_MARKER, Some(recorded), Match::Exact, FINAL_DIR)
            }),
            None => self.check_done(budget),
        }
    }

    /// Checks the records of a run about to be resumed or continued against the digests
    /// saved with its checkpoint (see the module documentation for what a kill between
    /// a checkpoint's writes may leave). A run without a checkpoint is not checked.
    ///
    /// # Errors
    /// As [`RunDir::verify_finished`].
    pub fn verify_for_resume(&self) -> Result<()> {
        if !self.has_checkpoint()? {
            return Ok(());
        }
        let ckpt = self.checkpoint_dir();
        let t = self.saved_table(&ckpt)?;
        let files = file_table(&t);
        for name in [
            ENV_FILE,
            GUIDE_LOS_FILE,
            RESIDUAL_FILE,
            TRANSFER_SOURCE_FILE,
        ] {
            self.check_file(name, files.get(name), Match::Exact, super::CHECKPOINT_DIR)?;
        }
        for name in LOGS {
            self.check_file(name, files.get(name), Match::Prefix, super::CHECKPOINT_DIR)?;
        }
        let at = trainer_episode(&ckpt)?;
        let best = self.file(BEST_DIR);
        let newer = best.join(SIDECAR_FILE).is_file() && trainer_episode(&best)? > at;
        if !newer {
            let name = best_sidecar();
            self.check_file(&name, files.get(&name), Match::Exact, super::CHECKPOINT_DIR)?;
            return self.check_file(
                BEST_SCORE_FILE,
                files.get(BEST_SCORE_FILE),
                Match::Exact,
                super::CHECKPOINT_DIR,
            );
        }
        // A best agent saved after the checkpoint: its score is the checkpoint's record,
        // or the one the best agent's sidecar recorded before it was written.
        let own = self.saved_table(&best)?;
        let own = file_table(&own);
        let recorded = files.get(BEST_SCORE_FILE);
        if self
            .check_file(
                BEST_SCORE_FILE,
                recorded,
                Match::Exact,
                super::CHECKPOINT_DIR,
            )
            .is_ok()
        {
            return Ok(());
        }
        self.check_file(
            BEST_SCORE_FILE,
            own.get(BEST_SCORE_FILE),
            Match::Exact,
            BEST_DIR,
        )
    }

    /// Checks record `name` against its `recorded` entry (`None`: the save found no such
    /// file) in the records saved in agent folder `by`.
    fn check_file(
        &self,
        name: &str,
        recorded: Option<&toml::Value>,
        how: Match,
        by: &str,
    ) -> Result<()> {
        let path = self.file(name);
        let refuse = |what: &str| Error::Record {
            path: path.clone(),
            reason: format!("{what} since the run saved {by}/; restore it, or train the run again"),
        };
        let present = path.is_file();
        let Some(recorded) = recorded.and_then(toml::Value::as_str) else {
            return if present || path.exists() {
                Err(refuse("it was added"))
            } else {
                Ok(())
            };
        };
        if !present {
            return Err(refuse("it is missing"));
        }
        let bytes = std::fs::read(&path).map_err(read_err(&path))?;
        let len = entry_len(recorded).unwrap_or(usize::MAX);
        let covered = match how {
            Match::Exact => &bytes[..],
            Match::Prefix if len <= bytes.len() => &bytes[..len],
            Match::Prefix => return Err(refuse("it is shorter than recorded")),
        };
        if entry(covered) == recorded {
            Ok(())
        } else {
            Err(refuse("its contents changed (edited, damaged or replaced)"))
        }
    }

    /// Checks the `done` marker of a finished run against the `budget` its final agent
    /// recorded: a marker must record a budget, and no larger one (the whole check for
    /// records saved before the marker's entry was kept).
    fn check_done(&self, budget: Option<i64>) -> Result<()> {
        let Some(done) = self.done_len() else {
            return Ok(());
        };
        let refuse = |reason: String| Error::Record {
            path: self.file(DONE_MARKER),
            reason,
        };
        match (done, budget) {
            (Some(d), Some(b)) if i64::try_from(d).is_ok_and(|d| d <= b) => Ok(()),
            (None, _) => Err(refuse(
                "it records no episode budget (edited or damaged); restore it, or train the \
                 run again"
                    .to_owned(),
            )),
            (Some(d), b) => Err(refuse(format!(
                "it records a budget of {d} episodes, but the final agent was trained for {}; \
                 restore it, or train the run again",
                b.map_or_else(|| "an unrecorded budget".to_owned(), |b| b.to_string())
            ))),
        }
    }
}

/// The table of file digests in a `[records]` table (empty when absent).
fn file_table(t: &toml::Table) -> toml::Table {
    t.get(FILES)
        .and_then(toml::Value::as_table)
        .cloned()
        .unwrap_or_default()
}

/// The episode at which the agent in `dir` was saved (0 without trainer counters).
fn trainer_episode(dir: &Path) -> Result<u64> {
    saved_trainer(dir)
        .map(|t| t.map_or(0, |t| t.episode))
        .map_err(|source| Error::Agent {
            what: "cannot read the agent in",
            path: PathBuf::from(dir),
            source,
        })
}
