//! Pieces shared by the experiments: training runs with checkpoints and resume, the LOS
//! baseline as a [`Policy`], evaluation runs, trajectory files and figures.

use anyhow::{Context, Result, anyhow, bail};
use helmsman_ddpg::{DdpgAgent, DdpgConfig, GreedyPolicy, LoadOptions, TransferMapping};
use helmsman_env::{
    Env, EnvConfig, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy, StepInfo,
    VesselKind, evaluate, vessel_model,
};
use helmsman_frames::wrap_to_pi;
use helmsman_los::{LosAutopilot, LosConfig, LosInput, LosVesselConfig, PathErrors};
use helmsman_plot::{Figure, Panel, Series};
use helmsman_rl::{
    EpisodeMetrics, GuideConfig as RlGuide, Schedule, ScheduleUnit, TrainHooks, TrainerConfig,
    TrainerState, train,
};
use helmsman_vessel::Current;
use indicatif::ProgressBar;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::config::{ExperimentConfig, GuideConfig};

/// Folder (inside a run folder) holding the resumable training checkpoint.
pub const CHECKPOINT_DIR: &str = "checkpoint";
/// Folder (inside a run folder) holding the final trained agent.
pub const FINAL_DIR: &str = "final";
/// Folder (inside a run folder) holding the agent that scored best on the validation
/// episodes at a checkpoint; evaluations use it when present.
pub const BEST_DIR: &str = "best";
/// Validation score of the agent in [`BEST_DIR`] (TOML: `episode`, `score`).
pub const BEST_SCORE_FILE: &str = "best-score.toml";
/// Number of fixed validation episodes run with the greedy policy at every checkpoint.
pub const VALIDATION_EPISODES: u64 = 10;
/// Seeds of the validation episodes start here (training episodes use other seeds).
const VALIDATION_SEED: u64 = 0x5EED_0000_0000;
/// Greedy validation return at every checkpoint of a run (CSV: `episode,score`).
pub const VALIDATION_FILE: &str = "validation.csv";
/// Per-episode training metrics of a run.
pub const METRICS_FILE: &str = "training.csv";
/// Default LOS tuning file.
pub const LOS_CONFIG: &str = "configs/los.toml";
/// The LOS tuning a guided run was trained with (inside its run folder; TOML of one
/// vessel's table of `configs/los.toml`), written before its first episode. A guided run
/// with a checkpoint but no record is not reused (it predates the record).
pub const GUIDE_LOS_FILE: &str = "guide-los.toml";
/// The environment a run was trained in (inside its run folder; an env TOML), written
/// before its first episode.
pub const ENV_FILE: &str = "env.toml";

/// The guide tuning a run folder records, or `None` when it has no record.
fn recorded_guide(run_dir: &Path) -> Result<Option<LosVesselConfig>> {
    let p = run_dir.join(GUIDE_LOS_FILE);
    if !p.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p)?;
    toml::from_str(&text)
        .map(Some)
        .map_err(|e| anyhow!("{}: {e}", p.display()))
}

/// File in a transferred run's folder naming the agent it started from.
pub const TRANSFER_SOURCE_FILE: &str = "transfer-source.toml";

/// The identity of the agent a finished run hands on: the name of its tensor file, which
/// carries a hash of the parameters (`tensors-<hash>.bin`).
fn agent_identity(run_dir: &Path) -> Result<String> {
    let dir = selected_agent_dir(run_dir);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with("tensors-"))
        .collect();
    names.sort();
    names
        .pop()
        .ok_or_else(|| anyhow!("{} holds no saved agent", dir.display()))
}

/// Why a transferred run cannot be reused: the agent it started from has been trained
/// again since, or the run has no record of it. `None` when it is the same one.
fn transfer_difference(spec: &TrainSpec) -> Result<Option<String>> {
    let (Some((from, _)), p) = (&spec.init_from, spec.dir.join(TRANSFER_SOURCE_FILE)) else {
        return Ok(None);
    };
    if !p.is_file() {
        return Ok(Some(format!(
            "no record of the agent it was transferred from ({TRANSFER_SOURCE_FILE})"
        )));
    }
    let text = std::fs::read_to_string(&p)?;
    let rec: toml::Table = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", p.display()))?;
    let was = rec.get("agent").and_then(|v| v.as_str()).unwrap_or("");
    let now = agent_identity(from)?;
    Ok((was != now).then(|| {
        format!(
            "transferred from an agent of {} that has since been trained again ({was}, now {now})",
            from.display()
        )
    }))
}

/// Why a guided run cannot continue with the guide tuning `requested`: it was guided by
/// another, or it has no record of its guide. `None` when they agree.
fn guide_difference(spec: &TrainSpec, requested: &LosVesselConfig) -> Result<Option<String>> {
    let Some(saved) = recorded_guide(&spec.dir)? else {
        return Ok(Some(format!(
            "no record of its LOS guide ({GUIDE_LOS_FILE})"
        )));
    };
    Ok((saved != *requested).then(|| {
        format!(
            "guided by LOS λ = {}, Δ = {} L_pp, requested λ = {}, Δ = {} L_pp",
            saved.lambda, saved.lookahead_lpp, requested.lambda, requested.lookahead_lpp
        )
    }))
}

/// How the environment a run recorded when it started (`env.toml`) differs from the one
/// its spec asks for (at most three settings named), or that it recorded none; `None`
/// when they agree.
fn env_difference(spec: &TrainSpec) -> Result<Option<String>> {
    let p = spec.dir.join(ENV_FILE);
    if !p.is_file() {
        return Ok(Some(format!("no record of its environment ({ENV_FILE})")));
    }
    let saved = load_env(&p)?;
    if saved == spec.env {
        return Ok(None);
    }
    let (was, now) = (flat_settings(&saved)?, flat_settings(&spec.env)?);
    let changed: Vec<String> = now
        .iter()
        .filter(|(k, v)| was.get(*k) != Some(*v))
        .take(3)
        .map(|(k, v)| {
            let old = was
                .get(k)
                .map_or_else(|| "absent".to_string(), ToString::to_string);
            format!("{k}: trained with {old}, requested {v}")
        })
        .collect();
    Ok(Some(if changed.is_empty() {
        "trained in another environment".to_string()
    } else {
        format!("environment {}", changed.join("; "))
    }))
}

/// Every setting of an environment config as `table.key` → value.
fn flat_settings(env: &EnvConfig) -> Result<std::collections::BTreeMap<String, toml::Value>> {
    fn walk(
        prefix: &str,
        t: &toml::Table,
        out: &mut std::collections::BTreeMap<String, toml::Value>,
    ) {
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
    let table = toml::Table::try_from(env).map_err(|e| anyhow!("{e}"))?;
    let mut out = std::collections::BTreeMap::new();
    walk("", &table, &mut out);
    Ok(out)
}

/// Parses a vessel name of the experiment files.
pub fn vessel_kind(name: &str) -> Result<VesselKind> {
    match name {
        "mariner" => Ok(VesselKind::Mariner),
        "tanker" => Ok(VesselKind::Tanker),
        "container" => Ok(VesselKind::Container),
        other => bail!("unknown vessel `{other}`"),
    }
}

/// Display name of a vessel.
#[must_use]
pub fn vessel_title(kind: VesselKind) -> &'static str {
    match kind {
        VesselKind::Mariner => "Mariner",
        VesselKind::Tanker => "Tanker",
        VesselKind::Container => "Container",
    }
}

/// Factor that shows a vessel's rudder state in the sign convention of its command: the
/// MSS Mariner negates its command internally (δ settles at −δ_c), the other models do not.
#[must_use]
pub fn rudder_display_sign(kind: VesselKind) -> f64 {
    if kind == VesselKind::Mariner {
        -1.0
    } else {
        1.0
    }
}

/// Reads an environment config file.
pub fn load_env(path: &Path) -> Result<EnvConfig> {
    EnvConfig::from_file(path).map_err(|e| anyhow!("{e}"))
}

/// Reads the agent config file.
pub fn load_agent(path: &Path) -> Result<DdpgConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("could not read agent config {}", path.display()))?;
    DdpgConfig::from_toml_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The LOS autopilot of a vessel, tuned by `configs/los.toml`.
pub fn los_autopilot(kind: VesselKind) -> Result<LosAutopilot> {
    los_autopilot_from(Path::new(LOS_CONFIG), kind)
}

/// The LOS tuning of a vessel in the file `file` (layout of `configs/los.toml`).
pub fn los_tuning(file: &Path, kind: VesselKind) -> Result<LosVesselConfig> {
    let cfg = LosConfig::load(&super::resolve(file)).map_err(|e| anyhow!("{e}"))?;
    cfg.vessel(kind.name())
        .copied()
        .map_err(|e| anyhow!("{}: {e}", file.display()))
}

/// The LOS autopilot of a vessel, tuned by the file `file` (layout of `configs/los.toml`).
pub fn los_autopilot_from(file: &Path, kind: VesselKind) -> Result<LosAutopilot> {
    let v = &los_tuning(file, kind)?;
    let model = vessel_model(kind);
    crate::los_vessel::los_autopilot(model.as_ref(), v)
        .map_err(|e| anyhow!("LOS for {}: {e}", kind.name()))
}

/// The LOS autopilot acting through the environment's side information: it reads the
/// true path-frame errors (never the SSEC-shifted observation) and returns the rudder
/// command normalised by the vessel's rudder limit.
#[derive(Debug, Clone)]
pub struct LosPolicy {
    los: LosAutopilot,
}

impl LosPolicy {
    /// Wraps an autopilot.
    #[must_use]
    pub fn new(los: LosAutopilot) -> Self {
        Self { los }
    }
}

impl Policy<StepInfo> for LosPolicy {
    fn act(&mut self, _observation: &[f64], info: &StepInfo) -> Vec<f64> {
        let input = LosInput {
            psi: info.pose.psi,
            r: info.velocity.r,
            beta: wrap_to_pi(info.course - info.pose.psi),
            path: PathErrors::from(&info.path),
        };
        // A failure (non-finite state) yields NaN, which the environment rejects loudly.
        let rudder = self.los.rudder(&input).unwrap_or(f64::NAN);
        vec![rudder / info.rudder_limit]
    }
}

/// Everything that defines one training run.
#[derive(Debug, Clone)]
pub struct TrainSpec {
    /// Run name (also the progress-bar label).
    pub name: String,
    /// Run folder.
    pub dir: PathBuf,
    /// Training environment.
    pub env: EnvConfig,
    /// Agent hyper-parameters (seed included).
    pub agent: DdpgConfig,
    /// Episodes.
    pub episodes: u64,
    /// Checkpoint period in episodes.
    pub checkpoint_every: u64,
    /// Seed of the episode resets.
    pub seed: u64,
    /// LOS guidance for guided training.
    pub guide: Option<GuideConfig>,
    /// Start from this finished run's agent, mapping inputs (transfer learning).
    pub init_from: Option<(PathBuf, TransferMapping)>,
}

struct Hooks<'a> {
    bar: &'a ProgressBar,
    metrics: std::fs::File,
    checkpoint: PathBuf,
    last_returns: Vec<f64>,
    run_dir: PathBuf,
    validation: PathFollowingEnv,
    best: Option<f64>,
    los_score: f64,
}

/// Mean return of the greedy policy over the fixed validation episodes (training
/// environment, random spawns and currents drawn from fixed seeds, no exploration noise).
fn validate(agent: &DdpgAgent, env: &mut PathFollowingEnv) -> Result<f64, String> {
    validate_policy(&mut agent.as_policy(), env)
}

/// Mean return of `policy` over the fixed validation episodes.
pub(crate) fn validate_policy(
    policy: &mut dyn Policy<StepInfo>,
    env: &mut PathFollowingEnv,
) -> Result<f64, String> {
    let mut total = 0.0;
    for k in 0..VALIDATION_EPISODES {
        policy.reset();
        let (mut obs, mut info) = env.reset(VALIDATION_SEED + k).map_err(|e| e.to_string())?;
        loop {
            let a = policy.act(&obs, &info);
            let s = env.step(&a).map_err(|e| e.to_string())?;
            total += s.reward;
            if s.terminated || s.truncated {
                break;
            }
            obs = s.observation;
            info = s.info;
        }
    }
    Ok(total / VALIDATION_EPISODES as f64)
}

/// Appends `episode,score,los_score` to the validation log (`los_score`: LOS on the same
/// episodes, for reference), replacing rows of the same or later episodes (a resumed run
/// validates those checkpoints again).
fn append_validation(path: &Path, episode: u64, score: f64, los: f64) -> std::io::Result<()> {
    let mut text = String::from("episode,score,los_score\n");
    for l in std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .skip(1)
    {
        if l.split(',')
            .next()
            .and_then(|e| e.parse::<u64>().ok())
            .is_some_and(|e| e < episode)
        {
            text.push_str(l);
            text.push('\n');
        }
    }
    let _ = writeln!(text, "{episode},{score},{los}");
    helmsman_ddpg::checkpoint::write_atomic(path, text.as_bytes())
        .map_err(|e| std::io::Error::other(e.to_string()))
}

fn read_best(run_dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(run_dir.join(BEST_SCORE_FILE)).ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix("score = "))
        .and_then(|v| v.trim().parse().ok())
}

impl TrainHooks<DdpgAgent> for Hooks<'_> {
    fn on_episode(&mut self, m: &EpisodeMetrics) {
        let _ = writeln!(self.metrics, "{}", m.to_csv_row());
        let _ = self.metrics.flush();
        self.last_returns.push(m.episode_return);
        let k = self.last_returns.len().min(10);
        let mean: f64 = self.last_returns[self.last_returns.len() - k..]
            .iter()
            .sum::<f64>()
            / k as f64;
        self.bar.set_position(m.episode + 1);
        if self.bar.is_hidden() && (m.episode + 1) % 10 == 0 {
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
        let score = validate(agent, &mut self.validation)?;
        append_validation(
            &self.run_dir.join(VALIDATION_FILE),
            state.episode,
            score,
            self.los_score,
        )
        .map_err(|e| format!("{VALIDATION_FILE}: {e}"))?;
        if self.bar.is_hidden() {
            eprintln!(
                "{}: validation return {score:.0} after episode {} (best so far {:.0}; LOS {:.0})",
                self.bar.prefix(),
                state.episode,
                self.best.map_or(score, |b| b.max(score)),
                self.los_score
            );
        }
        if self.best.is_none_or(|b| score > b) {
            agent
                .save_checkpoint(&self.run_dir.join(BEST_DIR), false, Some(state))
                .map_err(|e| e.to_string())?;
            let text = format!(
                "# Best greedy validation return so far ({VALIDATION_EPISODES} fixed episodes).\nepisode = {}\nscore = {score}\n",
                state.episode
            );
            helmsman_ddpg::checkpoint::write_atomic(
                &self.run_dir.join(BEST_SCORE_FILE),
                text.as_bytes(),
            )
            .map_err(|e| e.to_string())?;
            self.best = Some(score);
        }
        self.bar.set_message(format!(
            "validation {score:.0} (best {:.0})",
            self.best.unwrap_or(score)
        ));
        // The resumable checkpoint is written last, so a resume never loses a best agent.
        agent
            .save_checkpoint(&self.checkpoint, true, Some(state))
            .map_err(|e| e.to_string())
    }
}

/// Keeps the metrics rows of episodes before `episodes` (those after the last checkpoint
/// are run again on resume) and returns the file opened for appending.
fn open_metrics(path: &Path, episodes: u64) -> Result<std::fs::File> {
    let kept: Vec<String> = std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .skip(1)
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|e| e.parse::<u64>().ok())
                .is_some_and(|e| e < episodes)
        })
        .map(str::to_owned)
        .collect();
    let mut text = String::from(EpisodeMetrics::CSV_HEADER);
    text.push('\n');
    for l in kept {
        text.push_str(&l);
        text.push('\n');
    }
    std::fs::write(path, text)?;
    Ok(std::fs::OpenOptions::new().append(true).open(path)?)
}

/// The first setting in which two agent configurations differ, ignoring what a resume may
/// change (libtorch threads and device) and the guide schedule (which follows the episode
/// budget, and a continued run keeps its own); `None` when they agree.
fn learner_config_difference(saved: &DdpgConfig, requested: &DdpgConfig) -> Option<String> {
    let norm = |c: &DdpgConfig| {
        let mut c = c.clone();
        c.threads = 1;
        c.device = helmsman_ddpg::DeviceRequest::Cpu;
        c.guide = None;
        toml::to_string(&c).unwrap_or_default()
    };
    // "table.key = value" lines, so that a difference names its table
    let flat = |text: String| -> Vec<String> {
        let mut table = String::new();
        let mut out = Vec::new();
        for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
            if let Some(t) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                table = format!("{t}.");
            } else {
                out.push(format!("{table}{line}"));
            }
        }
        out
    };
    let (a, b) = (flat(norm(saved)), flat(norm(requested)));
    if a == b {
        return None;
    }
    let i = (0..a.len().max(b.len()))
        .find(|&i| a.get(i) != b.get(i))
        .unwrap_or(0);
    let show = |v: &[String]| v.get(i).map_or("(nothing)".to_string(), Clone::clone);
    Some(format!(
        "checkpoint `{}`, requested `{}`",
        show(&a),
        show(&b)
    ))
}

/// Refuses to reuse, continue or resume runs that were trained with another agent
/// configuration than their spec now asks for (unless `retrain`, which starts them again):
/// without this check a changed `train.agent` would silently keep the old agents.
///
/// # Errors
/// One message listing every such run, or an unreadable checkpoint.
pub fn check_reusable<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    retrain: bool,
) -> Result<()> {
    if retrain {
        return Ok(());
    }
    let mut stale = Vec::new();
    for spec in specs {
        let ckpt = spec.dir.join(CHECKPOINT_DIR);
        if !ckpt.join(helmsman_ddpg::checkpoint::SIDECAR_FILE).is_file() {
            continue;
        }
        let saved = helmsman_ddpg::checkpoint::saved_config(&ckpt)
            .map_err(|e| anyhow!("{}: {e}", ckpt.display()))?;
        if let Some(diff) = learner_config_difference(&saved, &spec.agent) {
            stale.push(format!("  {} ({diff})", spec.dir.display()));
        } else if let Some(diff) = env_difference(spec)? {
            stale.push(format!("  {} ({diff})", spec.dir.display()));
        } else if let Some(diff) = transfer_difference(spec)? {
            stale.push(format!("  {} ({diff})", spec.dir.display()));
        } else if let Some(g) = &spec.guide {
            if let Some(diff) = guide_difference(spec, &los_tuning(&g.los, spec.env.vessel)?)? {
                stale.push(format!("  {} ({diff})", spec.dir.display()));
            }
        }
    }
    if stale.is_empty() {
        Ok(())
    } else {
        bail!(
            "these runs were trained with another agent configuration, environment, LOS \
             guide or transfer source than the experiment now asks for, or lack the record \
             of one (runs from before the records were kept):\n{}\npass --retrain to train every run again, delete just these run folders, or choose another output folder",
            stale.join("\n")
        )
    }
}

/// Runs (or resumes) one training; writes `checkpoint/`, `final/` and `training.csv`.
pub fn run_training(spec: &TrainSpec, bar: &ProgressBar) -> Result<()> {
    let mut env = PathFollowingEnv::new(spec.env.clone()).map_err(|e| anyhow!("{e}"))?;
    let obs_dim = env.observation_space().dim();
    let action_space = env.action_space().clone();
    let mut agent_cfg = spec.agent.clone();
    if let Some(g) = &spec.guide {
        let ramp = (g.decay_fraction * spec.episodes as f64).round() as u64;
        agent_cfg.guide = Some(RlGuide {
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
    // The environment is recorded before the first episode, so that an interrupted run
    // is held to it as strictly as a finished one (see `check_reusable`).
    std::fs::create_dir_all(&spec.dir)
        .with_context(|| format!("could not create {}", spec.dir.display()))?;
    std::fs::write(
        spec.dir.join(ENV_FILE),
        spec.env.to_toml_string().map_err(|e| anyhow!("{e}"))?,
    )?;
    let ckpt = spec.dir.join(CHECKPOINT_DIR);
    let (mut agent, mut state) = if ckpt.join(helmsman_ddpg::checkpoint::SIDECAR_FILE).is_file() {
        let opts = LoadOptions {
            threads: Some(agent_cfg.threads),
            expect_obs_dim: Some(obs_dim),
            expect_action_space: Some(action_space.clone()),
            ..LoadOptions::default()
        };
        let (a, s) = DdpgAgent::load_checkpoint(&ckpt, &opts)
            .map_err(|e| anyhow!("cannot resume {}: {e}", ckpt.display()))?;
        if let Some(diff) = learner_config_difference(a.config(), &agent_cfg) {
            bail!(
                "cannot resume {}: it was trained with another agent configuration ({diff}); \
                 pass --retrain to start it again, or choose another output folder",
                ckpt.display()
            );
        }
        bar.println(format!(
            "{}: resuming from episode {}",
            spec.name,
            s.map_or(0, |s| s.episode)
        ));
        (a, s.unwrap_or_default())
    } else if let Some((from, mapping)) = &spec.init_from {
        let a = DdpgAgent::from_checkpoint_transfer(
            &selected_agent_dir(from),
            agent_cfg.clone(),
            obs_dim,
            &action_space,
            mapping,
        )
        .map_err(|e| anyhow!("transfer from {}: {e}", from.display()))?;
        std::fs::create_dir_all(&spec.dir)?;
        let mut rec = toml::Table::new();
        rec.insert("run".into(), from.display().to_string().into());
        rec.insert("agent".into(), agent_identity(from)?.into());
        std::fs::write(spec.dir.join(TRANSFER_SOURCE_FILE), toml::to_string(&rec)?)?;
        (a, TrainerState::default())
    } else {
        let a = DdpgAgent::new(agent_cfg.clone(), obs_dim, &action_space)
            .map_err(|e| anyhow!("{e}"))?;
        (a, TrainerState::default())
    };
    if let Some(note) = agent.device_note() {
        bar.println(format!("{}: {note}", spec.name));
    }
    bar.set_position(state.episode);
    let metrics = open_metrics(&spec.dir.join(METRICS_FILE), state.episode)?;
    let trainer = TrainerConfig {
        episodes: spec.episodes,
        max_steps_per_episode: spec.env.max_steps as u64,
        warmup_steps: agent_cfg.min_replay.max(agent_cfg.batch_size) as u64,
        updates_per_step: 1,
        seed: spec.seed,
        checkpoint_every: spec.checkpoint_every,
    };
    let kind = spec.env.vessel;
    // The guide's tuning (the baseline's when not guided): the LOS reference of the
    // validation log, and the guide of a guided run, recorded in the run folder.
    let los_file = spec
        .guide
        .as_ref()
        .map_or_else(|| PathBuf::from(LOS_CONFIG), |g| g.los.clone());
    let tuning = los_tuning(&los_file, kind)?;
    if spec.guide.is_some() {
        if ckpt.join(helmsman_ddpg::checkpoint::SIDECAR_FILE).is_file() {
            if let Some(diff) = guide_difference(spec, &tuning)? {
                bail!(
                    "cannot resume {}: {diff}; pass --retrain to start it again",
                    spec.dir.display()
                );
            }
        }
        std::fs::create_dir_all(&spec.dir)?;
        std::fs::write(
            spec.dir.join(GUIDE_LOS_FILE),
            format!(
                "# LOS tuning of the guide ({}, {})\n{}",
                los_file.display(),
                kind.name(),
                toml::to_string(&tuning)?
            ),
        )?;
    }
    let los_ap = crate::los_vessel::los_autopilot(vessel_model(kind).as_ref(), &tuning)
        .map_err(|e| anyhow!("LOS for {}: {e}", kind.name()))?;
    let mut validation = PathFollowingEnv::new(spec.env.clone()).map_err(|e| anyhow!("{e}"))?;
    let los_score = validate_policy(&mut LosPolicy::new(los_ap), &mut validation)
        .map_err(|e| anyhow!("LOS validation: {e}"))?;
    let mut hooks = Hooks {
        bar,
        metrics,
        checkpoint: ckpt,
        last_returns: Vec::new(),
        run_dir: spec.dir.clone(),
        validation,
        best: read_best(&spec.dir),
        los_score,
    };
    let mut los = spec.guide.as_ref().map(|_| LosPolicy::new(los_ap));
    let guide: Option<&mut dyn Policy<StepInfo>> =
        los.as_mut().map(|l| l as &mut dyn Policy<StepInfo>);
    train(
        &mut env, &mut agent, guide, &trainer, &mut state, &mut hooks,
    )
    .map_err(|e| anyhow!("{e}"))?;
    agent
        .save_checkpoint(&spec.dir.join(FINAL_DIR), false, Some(&state))
        .map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// The environment of a finished training run in `run_dir`: its recorded `env.toml`,
/// once `final/` has been written (a run still training, or interrupted, has none).
///
/// # Errors
/// A run that has not finished, or an unreadable record.
pub fn finished_run_env(run_dir: &Path) -> Result<EnvConfig> {
    let finished = run_dir
        .join(FINAL_DIR)
        .join(helmsman_ddpg::checkpoint::SIDECAR_FILE)
        .is_file();
    let record = run_dir.join(ENV_FILE);
    if !finished || !record.is_file() {
        bail!("{} is not a finished training run", run_dir.display());
    }
    load_env(&record)
}

/// The agent a finished run hands on: the one that scored best on the validation
/// episodes (`best/`), or the last one (`final/`) when no validation ran.
#[must_use]
pub fn selected_agent_dir(run_dir: &Path) -> PathBuf {
    let best = run_dir.join(BEST_DIR);
    if best.join(helmsman_ddpg::checkpoint::SIDECAR_FILE).is_file() {
        best
    } else {
        run_dir.join(FINAL_DIR)
    }
}

/// The greedy policy of a finished run (see [`selected_agent_dir`]).
pub fn load_policy(run_dir: &Path, obs_dim: usize) -> Result<GreedyPolicy> {
    let opts = LoadOptions {
        threads: Some(1),
        expect_obs_dim: Some(obs_dim),
        ..LoadOptions::default()
    };
    let (agent, _) =
        DdpgAgent::load_checkpoint(&selected_agent_dir(run_dir), &opts).map_err(|e| {
            anyhow!(
                "cannot load the trained policy in {}: {e}",
                run_dir.display()
            )
        })?;
    Ok(agent.into_policy())
}

/// Reads the per-episode returns of a run's `training.csv`.
pub fn read_returns(run_dir: &Path) -> Result<Vec<f64>> {
    let p = run_dir.join(METRICS_FILE);
    let text =
        std::fs::read_to_string(&p).with_context(|| format!("no training log {}", p.display()))?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(2).and_then(|r| r.parse().ok()))
        .collect())
}

/// The benchmark path of a vessel: Table 2 or the Table 3 spline (`evaluate.path`), the
/// tanker's scaled by `evaluate.tanker_path_scale`, with the circle of acceptance of
/// `evaluate.acceptance_radius_lpp` ship lengths on the straight path.
#[must_use]
pub fn benchmark_path(cfg: &ExperimentConfig, vessel: VesselKind) -> PathConfig {
    let scale = if vessel == VesselKind::Tanker {
        cfg.evaluate.tanker_path_scale
    } else {
        1.0
    };
    if cfg.evaluate.path == "table3" {
        PathConfig::table3(scale)
    } else {
        PathConfig {
            acceptance_radius: cfg
                .evaluate
                .acceptance_radius_lpp
                .map(|k| k * vessel_model(vessel).length()),
            ..PathConfig::table2(scale)
        }
    }
}

/// Cross-track error (m) beyond which an evaluation run counts as diverged.
pub const EVAL_MAX_CROSS_TRACK: f64 = 10_000.0;

/// An evaluation environment: the training config of a controller with the benchmark
/// path put in place of the training path.
pub fn eval_env(base: &EnvConfig, path: &PathConfig) -> Result<PathFollowingEnv> {
    let mut cfg = base.clone();
    cfg.path = path.clone();
    cfg.current = helmsman_env::CurrentConfig::default();
    // The training threshold (three spawn radii) would end a benchmark run while a slow
    // vessel is still turning towards a path that starts 1 km away (the tanker on the ×2
    // spline); an evaluation only ends early for a vessel that is truly lost.
    cfg.termination.max_cross_track = cfg.termination.max_cross_track.max(EVAL_MAX_CROSS_TRACK);
    PathFollowingEnv::new(cfg).map_err(|e| anyhow!("{e}"))
}

/// An evaluation scenario of the experiment settings.
#[must_use]
pub fn scenario(cfg: &ExperimentConfig, current: Current, ssec: bool) -> EvalScenario {
    EvalScenario {
        current,
        time_limit: cfg.evaluate.time_limit,
        ssec: ssec.then(|| helmsman_env::SsecConfig {
            k_i: cfg.evaluate.ssec_gain,
            limit: cfg.evaluate.ssec_limit,
            ..helmsman_env::SsecConfig::default()
        }),
        ..EvalScenario::default()
    }
}

/// Runs one evaluation.
pub fn run_eval(
    env: &mut PathFollowingEnv,
    policy: &mut dyn Policy<StepInfo>,
    sc: &EvalScenario,
) -> Result<EvalResult> {
    evaluate(env, policy, sc).map_err(|e| anyhow!("{e}"))
}

/// Writes an evaluation trajectory as CSV (SI units, radians).
pub fn write_trajectory(path: &Path, res: &EvalResult, provenance: &str) -> Result<()> {
    let mut s = String::from(provenance);
    s.push_str("t,x,y,psi,u,v,r,speed,chi,x_e,y_e,gamma_p,delta,delta_c,n,ssec,reward,gaussian\n");
    for p in &res.trajectory {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.t,
            p.x,
            p.y,
            p.psi,
            p.u,
            p.v,
            p.r,
            p.speed,
            p.chi,
            p.x_e,
            p.y_e,
            p.gamma_p,
            p.delta,
            p.delta_c,
            p.n,
            p.ssec,
            p.reward,
            p.gaussian
        );
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, s).with_context(|| format!("could not write {}", path.display()))
}

/// Samples the benchmark path for drawing: `(east, north)`.
pub fn path_polyline(path: &PathConfig) -> Result<(Vec<f64>, Vec<f64>)> {
    let env = PathFollowingEnv::new(EnvConfig {
        path: path.clone(),
        ..EnvConfig::default()
    })
    .map_err(|e| anyhow!("{e}"))?;
    let p = env.geometry().path();
    let (lo, hi) = p.range();
    let n = 800;
    let (mut east, mut north) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
    for i in 0..=n {
        let w = lo + (hi - lo) * i as f64 / n as f64;
        let pt = p.eval(w);
        north.push(pt.position[0]);
        east.push(pt.position[1]);
    }
    Ok((east, north))
}

/// Figure of several controllers on one scenario: the path followed, the cross-track
/// error over time and the rudder angle with its command.
pub fn comparison_figure(
    title: &str,
    path: &(Vec<f64>, Vec<f64>),
    runs: &[(String, EvalResult)],
    rudder_sign: f64,
) -> Figure {
    let mut map = Panel::new("Path followed", "east [m]", "north [m]")
        .equal_aspect()
        .with(Series::dashed("desired path", &path.0, &path.1).color(7));
    let mut ye = Panel::new("Cross-track error", "time [s]", "y_e [m]");
    let mut rudder = Panel::new(
        "Rudder angle (solid) and command (dashed)",
        "time [s]",
        "rudder [deg]",
    );
    for (i, (name, r)) in runs.iter().enumerate() {
        let col = |f: fn(&helmsman_env::TrajectorySample) -> f64| -> Vec<f64> {
            r.trajectory.iter().map(f).collect()
        };
        let t = col(|p| p.t);
        map = map.with(Series::line(name, &col(|p| p.y), &col(|p| p.x)).color(i));
        ye = ye.with(Series::line(name, &t, &col(|p| p.y_e)).color(i));
        rudder = rudder
            .with(
                Series::line(
                    name,
                    &t,
                    &col(|p| p.delta.to_degrees())
                        .iter()
                        .map(|d| rudder_sign * d)
                        .collect::<Vec<_>>(),
                )
                .color(i),
            )
            .with(Series::dashed("", &t, &col(|p| p.delta_c.to_degrees())).color(i));
    }
    Figure::new(vec![map, ye, rudder])
        .panel_size(900, 420)
        .caption(title)
}

/// Mean and standard deviation over runs of per-episode returns (shortest run length),
/// smoothed by a trailing moving average of `window` episodes.
#[must_use]
pub fn mean_std(curves: &[Vec<f64>], window: usize) -> (Vec<f64>, Vec<f64>) {
    let n = curves.iter().map(Vec::len).min().unwrap_or(0);
    let smooth: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| {
            (0..n)
                .map(|i| {
                    let lo = (i + 1).saturating_sub(window.max(1));
                    c[lo..=i].iter().sum::<f64>() / (i + 1 - lo) as f64
                })
                .collect()
        })
        .collect();
    let k = smooth.len().max(1) as f64;
    let mean: Vec<f64> = (0..n)
        .map(|i| smooth.iter().map(|c| c[i]).sum::<f64>() / k)
        .collect();
    let std: Vec<f64> = (0..n)
        .map(|i| (smooth.iter().map(|c| (c[i] - mean[i]).powi(2)).sum::<f64>() / k).sqrt())
        .collect();
    (mean, std)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_log_keeps_earlier_rows_and_replaces_rerun_ones() {
        let dir = std::env::temp_dir().join(format!("helmsman-val-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        let f = dir.join(VALIDATION_FILE);
        append_validation(&f, 10, 1.5, 9.0).expect("write");
        append_validation(&f, 20, -2.0, 9.0).expect("write");
        append_validation(&f, 30, 7.0, 9.0).expect("write");
        // resumed from episode 20: its checkpoint is validated again
        append_validation(&f, 20, 4.0, 9.0).expect("write");
        let text = std::fs::read_to_string(&f).expect("read");
        assert_eq!(text, "episode,score,los_score\n10,1.5,9\n20,4,9\n");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn runs_of_another_agent_configuration_are_not_reused() {
        let dir = std::env::temp_dir().join(format!("helmsman-reuse-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let space = helmsman_env::BoxSpace {
            low: vec![-1.0],
            high: vec![1.0],
        };
        let plain = DdpgConfig {
            actor_hidden: [4, 3],
            critic_hidden: [4, 3],
            replay_capacity: 64,
            ..DdpgConfig::default()
        };
        DdpgAgent::new(plain.clone(), 2, &space)
            .expect("agent")
            .save_checkpoint(&dir.join("run").join(CHECKPOINT_DIR), false, None)
            .expect("save");
        let spec = |agent: DdpgConfig| TrainSpec {
            name: "run".into(),
            dir: dir.join("run"),
            env: EnvConfig::default(),
            agent,
            episodes: 10,
            checkpoint_every: 10,
            seed: 1,
            guide: None,
            init_from: None,
        };
        let fresh = TrainSpec {
            dir: dir.join("never-trained"),
            ..spec(plain.clone())
        };
        // The message of a refused reuse.
        let refused = |s: &TrainSpec| {
            check_reusable([s], false)
                .expect_err("the run must not be reused")
                .to_string()
        };
        // A checkpoint without the environment record it should have been written with
        // (runs from before the record was kept) is not reused.
        let e = refused(&spec(plain.clone()));
        assert!(e.contains("no record of its environment"), "{e}");
        std::fs::write(
            dir.join("run").join(ENV_FILE),
            EnvConfig::default().to_toml_string().expect("toml"),
        )
        .expect("env record");
        check_reusable([&spec(plain.clone()), &fresh], false).expect("same config");
        let td3 = spec(DdpgConfig {
            td3: Some(helmsman_ddpg::Td3Config::default()),
            ..plain.clone()
        });
        let e = refused(&td3);
        assert!(
            e.contains("--retrain") && e.contains("run") && e.contains("td3."),
            "{e}"
        );
        check_reusable([&td3], true).expect("retrain starts afresh");

        // A run records its environment when it starts; another one is not reused.
        check_reusable([&spec(plain.clone())], false).expect("same environment");
        let longer = TrainSpec {
            env: EnvConfig {
                max_steps: 3000,
                ..EnvConfig::default()
            },
            ..spec(plain.clone())
        };
        let e = refused(&longer);
        assert!(
            e.contains("max_steps: trained with 1000, requested 3000"),
            "{e}"
        );

        // A guided run is held to the guide it recorded, and one without a record (from
        // before the record was kept) is not reused.
        let guided = |los: &str| TrainSpec {
            guide: Some(GuideConfig {
                los: PathBuf::from(los),
                ..GuideConfig::default()
            }),
            ..spec(plain.clone())
        };
        let e = refused(&guided(LOS_CONFIG));
        assert!(e.contains("no record of its LOS guide"), "{e}");
        let shipped = los_tuning(Path::new(LOS_CONFIG), VesselKind::Mariner).expect("shipped");
        std::fs::write(
            dir.join("run").join(GUIDE_LOS_FILE),
            toml::to_string(&shipped).expect("toml"),
        )
        .expect("record");
        check_reusable([&guided(LOS_CONFIG)], false).expect("same guide");
        let e = refused(&guided("configs/los-tuned-straight.toml"));
        assert!(
            e.contains("guided by LOS λ = 0.2") && e.contains("λ = 0.15"),
            "{e}"
        );
        let tuned = los_tuning(
            Path::new("configs/los-tuned-straight.toml"),
            VesselKind::Mariner,
        )
        .expect("tuned file");
        std::fs::write(
            dir.join("run").join(GUIDE_LOS_FILE),
            toml::to_string(&tuned).expect("toml"),
        )
        .expect("record");
        assert_eq!(recorded_guide(&dir.join("run")).expect("read"), Some(tuned));
        check_reusable([&guided("configs/los-tuned-straight.toml")], false).expect("same guide");
        assert!(check_reusable([&guided(LOS_CONFIG)], false).is_err());

        // A transferred run records the agent it started from; once that source is
        // trained again, the run is not reused.
        let src = dir.join("source");
        let save_source = |seed: u64| {
            DdpgAgent::new(
                DdpgConfig {
                    seed,
                    ..plain.clone()
                },
                2,
                &space,
            )
            .expect("agent")
            .save_checkpoint(&src.join(BEST_DIR), false, None)
            .expect("save source");
        };
        save_source(1);
        let transferred = TrainSpec {
            init_from: Some((src.clone(), TransferMapping::append(2, 2))),
            ..spec(plain.clone())
        };
        let e = refused(&transferred);
        assert!(
            e.contains("no record of the agent it was transferred from"),
            "{e}"
        );
        let mut rec = toml::Table::new();
        rec.insert(
            "agent".into(),
            agent_identity(&src).expect("identity").into(),
        );
        std::fs::write(
            dir.join("run").join(TRANSFER_SOURCE_FILE),
            toml::to_string(&rec).expect("toml"),
        )
        .expect("record");
        check_reusable([&transferred], false).expect("same source");
        save_source(2);
        let e = refused(&transferred);
        assert!(e.contains("has since been trained again"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn resume_refuses_another_learner_but_not_another_thread_count() {
        let base = DdpgConfig::default();
        let same = DdpgConfig {
            threads: 2,
            device: helmsman_ddpg::DeviceRequest::Cuda,
            ..base.clone()
        };
        assert_eq!(learner_config_difference(&base, &same), None);
        let lr = DdpgConfig {
            actor_lr: 3e-4,
            ..base.clone()
        };
        let d = learner_config_difference(&base, &lr).expect("differs");
        assert!(
            d.contains("actor_lr = 0.0001") && d.contains("actor_lr = 0.0003"),
            "{d}"
        );
        let td3 = DdpgConfig {
            td3: Some(helmsman_ddpg::Td3Config::default()),
            ..base.clone()
        };
        let d = learner_config_difference(&base, &td3).expect("differs");
        assert!(d.contains("requested `td3."), "{d}");
    }

    #[test]
    fn a_run_counts_as_finished_only_once_its_final_agent_is_written() {
        let dir = std::env::temp_dir().join(format!("helmsman-finished-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(FINAL_DIR)).expect("dir");
        assert!(finished_run_env(&dir).is_err(), "nothing recorded");
        // Recorded at the start of training: still running or interrupted.
        let env = EnvConfig {
            max_steps: 321,
            ..EnvConfig::default()
        };
        std::fs::write(dir.join(ENV_FILE), env.to_toml_string().expect("toml")).expect("w");
        let e = finished_run_env(&dir)
            .expect_err("not finished")
            .to_string();
        assert!(e.contains("not a finished training run"), "{e}");
        std::fs::write(
            dir.join(FINAL_DIR)
                .join(helmsman_ddpg::checkpoint::SIDECAR_FILE),
            "",
        )
        .expect("w");
        assert_eq!(finished_run_env(&dir).expect("finished").max_steps, 321);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn best_agent_is_preferred_and_its_score_read_back() {
        let dir = std::env::temp_dir().join(format!("helmsman-best-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(BEST_DIR)).expect("dir");
        // Without a sidecar in best/, the final agent is the selected one.
        assert_eq!(selected_agent_dir(&dir), dir.join(FINAL_DIR));
        std::fs::write(
            dir.join(BEST_DIR)
                .join(helmsman_ddpg::checkpoint::SIDECAR_FILE),
            "",
        )
        .expect("w");
        assert_eq!(selected_agent_dir(&dir), dir.join(BEST_DIR));
        assert_eq!(read_best(&dir), None);
        std::fs::write(
            dir.join(BEST_SCORE_FILE),
            "# c\nepisode = 30\nscore = -12.5\n",
        )
        .expect("w");
        assert_eq!(read_best(&dir), Some(-12.5));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn mean_std_of_two_runs() {
        let (m, s) = mean_std(&[vec![0.0, 2.0, 4.0], vec![2.0, 2.0]], 1);
        assert_eq!(m, vec![1.0, 2.0]);
        assert_eq!(s, vec![1.0, 0.0]);
        let (m, _) = mean_std(&[vec![0.0, 2.0, 4.0]], 2);
        assert_eq!(m, vec![0.0, 1.0, 3.0]);
    }

    #[test]
    fn metrics_rows_after_the_checkpoint_are_dropped() {
        let dir = std::env::temp_dir().join(format!("helmsman-metrics-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let p = dir.join("m.csv");
        std::fs::write(
            &p,
            format!("{}\n0,1,5\n1,2,6\n2,3,7\n", EpisodeMetrics::CSV_HEADER),
        )
        .expect("write");
        drop(open_metrics(&p, 2).expect("open"));
        let text = std::fs::read_to_string(&p).expect("read");
        assert_eq!(text.lines().count(), 3);
        assert!(!text.contains("2,3,7"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn los_policy_steers_towards_the_path() {
        let mut env = PathFollowingEnv::new(EnvConfig::default()).expect("env");
        let (obs, info) = env
            .reset_with(
                0,
                &helmsman_env::EpisodeOptions {
                    start: Some(helmsman_vessel::Pose {
                        north: 0.0,
                        east: 200.0,
                        psi: 0.0,
                    }),
                    ..Default::default()
                },
            )
            .expect("reset");
        // 200 m to starboard of a northbound line, heading along it: within two
        // minutes the LOS autopilot must have reduced the cross-track error.
        let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
        assert!(obs.len() == 6 && (info.path.eps[1] - 200.0).abs() < 1e-9);
        let mut info = info;
        for _ in 0..120 {
            let a = los.act(&[], &info);
            assert!(a.len() == 1 && a[0].abs() <= 1.0);
            info = env.step(&a).expect("step").info;
        }
        assert!(info.path.eps[1] < 150.0, "y_e = {}", info.path.eps[1]);
    }
}
