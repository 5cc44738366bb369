//! Experiment configuration (`configs/experiments/*.toml`).
//!
//! Every key has a documented default; a file only needs the keys it changes. Angles are
//! given in degrees in these files (they are a user-facing edge) and converted to radians
//! on load.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A vessel, as named in the files.
pub type VesselName = String;

/// An evaluation condition: a constant current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalCurrent {
    /// Current speed, m/s.
    pub speed: f64,
    /// Direction the water flows towards, degrees clockwise from north.
    pub direction_deg: f64,
}

/// Guided training (thesis eq. 3.21) with the LOS autopilot as the guide.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideConfig {
    /// Vessels trained with guidance (default `["tanker"]`, as in the thesis).
    pub vessels: Vec<VesselName>,
    /// Initial probability p that an episode step uses the blended action (default 0.5).
    pub probability: f64,
    /// Blending weight ω of the guide's action (default 0.5).
    pub weight: f64,
    /// p decays linearly to 0 over this fraction of the episodes (default 0.5; 0 keeps
    /// p constant).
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
        Self {
            vessels: vec!["tanker".into()],
            probability: 0.5,
            weight: 0.5,
            decay_fraction: 0.5,
            noise: false,
            los: PathBuf::from(super::common::LOS_CONFIG),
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
    /// A random current per episode: speed ~ U(0, `random_current_max_speed`), any direction.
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
    pub scratch_baseline: Vec<VesselName>,
    /// Training episodes per run (default 300).
    pub episodes: usize,
    /// Steps per episode, each of dt = 1 s (default 1000).
    pub steps_per_episode: usize,
    /// Budgets of particular vessels, overriding `episodes`, `steps_per_episode` and
    /// `checkpoint_every` for that vessel's runs, e.g. `[train.by_vessel.tanker]` with
    /// `steps_per_episode = 3000` for a vessel that needs longer to reach the path
    /// (default none). `--quick` ignores it.
    pub by_vessel: BTreeMap<VesselName, VesselBudget>,
    /// Agent config file, relative to the workspace (default `configs/agents/ddpg-thesis.toml`).
    pub agent: PathBuf,
    /// Checkpoint every this many episodes (default 10).
    pub checkpoint_every: usize,
    /// Largest random current speed of `current = "random"` trainings, m/s (default 1.0).
    pub random_current_max_speed: f64,
    /// Guided training.
    pub guide: GuideConfig,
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
    /// The budget of a vessel (by its experiment-file name): its `by_vessel` entries,
    /// else the experiment-wide values.
    #[must_use]
    pub fn budget_for(&self, vessel: &str) -> Budget {
        let o = self.by_vessel.get(vessel).cloned().unwrap_or_default();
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
        let mut t = format!(
            "{} episodes × {} steps",
            self.episodes, self.steps_per_episode
        );
        if !self.by_vessel.is_empty() {
            let each: Vec<String> = self
                .by_vessel
                .keys()
                .map(|v| {
                    let b = self.budget_for(v);
                    format!(
                        "{v}: {} episodes × {} steps",
                        b.episodes, b.steps_per_episode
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
            by_vessel: BTreeMap::new(),
            agent: PathBuf::from("configs/agents/ddpg-thesis.toml"),
            checkpoint_every: 10,
            random_current_max_speed: 1.0,
            guide: GuideConfig::default(),
        }
    }
}

/// Evaluation settings (`[evaluate]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// Benchmark path: `"table2"` (straight, default) or `"table3"` (curved).
    pub path: String,
    /// Scale of the benchmark path (and of a built-in training path) for the tanker
    /// (default 1; the thesis uses 2 on the curved path).
    pub tanker_path_scale: f64,
    /// Conditions; the first is also the "no current" column (default 0 m/s and
    /// 0.9 m/s towards 45°).
    pub currents: Vec<EvalCurrent>,
    /// Time limit of an evaluation episode, s (default 6000; runs also end at the path end).
    pub time_limit: f64,
    /// SSEC integral gain k_i, 1/s (default 0.01).
    pub ssec_gain: f64,
    /// SSEC anti-windup clamp on the estimate |ê|, m (default 150).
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
            path: "table2".into(),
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
    pub vessels: Vec<VesselName>,
    /// Evaluation time limit, s (default 300).
    pub time_limit: f64,
}

impl Default for QuickConfig {
    fn default() -> Self {
        Self {
            episodes: 2,
            steps_per_episode: 200,
            vessels: vec!["mariner".into()],
            time_limit: 300.0,
        }
    }
}

/// One arm of a comparison experiment (`[[arms]]`: `training`, `rudder-penalty`,
/// `convergence`): a training setup whose results are compared with the other arms'.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// Name in legends, tables and folder names.
    pub name: String,
    /// Environment config file it trains in.
    pub env: PathBuf,
    /// LOS-guided training with `[train.guide]`'s settings (default false).
    #[serde(default)]
    pub guided: bool,
    /// Reward path term instead of the environment file's: `"gaussian"` or `"boundary"`.
    #[serde(default)]
    pub reward: Option<helmsman_env::RewardKind>,
    /// Rudder-rate penalty weight c (per (rad/s)²) instead of the environment file's.
    #[serde(default)]
    pub rudder_rate_weight: Option<f64>,
    /// Also evaluate this arm's policy with steady-state error compensation (default false).
    #[serde(default)]
    pub with_ssec: bool,
}

/// One experiment (one file in `configs/experiments/`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Output folder, relative to the workspace (default `results/<experiment name>`).
    pub output: Option<PathBuf>,
    /// Vessels (default all three: mariner, container, tanker).
    pub vessels: Vec<VesselName>,
    /// Training seeds (default `[1]`); tables report the mean over seeds.
    pub seeds: Vec<u64>,
    /// Trainings run at once (default 2, one per core).
    pub parallel: usize,
    /// Intra-op threads of each training (default 1).
    pub threads_per_training: usize,
    /// Training settings.
    pub train: TrainConfig,
    /// Evaluation settings.
    pub evaluate: EvalConfig,
    /// `--quick` overrides.
    pub quick: QuickConfig,
    /// Arms of a comparison experiment (`training`, `rudder-penalty`, `convergence`).
    pub arms: Vec<Arm>,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            output: None,
            vessels: vec!["mariner".into(), "container".into(), "tanker".into()],
            seeds: vec![1],
            parallel: 2,
            threads_per_training: 1,
            train: TrainConfig::default(),
            evaluate: EvalConfig::default(),
            quick: QuickConfig::default(),
            arms: Vec::new(),
        }
    }
}

impl ExperimentConfig {
    /// Reads and validates a config file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("could not read experiment config {}", path.display()))?;
        let c: Self =
            toml::from_str(&text).with_context(|| format!("invalid TOML in {}", path.display()))?;
        c.validate()
            .with_context(|| format!("invalid experiment config {}", path.display()))?;
        Ok(c)
    }

    /// Applies the `--quick` overrides.
    pub fn make_quick(&mut self) {
        self.train.episodes = self.quick.episodes;
        self.train.steps_per_episode = self.quick.steps_per_episode;
        self.train.by_vessel.clear();
        self.train.checkpoint_every = 1;
        self.vessels = self.quick.vessels.clone();
        self.evaluate.time_limit = self.quick.time_limit;
        self.seeds.truncate(1);
    }

    /// Checks values that serde cannot.
    pub fn validate(&self) -> Result<()> {
        for v in self
            .vessels
            .iter()
            .chain(&self.quick.vessels)
            .chain(&self.train.guide.vessels)
        {
            check_vessel_name(v, "")?;
        }
        if self.vessels.is_empty() || self.seeds.is_empty() {
            bail!("vessels and seeds must not be empty");
        }
        if self.train.episodes == 0 || self.train.steps_per_episode == 0 {
            bail!("train.episodes and train.steps_per_episode must be ≥ 1");
        }
        for (v, b) in &self.train.by_vessel {
            check_vessel_name(v, "train.by_vessel: ")?;
            for (key, n) in [
                ("episodes", b.episodes),
                ("steps_per_episode", b.steps_per_episode),
                ("checkpoint_every", b.checkpoint_every),
            ] {
                if n == Some(0) {
                    bail!("train.by_vessel.{v}.{key} must be ≥ 1");
                }
            }
        }
        if self.train.checkpoint_every == 0 {
            bail!("train.checkpoint_every must be ≥ 1");
        }
        for a in &self.arms {
            if let Some(c) = a.rudder_rate_weight {
                if !(c.is_finite() && c >= 0.0) {
                    bail!("arms.{}: rudder_rate_weight must be ≥ 0", a.name);
                }
            }
        }
        let g = &self.train.guide;
        if !(0.0..=1.0).contains(&g.probability) || !(0.0..=1.0).contains(&g.weight) {
            bail!("train.guide.probability and weight must lie in [0, 1]");
        }
        if !(self.evaluate.time_limit.is_finite() && self.evaluate.time_limit > 0.0) {
            bail!("evaluate.time_limit must be > 0");
        }
        if !matches!(self.evaluate.path.as_str(), "table2" | "table3") {
            bail!("evaluate.path must be \"table2\" or \"table3\"");
        }
        if !(self.evaluate.tanker_path_scale.is_finite() && self.evaluate.tanker_path_scale > 0.0) {
            bail!("evaluate.tanker_path_scale must be > 0");
        }
        if let Some(r) = self.evaluate.acceptance_radius_lpp {
            if !(r.is_finite() && r > 0.0) {
                bail!("evaluate.acceptance_radius_lpp must be > 0");
            }
            if self.evaluate.path != "table2" {
                bail!("evaluate.acceptance_radius_lpp applies to the straight (table2) path only");
            }
        }
        if self.train.variants.is_empty() || self.train.currents.is_empty() {
            bail!("train.variants and train.currents must not be empty");
        }
        for r in &self.evaluate.reference_los {
            if r.name.trim().is_empty() || r.name == "LOS" {
                bail!("evaluate.reference_los: each needs a name other than \"LOS\"");
            }
        }
        if self.evaluate.currents.is_empty() {
            bail!("evaluate.currents must list at least one condition");
        }
        for c in &self.evaluate.currents {
            if !(c.speed.is_finite() && c.speed >= 0.0 && c.direction_deg.is_finite()) {
                bail!("evaluate.currents: speed must be ≥ 0 and direction finite");
            }
        }
        Ok(())
    }
}

/// An error for a vessel name the experiments do not know, prefixed by `what`.
fn check_vessel_name(v: &str, what: &str) -> Result<()> {
    if matches!(v, "mariner" | "tanker" | "container") {
        Ok(())
    } else {
        bail!("{what}unknown vessel `{v}` (expected mariner, tanker or container)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> ExperimentConfig {
        ExperimentConfig::from_file(&crate::experiment::resolve(Path::new(&format!(
            "configs/experiments/{name}.toml"
        ))))
        .expect("shipped config parses")
    }

    #[test]
    fn reference_los_rows_need_their_own_name_and_an_existing_tuning() {
        let mut cfg = shipped("straight-line");
        assert_eq!(cfg.evaluate.reference_los.len(), 1);
        for r in &cfg.evaluate.reference_los {
            assert!(crate::experiment::resolve(&r.file).is_file(), "{r:?}");
        }
        cfg.evaluate.reference_los[0].name = "LOS".into();
        assert!(cfg.validate().is_err());
        cfg.evaluate.reference_los[0].name = " ".into();
        assert!(cfg.validate().is_err());
        let text = "[evaluate]\nreference_los = [{ name = \"x\", file = \"a.toml\", k = 1 }]\n";
        assert!(
            toml::from_str::<ExperimentConfig>(text).is_err(),
            "unknown key accepted"
        );
    }

    #[test]
    fn a_vessel_can_have_its_own_budget() {
        let text = "[train]\nepisodes = 60\nsteps_per_episode = 1000\n\n[train.by_vessel.tanker]\nepisodes = 30\nsteps_per_episode = 3000\n";
        let mut cfg: ExperimentConfig = toml::from_str(text).expect("parses");
        cfg.validate().expect("valid");
        let tanker = cfg.train.budget_for("tanker");
        assert_eq!((tanker.episodes, tanker.steps_per_episode), (30, 3000));
        assert_eq!(tanker.checkpoint_every, cfg.train.checkpoint_every);
        let mariner = cfg.train.budget_for("mariner");
        assert_eq!((mariner.episodes, mariner.steps_per_episode), (60, 1000));
        assert_eq!(
            cfg.train.budget_text(),
            "60 episodes × 1000 steps (tanker: 30 episodes × 3000 steps)"
        );
        let mut quick = cfg.clone();
        quick.make_quick();
        assert_eq!(
            quick.train.budget_for("tanker").steps_per_episode,
            quick.quick.steps_per_episode
        );
        cfg.train
            .by_vessel
            .get_mut("tanker")
            .expect("entry")
            .checkpoint_every = Some(0);
        let e = cfg.validate().expect_err("zero").to_string();
        assert!(e.contains("tanker.checkpoint_every"), "{e}");
        cfg.train.by_vessel.clear();
        cfg.train
            .by_vessel
            .insert("trawler".into(), VesselBudget::default());
        let e = cfg.validate().expect_err("unknown vessel").to_string();
        assert!(e.contains("trawler"), "{e}");
        let typo = "[train.by_vessel.tanker]\nsteps = 3000\n";
        assert!(toml::from_str::<ExperimentConfig>(typo).is_err());
    }

    #[test]
    fn every_shipped_experiment_parses_and_the_tanker_trains_in_long_episodes() {
        for name in [
            "straight-line",
            "curved",
            "training",
            "rudder-penalty",
            "convergence",
        ] {
            let cfg = shipped(name);
            let b = cfg.train.budget_for("tanker");
            if cfg.vessels.iter().any(|v| v == "tanker") {
                assert_eq!(b.steps_per_episode, 3000, "{name}");
            }
            assert_eq!(
                cfg.train.budget_for("mariner").steps_per_episode,
                1000,
                "{name}"
            );
            crate::experiment::common::load_agent(&crate::experiment::resolve(&cfg.train.agent))
                .unwrap_or_else(|e| panic!("{name}: agent file: {e}"));
        }
        // The curved runs continue the straight-line ones, so they learn with the same agent.
        let straight = shipped("straight-line");
        assert_eq!(shipped("curved").train.agent, straight.train.agent);
        let agent = crate::experiment::common::load_agent(&crate::experiment::resolve(
            &straight.train.agent,
        ))
        .expect("agent");
        assert!(agent.bc_demonstrations_only && agent.bc_floor == 0.04 && agent.td3.is_some());
    }
}
