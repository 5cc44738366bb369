//! Experiment configuration (`configs/experiments/*.toml`).
//!
//! Every key has a documented default; a file only needs the keys it changes. Angles are
//! given in degrees in these files (they are a user-facing edge) and converted to radians
//! on load.

use helmsman_env::VesselKind;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, read_err};
use crate::workspace::LOS_CONFIG;

/// Number of fixed validation episodes run with the greedy policy at every checkpoint
/// (and the default of `train.ars.validation_episodes`).
pub const VALIDATION_EPISODES: u64 = 10;

/// An evaluation condition: a constant current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalCurrent {
    /// Current speed, 0 to 10 m/s.
    pub speed: f64,
    /// Direction the water flows towards, degrees clockwise from north.
    pub direction_deg: f64,
}

/// The blending of LOS-guided exploration (thesis eq. 3.21): with probability p the
/// applied action is (1 − ω)·π(x) + ω·π_LOS(x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideBlend {
    /// Initial probability p that a step uses the blended action, 0 ..= 1 (default 0.5).
    pub probability: f64,
    /// Blending weight ω of the guide's action, 0 ..= 1 (default 0.5).
    pub weight: f64,
    /// p decays linearly to 0 over this fraction of the episodes, 0 ..= 1 (default 0.5;
    /// 0 keeps p constant).
    pub decay_fraction: f64,
    /// Add the exploration noise to blended actions too (default false, eq. 3.21 as is).
    pub noise: bool,
}

impl Default for GuideBlend {
    fn default() -> Self {
        Self {
            probability: 0.5,
            weight: 0.5,
            decay_fraction: 0.5,
            noise: false,
        }
    }
}

/// Guided training (thesis eq. 3.21) with the LOS autopilot as the guide.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideConfig {
    /// Vessels trained with guidance (default `["tanker"]`, as in the thesis).
    pub vessels: Vec<VesselKind>,
    /// Initial probability p that an episode step uses the blended action (default 0.5).
    pub probability: f64,
    /// Blending weight ω of the guide's action (default 0.5).
    pub weight: f64,
    /// p decays linearly to 0 over this fraction of the episodes, 0 ..= 1 (default 0.5;
    /// 0 keeps p constant).
    pub decay_fraction: f64,
    /// Add the exploration noise to blended actions too (default false, eq. 3.21 as is).
    pub noise: bool,
    /// LOS tuning file of the guide, in the layout of `configs/los.toml` (default
    /// `configs/los.toml`, the baseline's tuning). A run records the tuning it was guided
    /// with (`guide-los.toml`), and a run guided with another one is not reused.
    pub los: PathBuf,
}

impl Default for GuideConfig {
    fn default() -> Self {
        let blend = GuideBlend::default();
        Self {
            vessels: vec![VesselKind::Tanker],
            probability: blend.probability,
            weight: blend.weight,
            decay_fraction: blend.decay_fraction,
            noise: blend.noise,
            los: PathBuf::from(LOS_CONFIG),
        }
    }
}

/// One observation variant: a name for tables and the environment file it trains in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Name in tables and folder names (e.g. `minimal`).
    pub name: String,
    /// Environment config file (observation layout, reward, spawn, ...).
    pub env: PathBuf,
}

/// Current during training.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrainCurrent {
    /// No current.
    None,
    /// A random current per episode: speed ~ U(`random_current_min_speed`,
    /// `random_current_max_speed`), any direction.
    Random,
}

impl TrainCurrent {
    /// Name used in folder names.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "no-current",
            Self::Random => "random-current",
        }
    }
}

/// Training settings (`[train]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Observation variants (default: `minimal` = configs/envs/straight-minimal.toml and
    /// `extended` = configs/envs/straight-extended.toml).
    pub variants: Vec<Variant>,
    /// Currents to train with (default `["none", "random"]`).
    pub currents: Vec<TrainCurrent>,
    /// Divide observations by their documented scales (default true).
    pub normalize_observations: bool,
    /// Start every run from the finished run of the same vessel, variant, current and
    /// seed in this experiment output folder (transfer learning; default none).
    pub transfer_from: Option<PathBuf>,
    /// Vessels also trained from scratch, for the transfer-versus-scratch curve
    /// (default none).
    pub scratch_baseline: Vec<VesselKind>,
    /// Training episodes per run (default 300).
    pub episodes: usize,
    /// Steps per episode, each of dt = 1 s (default 1000).
    pub steps_per_episode: usize,
    /// Budgets of particular vessels, overriding `episodes`, `steps_per_episode` and
    /// `checkpoint_every` for that vessel's runs, e.g. `[train.by_vessel.tanker]` with
    /// `steps_per_episode = 3000` for a vessel that needs longer to reach the path
    /// (default none). `--quick` ignores it.
    #[serde(with = "crate::vessels::by_name")]
    pub by_vessel: Vec<(VesselKind, VesselBudget)>,
    /// Agent config file, relative to the workspace (default `configs/agents/ddpg-thesis.toml`).
    pub agent: PathBuf,
    /// Checkpoint every this many episodes (default 10).
    pub checkpoint_every: usize,
    /// Largest random current speed of `current = "random"` trainings, 0 to 10 m/s
    /// (default 1.0).
    pub random_current_max_speed: f64,
    /// Smallest random current speed of `current = "random"` trainings, 0 m/s to
    /// `random_current_max_speed` (default 0).
    pub random_current_min_speed: f64,
    /// Guided training.
    pub guide: GuideConfig,
    /// Residual learning (`[train.residual]`): the learned action is a bounded
    /// correction to a base LOS autopilot's rudder command (default none: the agent
    /// commands the rudder itself, end to end).
    pub residual: Option<ResidualConfig>,
    /// Learning algorithm (default `"ddpg"`: the agent file's DDPG or TD3 on libtorch).
    /// `"ars"`: augmented random search of a linear policy (`[train.ars]`; the agent file
    /// and guide are not used, and the learned rows are named `ARS <variant>`).
    pub learner: Learner,
    /// Settings of `learner = "ars"` (`[train.ars]`).
    pub ars: ArsTraining,
}

/// The learning algorithm of an experiment's runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Learner {
    /// DDPG or TD3 (`helmsman-ddpg`), configured by `train.agent`.
    #[default]
    Ddpg,
    /// Augmented random search of a linear policy (`helmsman-ars`), configured by
    /// `[train.ars]`.
    Ars,
}

impl Learner {
    /// The prefix of the learned rows' names: `DRL` or `ARS`.
    #[must_use]
    pub fn row_prefix(self) -> &'static str {
        match self {
            Self::Ddpg => "DRL",
            Self::Ars => "ARS",
        }
    }
}

/// Augmented random search (`learner = "ars"`, `helmsman_ars`): every run searches a
/// linear policy `a = tanh(W·[x; 1])` from the zero policy (for a residual run: its base
/// alone), on episodes of the run's training environment, and hands on the parameters
/// with the best greedy validation return (the same fixed validation episodes as the
/// DDPG runs), or its base when none beat it. Each generation costs
/// `2 · directions · episodes` training episodes. A run's seed seeds the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArsTraining {
    /// Generations per run (default 40). Raising it continues finished runs.
    pub generations: usize,
    /// Validate (and checkpoint the best parameters) every this many generations
    /// (default 5), and before the first.
    pub validate_every: usize,
    /// Directions per generation, N (default 16).
    pub directions: usize,
    /// Directions kept per update, 1 ≤ b ≤ N (default 8).
    pub top: usize,
    /// Training episodes per candidate, the same for every candidate of a generation
    /// (default 6).
    pub episodes: usize,
    /// Exploration noise ν, in parameter units (observations are normalised by their
    /// documented scales; default 0.03).
    pub noise: f64,
    /// Step size α (default 0.01).
    pub step_size: f64,
    /// Fixed validation episodes per validation (default 10, the DDPG runs' count;
    /// 1 ..= 1000). The first 10 are the DDPG runs' own; more make the choice of the
    /// parameters handed on less noisy, at one validation's cost per `validate_every`
    /// generations.
    pub validation_episodes: u64,
    /// Steady-state error compensation in every training and validation episode
    /// (`[train.ars.ssec]`, keys as `helmsman_env::SsecConfig`: `k_i` in 1/s, `limit`
    /// and `band` in m, `rate_band` in m/s; default: none). The policy then observes
    /// `y_e + ê` while it is searched, as its SSEC rows run it at evaluation; set it to
    /// the evaluation's `ssec_gain` and `ssec_limit` to search exactly those closed
    /// loops. Random search scores deterministic candidates, so the integrator sees no
    /// exploration noise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ssec: Option<helmsman_env::SsecConfig>,
}

impl Default for ArsTraining {
    fn default() -> Self {
        let d = helmsman_ars::ArsConfig::default();
        Self {
            generations: 40,
            validate_every: 5,
            directions: d.directions,
            top: d.top,
            episodes: d.episodes,
            noise: d.noise,
            step_size: d.step_size,
            validation_episodes: VALIDATION_EPISODES,
            ssec: None,
        }
    }
}

/// A `[<prefix>.ssec]` key out of range, named in full.
fn ssec_error(prefix: &str, e: helmsman_env::ConfigError) -> Error {
    match e {
        helmsman_env::ConfigError::OutOfRange {
            field,
            value,
            allowed,
        } => Error::OutOfRange {
            field: format!("{prefix}.{field}"),
            value: value.to_string(),
            allowed,
        },
        other => Error::OutOfRange {
            field: format!("{prefix}.ssec"),
            value: other.to_string(),
            allowed: "valid SSEC settings",
        },
    }
}

/// Largest `train.ars.validation_episodes`.
pub const MAX_VALIDATION_EPISODES: u64 = 1000;

/// Largest `train.ars.generations`.
pub const MAX_GENERATIONS: usize = 1_000_000;

impl ArsTraining {
    /// The search settings of the run of training seed `seed`.
    #[must_use]
    pub fn search(&self, seed: u64) -> helmsman_ars::ArsConfig {
        helmsman_ars::ArsConfig {
            directions: self.directions,
            top: self.top,
            episodes: self.episodes,
            noise: self.noise,
            step_size: self.step_size,
            seed,
        }
    }

    fn validate(&self) -> Result<()> {
        self.validate_as("train.ars")
    }

    /// Checks the bounds, naming each key under `prefix` (e.g. `train.ars`).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for the first key out of its range.
    pub fn validate_as(&self, prefix: &str) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        check(
            (1..=MAX_GENERATIONS).contains(&self.generations),
            &key("generations"),
            self.generations,
            "1 ..= 1000000",
        )?;
        check(
            self.validate_every >= 1,
            &key("validate_every"),
            self.validate_every,
            "≥ 1",
        )?;
        check(
            (1..=MAX_VALIDATION_EPISODES).contains(&self.validation_episodes),
            &key("validation_episodes"),
            self.validation_episodes,
            "1 ..= 1000",
        )?;
        if let Some(ssec) = &self.ssec {
            ssec.validate().map_err(|e| ssec_error(prefix, e))?;
        }
        self.search(0).validate().map_err(|e| match e {
            helmsman_ars::ArsError::Config {
                field,
                value,
                allowed,
            } => Error::OutOfRange {
                field: key(field),
                value,
                allowed,
            },
            other => Error::OutOfRange {
                field: prefix.to_owned(),
                value: other.to_string(),
                allowed: "valid search settings",
            },
        })
    }
}

/// Residual learning: every learned run of the experiment acts through
/// [`helmsman_env::residual`], its action `a ∈ [−1, 1]` applied as the normalised rudder
/// command `clip(u_base + authority · a, −1, 1)`, `u_base` the base autopilot's. The
/// guide of a guided run is then the base itself (the zero correction). A run records
/// its base and authority (`residual.toml`) and is not reused with others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResidualConfig {
    /// LOS tuning file of the base autopilot, in the layout of `configs/los.toml` (its
    /// `guidance` may be `los`, `ilos` or `alos`; default `configs/los-tuned-straight.toml`).
    pub los: PathBuf,
    /// Authority κ of the correction, in units of the rudder limit, in (0, 2]
    /// (default 0.5).
    pub authority: f64,
}

impl Default for ResidualConfig {
    fn default() -> Self {
        Self {
            los: PathBuf::from("configs/los-tuned-straight.toml"),
            authority: 0.5,
        }
    }
}

/// A vessel's own training budget (`[train.by_vessel.<vessel>]`); every key absent takes
/// the experiment-wide value of `[train]`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VesselBudget {
    /// Training episodes per run.
    pub episodes: Option<usize>,
    /// Steps per episode, each of dt = 1 s.
    pub steps_per_episode: Option<usize>,
    /// Checkpoint (and validate) every this many episodes.
    pub checkpoint_every: Option<usize>,
}

/// The budget one vessel's runs train with, overrides applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Training episodes per run.
    pub episodes: usize,
    /// Steps per episode.
    pub steps_per_episode: usize,
    /// Checkpoint every this many episodes.
    pub checkpoint_every: usize,
}

impl TrainConfig {
    /// The budget of a vessel: its `by_vessel` entries, else the experiment-wide values.
    #[must_use]
    pub fn budget_for(&self, vessel: VesselKind) -> Budget {
        let o = self
            .by_vessel
            .iter()
            .find(|(k, _)| *k == vessel)
            .map(|(_, b)| b.clone())
            .unwrap_or_default();
        Budget {
            episodes: o.episodes.unwrap_or(self.episodes),
            steps_per_episode: o.steps_per_episode.unwrap_or(self.steps_per_episode),
            checkpoint_every: o.checkpoint_every.unwrap_or(self.checkpoint_every),
        }
    }

    /// The training budget in words, e.g.
    /// `60 episodes × 1000 steps (tanker: 30 episodes × 3000 steps)`.
    #[must_use]
    pub fn budget_text(&self) -> String {
        if self.learner == Learner::Ars {
            let a = &self.ars;
            return format!(
                "{} generations of random search, each scoring {} candidates on {} episodes × {} steps",
                a.generations,
                2 * a.directions,
                a.episodes,
                self.steps_per_episode
            );
        }
        let mut t = format!(
            "{} episodes × {} steps",
            self.episodes, self.steps_per_episode
        );
        if !self.by_vessel.is_empty() {
            let each: Vec<String> = self
                .by_vessel
                .iter()
                .map(|&(v, _)| {
                    let b = self.budget_for(v);
                    format!(
                        "{}: {} episodes × {} steps",
                        v.name(),
                        b.episodes,
                        b.steps_per_episode
                    )
                })
                .collect();
            t.push_str(&format!(" ({})", each.join("; ")));
        }
        t
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            variants: vec![
                Variant {
                    name: "minimal".into(),
                    env: PathBuf::from("configs/envs/straight-minimal.toml"),
                },
                Variant {
                    name: "extended".into(),
                    env: PathBuf::from("configs/envs/straight-extended.toml"),
                },
            ],
            currents: vec![TrainCurrent::None, TrainCurrent::Random],
            normalize_observations: true,
            transfer_from: None,
            scratch_baseline: Vec::new(),
            episodes: 300,
            steps_per_episode: 1000,
            by_vessel: Vec::new(),
            agent: PathBuf::from("configs/agents/ddpg-thesis.toml"),
            checkpoint_every: 10,
            random_current_max_speed: 1.0,
            random_current_min_speed: 0.0,
            guide: GuideConfig::default(),
            residual: None,
            learner: Learner::default(),
            ars: ArsTraining::default(),
        }
    }
}

/// The benchmark path of an experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchmarkPath {
    /// The thesis's Table 2 waypoints (straight legs).
    #[default]
    Table2,
    /// The thesis's Table 3 cubic spline (curved).
    Table3,
}

impl BenchmarkPath {
    /// Name in the files (`table2`, `table3`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Table2 => "table2",
            Self::Table3 => "table3",
        }
    }

    /// Title in tables and figures (`Table 2`, `Table 3`).
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Table2 => "Table 2",
            Self::Table3 => "Table 3",
        }
    }
}

/// Evaluation settings (`[evaluate]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// Benchmark path: `"table2"` (straight, default) or `"table3"` (curved).
    pub path: BenchmarkPath,
    /// Scale of the benchmark path (and of a built-in training path) for the tanker
    /// (default 1; the thesis uses 2 on the curved path).
    pub tanker_path_scale: f64,
    /// Conditions; the first is also the "no current" column (default 0 m/s and
    /// 0.9 m/s towards 45°).
    pub currents: Vec<EvalCurrent>,
    /// Time limit of an evaluation episode, s (default 6000; runs also end at the path end).
    pub time_limit: f64,
    /// SSEC integral gain k_i, ≥ 0 1/s (default 0.01).
    pub ssec_gain: f64,
    /// SSEC anti-windup clamp on the estimate |ê|, > 0 m (default 150).
    pub ssec_limit: f64,
    /// Straight benchmark path only: radius of the circle of acceptance in ship lengths
    /// L_pp (the active leg switches to the next one within this distance of its end
    /// waypoint). Default absent: switch on passing the waypoint's normal line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceptance_radius_lpp: Option<f64>,
    /// Further LOS baselines evaluated beside the one of `configs/los.toml` (which also
    /// guides training), each a row of the tables: `{ name = "...", file = "..." }`, the
    /// file in the layout of `configs/los.toml`. Default: none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub reference_los: Vec<ReferenceLos>,
    /// Seeded starts per vessel × current cell of the multi-start suite (`suite.csv`,
    /// `verdicts.csv`), at least 1 (default 100).
    pub suite_starts: usize,
    /// Start `k` of the suite is the training spawn of seed `suite_seed + k` (default
    /// 20 000 000; training and validation use other seeds).
    pub suite_seed: u64,
}

/// A further LOS baseline of the result tables (`[[evaluate.reference_los]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceLos {
    /// Row label, e.g. `"LOS (tuned on the training episodes)"`.
    pub name: String,
    /// LOS tuning file (workspace-relative or absolute).
    pub file: PathBuf,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            path: BenchmarkPath::Table2,
            tanker_path_scale: 1.0,
            currents: vec![
                EvalCurrent {
                    speed: 0.0,
                    direction_deg: 0.0,
                },
                EvalCurrent {
                    speed: 0.9,
                    direction_deg: 45.0,
                },
            ],
            time_limit: 6000.0,
            ssec_gain: 0.01,
            ssec_limit: 150.0,
            acceptance_radius_lpp: None,
            reference_los: Vec::new(),
            suite_starts: 100,
            suite_seed: 20_000_000,
        }
    }
}

/// Settings that replace the normal ones under `--quick`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QuickConfig {
    /// Episodes per training (default 2).
    pub episodes: usize,
    /// Steps per episode (default 200).
    pub steps_per_episode: usize,
    /// Vessels (default: only the Mariner).
    pub vessels: Vec<VesselKind>,
    /// Evaluation time limit, s (default 300).
    pub time_limit: f64,
    /// Starts per cell of the multi-start suite (default 3).
    pub suite_starts: usize,
}

impl Default for QuickConfig {
    fn default() -> Self {
        Self {
            episodes: 2,
            steps_per_episode: 200,
            vessels: vec![VesselKind::Mariner],
            time_limit: 300.0,
            suite_starts: 3,
        }
    }
}

/// Largest `population_size`.
const MAX_POPULATION: usize = 256;
/// Largest `parallel` and `threads_per_training`.
const MAX_PARALLEL: usize = 64;

/// One experiment (one file in `configs/experiments/`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Output folder, relative to the workspace (default `results/<experiment name>`).
    pub output: Option<PathBuf>,
    /// Vessels (default all three: mariner, container, tanker).
    pub vessels: Vec<VesselKind>,
    /// Training seeds (default `[1]`); tables report the mean over seeds and, with more
    /// than one, their sample standard deviation (`mean ± sd` in `table.md`, `<metric>_sd`
    /// rows in `table.csv`).
    pub seeds: Vec<u64>,
    /// Trainings run at once (default 2, one per core); a population counts as one.
    pub parallel: usize,
    /// Intra-op threads of each training or population (default 1).
    pub threads_per_training: usize,
    /// Most runs trained together as one population (one stacked learner, see
    /// `helmsman_ddpg::Population`) when their budget, observation and agent agree but
    /// for the seed (default 1: every run trains alone; at most 256).
    pub population_size: usize,
    /// Training settings.
    pub train: TrainConfig,
    /// Evaluation settings.
    pub evaluate: EvalConfig,
    /// `--quick` overrides.
    pub quick: QuickConfig,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            output: None,
            vessels: crate::vessels::ALL.to_vec(),
            seeds: vec![1],
            parallel: 2,
            threads_per_training: 1,
            population_size: 1,
            train: TrainConfig::default(),
            evaluate: EvalConfig::default(),
            quick: QuickConfig::default(),
        }
    }
}

impl ExperimentConfig {
    /// Reads and validates a config file.
    ///
    /// # Errors
    /// An unreadable file, invalid TOML, or a value out of range ([`Self::validate`]).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(read_err(path))?;
        let c: Self = toml::from_str(&text).map_err(|source| Error::Toml {
            path: path.to_path_buf(),
            source,
        })?;
        c.validate().map_err(|e| Error::InvalidConfig {
            path: path.to_path_buf(),
            source: Box::new(e),
        })?;
        Ok(c)
    }

    /// How the trainings run, for progress output: "2 at a time" or "1 at a time, runs
    /// differing only in their seed as populations of up to 4".
    #[must_use]
    pub fn schedule_text(&self) -> String {
        if self.train.learner == Learner::Ars {
            return format!(
                "one after the other, each on {} threads",
                self.parallel * self.threads_per_training
            );
        }
        let mut t = format!("{} at a time", self.parallel);
        if self.population_size > 1 {
            t.push_str(&format!(
                ", runs differing only in their seed as populations of up to {}",
                self.population_size
            ));
        }
        t
    }

    /// Applies the `--quick` overrides.
    pub fn make_quick(&mut self) {
        self.train.episodes = self.quick.episodes;
        self.train.steps_per_episode = self.quick.steps_per_episode;
        self.train.by_vessel.clear();
        self.train.checkpoint_every = 1;
        self.train.ars.generations = self.quick.episodes;
        self.train.ars.validate_every = 1;
        self.train.ars.episodes = 1;
        self.vessels.clone_from(&self.quick.vessels);
        self.evaluate.time_limit = self.quick.time_limit;
        self.evaluate.suite_starts = self.quick.suite_starts;
        self.seeds.truncate(1);
    }

    /// Checks values that serde cannot.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the first key out of its range.
    pub fn validate(&self) -> Result<()> {
        check(
            !self.vessels.is_empty(),
            "vessels",
            "[]",
            "at least one vessel",
        )?;
        check(!self.seeds.is_empty(), "seeds", "[]", "at least one seed")?;
        check(
            (1..=MAX_POPULATION).contains(&self.population_size),
            "population_size",
            self.population_size,
            "1 ..= 256",
        )?;
        check(
            (1..=MAX_PARALLEL).contains(&self.parallel),
            "parallel",
            self.parallel,
            "1 ..= 64",
        )?;
        check(
            (1..=MAX_PARALLEL).contains(&self.threads_per_training),
            "threads_per_training",
            self.threads_per_training,
            "1 ..= 64",
        )?;
        check(
            self.quick.suite_starts >= 1,
            "quick.suite_starts",
            self.quick.suite_starts,
            "≥ 1",
        )?;
        self.train.validate()?;
        self.evaluate.validate()?;
        Ok(())
    }
}

impl TrainConfig {
    fn validate(&self) -> Result<()> {
        for (key, n) in [
            ("train.episodes", self.episodes),
            ("train.steps_per_episode", self.steps_per_episode),
            ("train.checkpoint_every", self.checkpoint_every),
        ] {
            check(n >= 1, key, n, "≥ 1")?;
        }
        for (v, b) in &self.by_vessel {
            for (key, n) in [
                ("episodes", b.episodes),
                ("steps_per_episode", b.steps_per_episode),
                ("checkpoint_every", b.checkpoint_every),
            ] {
                if let Some(n) = n {
                    check(
                        n >= 1,
                        &format!("train.by_vessel.{}.{key}", v.name()),
                        n,
                        "≥ 1",
                    )?;
                }
            }
        }
        let v = self.random_current_max_speed;
        check(
            v.is_finite() && (0.0..=10.0).contains(&v),
            "train.random_current_max_speed",
            v,
            "0 to 10 m/s",
        )?;
        let lo = self.random_current_min_speed;
        check(
            // v is finite (checked above), so NaN and ±∞ fall outside too.
            (0.0..=v).contains(&lo),
            "train.random_current_min_speed",
            lo,
            "0 m/s to train.random_current_max_speed",
        )?;
        self.ars.validate()?;
        if let Some(r) = &self.residual {
            let k = r.authority;
            check(
                k.is_finite() && k > 0.0 && k <= helmsman_env::residual::MAX_AUTHORITY,
                "train.residual.authority",
                k,
                "> 0 and ≤ 2 rudder limits",
            )?;
        }
        let g = &self.guide;
        for (key, x) in [
            ("train.guide.probability", g.probability),
            ("train.guide.weight", g.weight),
        ] {
            check((0.0..=1.0).contains(&x), key, x, "[0, 1]")?;
        }
        check(
            (0.0..=1.0).contains(&g.decay_fraction),
            "train.guide.decay_fraction",
            g.decay_fraction,
            "[0, 1]",
        )?;
        check(
            !self.variants.is_empty(),
            "train.variants",
            "[]",
            "at least one variant",
        )?;
        check(
            !self.currents.is_empty(),
            "train.currents",
            "[]",
            "at least one current",
        )?;
        Ok(())
    }
}

impl EvalConfig {
    fn validate(&self) -> Result<()> {
        let limit = self.time_limit;
        check(
            limit.is_finite() && limit > 0.0,
            "evaluate.time_limit",
            limit,
            "> 0 s",
        )?;
        let scale = self.tanker_path_scale;
        check(
            scale.is_finite() && scale > 0.0,
            "evaluate.tanker_path_scale",
            scale,
            "> 0",
        )?;
        check(
            self.ssec_gain.is_finite() && self.ssec_gain >= 0.0,
            "evaluate.ssec_gain",
            self.ssec_gain,
            "≥ 0 1/s",
        )?;
        check(
            self.ssec_limit.is_finite() && self.ssec_limit > 0.0,
            "evaluate.ssec_limit",
            self.ssec_limit,
            "> 0 m",
        )?;
        if let Some(r) = self.acceptance_radius_lpp {
            check(
                r.is_finite() && r > 0.0,
                "evaluate.acceptance_radius_lpp",
                r,
                "> 0",
            )?;
            check(
                self.path == BenchmarkPath::Table2,
                "evaluate.acceptance_radius_lpp",
                r,
                "the straight (table2) path only",
            )?;
        }
        for r in &self.reference_los {
            check(
                !(r.name.trim().is_empty() || r.name == "LOS"),
                "evaluate.reference_los.name",
                format!("{:?}", r.name),
                "a name other than \"LOS\"",
            )?;
        }
        check(
            self.suite_starts >= 1,
            "evaluate.suite_starts",
            self.suite_starts,
            "≥ 1",
        )?;
        check(
            !self.currents.is_empty(),
            "evaluate.currents",
            "[]",
            "at least one condition",
        )?;
        for c in &self.currents {
            check(
                c.speed.is_finite() && (0.0..=10.0).contains(&c.speed),
                "evaluate.currents.speed",
                c.speed,
                "0 to 10 m/s",
            )?;
            let d = c.direction_deg;
            check(
                d.is_finite(),
                "evaluate.currents.direction_deg",
                d,
                "finite",
            )?;
        }
        Ok(())
    }
}

/// [`Error::OutOfRange`] for `field` unless `ok`.
fn check(
    ok: bool,
    field: &str,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            field: field.to_owned(),
            value: value.to_string(),
            allowed,
        })
    }
}

#[cfg(test)]
mod tests;
