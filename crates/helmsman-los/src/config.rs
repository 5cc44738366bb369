//! Per-vessel tuning of the LOS baseline, read from TOML (`configs/los.toml`).
//!
//! ```toml
//! [mariner]
//! lambda = 0.2             # closed-loop heading pole −λ, rad/s
//! lookahead_lpp = 2.5      # Δ / L_pp (thesis: 3)
//! feedforward = "path-rate" # "none" | "path-rate" | "full"
//! integral = false         # integral action (not in the thesis)
//! # nomoto = { k = 0.0846, t = 19.0 }   # skip identification (1/s, s)
//! [mariner.identification]
//! rudder = 0.08726646259971647   # step rudder angle, rad (5°)
//! duration = 5000.0              # s
//! dt = 0.1                       # s
//! ```
//!
//! A vessel table that is left out takes the defaults of [`LosConfig::default`]; inside a
//! table every key is optional and takes that vessel's default.

use crate::error::LosError;
use crate::guidance::YawRateFeedforward;
use crate::nomoto::NomotoModel;
use serde::{Deserialize, Serialize};

/// Settings of the rudder step used for Nomoto identification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationConfig {
    /// Step rudder angle δ₀, radians. Default 5° (thesis §3.1.1).
    pub rudder: f64,
    /// Length of the simulated window fitted, seconds. Default 5000 s.
    pub duration: f64,
    /// RK4 time step, seconds. Default 0.1 s.
    pub dt: f64,
}

impl Default for IdentificationConfig {
    fn default() -> Self {
        Self {
            rudder: 5f64.to_radians(),
            duration: 5000.0,
            dt: 0.1,
        }
    }
}

impl IdentificationConfig {
    /// Checks that all values are finite, `rudder ≠ 0`, `0 < dt < duration`.
    pub fn validate(&self) -> Result<(), LosError> {
        let ok = self.rudder.is_finite()
            && self.rudder != 0.0
            && self.dt.is_finite()
            && self.duration.is_finite()
            && self.dt > 0.0
            && self.duration > 2.0 * self.dt;
        if ok {
            Ok(())
        } else {
            Err(LosError::Config(format!(
                "identification needs a non-zero finite rudder and 0 < 2·dt < duration, got {self:?}"
            )))
        }
    }
}

/// Tuning of the LOS autopilot for one vessel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LosVesselConfig {
    /// Closed-loop heading pole −λ of the PD autopilot, rad/s (K_p = λ², K_d = 2λ).
    pub lambda: f64,
    /// Lookahead distance as a multiple of L_pp (Δ = lookahead_lpp·L_pp). Thesis: 3.
    pub lookahead_lpp: f64,
    /// Desired yaw rate fed forward. Thesis: `path-rate` (r_d = γ̇_p).
    #[serde(default)]
    pub feedforward: YawRateFeedforward,
    /// Integral action in the heading autopilot (not in the thesis; poles (s + λ)³).
    /// Default: false.
    #[serde(default)]
    pub integral: bool,
    /// Nomoto model to use instead of identifying one (K in 1/s, T in s). Default: none
    /// (identify from a step response).
    #[serde(default)]
    pub nomoto: Option<NomotoModel>,
    /// Step-response settings for identification.
    #[serde(default)]
    pub identification: IdentificationConfig,
}

impl LosVesselConfig {
    /// Default tuning for the Mariner (L_pp = 160.93 m, T ≈ 19 s, rudder ±40°):
    /// λ = 0.2 rad/s, Δ = 2.5 L_pp (see the crate README for the tuning study).
    #[must_use]
    pub fn mariner() -> Self {
        Self::with(0.2, 2.5)
    }

    /// Default tuning for the Tanker (L_pp = 304.8 m, T ≈ 100 s, rudder ±10°):
    /// λ = 0.1 rad/s, Δ = 6 L_pp.
    #[must_use]
    pub fn tanker() -> Self {
        Self::with(0.1, 6.0)
    }

    /// Default tuning for the Container ship (L_pp = 175 m, T ≈ 30 s, rudder ±10°):
    /// λ = 0.1 rad/s, Δ = 3 L_pp (the thesis's lookahead).
    #[must_use]
    pub fn container() -> Self {
        Self::with(0.1, 3.0)
    }

    /// The thesis structure with pole `lambda` and lookahead `lookahead_lpp`·L_pp:
    /// r_d = γ̇_p, identified Nomoto model, default identification.
    #[must_use]
    pub fn with(lambda: f64, lookahead_lpp: f64) -> Self {
        Self {
            lambda,
            lookahead_lpp,
            feedforward: YawRateFeedforward::PathRate,
            integral: false,
            nomoto: None,
            identification: IdentificationConfig::default(),
        }
    }

    /// Defaults for a vessel by model name (`mariner`, `tanker`, `container`).
    pub fn for_vessel(name: &str) -> Result<Self, LosError> {
        match name {
            "mariner" => Ok(Self::mariner()),
            "tanker" => Ok(Self::tanker()),
            "container" => Ok(Self::container()),
            other => Err(LosError::Config(format!("unknown vessel `{other}`"))),
        }
    }

    /// Checks λ > 0, lookahead > 0, a valid Nomoto override and identification.
    pub fn validate(&self) -> Result<(), LosError> {
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(LosError::Config(format!(
                "lambda must be positive and finite, got {}",
                self.lambda
            )));
        }
        if !(self.lookahead_lpp.is_finite() && self.lookahead_lpp > 0.0) {
            return Err(LosError::Config(format!(
                "lookahead_lpp must be positive and finite, got {}",
                self.lookahead_lpp
            )));
        }
        if let Some(m) = &self.nomoto {
            m.validate()?;
        }
        self.identification.validate()
    }
}

/// Partial vessel table: every key optional, missing keys take the vessel's default.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialVessel {
    lambda: Option<f64>,
    lookahead_lpp: Option<f64>,
    feedforward: Option<YawRateFeedforward>,
    integral: Option<bool>,
    nomoto: Option<NomotoModel>,
    identification: Option<IdentificationConfig>,
}

impl PartialVessel {
    fn over(self, d: LosVesselConfig) -> LosVesselConfig {
        LosVesselConfig {
            lambda: self.lambda.unwrap_or(d.lambda),
            lookahead_lpp: self.lookahead_lpp.unwrap_or(d.lookahead_lpp),
            feedforward: self.feedforward.unwrap_or(d.feedforward),
            integral: self.integral.unwrap_or(d.integral),
            nomoto: self.nomoto.or(d.nomoto),
            identification: self.identification.unwrap_or(d.identification),
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialConfig {
    #[serde(default)]
    mariner: PartialVessel,
    #[serde(default)]
    tanker: PartialVessel,
    #[serde(default)]
    container: PartialVessel,
}

/// LOS tuning for the three vessels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LosConfig {
    /// Mariner tuning.
    pub mariner: LosVesselConfig,
    /// Tanker tuning.
    pub tanker: LosVesselConfig,
    /// Container ship tuning.
    pub container: LosVesselConfig,
}

impl Default for LosConfig {
    fn default() -> Self {
        Self {
            mariner: LosVesselConfig::mariner(),
            tanker: LosVesselConfig::tanker(),
            container: LosVesselConfig::container(),
        }
    }
}

impl LosConfig {
    /// Parses a TOML document; missing tables and keys take the defaults.
    pub fn from_toml_str(s: &str) -> Result<Self, LosError> {
        let p: PartialConfig = toml::from_str(s).map_err(|e| LosError::Config(e.to_string()))?;
        let c = Self {
            mariner: p.mariner.over(LosVesselConfig::mariner()),
            tanker: p.tanker.over(LosVesselConfig::tanker()),
            container: p.container.over(LosVesselConfig::container()),
        };
        c.mariner.validate()?;
        c.tanker.validate()?;
        c.container.validate()?;
        Ok(c)
    }

    /// Reads and parses a TOML file.
    pub fn load(path: &std::path::Path) -> Result<Self, LosError> {
        let s = std::fs::read_to_string(path)
            .map_err(|e| LosError::Config(format!("{}: {e}", path.display())))?;
        Self::from_toml_str(&s)
    }

    /// The tuning of a vessel by model name.
    pub fn vessel(&self, name: &str) -> Result<&LosVesselConfig, LosError> {
        match name {
            "mariner" => Ok(&self.mariner),
            "tanker" => Ok(&self.tanker),
            "container" => Ok(&self.container),
            other => Err(LosError::Config(format!("unknown vessel `{other}`"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_tables_keep_defaults() {
        let c = LosConfig::from_toml_str(
            "[tanker]\nlambda = 0.02\nfeedforward = \"full\"\n[mariner.identification]\nduration = 300.0\n",
        )
        .unwrap();
        assert_eq!(c.tanker.lambda, 0.02);
        assert_eq!(c.tanker.feedforward, YawRateFeedforward::Full);
        assert_eq!(
            c.tanker.lookahead_lpp,
            LosVesselConfig::tanker().lookahead_lpp
        );
        assert_eq!(c.mariner.identification.duration, 300.0);
        assert_eq!(c.mariner.identification.dt, 0.1);
        assert_eq!(c.container, LosVesselConfig::container());
        assert_eq!(LosConfig::from_toml_str("").unwrap(), LosConfig::default());
    }

    #[test]
    fn bad_config_is_an_error() {
        assert!(LosConfig::from_toml_str("[mariner]\nlambda = -1.0\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nlamda = 1.0\n").is_err());
        assert!(LosConfig::from_toml_str("[ferry]\nlambda = 1.0\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nnomoto = { k = 0.0, t = 1.0 }\n").is_err());
        assert!(LosConfig::default().vessel("ferry").is_err());
    }

    #[test]
    fn shipped_config_parses_and_matches_defaults() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/los.toml");
        let c = LosConfig::load(&path).unwrap();
        assert_eq!(c, LosConfig::default());
    }
}
