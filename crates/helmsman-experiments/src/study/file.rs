//! The study file (`configs/studies/*.toml`): one question, its cells, its baselines and
//! its named arms. Every default is stated once, beside its field below; a file states
//! only what differs, and may start from another study (`extends = "other.toml"`, a path
//! relative to the file). Only [`super::plan`] reads this type.
//!
//! Resolution: the `extends` chain is merged table by table (a key of the extending file
//! replaces the same key of its base; arrays, `[[arms]]` included, are replaced whole),
//! then every `[[arms]]` entry is merged over the study's `[arm]` table (a `learner`
//! table of another `kind` replaces the base's instead of merging into it). The resolved
//! study, every default written out, is the normalised text whose digest names it.

use helmsman_env::VesselKind;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::config::{ArsTraining, BenchmarkPath, GuideBlend};
use crate::error::{Error, Result, read_err};

/// Deepest `extends` chain.
const MAX_EXTENDS: usize = 8;

/// One study, resolved: the question and everything that answers it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Study {
    /// The question the study answers, one sentence (required, non-empty).
    pub question: String,
    /// Benchmark path of every cell: `"table2"` (straight legs, default) or `"table3"`
    /// (the curved spline).
    pub path: BenchmarkPath,
    /// Vessels (default all three: mariner, container, tanker).
    pub vessels: Vec<VesselKind>,
    /// The currents of the cells, each with its fitting current band (default: 0 m/s
    /// fitted without current; 0.9 m/s towards 45° fitted on random currents of
    /// 0–1 m/s in any direction, as the thesis trains its current policies).
    pub currents: Vec<CellCurrent>,
    /// The fitting distribution every controller is trained, tuned and selected on.
    pub fitting: Fitting,
    /// How the benchmark episodes run.
    pub benchmark: Benchmark,
    /// The start sets.
    pub starts: Starts,
    /// Held-out paths of the benchmark path's family, scored beside the verdict and never
    /// used for it.
    pub held_out: HeldOut,
    /// The classical rows.
    pub baselines: Baselines,
    /// The rule of the verdict.
    pub verdict: VerdictRule,
    /// Settings every arm shares unless it states its own (`[arm]`).
    pub arm: ArmSettings,
    /// The learned arms (`[[arms]]`, each `name` plus any keys of `[arm]`); at least one.
    pub arms: Vec<Arm>,
    /// Threads that train and score at once (default 2, one per core), 1 ..= 64.
    pub threads: usize,
    /// What `--quick` changes.
    pub quick: Quick,
    /// Figures drawn beside the verdict (default none): `"training-curves"` (thesis
    /// Fig. 24: each DDPG arm's return per episode, mean ± sd over seeds),
    /// `"rudder"` (Figs. 25–26: rudder angle and command on the thesis's start) and
    /// `"cross-track"` (Fig. 27: y_e on the thesis's start). A study with figures is a
    /// figure question: `experiment all` leaves it out.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub figures: Vec<FigureKind>,
}

/// A figure a study draws beside its verdict (`figures = [...]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FigureKind {
    /// Return per training episode of each DDPG arm (thesis Fig. 24).
    TrainingCurves,
    /// Rudder angle δ and command δ_c on the thesis's start (Figs. 25–26).
    Rudder,
    /// Cross-track error on the thesis's start, whole run and zoomed (Fig. 27).
    CrossTrack,
}

impl FigureKind {
    /// Name in the study file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::TrainingCurves => "training-curves",
            Self::Rudder => "rudder",
            Self::CrossTrack => "cross-track",
        }
    }
}

impl Default for Study {
    fn default() -> Self {
        Self {
            question: String::new(),
            path: BenchmarkPath::Table2,
            vessels: crate::vessels::ALL.to_vec(),
            currents: vec![
                CellCurrent {
                    speed: 0.0,
                    direction_deg: 0.0,
                    fit: FitCurrent::default(),
                },
                CellCurrent {
                    speed: 0.9,
                    direction_deg: 45.0,
                    fit: FitCurrent {
                        min_speed: 0.0,
                        max_speed: 1.0,
                    },
                },
            ],
            fitting: Fitting::default(),
            benchmark: Benchmark::default(),
            starts: Starts::default(),
            held_out: HeldOut::default(),
            baselines: Baselines::default(),
            verdict: VerdictRule::default(),
            arm: ArmSettings::default(),
            arms: Vec::new(),
            threads: 2,
            quick: Quick::default(),
            figures: Vec::new(),
        }
    }
}

/// The current of a cell and the current band it is fitted on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellCurrent {
    /// Benchmark current speed, m/s, 0 ..= 10.
    pub speed: f64,
    /// Direction the water flows towards, degrees clockwise from north.
    pub direction_deg: f64,
    /// Fitting episodes draw their current speed from this band, any direction
    /// (default 0 ..= 0 m/s: no current).
    #[serde(default)]
    pub fit: FitCurrent,
}

/// A band of current speeds, m/s; each fitting episode draws one, and a direction in
/// (−180°, 180°].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitCurrent {
    /// Smallest speed, m/s (default 0).
    pub min_speed: f64,
    /// Largest speed, m/s, min_speed ..= 10 (default 0: no current).
    pub max_speed: f64,
}

/// The fitting distribution of every cell: the episodes that train the learners, tune
/// the baselines and select among arms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fitting {
    /// Environment file: reward, spawn rule, observation scales, termination (default
    /// `configs/envs/straight-minimal.toml`). Its vessel, current, step count and (with
    /// `on_benchmark_path`) path are the study's.
    pub env: PathBuf,
    /// Fit on the cell's benchmark path, as the thesis trains on its paths (default
    /// true); false keeps the environment file's path.
    pub on_benchmark_path: bool,
    /// Steps of a fitting episode, each dt = 1 s (default 3000), 1 ..= 1 000 000.
    pub episode_steps: usize,
}

impl Default for Fitting {
    fn default() -> Self {
        Self {
            env: PathBuf::from("configs/envs/straight-minimal.toml"),
            on_benchmark_path: true,
            episode_steps: 3000,
        }
    }
}

/// How benchmark episodes (selection, report and the thesis's start) run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Benchmark {
    /// Time limit of a run, s (default 3000), > 0; a run also ends at the path's end.
    pub time_limit: f64,
    /// Scale of the tanker's benchmark path (default 1; the thesis's curved benchmark
    /// uses 2), > 0.
    pub tanker_path_scale: f64,
    /// Straight path only: circle of acceptance in ship lengths L_pp (default 2, Fossen's
    /// R = 2 L_pp), > 0; `0` switches legs only on passing a waypoint's normal line.
    pub acceptance_radius_lpp: f64,
    /// SSEC integral gain k_i, 1/s (default 0.01), of arms evaluated with SSEC.
    pub ssec_gain: f64,
    /// SSEC clamp |ê| ≤ this, m (default 150).
    pub ssec_limit: f64,
}

impl Default for Benchmark {
    fn default() -> Self {
        Self {
            time_limit: 3000.0,
            tanker_path_scale: 1.0,
            acceptance_radius_lpp: 2.0,
            ssec_gain: 0.01,
            ssec_limit: 150.0,
        }
    }
}

/// Sizes of the start sets of every cell (their seeds are disjoint; the report set's is
/// drawn from the study's digest).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Starts {
    /// Selection episodes per cell (default 32), 1 ..= 10 000: the baselines' search
    /// scores and the choice of the arm.
    pub selection: usize,
    /// Report starts per cell (default 100), 1 ..= 10 000: the verdict.
    pub report: usize,
}

impl Default for Starts {
    fn default() -> Self {
        Self {
            selection: 32,
            report: 100,
        }
    }
}

/// The held-out paths of every cell: the benchmark path with each waypoint but the first
/// moved by a seeded uniform offset, north and east, so that no controller fitted on them.
/// The cell's chosen arm (every seed) and its best baseline are scored on them after the
/// verdict; the verdict never reads them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HeldOut {
    /// Held-out paths per cell (default 5), 0 ..= 100 (0: none).
    pub paths: usize,
    /// Starts per held-out path (default 20), 1 ..= 1000, drawn by the benchmark's start
    /// rule on that path, in the cell's current.
    pub starts: usize,
    /// Largest offset of a waypoint from the benchmark path's, north and east, in m before
    /// the tanker's path scale (default 1000), > 0 and ≤ 5000.
    pub waypoint_offset: f64,
}

impl Default for HeldOut {
    fn default() -> Self {
        Self {
            paths: 5,
            starts: 20,
            waypoint_offset: 1000.0,
        }
    }
}

/// The classical rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Baselines {
    /// Laws tuned per cell by a continuous search over their gains on the selection
    /// episodes: `"los"`, `"ilos"`, `"alos"` (default all three).
    pub tuned: Vec<String>,
    /// Score evaluations per law of that search (default 40), 1 ..= 10 000; each runs
    /// every selection episode.
    pub search_evaluations: usize,
    /// Rows with a fixed tuning, never searched (default: `LOS` of `configs/los.toml`,
    /// and `LOS (thesis)` of `configs/los-thesis.toml`: the thesis's lookahead
    /// Δ = 3 L_pp, Nomoto models and PD law).
    pub fixed: Vec<FixedBaseline>,
}

impl Default for Baselines {
    fn default() -> Self {
        Self {
            tuned: vec!["los".into(), "ilos".into(), "alos".into()],
            search_evaluations: 40,
            fixed: vec![
                FixedBaseline {
                    name: "LOS".into(),
                    file: PathBuf::from(crate::workspace::LOS_CONFIG),
                    lookahead_lpp: None,
                },
                FixedBaseline {
                    name: "LOS (thesis)".into(),
                    file: PathBuf::from("configs/los-thesis.toml"),
                    lookahead_lpp: None,
                },
            ],
        }
    }
}

/// A baseline row with a fixed tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedBaseline {
    /// Row name.
    pub name: String,
    /// Tuning file, layout of `configs/los.toml`.
    pub file: PathBuf,
    /// Lookahead Δ / L_pp in place of the file's, for every vessel (default: the file's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lookahead_lpp: Option<f64>,
}

/// The verdict's rule: a **win** needs the 95 % interval of the paired difference above
/// zero, a mean gain of at least `min_gain` of the baseline's mean, and rudder travel and
/// time hard over each at most `max_rudder_ratio` of the baseline's; a **loss** is an
/// interval below zero; anything else is a tie.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VerdictRule {
    /// Smallest relative gain of a win (default 0.02), 0 ..= 1.
    pub min_gain: f64,
    /// Largest ratio of rudder travel and of time hard over to the baseline's (default
    /// 1.10), ≥ 1.
    pub max_rudder_ratio: f64,
    /// Bootstrap resamples of the interval (default 10 000), 100 ..= 1 000 000.
    pub resamples: usize,
}

impl Default for VerdictRule {
    fn default() -> Self {
        Self {
            min_gain: 0.02,
            max_rudder_ratio: 1.10,
            resamples: 10_000,
        }
    }
}

/// The learner of an arm: the settings of one algorithm only (`kind = "ars"` or
/// `"ddpg"` beside them).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Learner {
    /// Augmented random search of a linear policy (`helmsman-ars`); keys as
    /// `[train.ars]` of the run store's random-search runs (generations, directions,
    /// top, episodes, noise, step_size, validate_every, validation_episodes).
    Ars(ArsTraining),
    /// DDPG or TD3 on libtorch, configured by an agent file.
    Ddpg(DdpgLearner),
}

/// Read by hand rather than as serde's tagged enum, which loses the name of a key of
/// the wrong type (`generations = "3"` would be refused without naming `generations`).
impl<'de> Deserialize<'de> for Learner {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let mut t = toml::Table::deserialize(d)?;
        let kind = match t.remove("kind") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "learner.kind: expected a string, got {other}"
                )));
            }
            None => return Err(D::Error::missing_field("kind")),
        };
        let rest = toml::Value::Table(t);
        let settings = |e: toml::de::Error| D::Error::custom(whole_message(&e));
        match kind.as_str() {
            "ars" => rest.try_into().map(Self::Ars).map_err(settings),
            "ddpg" => rest.try_into().map(Self::Ddpg).map_err(settings),
            other => Err(D::Error::unknown_variant(other, &["ars", "ddpg"])),
        }
    }
}

/// A TOML error's message and the key it is in, on one line
/// (`invalid type: …, in `generations``).
fn whole_message(e: &toml::de::Error) -> String {
    e.to_string().trim_end().replace("\nin ", ", in ")
}

impl Default for Learner {
    fn default() -> Self {
        Self::Ars(ArsTraining::default())
    }
}

/// The settings of a DDPG (or TD3) arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DdpgLearner {
    /// Agent file (default `configs/agents/ddpg-thesis.toml`, the thesis's DDPG).
    pub agent: PathBuf,
    /// Training episodes per run (default 300), ≥ 1.
    pub episodes: usize,
    /// Checkpoint and validate every this many episodes (default 10), ≥ 1.
    pub checkpoint_every: usize,
    /// LOS-guided exploration (eq. 3.21) with the shipped LOS as the guide (default
    /// false).
    pub guided: bool,
    /// How a guided run blends the guide's action into its own.
    pub guide: GuideBlend,
}

impl Default for DdpgLearner {
    fn default() -> Self {
        Self {
            agent: PathBuf::from(crate::workspace::DEFAULT_AGENT),
            episodes: 300,
            checkpoint_every: 10,
            guided: false,
            guide: GuideBlend::default(),
        }
    }
}

/// The base autopilot a residual arm corrects.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResidualBase {
    /// No base: the learner commands the rudder itself, end to end (default).
    #[default]
    None,
    /// The cell's best tuned baseline, chosen on the selection episodes.
    Tuned,
}

/// The observation an arm sees.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Observation {
    /// Eq. 3.17 (straight) or 3.19 (curved) (default).
    #[default]
    Minimal,
    /// Eq. 3.18 (straight) or 3.20 (curved): the course error and its rate added.
    Extended,
}

/// Settings of an arm (`[arm]` for all, or per `[[arms]]` entry).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmSettings {
    /// The learner (default: random search with its defaults).
    pub learner: Learner,
    /// The base the learned action corrects (default `"none"`).
    pub residual: ResidualBase,
    /// Authority of a residual correction, rudder limits, (0, 2] (default 0.5).
    pub authority: f64,
    /// Observation (default `"minimal"`).
    pub observation: Observation,
    /// Steady-state error compensation on every benchmark run, and while training a
    /// random search (default false).
    pub ssec: bool,
    /// Training seeds (default `[1, 2, 3, 4, 5]`), at least one.
    pub seeds: Vec<u64>,
    /// Path term of the training reward, `"gaussian"` or `"boundary"` (default: the
    /// fitting environment's). Every row is scored by the same Gaussian benchmark
    /// score whatever it trained on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reward: Option<helmsman_env::RewardKind>,
    /// Weight c of the training reward's rudder-rate penalty −c·δ̇² (δ̇ in rad/s),
    /// 0 ..= 10000 (default: the fitting environment's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rudder_rate_weight: Option<f64>,
}

impl Default for ArmSettings {
    fn default() -> Self {
        Self {
            learner: Learner::default(),
            residual: ResidualBase::None,
            authority: 0.5,
            observation: Observation::Minimal,
            ssec: false,
            seeds: vec![1, 2, 3, 4, 5],
            reward: None,
            rudder_rate_weight: None,
        }
    }
}

/// A named arm: its settings are `[arm]`'s with its own keys in their place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "toml::Table", into = "toml::Table")]
pub struct Arm {
    /// Name in tables and run folders: letters, digits and `-`.
    pub name: String,
    /// Its settings.
    pub settings: ArmSettings,
}

impl TryFrom<toml::Table> for Arm {
    type Error = String;

    fn try_from(mut t: toml::Table) -> Result<Self, String> {
        let name = match t.remove("name") {
            Some(toml::Value::String(s)) => s,
            Some(other) => return Err(format!("arms.name: expected a string, got {other}")),
            None => return Err("every [[arms]] entry needs a `name`".into()),
        };
        let settings = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| format!("arm {name:?}: {}", whole_message(&e)))?;
        Ok(Self { name, settings })
    }
}

impl From<Arm> for toml::Table {
    fn from(a: Arm) -> Self {
        let mut t = toml::Table::new();
        t.insert("name".into(), toml::Value::String(a.name));
        if let Ok(toml::Value::Table(s)) = toml::Value::try_from(a.settings) {
            t.extend(s);
        }
        t
    }
}

/// What `--quick` changes: a tiny run of the same code path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Quick {
    /// Vessels (default: the Mariner).
    pub vessels: Vec<VesselKind>,
    /// Seeds per arm (default 1: the first).
    pub seeds: usize,
    /// Random-search generations or DDPG episodes (default 2).
    pub budget: usize,
    /// Steps of a fitting episode and the benchmark time limit in s (default 200).
    pub steps: usize,
    /// Selection episodes and report starts per cell (default 3).
    pub starts: usize,
    /// Search evaluations per tuned law (default 3).
    pub search_evaluations: usize,
}

impl Default for Quick {
    fn default() -> Self {
        Self {
            vessels: vec![VesselKind::Mariner],
            seeds: 1,
            budget: 2,
            steps: 200,
            starts: 3,
            search_evaluations: 3,
        }
    }
}

/// A study read from its file: the resolved study, its normalised text and its digest.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The study.
    pub study: Study,
    /// The file it was read from.
    pub file: PathBuf,
    /// The normalised text (`study.resolved.toml`): every key, defaults included.
    pub text: String,
    /// FNV-1a 64 of `text`, 16 hex digits.
    pub digest: String,
}

/// Reads, resolves and validates a study file.
///
/// # Errors
/// An unreadable file or `extends` target, invalid TOML, an unknown key, or a value
/// outside its range (naming the key).
pub fn load(file: &Path) -> Result<Resolved> {
    let value = read_chain(file, 0)?;
    let value = merge_arms(value);
    let study: Study = value.try_into().map_err(|source| Error::Toml {
        path: file.to_path_buf(),
        source,
    })?;
    study.validate().map_err(|e| Error::InvalidConfig {
        path: file.to_path_buf(),
        source: Box::new(e),
    })?;
    let text = toml::to_string(&study).map_err(|source| Error::TomlWrite {
        what: "resolved study",
        source,
    })?;
    let digest = digest(&text);
    Ok(Resolved {
        study,
        file: file.to_path_buf(),
        text,
        digest,
    })
}

/// FNV-1a 64 of a text, as 16 hex digits.
#[must_use]
pub fn digest(text: &str) -> String {
    use helmsman_rl::replay::{FNV_OFFSET, fnv1a};
    format!("{:016x}", fnv1a(FNV_OFFSET, text.as_bytes()))
}

/// The file's table with its `extends` chain merged under it.
fn read_chain(file: &Path, depth: usize) -> Result<toml::Table> {
    let text = std::fs::read_to_string(file).map_err(read_err(file))?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|source| Error::Toml {
        path: file.to_path_buf(),
        source,
    })?;
    let Some(base) = table.remove("extends") else {
        return Ok(table);
    };
    let Some(base) = base.as_str() else {
        return Err(out_of_range("extends", &base, "a file name (a string)"));
    };
    if depth >= MAX_EXTENDS {
        return Err(out_of_range("extends", base, "a chain of at most 8 files"));
    }
    let base_file = file.parent().unwrap_or(Path::new(".")).join(base);
    let mut merged = read_chain(&base_file, depth + 1)?;
    merge(&mut merged, table);
    Ok(merged)
}

/// Merges `over` into `base`: tables key by key, anything else replaced; a `learner`
/// table of another `kind` replaces the base's.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if !(key == "learner" && b.get("kind") != o.get("kind")) =>
            {
                merge(b, o);
            }
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// Every `[[arms]]` entry with `[arm]` merged under it.
fn merge_arms(mut table: toml::Table) -> toml::Table {
    let base = match table.get("arm") {
        Some(toml::Value::Table(t)) => t.clone(),
        _ => toml::Table::new(),
    };
    if let Some(toml::Value::Array(arms)) = table.get_mut("arms") {
        for arm in arms.iter_mut() {
            if let toml::Value::Table(own) = arm {
                let mut merged = base.clone();
                merge(&mut merged, std::mem::take(own));
                *own = merged;
            }
        }
    }
    table
}

/// [`Error::OutOfRange`] for `field`.
fn out_of_range(field: &str, value: impl std::fmt::Display, allowed: &'static str) -> Error {
    Error::OutOfRange {
        field: field.to_owned(),
        value: value.to_string(),
        allowed,
    }
}

/// `Ok` when `ok`, else [`Error::OutOfRange`] for `field`.
fn check(
    ok: bool,
    field: &str,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(out_of_range(field, value, allowed))
    }
}

/// A finite speed in 0 ..= 10 m/s.
fn speed_ok(v: f64) -> bool {
    v.is_finite() && (0.0..=10.0).contains(&v)
}

impl Study {
    /// Checks every bound serde cannot, naming the key.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for the first key out of its range.
    pub fn validate(&self) -> Result<()> {
        check(
            !self.question.trim().is_empty(),
            "question",
            "\"\"",
            "one sentence",
        )?;
        check(
            !self.vessels.is_empty(),
            "vessels",
            "[]",
            "at least one vessel",
        )?;
        check(
            !self.currents.is_empty(),
            "currents",
            "[]",
            "at least one current",
        )?;
        for (i, c) in self.currents.iter().enumerate() {
            let key = |k: &str| format!("currents[{i}].{k}");
            check(speed_ok(c.speed), &key("speed"), c.speed, "0 ..= 10 m/s")?;
            check(
                c.direction_deg.is_finite(),
                &key("direction_deg"),
                c.direction_deg,
                "finite",
            )?;
            check(
                speed_ok(c.fit.max_speed),
                &key("fit.max_speed"),
                c.fit.max_speed,
                "0 ..= 10 m/s",
            )?;
            check(
                (0.0..=c.fit.max_speed).contains(&c.fit.min_speed),
                &key("fit.min_speed"),
                c.fit.min_speed,
                "0 m/s ..= fit.max_speed",
            )?;
        }
        check(
            (1..=1_000_000).contains(&self.fitting.episode_steps),
            "fitting.episode_steps",
            self.fitting.episode_steps,
            "1 ..= 1000000",
        )?;
        self.benchmark.validate(self.path)?;
        let h = &self.held_out;
        check(h.paths <= 100, "held_out.paths", h.paths, "0 ..= 100")?;
        check(
            (1..=1000).contains(&h.starts),
            "held_out.starts",
            h.starts,
            "1 ..= 1000",
        )?;
        check(
            h.waypoint_offset.is_finite() && h.waypoint_offset > 0.0 && h.waypoint_offset <= 5000.0,
            "held_out.waypoint_offset",
            h.waypoint_offset,
            "> 0 and ≤ 5000 m",
        )?;
        for (key, n) in [
            ("starts.selection", self.starts.selection),
            ("starts.report", self.starts.report),
            (
                "baselines.search_evaluations",
                self.baselines.search_evaluations,
            ),
        ] {
            check((1..=10_000).contains(&n), key, n, "1 ..= 10000")?;
        }
        for law in &self.baselines.tuned {
            check(
                crate::tuning::parse_law(law).is_some(),
                "baselines.tuned",
                format!("{law:?}"),
                "\"los\", \"ilos\" or \"alos\"",
            )?;
        }
        for f in &self.baselines.fixed {
            if let Some(d) = f.lookahead_lpp {
                check(
                    d.is_finite() && d > 0.0 && d <= 100.0,
                    "baselines.fixed.lookahead_lpp",
                    d,
                    "> 0 and ≤ 100 ship lengths",
                )?;
            }
        }
        check(
            !self.baselines.tuned.is_empty() || !self.baselines.fixed.is_empty(),
            "baselines",
            "none",
            "at least one tuned law or fixed row",
        )?;
        self.verdict.validate()?;
        let tuned_base = self
            .arms
            .iter()
            .any(|a| a.settings.residual == ResidualBase::Tuned);
        check(
            !tuned_base || !self.baselines.tuned.is_empty(),
            "baselines.tuned",
            "[]",
            "at least one law when an arm corrects the tuned baseline (residual = \"tuned\")",
        )?;
        check(
            !self.arms.is_empty(),
            "arms",
            "[]",
            "at least one [[arms]] entry",
        )?;
        for (i, a) in self.arms.iter().enumerate() {
            a.validate(i, &self.arms[..i])?;
        }
        check(
            (1..=64).contains(&self.threads),
            "threads",
            self.threads,
            "1 ..= 64",
        )?;
        let all_ddpg = self
            .arms
            .iter()
            .all(|a| matches!(a.settings.learner, Learner::Ddpg(_)));
        check(
            all_ddpg || !self.figures.contains(&FigureKind::TrainingCurves),
            "figures",
            "\"training-curves\"",
            "training curves of DDPG arms only (a random search logs generations, not episodes)",
        )?;
        self.quick.validate()
    }
}

impl Benchmark {
    fn validate(&self, path: BenchmarkPath) -> Result<()> {
        let b = self;
        check(
            b.time_limit.is_finite() && b.time_limit > 0.0 && b.time_limit <= 1e6,
            "benchmark.time_limit",
            b.time_limit,
            "> 0 and ≤ 1000000 s",
        )?;
        check(
            b.tanker_path_scale.is_finite() && b.tanker_path_scale > 0.0,
            "benchmark.tanker_path_scale",
            b.tanker_path_scale,
            "> 0",
        )?;
        let r = b.acceptance_radius_lpp;
        check(
            r.is_finite() && r >= 0.0,
            "benchmark.acceptance_radius_lpp",
            r,
            "≥ 0 ship lengths",
        )?;
        check(
            r == 0.0 || path == BenchmarkPath::Table2,
            "benchmark.acceptance_radius_lpp",
            r,
            "0 on the curved (table3) path",
        )?;
        check(
            b.ssec_gain.is_finite() && b.ssec_gain >= 0.0,
            "benchmark.ssec_gain",
            b.ssec_gain,
            "≥ 0 1/s",
        )?;
        check(
            b.ssec_limit.is_finite() && b.ssec_limit > 0.0,
            "benchmark.ssec_limit",
            b.ssec_limit,
            "> 0 m",
        )
    }
}

impl VerdictRule {
    fn validate(&self) -> Result<()> {
        check(
            (0.0..=1.0).contains(&self.min_gain),
            "verdict.min_gain",
            self.min_gain,
            "0 ..= 1",
        )?;
        check(
            self.max_rudder_ratio.is_finite() && self.max_rudder_ratio >= 1.0,
            "verdict.max_rudder_ratio",
            self.max_rudder_ratio,
            "≥ 1",
        )?;
        check(
            (100..=1_000_000).contains(&self.resamples),
            "verdict.resamples",
            self.resamples,
            "100 ..= 1000000",
        )
    }
}

impl Arm {
    fn validate(&self, i: usize, before: &[Arm]) -> Result<()> {
        let key = |k: &str| format!("arms[{i}].{k}");
        check(
            !self.name.is_empty()
                && self
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-'),
            &key("name"),
            format!("{:?}", self.name),
            "letters, digits and '-'",
        )?;
        check(
            before.iter().all(|b| b.name != self.name),
            &key("name"),
            format!("{:?}", self.name),
            "a name no other arm has",
        )?;
        let s = &self.settings;
        check(
            s.authority.is_finite()
                && s.authority > 0.0
                && s.authority <= helmsman_env::residual::MAX_AUTHORITY,
            &key("authority"),
            s.authority,
            "> 0 and ≤ 2 rudder limits",
        )?;
        check(
            !s.seeds.is_empty(),
            &key("seeds"),
            "[]",
            "at least one seed",
        )?;
        if let Some(c) = s.rudder_rate_weight {
            check(
                c.is_finite() && (0.0..=10_000.0).contains(&c),
                &key("rudder_rate_weight"),
                c,
                "0 ..= 10000",
            )?;
        }
        match &s.learner {
            Learner::Ars(a) => a.validate_as(&key("learner")),
            Learner::Ddpg(d) => {
                for (k, n) in [
                    ("learner.episodes", d.episodes),
                    ("learner.checkpoint_every", d.checkpoint_every),
                ] {
                    check(n >= 1, &key(k), n, "≥ 1")?;
                }
                let g = &d.guide;
                for (k, v) in [
                    ("learner.guide.probability", g.probability),
                    ("learner.guide.weight", g.weight),
                    ("learner.guide.decay_fraction", g.decay_fraction),
                ] {
                    check((0.0..=1.0).contains(&v), &key(k), v, "0 ..= 1")?;
                }
                Ok(())
            }
        }
    }
}

impl Quick {
    fn validate(&self) -> Result<()> {
        check(
            !self.vessels.is_empty(),
            "quick.vessels",
            "[]",
            "at least one vessel",
        )?;
        for (key, n) in [
            ("quick.seeds", self.seeds),
            ("quick.budget", self.budget),
            ("quick.steps", self.steps),
            ("quick.starts", self.starts),
            ("quick.search_evaluations", self.search_evaluations),
        ] {
            check((1..=10_000).contains(&n), key, n, "1 ..= 10000")?;
        }
        Ok(())
    }
}
