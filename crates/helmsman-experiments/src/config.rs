//! The settings a study's arms and `helmsman train` share: guided exploration
//! ([`GuideBlend`], [`GuideConfig`]), residual learning ([`ResidualConfig`]), random
//! search ([`ArsTraining`]) and the benchmark path ([`BenchmarkPath`]).
//!
//! Every key has its default stated beside its field; a file only needs the keys it
//! changes.

use helmsman_env::VesselKind;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::workspace::LOS_CONFIG;

/// Number of fixed validation episodes run with the greedy policy at every checkpoint
/// (and the default of `train.ars.validation_episodes`).
pub const VALIDATION_EPISODES: u64 = 10;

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
