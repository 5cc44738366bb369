//! Training by augmented random search (`learner = "ars"`, [`helmsman_ars`]): each run
//! searches a linear policy from the zero policy (a residual run's base alone) on its
//! training environment, validates it on the fixed validation episodes of the DDPG runs
//! (every `validate_every` generations, before the first and after the last) and hands
//! on the best validated parameters, or the zero policy when none beat it.
//!
//! A run folder holds `ars-run.toml` (what the run is: search settings, environment,
//! residual base), `ars-state.toml` (the search's state, the best parameters and the
//! validation log, rewritten atomically after every generation, so a stopped run resumes
//! exactly), `ars-validation.csv` (the log, for people and plots), `ars-policy.toml` (the
//! parameters handed on) and the `done` marker. With `[train.ars.ssec]` every training
//! and validation episode runs with that steady-state error compensation, and the
//! record says so. The three TOML records start with a
//! digest line (FNV-1a 64 of the rest), so an edited or damaged record is refused, not
//! used. A run is resumed, and a finished one reused, only with the same record
//! ([`Asked`], through the one agreement check of every reuse,
//! [`crate::run_store::check_reusable`]); a raised generation budget continues a
//! finished run. The
//! `env.toml` and `residual.toml` that `helmsman evaluate` reads beside the policy are
//! held to the record ([`verify_finished`]).

use helmsman_ars::{Ars, ArsState, LinearPolicy, rollout};
use helmsman_env::{BatchEnv, Env, PathFollowingEnv};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

use super::TrainingError;
use super::runner;
use crate::baselines::residual::with_residual;
use crate::config::ArsTraining;
use crate::error::{Error, Result};
use crate::evaluation::{VALIDATION_EPISODES, validate_over};
use crate::run_store::RunDir;
use crate::spec::TrainSpec;

/// The record files of a random-search run (named in [`crate::run_store`], whose
/// digests cover them).
pub use crate::run_store::{
    ARS_LOG_FILE as LOG_FILE, ARS_POLICY_FILE as POLICY_FILE, ARS_RUN_FILE as RUN_FILE,
    ARS_STATE_FILE as STATE_FILE,
};

/// What a run is: the settings that decide its results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct RunRecord {
    search: helmsman_ars::ArsConfig,
    validate_every: u64,
    env: helmsman_env::EnvConfig,
    residual: Option<crate::config::ResidualConfig>,
    /// SSEC in the training and validation episodes (absent in older records).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ssec: Option<helmsman_env::SsecConfig>,
    /// Validation episodes per validation (absent, as in older records, for the default).
    #[serde(
        default = "default_validation_episodes",
        skip_serializing_if = "is_default_validation_episodes"
    )]
    validation_episodes: u64,
}

fn default_validation_episodes() -> u64 {
    VALIDATION_EPISODES
}

fn is_default_validation_episodes(n: &u64) -> bool {
    *n == VALIDATION_EPISODES
}

/// One validation of the search's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Validation {
    /// Generations completed when validated.
    generation: u64,
    /// Mean greedy return on the validation episodes.
    score: f64,
}

/// The resumable state of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Saved {
    search: ArsState,
    /// Validation return of the zero policy (the base alone).
    base_score: f64,
    /// The best validated parameters so far, with their validation.
    best: Option<(Validation, Vec<f64>)>,
    log: Vec<Validation>,
}

/// What a finished run hands on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandedOn {
    /// The policy.
    pub policy: LinearPolicy,
    /// Generation of the selected parameters (0: the zero policy).
    pub generation: u64,
    /// Their validation return.
    pub score: f64,
    /// The zero policy's (the base's) validation return.
    pub base_score: f64,
}

/// The specs trained by random search: every run in turn, each spreading its candidates
/// over `threads` environments. Finished runs are reused.
///
/// # Errors
/// A run that may not be resumed, or the first failure.
pub fn train_all<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    threads: usize,
    retrain: bool,
) -> anyhow::Result<()> {
    let specs: Vec<&TrainSpec> = specs.into_iter().collect();
    crate::run_store::check_reusable(Asked::runs(specs.iter().copied(), false), retrain)?;
    let todo = runner::pending(specs, retrain, |s| &s.name, |s| &s.dir, |s| s.episodes)?;
    let jobs = todo
        .into_iter()
        .map(|s| runner::Job {
            name: s.name.clone(),
            dirs: vec![s.dir.clone()],
            len: s.episodes,
            run: Box::new(move |bar| Ok(train_run(s, threads, bar)?)),
        })
        .collect();
    runner::run_jobs(jobs, 1, "generations")?;
    Ok(())
}

fn search_err(run: &RunDir) -> impl Fn(helmsman_ars::ArsError) -> Error + '_ {
    |source| Error::Search {
        run: run.path().to_path_buf(),
        source: Box::new(source),
    }
}

fn settings(spec: &TrainSpec) -> Result<&ArsTraining> {
    spec.ars.as_ref().ok_or_else(|| Error::Record {
        path: spec.dir.path().to_path_buf(),
        reason: "is not a random-search run".into(),
    })
}

/// The run's training environment (with its residual base, and its SSEC when
/// `[train.ars.ssec]` sets one).
fn training_env(spec: &TrainSpec) -> Result<PathFollowingEnv> {
    let env_err = |source| Error::Env {
        path: spec.dir.path().to_path_buf(),
        source: Box::new(source),
    };
    let mut env = PathFollowingEnv::new(spec.env.clone()).map_err(env_err)?;
    if let Some(ssec) = spec.ars.as_ref().and_then(|a| a.ssec) {
        env = env.with_reset_ssec(ssec).map_err(env_err)?;
    }
    with_residual(env, spec.residual.as_ref())
}

fn record(spec: &TrainSpec, a: &ArsTraining) -> RunRecord {
    RunRecord {
        search: a.search(spec.seed),
        validate_every: a.validate_every as u64,
        env: spec.env.clone(),
        residual: spec.residual.clone(),
        ssec: a.ssec,
        validation_episodes: a.validation_episodes,
    }
}

/// The first line of every record of a random-search run: the FNV-1a 64-bit hash of the
/// rest of the file, so that an edited or damaged record is refused on load instead of
/// resuming or evaluating other parameters.
const DIGEST_LINE: &str = "digest = \"fnv1a64:";

fn digest(text: &str) -> String {
    use helmsman_rl::replay::{FNV_OFFSET, fnv1a};
    format!("{:016x}", fnv1a(FNV_OFFSET, text.as_bytes()))
}

fn write_toml<T: Serialize>(dir: &RunDir, name: &str, what: &'static str, v: &T) -> Result<()> {
    let text = toml::to_string(v).map_err(|source| Error::TomlWrite { what, source })?;
    dir.write_record(name, &format!("{DIGEST_LINE}{}\"\n{text}", digest(&text)))
}

/// The body of a record after its digest line, if the digest matches.
fn checked<'t>(text: &'t str, path: &std::path::Path) -> Result<&'t str> {
    let refuse = |reason: &str| Error::Record {
        path: path.to_path_buf(),
        reason: format!(
            "{reason}; restore the file, or start the run again (--retrain, or delete the folder)"
        ),
    };
    let (first, body) = text
        .split_once('\n')
        .ok_or_else(|| refuse("holds no digest line"))?;
    let hex = first
        .strip_prefix(DIGEST_LINE)
        .and_then(|r| r.strip_suffix('"'))
        .ok_or_else(|| refuse("does not start with its digest line"))?;
    if hex != digest(body) {
        return Err(refuse("fails its digest: it was edited or damaged"));
    }
    Ok(body)
}

fn read_toml<T: for<'de> Deserialize<'de>>(dir: &RunDir, name: &str) -> Result<Option<T>> {
    let path = dir.file(name);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|source| Error::Read {
        path: path.clone(),
        source,
    })?;
    toml::from_str(checked(&text, &path)?)
        .map(Some)
        .map_err(|source| Error::Toml { path, source })
}

/// What a random-search run is asked to be, for the one agreement check of every reuse
/// ([`crate::run_store::check_reusable`]): a finished run is reused, and an unfinished
/// one resumed or continued, only when its `ars-run.toml` holds the record `spec` makes.
#[derive(Debug, Clone, Copy)]
pub struct Asked<'a> {
    spec: &'a TrainSpec,
    any_base_path: bool,
}

impl<'a> Asked<'a> {
    /// Run `spec` as it is asked. With `any_base_path` a residual base read from another
    /// file (a study re-scored from its results folder) agrees when the two files hold
    /// the same tuning.
    #[must_use]
    pub fn new(spec: &'a TrainSpec, any_base_path: bool) -> Self {
        Self {
            spec,
            any_base_path,
        }
    }

    /// Each spec of `specs` with its run folder, as [`crate::run_store::check_reusable`]
    /// takes them.
    pub fn runs(
        specs: impl IntoIterator<Item = &'a TrainSpec>,
        any_base_path: bool,
    ) -> impl Iterator<Item = (&'a RunDir, Self)> {
        specs
            .into_iter()
            .map(move |s| (&s.dir, Self::new(s, any_base_path)))
    }
}

impl crate::run_store::Agreement for Asked<'_> {
    /// The refusal of a run whose `ars-run.toml` disagrees with the spec, naming up to
    /// three settings with both values ([`crate::run_store::setting_differences`]).
    fn refusal(&self, run: &RunDir) -> Result<Option<String>> {
        let spec = self.spec;
        let Some(old) = read_toml::<RunRecord>(run, RUN_FILE)? else {
            return Ok(None);
        };
        let mut rec = record(spec, settings(spec)?);
        if self.any_base_path
            && let (Some(r), Some(o)) = (&mut rec.residual, &old.residual)
            && crate::baselines::los_tuning(&r.los, rec.env.vessel)?
                == crate::baselines::los_tuning(&o.los, old.env.vessel)?
        {
            r.los.clone_from(&o.los);
        }
        if old == rec {
            return Ok(None);
        }
        let changed: Vec<String> =
            crate::run_store::setting_differences(&old, &rec, "random-search record")?
                .iter()
                .take(3)
                .map(|d| d.describe("searched with"))
                .collect();
        let mut reason =
            format!("it was searched with other settings, environment or base ({RUN_FILE})");
        if !changed.is_empty() {
            reason = format!("{reason}: {}", changed.join("; "));
        }
        Ok(Some(reason))
    }
}

/// Checks the records `helmsman evaluate --policy` reads beside a finished random-search
/// run's policy against its digested `ars-run.toml`: `env.toml` must hold the recorded
/// environment, and `residual.toml` be present exactly for a residual run, with the
/// recorded authority and the tuning of the recorded base file.
///
/// # Errors
/// [`Error::Record`] naming the record that is missing, added or differs (or the base
/// file that cannot be read to check it), or a damaged `ars-run.toml`.
pub fn verify_finished(run: &RunDir) -> Result<()> {
    let refuse = |name: &str, reason: String| Error::Record {
        path: run.file(name),
        reason: format!("{reason}; restore it, or train the run again"),
    };
    let Some(rec) = read_toml::<RunRecord>(run, RUN_FILE)? else {
        return Err(refuse(
            RUN_FILE,
            "it is missing (a random-search run records what it is)".to_owned(),
        ));
    };
    let env = crate::run_store::ENV_FILE;
    match run.recorded_env()? {
        None => return Err(refuse(env, "it is missing".to_owned())),
        Some(e) if e != rec.env => {
            return Err(refuse(
                env,
                format!("it differs from the environment {RUN_FILE} records (edited or replaced)"),
            ));
        }
        Some(_) => {}
    }
    let name = crate::run_store::RESIDUAL_FILE;
    match (run.recorded_residual()?, &rec.residual) {
        (None, None) => Ok(()),
        (Some(_), None) => Err(refuse(
            name,
            format!("it was added: {RUN_FILE} records an end-to-end run"),
        )),
        (None, Some(_)) => Err(refuse(
            name,
            format!("it is missing: {RUN_FILE} records a residual run"),
        )),
        (Some(r), Some(c)) if r.authority != c.authority => Err(refuse(
            name,
            format!(
                "it records authority {}, {RUN_FILE} {}",
                r.authority, c.authority
            ),
        )),
        (Some(r), Some(c)) => {
            let base = crate::baselines::los_tuning(&c.los, rec.env.vessel).map_err(|e| {
                refuse(
                    name,
                    format!(
                        "its base cannot be checked against {}, the base file {RUN_FILE} \
                         records ({})",
                        c.los.display(),
                        crate::chain::describe(&e)
                    ),
                )
            })?;
            if base == r.base {
                Ok(())
            } else {
                Err(refuse(
                    name,
                    format!(
                        "its base differs from the tuning of {}, the base file {RUN_FILE} records",
                        c.los.display()
                    ),
                ))
            }
        }
    }
}

/// The saved state of a run that may continue, after checking its record; `None` for a
/// fresh run (whose record is then written).
fn resume_or_start(spec: &TrainSpec, rec: &RunRecord) -> Result<Option<Saved>, TrainingError> {
    // The agreement check of every reuse, again under the run's lock.
    if let Some(diff) = crate::run_store::Agreement::refusal(&Asked::new(spec, false), &spec.dir)? {
        return Err(TrainingError::Refused {
            run: spec.dir.path().to_path_buf(),
            diff,
        });
    }
    match read_toml::<RunRecord>(&spec.dir, RUN_FILE)? {
        Some(_) => Ok(read_toml(&spec.dir, STATE_FILE)?),
        None => {
            write_toml(&spec.dir, RUN_FILE, "random-search record", rec)?;
            // The records `helmsman evaluate --policy` reads, as a DDPG run's.
            spec.dir.write_env(&spec.env)?;
            if let Some(r) = &spec.residual {
                let kind = spec.env.vessel;
                let base = crate::baselines::los_tuning(&r.los, kind)?;
                let residual = crate::run_store::ResidualRecord {
                    authority: r.authority,
                    base,
                };
                spec.dir.write_residual(&r.los, kind, &residual)?;
            }
            Ok(None)
        }
    }
}

/// The validation return of `policy` over the run's validation episodes.
fn validate(policy: &LinearPolicy, env: &mut PathFollowingEnv, spec: &TrainSpec) -> Result<f64> {
    let episodes = spec
        .ars
        .as_ref()
        .map_or(VALIDATION_EPISODES, |a| a.validation_episodes);
    validate_over(&mut policy.clone(), env, episodes)
}

fn write_log(dir: &RunDir, s: &Saved) -> Result<()> {
    let mut csv = String::from("generation,validation_return\n");
    for v in &s.log {
        let _ = writeln!(csv, "{},{}", v.generation, v.score);
    }
    dir.write_record(LOG_FILE, &csv)
}

impl Saved {
    /// Keeps `params` as the best when their validation beats the best so far.
    fn consider(&mut self, v: Validation, params: &[f64]) {
        if self.best.as_ref().is_none_or(|(b, _)| v.score > b.score) {
            self.best = Some((v, params.to_vec()));
        }
    }
}

/// One batch of training environments per thread, each as wide as that thread's share
/// of a generation's episodes (both signs of its directions, every episode seed): the
/// candidates are scored in lockstep, with the same returns as one by one.
fn lockstep_batches(spec: &TrainSpec, threads: usize) -> Result<Vec<BatchEnv>> {
    let a = spec.ars.as_ref().map_or(1, |a| {
        let per_thread = a.directions.div_ceil(threads.max(1));
        2 * per_thread * a.episodes
    });
    (0..threads.max(1))
        .map(|_| {
            let envs = (0..a.max(1))
                .map(|_| training_env(spec))
                .collect::<Result<Vec<_>>>()?;
            BatchEnv::from_envs(envs).map_err(|source| Error::Env {
                path: spec.dir.path().join("env.toml"),
                source: Box::new(source),
            })
        })
        .collect()
}

/// Trains (or resumes, or continues) one run; the caller holds its lock.
fn train_run(spec: &TrainSpec, threads: usize, bar: &ProgressBar) -> Result<(), TrainingError> {
    let rec = record(spec, settings(spec)?);
    let mut val_env = training_env(spec)?;
    let (mut ars, mut saved) = start_or_resume(spec, &rec, &mut val_env)?;
    let mut envs = lockstep_batches(spec, threads)?;
    runner::resume_at(bar, ars.generation());
    while ars.generation() < spec.episodes {
        if crate::interrupt::requested() {
            return Err(TrainingError::Interrupted {
                run: spec.dir.path().to_path_buf(),
                episode: ars.generation(),
            });
        }
        generation(
            spec,
            &rec,
            (&mut ars, &mut saved),
            (&mut envs, &mut val_env),
            bar,
        )?;
    }
    finish(spec, &ars, saved, &mut val_env)
}

/// The search and its saved state: resumed from the run's state file, or started from
/// the zero policy, whose validation return is the base's score.
fn start_or_resume(
    spec: &TrainSpec,
    rec: &RunRecord,
    val_env: &mut PathFollowingEnv,
) -> Result<(Ars, Saved), TrainingError> {
    let err = search_err(&spec.dir);
    let (obs, act) = (
        val_env.observation_space().dim(),
        val_env.action_space().dim(),
    );
    if let Some(s) = resume_or_start(spec, rec)? {
        let ars = Ars::resume(rec.search.clone(), obs, act, &s.search).map_err(&err)?;
        return Ok((ars, s));
    }
    let ars = Ars::new(rec.search.clone(), obs, act).map_err(&err)?;
    let base_score = validate(ars.policy(), val_env, spec)?;
    let saved = Saved {
        search: ars.state(),
        base_score,
        best: None,
        log: vec![Validation {
            generation: 0,
            score: base_score,
        }],
    };
    Ok((ars, saved))
}

/// One generation: scores the candidates, steps the search, validates every
/// `validate_every` generations and rewrites the state and the log.
fn generation(
    spec: &TrainSpec,
    rec: &RunRecord,
    (ars, saved): (&mut Ars, &mut Saved),
    (envs, val_env): (&mut [BatchEnv], &mut PathFollowingEnv),
    bar: &ProgressBar,
) -> Result<(), TrainingError> {
    let err = search_err(&spec.dir);
    let (obs, act) = (ars.policy().obs_dim(), ars.policy().action_dim());
    let g = ars.ask();
    let returns = rollout::score_generation_lockstep(envs, &g, obs, act).map_err(&err)?;
    let update = ars.tell(&g, &returns).map_err(&err)?;
    let generation = ars.generation();
    if generation.is_multiple_of(rec.validate_every) {
        let v = Validation {
            generation,
            score: validate(ars.policy(), val_env, spec)?,
        };
        saved.log.push(v);
        saved.consider(v, ars.policy().params());
        progress(bar, v, saved);
    }
    saved.search = ars.state();
    write_toml(&spec.dir, STATE_FILE, "random-search state", saved)?;
    write_log(&spec.dir, saved)?;
    bar.set_position(generation);
    bar.set_message(format!("candidates' mean return {:.0}", update.mean_return));
    Ok(())
}

/// Hands on the best validated parameters and marks the run done. The final parameters
/// are a candidate too; validated here when the loop did not, without entering the
/// state, so that a run continued from here later follows the same path as one trained
/// straight through.
fn finish(
    spec: &TrainSpec,
    ars: &Ars,
    mut last: Saved,
    val_env: &mut PathFollowingEnv,
) -> Result<(), TrainingError> {
    if last.log.last().map(|v| v.generation) != Some(ars.generation()) {
        let v = Validation {
            generation: ars.generation(),
            score: validate(ars.policy(), val_env, spec)?,
        };
        last.consider(v, ars.policy().params());
    }
    let (obs, act) = (ars.policy().obs_dim(), ars.policy().action_dim());
    let handed = handed_on(&last, obs, act).map_err(search_err(&spec.dir))?;
    write_toml(&spec.dir, POLICY_FILE, "random-search policy", &handed)?;
    spec.dir.mark_done(spec.episodes)?;
    Ok(())
}

fn progress(bar: &ProgressBar, v: Validation, s: &Saved) {
    let best = s.best.as_ref().map_or(v.score, |(b, _)| b.score);
    let line = format!(
        "{}: validation return {:.1} after generation {} (best {:.1}; base {:.1})",
        bar.prefix(),
        v.score,
        v.generation,
        best,
        s.base_score
    );
    if bar.is_hidden() {
        eprintln!("{line}");
    }
    bar.set_message(line);
}

/// The best validated parameters if they beat the zero policy's validation return, else
/// the zero policy.
fn handed_on(s: &Saved, obs: usize, act: usize) -> Result<HandedOn, helmsman_ars::ArsError> {
    match &s.best {
        Some((v, params)) if v.score > s.base_score => Ok(HandedOn {
            policy: LinearPolicy::new(obs, act, params.clone())?,
            generation: v.generation,
            score: v.score,
            base_score: s.base_score,
        }),
        _ => Ok(HandedOn {
            policy: LinearPolicy::zeros(obs, act),
            generation: 0,
            score: s.base_score,
            base_score: s.base_score,
        }),
    }
}

/// Whether `run` is a finished random-search run (it holds [`POLICY_FILE`]).
#[must_use]
pub fn is_search_run(run: &RunDir) -> bool {
    run.file(POLICY_FILE).is_file()
}

/// The policy a finished random-search run hands on, `None` for a folder that is not
/// one; its observation width must be `obs_dim`.
///
/// # Errors
/// An unreadable policy file, or one of another observation width.
pub fn load(run: &RunDir, obs_dim: usize) -> Result<Option<HandedOn>> {
    let Some(h) = read_toml::<HandedOn>(run, POLICY_FILE)? else {
        return Ok(None);
    };
    // Deserialising skips the constructor's checks: rebuild through it.
    let policy = LinearPolicy::new(
        h.policy.obs_dim(),
        h.policy.action_dim(),
        h.policy.params().to_vec(),
    )
    .map_err(|e| Error::Record {
        path: run.file(POLICY_FILE),
        reason: e.to_string(),
    })?;
    if policy.obs_dim() != obs_dim {
        return Err(Error::Record {
            path: run.file(POLICY_FILE),
            reason: format!(
                "its policy reads {} observations, the environment gives {obs_dim}",
                policy.obs_dim()
            ),
        });
    }
    Ok(Some(HandedOn { policy, ..h }))
}

/// A Markdown list of random-search runs: generations, the parameters handed on and
/// their validation return against the base's.
///
/// # Errors
/// A run without its policy file.
pub fn runs_summary<'a>(specs: impl IntoIterator<Item = &'a TrainSpec>) -> Result<String> {
    let mut md = String::from(
        "**Training runs** (augmented random search; handed on: the parameters with the best validation return, or the base alone when none beat it)\n\n| run | generations | handed on | validation return | base |\n|---|---:|---|---:|---:|\n",
    );
    for s in specs {
        let h = load_any(&s.dir)?;
        let which = if h.generation == 0 {
            "base alone".to_owned()
        } else {
            format!("generation {}", h.generation)
        };
        let _ = writeln!(
            md,
            "| {} | {} | {which} | {:.0} | {:.0} |",
            s.name, s.episodes, h.score, h.base_score
        );
    }
    md.push('\n');
    Ok(md)
}

fn load_any(run: &RunDir) -> Result<HandedOn> {
    read_toml::<HandedOn>(run, POLICY_FILE)?.ok_or_else(|| Error::NotFinished {
        run: run.path().to_path_buf(),
    })
}
