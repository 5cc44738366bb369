//! The reuse rules of the run store: a run is reused, continued or resumed only when
//! its records agree with what it is asked to be.

use helmsman_ddpg::DdpgConfig;
use helmsman_env::EnvConfig;
use helmsman_los::LosVesselConfig;
use serde::Serialize;
use std::collections::BTreeMap;

use super::{
    BEST_DIR, BEST_SCORE_FILE, CHECKPOINT_DIR, ENV_FILE, FINAL_DIR, GUIDE_LOS_FILE, METRICS_FILE,
    RESIDUAL_FILE, ResidualRecord, RunDir, TRANSFER_SOURCE_FILE, VALIDATION_FILE,
};
use crate::error::{Error, Refusal, Result};

/// What a run is asked to be: the settings its records must agree with to be reused.
#[derive(Debug, Clone, Copy)]
pub struct Expected<'a> {
    /// The agent configuration.
    pub agent: &'a DdpgConfig,
    /// The training environment.
    pub env: &'a EnvConfig,
    /// The guide's LOS tuning, for a guided run.
    pub guide: Option<&'a LosVesselConfig>,
    /// The finished run it starts from, for a transferred run.
    pub transfer_from: Option<&'a RunDir>,
    /// The residual base and authority, for a residual run.
    pub residual: Option<&'a ResidualRecord>,
}

/// A learner's side of the one agreement check ([`check_reusable`]): what a run is asked
/// to be, and why its records say it may not be reused, continued or resumed as that.
/// A DDPG run is asked as an [`Expected`] ([`RunDir::reuse_refusal`]); a random-search
/// run as a [`crate::training::ars::Asked`]. Both compare their records setting by
/// setting through [`setting_differences`], so that a refusal names the setting with
/// both values.
pub trait Agreement {
    /// Why `run` may not be reused as asked; `None` when it may be.
    ///
    /// # Errors
    /// An unreadable or damaged record.
    fn refusal(&self, run: &RunDir) -> Result<Option<String>>;
}

impl Agreement for Expected<'_> {
    fn refusal(&self, run: &RunDir) -> Result<Option<String>> {
        run.reuse_refusal(self)
    }
}

/// One setting in which two records differ ([`setting_differences`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// The setting, `table.key` for a nested one.
    pub key: String,
    /// Its value in the record on disk (`None`: absent there).
    pub saved: Option<toml::Value>,
    /// Its value in what the run is asked to be (`None`: absent there).
    pub requested: Option<toml::Value>,
}

impl Difference {
    /// `key: {verb} A, requested B` (`absent` for a side without it), e.g.
    /// `reward.sigma: trained with 10, requested 25`.
    #[must_use]
    pub fn describe(&self, verb: &str) -> String {
        let show = |v: &Option<toml::Value>| {
            v.as_ref()
                .map_or_else(|| "absent".to_owned(), ToString::to_string)
        };
        format!(
            "{}: {verb} {}, requested {}",
            self.key,
            show(&self.saved),
            show(&self.requested)
        )
    }

    /// `` `key = A` `` of one side (`(nothing)` when it lacks the setting).
    fn line(&self, v: &Option<toml::Value>) -> String {
        v.as_ref()
            .map_or_else(|| "(nothing)".to_owned(), |v| format!("{} = {v}", self.key))
    }
}

/// The record comparison of every reuse check: the settings of two records (anything
/// serialisable as a TOML table, nested tables read as `table.key`) that differ, in key
/// order, with both values. Empty when every setting agrees.
///
/// # Errors
/// A record that cannot be serialised as a TOML table (`what` names it).
pub fn setting_differences<T: Serialize>(
    saved: &T,
    requested: &T,
    what: &'static str,
) -> Result<Vec<Difference>> {
    let (was, now) = (flat_settings(saved, what)?, flat_settings(requested, what)?);
    let mut keys: Vec<&String> = was.keys().chain(now.keys()).collect();
    keys.sort();
    keys.dedup();
    Ok(keys
        .into_iter()
        .filter(|k| was.get(*k) != now.get(*k))
        .map(|k| Difference {
            key: k.clone(),
            saved: was.get(k).cloned(),
            requested: now.get(k).cloned(),
        })
        .collect())
}

impl RunDir {
    /// Why the run may not be reused, continued or resumed as `expected`: another
    /// agent configuration, environment, transfer source, residual base or guide than
    /// its records say (a guide or transfer source recorded but not asked for counts
    /// too), a missing record, or a run that trained past a checkpoint it no longer
    /// holds ([`RunDir::lost_checkpoint`]). `None` when it may be, and for a run
    /// without a checkpoint whose records show no checkpoint completed (nothing to
    /// reuse: it starts again).
    ///
    /// This is the one agreement check of every way a run is reused: an experiment's
    /// reuse of a finished run ([`check_reusable`]), a resume, a finished run continued
    /// with a raised budget, and a transferred run; each caller runs it before it writes
    /// anything in the run folder.
    ///
    /// The records are checked first against the digests saved with the checkpoint
    /// ([`RunDir::verify_for_resume`]).
    ///
    /// # Errors
    /// An unreadable checkpoint or record, or one that fails its digest.
    pub fn reuse_refusal(&self, expected: &Expected<'_>) -> Result<Option<String>> {
        if !self.has_checkpoint()? {
            // A finished run, or one that trained past a checkpoint, that lost its
            // checkpoint is no fresh start: that would overwrite its logs and agents.
            if self.is_finished() {
                return Ok(Some(format!(
                    "it holds a finished training ({FINAL_DIR}/) but no {CHECKPOINT_DIR}/ \
                     to continue from"
                )));
            }
            return self.lost_checkpoint();
        }
        self.verify_for_resume()?;
        let ckpt = self.checkpoint_dir();
        let saved =
            helmsman_ddpg::checkpoint::saved_config(&ckpt).map_err(|source| Error::Agent {
                what: "cannot read the checkpoint",
                path: ckpt,
                source,
            })?;
        if let Some(diff) = learner_config_difference(&saved, expected.agent) {
            return Ok(Some(diff));
        }
        if let Some(diff) = self.env_difference(expected.env)? {
            return Ok(Some(diff));
        }
        if let Some(diff) = self.transfer_difference(expected.transfer_from)? {
            return Ok(Some(diff));
        }
        if let Some(diff) = self.residual_difference(expected.residual)? {
            return Ok(Some(diff));
        }
        self.guide_difference(expected.guide)
    }

    /// Why a run that has not finished and holds no loadable checkpoint is no fresh
    /// start: its records show a checkpoint completed, so the checkpoint was deleted,
    /// emptied or replaced, and starting again would overwrite the logs and agents of
    /// the episodes trained. `None` when they show none completed: a run killed before
    /// its first checkpoint, or during the writes of its first one (which starts again,
    /// as it would have; [`RunDir::clear_first_checkpoint`] then removes what that
    /// checkpoint had written).
    ///
    /// A checkpoint writes the validation log's row first, then the best agent, then
    /// the checkpoint, so the records of a completed one are: more than one validation
    /// row; training rows of episodes at or after the one validated (trained after it);
    /// a best agent or score without a validation row, or of another episode.
    ///
    /// # Errors
    /// An unreadable record.
    pub fn lost_checkpoint(&self) -> Result<Option<String>> {
        let lost = |what: String| {
            Some(format!(
                "{what}, but no loadable {CHECKPOINT_DIR}/ to resume from (deleted, emptied \
                 or replaced)"
            ))
        };
        let rows = |text: Option<String>| -> Vec<String> {
            text.unwrap_or_default()
                .lines()
                .skip(1)
                .filter(|l| !l.trim().is_empty())
                .map(str::to_owned)
                .collect()
        };
        let first = |row: &str| {
            row.split(',')
                .next()
                .and_then(|e| e.trim().parse::<u64>().ok())
        };
        let validated = rows(self.read_record(VALIDATION_FILE)?);
        let best = self.file(BEST_DIR).exists() || self.file(BEST_SCORE_FILE).exists();
        let at = match validated.as_slice() {
            [] if best => {
                return Ok(lost(format!(
                    "it holds a best agent ({BEST_DIR}/ or {BEST_SCORE_FILE}) but no \
                     checkpoint in {VALIDATION_FILE}"
                )));
            }
            [] => return Ok(None),
            [row] => match first(row) {
                Some(e) => e,
                None => {
                    return Ok(lost(format!(
                        "its {VALIDATION_FILE} holds a row that is not a checkpoint's"
                    )));
                }
            },
            more => {
                return Ok(lost(format!(
                    "its {VALIDATION_FILE} records {} checkpoints",
                    more.len()
                )));
            }
        };
        let trained = rows(self.read_record(METRICS_FILE)?)
            .iter()
            .filter_map(|r| first(r))
            .max();
        if let Some(last) = trained.filter(|&e| e >= at) {
            return Ok(lost(format!(
                "its {METRICS_FILE} records training after the checkpoint of episode {at} \
                 (up to episode {})",
                last + 1
            )));
        }
        Ok(match self.best_score()? {
            Some(b) if b.episode != at => lost(format!(
                "its {BEST_SCORE_FILE} records the best agent of episode {}, its \
                 {VALIDATION_FILE} a checkpoint of episode {at}",
                b.episode
            )),
            _ => None,
        })
    }

    /// Why a run cannot continue as a residual run on `requested` (or end to end when
    /// `None`).
    fn residual_difference(&self, requested: Option<&ResidualRecord>) -> Result<Option<String>> {
        let saved = self.recorded_residual()?;
        Ok(match (saved, requested) {
            (None, None) => None,
            (Some(s), Some(r)) if s == *r => None,
            (None, Some(_)) => Some(format!(
                "trained end to end (no {RESIDUAL_FILE}), requested as a residual correction"
            )),
            (Some(s), None) => Some(format!(
                "trained as a residual correction (authority {}), requested end to end",
                s.authority
            )),
            (Some(s), Some(r)) => Some(format!(
                "trained as a residual correction of authority {} on LOS λ = {}, Δ = {} L_pp ({:?}), requested authority {} on λ = {}, Δ = {} L_pp ({:?})",
                s.authority,
                s.base.lambda,
                s.base.lookahead_lpp,
                s.base.guidance,
                r.authority,
                r.base.lambda,
                r.base.lookahead_lpp,
                r.base.guidance
            )),
        })
    }

    /// How the recorded environment differs from `env` (at most three settings named),
    /// or that none is recorded; `None` when they agree.
    fn env_difference(&self, env: &EnvConfig) -> Result<Option<String>> {
        let Some(saved) = self.recorded_env()? else {
            return Ok(Some(format!("no record of its environment ({ENV_FILE})")));
        };
        if saved == *env {
            return Ok(None);
        }
        let changed: Vec<String> = setting_differences(&saved, env, "environment")?
            .iter()
            .take(3)
            .map(|d| d.describe("trained with"))
            .collect();
        Ok(Some(if changed.is_empty() {
            "trained in another environment".to_string()
        } else {
            format!("environment {}", changed.join("; "))
        }))
    }

    /// Why a run cannot be reused as transferred from `source` (or as trained from
    /// scratch when `None`): its source agent has been trained again since, the run has
    /// no record of it, or it records a transfer that is not asked for.
    fn transfer_difference(&self, source: Option<&RunDir>) -> Result<Option<String>> {
        let rec = self.read_toml::<toml::Table>(TRANSFER_SOURCE_FILE)?;
        let (rec, source) = match (rec, source) {
            (None, None) => return Ok(None),
            (Some(rec), None) => {
                let from = rec.get("run").and_then(|v| v.as_str()).unwrap_or("?");
                return Ok(Some(format!(
                    "transferred from {from} ({TRANSFER_SOURCE_FILE}), requested from scratch"
                )));
            }
            (None, Some(_)) => {
                return Ok(Some(format!(
                    "no record of the agent it was transferred from ({TRANSFER_SOURCE_FILE})"
                )));
            }
            (Some(rec), Some(source)) => (rec, source),
        };
        let was = rec.get("agent").and_then(|v| v.as_str()).unwrap_or("");
        let now = source.agent_identity()?;
        Ok((was != now).then(|| {
            format!(
                "transferred from an agent of {} that has since been trained again ({was}, now {now})",
                source.root.display()
            )
        }))
    }

    /// Why a run cannot continue guided by the tuning `requested` (or unguided when
    /// `None`).
    fn guide_difference(&self, requested: Option<&LosVesselConfig>) -> Result<Option<String>> {
        let saved = self.recorded_guide()?;
        let (saved, requested) = match (saved, requested) {
            (None, None) => return Ok(None),
            (Some(s), None) => {
                return Ok(Some(format!(
                    "guided by LOS λ = {}, Δ = {} L_pp ({GUIDE_LOS_FILE}), requested unguided",
                    s.lambda, s.lookahead_lpp
                )));
            }
            (None, Some(_)) => {
                return Ok(Some(format!(
                    "no record of its LOS guide ({GUIDE_LOS_FILE})"
                )));
            }
            (Some(s), Some(r)) => (s, r),
        };
        Ok((saved != *requested).then(|| {
            format!(
                "guided by LOS λ = {}, Δ = {} L_pp, requested λ = {}, Δ = {} L_pp",
                saved.lambda, saved.lookahead_lpp, requested.lambda, requested.lookahead_lpp
            )
        }))
    }
}

/// The one agreement check of every way a run of either learner is reused (an
/// experiment's or a study's reuse of a finished run, a resume, a continuation with a
/// raised budget, a transfer, a re-scoring): refuses to reuse, continue or resume runs
/// whose records disagree with what they are asked to be ([`Agreement`]), all of them
/// named, before anything is written (unless `retrain`, which starts them again).
/// Without it a changed agent, environment, search, guide or transfer source would
/// silently keep the old results.
///
/// # Errors
/// [`Error::Refused`] listing every such run, or an unreadable checkpoint or record.
pub fn check_reusable<'a, A: Agreement>(
    runs: impl IntoIterator<Item = (&'a RunDir, A)>,
    retrain: bool,
) -> Result<()> {
    if retrain {
        return Ok(());
    }
    let mut refusals = Vec::new();
    for (run, asked) in runs {
        if let Some(reason) = asked.refusal(run)? {
            refusals.push(Refusal {
                run: run.root.clone(),
                reason,
            });
        }
    }
    if refusals.is_empty() {
        Ok(())
    } else {
        Err(Error::Refused { refusals })
    }
}

/// Every setting of a record as `table.key` → value.
fn flat_settings<T: Serialize>(
    record: &T,
    what: &'static str,
) -> Result<BTreeMap<String, toml::Value>> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut BTreeMap<String, toml::Value>) {
        for (k, v) in t {
            let key = format!("{prefix}{k}");
            match v {
                toml::Value::Table(sub) => walk(&format!("{key}."), sub, out),
                other => {
                    out.insert(key, other.clone());
                }
            }
        }
    }
    let table =
        toml::Table::try_from(record).map_err(|source| Error::TomlWrite { what, source })?;
    let mut out = BTreeMap::new();
    walk("", &table, &mut out);
    Ok(out)
}

/// The first setting in which two agent configurations differ, ignoring what a resume may
/// change (libtorch threads and device) and the guide schedule (which follows the episode
/// budget, and a continued run keeps its own); `None` when they agree.
#[must_use]
pub fn learner_config_difference(saved: &DdpgConfig, requested: &DdpgConfig) -> Option<String> {
    let norm = |c: &DdpgConfig| {
        let mut c = c.clone();
        c.threads = 1;
        c.device = helmsman_ddpg::DeviceRequest::Cpu;
        c.guide = None;
        c
    };
    match setting_differences(&norm(saved), &norm(requested), "agent configuration") {
        Ok(diffs) => diffs.first().map(|d| {
            format!(
                "checkpoint `{}`, requested `{}`",
                d.line(&d.saved),
                d.line(&d.requested)
            )
        }),
        Err(e) => Some(format!("the agent configurations cannot be compared: {e}")),
    }
}
