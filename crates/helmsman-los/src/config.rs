//! Per-vessel tuning of the LOS baseline, read from TOML (`configs/los.toml`).
//!
//! ```toml
//! [mariner]
//! lambda = 0.2             # closed-loop heading pole −λ, rad/s
//! lookahead_lpp = 2.5      # Δ / L_pp (thesis: 3)
//! feedforward = "path-rate" # "none" | "path-rate" | "full"
//! integral = false         # PID instead of PD (not in the thesis)
//! guidance = "los"         # "los" | "ilos" | "alos"
//! kappa = 2.0              # ILOS integral gain κ, m/s
//! adaptation_gain = 1e-5   # ALOS gain γ, rad/(m s)
//! crab_limit = 0.5236      # ALOS projection bound |β̂| ≤ this, rad (30°)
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
use crate::guidance::{GuidanceKind, YawRateFeedforward};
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

/// Largest closed-loop heading pole λ, rad/s (gains grow as λ²: beyond it the PD
/// autopilot is a bang-bang rudder and its numbers mean nothing).
pub const MAX_LAMBDA: f64 = 10.0;
/// Largest lookahead distance, in ship lengths.
pub const MAX_LOOKAHEAD_LPP: f64 = 100.0;
/// Largest identification step, s (the vessel models' stable RK4 step).
const MAX_IDENT_DT: f64 = 1.0;
/// Most samples of an identification window (`duration / dt`).
const MAX_IDENT_SAMPLES: f64 = 1.0e6;

impl IdentificationConfig {
    /// Checks that all values are finite, `rudder ≠ 0`, `0 < dt ≤ 1 s`,
    /// `duration > 2 dt` and at most 1 000 000 samples (`duration / dt`).
    pub fn validate(&self) -> Result<(), LosError> {
        self.validate_values()?;
        let samples = self.duration / self.dt;
        if self.dt > MAX_IDENT_DT {
            return Err(LosError::OutOfRange {
                name: "identification.dt",
                value: self.dt,
                allowed: "in (0, 1] s (the vessel models' stable RK4 step)",
            });
        }
        if samples > MAX_IDENT_SAMPLES {
            return Err(LosError::OutOfRange {
                name: "identification.duration / identification.dt",
                value: samples,
                allowed: "at most 1 000 000 samples",
            });
        }
        Ok(())
    }

    fn validate_values(&self) -> Result<(), LosError> {
        let ok = self.rudder.is_finite()
            && self.rudder != 0.0
            && self.dt.is_finite()
            && self.duration.is_finite()
            && self.dt > 0.0
            && self.duration > 2.0 * self.dt;
        if !(self.rudder.is_finite() && self.rudder != 0.0) {
            return Err(LosError::OutOfRange {
                name: "identification.rudder",
                value: self.rudder,
                allowed: "finite and non-zero rad",
            });
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(LosError::OutOfRange {
                name: "identification.dt",
                value: self.dt,
                allowed: "finite and > 0 s",
            });
        }
        if ok {
            Ok(())
        } else {
            Err(LosError::OutOfRange {
                name: "identification.duration",
                value: self.duration,
                allowed: "finite and > 2 dt",
            })
        }
    }
}

/// Tuning of the LOS autopilot for one vessel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LosVesselConfig {
    /// Closed-loop heading pole −λ of the PD autopilot, rad/s, in (0, 10] (K_p = λ²,
    /// K_d = 2λ).
    pub lambda: f64,
    /// Lookahead distance as a multiple of L_pp (Δ = lookahead_lpp·L_pp), in (0, 100].
    /// Thesis: 3.
    pub lookahead_lpp: f64,
    /// Desired yaw rate fed forward. Thesis: `path-rate` (r_d = γ̇_p).
    #[serde(default)]
    pub feedforward: YawRateFeedforward,
    /// Integral action in the heading autopilot (not in the thesis): MSS's PID pole
    /// placement, K_i = λ³/10, with anti-windup against the rudder's angle and rate
    /// limits. Default: false.
    #[serde(default)]
    pub integral: bool,
    /// Actuator-aware pole placement: when set, the heading error ψ̃_lin (rad, > 0) up
    /// to which the PD law must keep the rudder unsaturated, which caps the pole at
    /// λ ≤ √(|K| δ_max / (T ψ̃_lin)) (the PD's command for ψ̃ at rest is
    /// (T/|K|) λ² ψ̃). Default: none (λ as given).
    #[serde(default)]
    pub linear_heading_error: Option<f64>,
    /// Guidance law. Thesis: `los`.
    #[serde(default)]
    pub guidance: GuidanceKind,
    /// ILOS integral gain κ, m/s (> 0; MSS's `kappa`). Default 2.0 ≈ U/4, which
    /// damps the linearised cross-track loop `ÿ_e + (U/Δ) ẏ_e + (Uκ/Δ²) y_e = 0`
    /// critically at cruise speed U ≈ 8 m/s.
    #[serde(default = "default_kappa")]
    pub kappa: f64,
    /// ALOS adaptation gain γ, rad/(m·s) (> 0; MSS's `gamma_h`). Default 1e-5, near
    /// U/(4Δ²), which damps the linearised loop `ÿ_e + (U/Δ) ẏ_e + Uγ y_e = 0`
    /// critically, for the Mariner (1.2e-5) and the Container ship (7.5e-6) at their
    /// default lookahead; the tanker's (6e-7) would be 16 times smaller. One default
    /// for all vessels, so that a record written without the key reads back equal.
    #[serde(default = "default_adaptation_gain")]
    pub adaptation_gain: f64,
    /// ILOS and ALOS also subtract the measured sideslip β (plain LOS always does).
    /// Default: false (MSS's laws).
    #[serde(default)]
    pub compensate_sideslip: bool,
    /// ALOS projection bound β̂_max, rad, in (0, π/2]. Default π/6 (30°).
    #[serde(default = "default_crab_limit")]
    pub crab_limit: f64,
    /// A heading reference between guidance and autopilot whose yaw rate and
    /// acceleration the rudder can give ([`crate::reference`]). Default: false.
    #[serde(default)]
    pub reference: bool,
    /// Its yaw-rate limit as a share of |K| δ_max, in (0, 1]. Default 0.5.
    #[serde(default = "default_rate_share")]
    pub reference_rate_share: f64,
    /// Its yaw-acceleration limit as a share of |K| δ_max / T, in (0, 1]. Default 0.25.
    #[serde(default = "default_accel_share")]
    pub reference_accel_share: f64,
    /// Nomoto model to use instead of identifying one (K in 1/s, T in s). Default: none
    /// (identify from a step response).
    #[serde(default)]
    pub nomoto: Option<NomotoModel>,
    /// Step-response settings for identification.
    #[serde(default)]
    pub identification: IdentificationConfig,
}

fn default_kappa() -> f64 {
    2.0
}

fn default_adaptation_gain() -> f64 {
    1e-5
}

fn default_crab_limit() -> f64 {
    std::f64::consts::FRAC_PI_6
}

fn default_rate_share() -> f64 {
    0.5
}

fn default_accel_share() -> f64 {
    0.25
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
            linear_heading_error: None,
            guidance: GuidanceKind::Los,
            kappa: default_kappa(),
            adaptation_gain: default_adaptation_gain(),
            crab_limit: default_crab_limit(),
            compensate_sideslip: false,
            reference: false,
            reference_rate_share: default_rate_share(),
            reference_accel_share: default_accel_share(),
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
            other => Err(LosError::UnknownVessel {
                name: other.to_string(),
            }),
        }
    }

    /// The pole λ the autopilot uses with Nomoto model `nomoto` and rudder limit
    /// `rudder_limit` (rad): `lambda`, capped by `linear_heading_error` when set.
    #[must_use]
    pub fn effective_lambda(&self, nomoto: NomotoModel, rudder_limit: f64) -> f64 {
        match self.linear_heading_error {
            None => self.lambda,
            Some(e) => self
                .lambda
                .min((nomoto.k.abs() * rudder_limit / (nomoto.t * e)).sqrt()),
        }
    }

    /// Checks λ > 0, lookahead > 0, the ILOS/ALOS gains, a valid Nomoto override and
    /// identification.
    pub fn validate(&self) -> Result<(), LosError> {
        use crate::error::positive;
        for (name, v, max, allowed) in [
            ("lambda", self.lambda, MAX_LAMBDA, "in (0, 10] rad/s"),
            (
                "lookahead_lpp",
                self.lookahead_lpp,
                MAX_LOOKAHEAD_LPP,
                "in (0, 100]",
            ),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(LosError::OutOfRange {
                    name,
                    value: v,
                    allowed,
                });
            }
        }
        positive("kappa", self.kappa, "finite and > 0")?;
        positive(
            "adaptation_gain",
            self.adaptation_gain,
            "finite and > 0 1/(m s)",
        )?;
        positive("crab_limit", self.crab_limit, "in (0, π/2] rad")?;
        if self.crab_limit > std::f64::consts::FRAC_PI_2 {
            return Err(LosError::OutOfRange {
                name: "crab_limit",
                value: self.crab_limit,
                allowed: "in (0, π/2] rad",
            });
        }
        for (name, v) in [
            ("reference_rate_share", self.reference_rate_share),
            ("reference_accel_share", self.reference_accel_share),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(LosError::OutOfRange {
                    name,
                    value: v,
                    allowed: "in (0, 1]",
                });
            }
        }
        if let Some(e) = self.linear_heading_error {
            positive("linear_heading_error", e, "finite and > 0 rad")?;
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
    linear_heading_error: Option<f64>,
    guidance: Option<GuidanceKind>,
    kappa: Option<f64>,
    adaptation_gain: Option<f64>,
    crab_limit: Option<f64>,
    compensate_sideslip: Option<bool>,
    reference: Option<bool>,
    reference_rate_share: Option<f64>,
    reference_accel_share: Option<f64>,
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
            linear_heading_error: self.linear_heading_error.or(d.linear_heading_error),
            guidance: self.guidance.unwrap_or(d.guidance),
            kappa: self.kappa.unwrap_or(d.kappa),
            adaptation_gain: self.adaptation_gain.unwrap_or(d.adaptation_gain),
            crab_limit: self.crab_limit.unwrap_or(d.crab_limit),
            compensate_sideslip: self.compensate_sideslip.unwrap_or(d.compensate_sideslip),
            reference: self.reference.unwrap_or(d.reference),
            reference_rate_share: self.reference_rate_share.unwrap_or(d.reference_rate_share),
            reference_accel_share: self
                .reference_accel_share
                .unwrap_or(d.reference_accel_share),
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
        let p: PartialConfig = toml::from_str(s)?;
        let c = Self {
            mariner: p.mariner.over(LosVesselConfig::mariner()),
            tanker: p.tanker.over(LosVesselConfig::tanker()),
            container: p.container.over(LosVesselConfig::container()),
        };
        for (vessel, v) in [
            ("mariner", &c.mariner),
            ("tanker", &c.tanker),
            ("container", &c.container),
        ] {
            v.validate().map_err(|e| LosError::InvalidVesselConfig {
                vessel,
                source: Box::new(e),
            })?;
        }
        Ok(c)
    }

    /// Reads and parses a TOML file.
    pub fn load(path: &std::path::Path) -> Result<Self, LosError> {
        let s = std::fs::read_to_string(path).map_err(|source| LosError::ConfigRead {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&s)
    }

    /// The tuning of a vessel by model name.
    pub fn vessel(&self, name: &str) -> Result<&LosVesselConfig, LosError> {
        match name {
            "mariner" => Ok(&self.mariner),
            "tanker" => Ok(&self.tanker),
            "container" => Ok(&self.container),
            other => Err(LosError::UnknownVessel {
                name: other.to_string(),
            }),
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
        let c =
            LosConfig::from_toml_str("[container]\nguidance = \"alos\"\nadaptation_gain = 2e-4\n")
                .unwrap();
        assert_eq!(c.container.guidance, GuidanceKind::Alos);
        assert_eq!(c.container.adaptation_gain, 2e-4);
        assert_eq!(c.container.kappa, 2.0);
        assert!(LosConfig::from_toml_str("[tanker]\nlinear_heading_error = 0.0\n").is_err());
    }

    /// λ ≤ √(|K| δ_max / (T ψ̃_lin)): K = −0.07 1/s, T = 100 s, δ_max = 0.175 rad,
    /// ψ̃_lin = 0.35 rad give √(3.5e-4) ≈ 0.0187 rad/s.
    #[test]
    fn linear_range_caps_the_pole() {
        let m = NomotoModel::new(-0.07, 100.0).unwrap();
        let mut c = LosVesselConfig::tanker();
        assert_eq!(c.effective_lambda(m, 0.175), 0.1);
        c.linear_heading_error = Some(0.35);
        let l = c.effective_lambda(m, 0.175);
        assert!((l - 3.5e-4f64.sqrt()).abs() < 1e-15, "{l}");
        // At that λ the PD commands exactly δ_max for ψ̃_lin at rest.
        assert!((100.0 / 0.07 * l * l * 0.35 - 0.175).abs() < 1e-12);
        // A loose range does not raise λ.
        c.linear_heading_error = Some(1e-6);
        assert_eq!(c.effective_lambda(m, 0.175), 0.1);
    }

    /// A one-vessel table written before the newer keys existed (as a run folder's guide
    /// record) reads back equal to that vessel's defaults.
    #[test]
    fn old_vessel_tables_read_back_equal() {
        for (name, text) in [
            ("mariner", "lambda = 0.2\nlookahead_lpp = 2.5\n"),
            (
                "tanker",
                "lambda = 0.1\nlookahead_lpp = 6.0\nfeedforward = \"path-rate\"\nintegral = false\n",
            ),
            ("container", "lambda = 0.1\nlookahead_lpp = 3.0\n"),
        ] {
            let c: LosVesselConfig = toml::from_str(text).unwrap();
            assert_eq!(c, LosVesselConfig::for_vessel(name).unwrap(), "{name}");
            let back: LosVesselConfig = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn bad_config_is_an_error() {
        let e = LosConfig::from_toml_str("[tanker]\nlambda = -1.0\n").unwrap_err();
        let LosError::InvalidVesselConfig { vessel, source } = &e else {
            panic!("{e:?}")
        };
        assert_eq!(*vessel, "tanker");
        assert!(matches!(
            **source,
            LosError::OutOfRange { name: "lambda", .. }
        ));
        assert!(LosConfig::from_toml_str("[alos]\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\ncrab_limit = 2.0\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nkappa = 0.0\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nguidance = \"pid\"\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nlamda = 1.0\n").is_err());
        assert!(LosConfig::from_toml_str("[ferry]\nlambda = 1.0\n").is_err());
        assert!(LosConfig::from_toml_str("[mariner]\nnomoto = { k = 0.0, t = 1.0 }\n").is_err());
        assert!(matches!(
            LosConfig::default().vessel("ferry"),
            Err(LosError::UnknownVessel { .. })
        ));
    }

    #[test]
    fn shipped_config_parses_and_matches_defaults() {
        // The constructors carry the tunings of the repository's `configs/los.toml`, so
        // that the crate works without that file; this keeps the two equal.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/los.toml");
        let c = LosConfig::load(&path).unwrap();
        assert_eq!(c.mariner, LosVesselConfig::mariner());
        assert_eq!(c.tanker, LosVesselConfig::tanker());
        assert_eq!(c.container, LosVesselConfig::container());
        assert_eq!(c, LosConfig::default());
        for name in ["mariner", "tanker", "container"] {
            assert_eq!(
                c.vessel(name).unwrap(),
                &LosVesselConfig::for_vessel(name).unwrap()
            );
        }
    }

    #[test]
    fn gains_and_identification_windows_are_bounded() {
        let name = |text: &str| match LosConfig::from_toml_str(text) {
            Err(LosError::InvalidVesselConfig { vessel, source }) => match *source {
                LosError::OutOfRange { name, .. } => (vessel, name),
                other => panic!("{text}: {other:?}"),
            },
            other => panic!("{text}: {other:?}"),
        };
        assert_eq!(name("[tanker]\nlambda = 1e300\n"), ("tanker", "lambda"));
        assert_eq!(
            name("[mariner]\nlookahead_lpp = 1e9\n"),
            ("mariner", "lookahead_lpp")
        );
        let window = |duration: f64, dt: f64| {
            IdentificationConfig {
                duration,
                dt,
                ..IdentificationConfig::default()
            }
            .validate()
        };
        assert!(window(5000.0, 0.1).is_ok());
        assert!(window(100_000.0, 0.1).is_ok(), "exactly 1e6 samples");
        for (d, dt, field) in [
            (1e9, 0.1, "identification.duration / identification.dt"),
            (5000.0, 1e-6, "identification.duration / identification.dt"),
            (5000.0, 10.0, "identification.dt"),
        ] {
            match window(d, dt) {
                Err(LosError::OutOfRange { name, .. }) => assert_eq!(name, field),
                other => panic!("{d} / {dt}: {other:?}"),
            }
        }
    }
}
