//! Typed environment configuration (serde + TOML). Every field documents its unit and
//! default; `configs/envs/*.toml` in the workspace are commented examples.

use helmsman_vessel::RudderActuator;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::observation::ObservationConfig;
use crate::reward::RewardConfig;
use crate::{ConfigError, EnvError};

/// Which MSS vessel model to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VesselKind {
    /// The Mariner class cargo ship (L = 160.93 m).
    #[default]
    Mariner,
    /// The Esso Osaka tanker (L = 304.8 m).
    Tanker,
    /// The container ship (L = 175 m).
    Container,
}

impl VesselKind {
    /// Lower-case name, as in the TOML files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Mariner => "mariner",
            Self::Tanker => "tanker",
            Self::Container => "container",
        }
    }
}

/// How the path between the waypoints is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathShape {
    /// Straight segments between waypoints; the error is taken relative to the active
    /// segment, which switches to the next one once the along-track distance passes the
    /// segment's end (the waypoint's normal line).
    #[default]
    Straight,
    /// A not-a-knot cubic spline through the waypoints; the error is taken at the closest
    /// point, tracked by warm-started Newton projection.
    Curved,
}

/// Built-in waypoint tables of the thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BuiltinPath {
    /// Table 2: five waypoints (0, 600), (−3880, −4680), (−2248, −7662), (−3878, −10644),
    /// (−2246, −13626) m (north, east).
    Table2,
    /// Table 3: Table 2 plus (0, −12000) m, with path parameter ω = 0, 1000, …, 5000.
    Table3,
}

/// Path configuration (TOML table `[path]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathConfig {
    /// `"straight"` (default) or `"curved"`.
    pub shape: PathShape,
    /// `"table2"` or `"table3"`; when absent `waypoints` is used. Default absent.
    pub builtin: Option<BuiltinPath>,
    /// Waypoints `[north, east]` in m (used when `builtin` is absent). Default: a single
    /// 30 km line from (0, 0) due north.
    #[serde(deserialize_with = "crate::exact::arrays")]
    pub waypoints: Vec<[f64; 2]>,
    /// Curved paths only: the path parameter ω at each waypoint. Default absent: Table 3's
    /// ω for `builtin = "table3"`, cumulative chord length (m) otherwise.
    pub knots: Option<Vec<f64>>,
    /// Factor applied to the waypoints and knots about the NED origin (default 1; the
    /// thesis uses 2 for the tanker on the curved path).
    pub scale: f64,
    /// Straight paths only: radius R of the circle of acceptance, m. The active segment
    /// then also switches to the next one as soon as the vessel is within R of the
    /// segment's end waypoint (and the path counts as finished within R of the final
    /// one). Default absent: switch only on passing the waypoint's normal line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceptance_radius: Option<f64>,
}

impl Default for PathConfig {
    fn default() -> Self {
        Self {
            shape: PathShape::Straight,
            builtin: None,
            waypoints: vec![[0.0, 0.0], [30_000.0, 0.0]],
            knots: None,
            scale: 1.0,
            acceptance_radius: None,
        }
    }
}

impl PathConfig {
    /// The thesis's straight benchmark path (Table 2) at `scale`.
    #[must_use]
    pub fn table2(scale: f64) -> Self {
        Self {
            shape: PathShape::Straight,
            builtin: Some(BuiltinPath::Table2),
            waypoints: Vec::new(),
            knots: None,
            scale,
            acceptance_radius: None,
        }
    }

    /// The thesis's benchmark path for a shape and vessel: Table 2 (straight) at scale 1,
    /// or the Table 3 spline (curved) at scale 1 — 2 for the tanker, whose turning rate
    /// cannot follow the unscaled spline (thesis §4.1.5; the straight path is not scaled).
    #[must_use]
    pub fn benchmark(shape: PathShape, vessel: VesselKind) -> Self {
        match shape {
            PathShape::Straight => Self::table2(1.0),
            PathShape::Curved => Self::table3(if vessel == VesselKind::Tanker {
                2.0
            } else {
                1.0
            }),
        }
    }

    /// The thesis's curved benchmark path (Table 3 spline) at `scale`.
    #[must_use]
    pub fn table3(scale: f64) -> Self {
        Self {
            shape: PathShape::Curved,
            builtin: Some(BuiltinPath::Table3),
            waypoints: Vec::new(),
            knots: None,
            scale,
            acceptance_radius: None,
        }
    }
}

/// Random initial condition of a training episode (TOML table `[spawn]`).
///
/// The vessel is placed at the path point p_d(ω) with ω at the fraction
/// `f ~ U(along_track[0], along_track[1])` of the parameter range (of the arc length for
/// straight paths), offset by `d ~ U(−max_distance, max_distance)` along the path normal
/// there, so it is within `max_distance` of the path; its heading is
/// `γ_p(ω) + U(−heading_spread, heading_spread)`; it starts at the vessel's cruise state
/// (cruise surge speed, v = r = 0, rudder 0, shaft at cruise rpm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpawnConfig {
    /// Largest cross-track offset, m (default 1000); below
    /// `termination.max_cross_track`, or every episode would end at its first step.
    pub max_distance: f64,
    /// Range of the start point as a fraction of the path parameter range, within [0, 1]
    /// (default [0, 0.2]: the first 6 km of the default 30 km line).
    #[serde(deserialize_with = "crate::exact::array")]
    pub along_track: [f64; 2],
    /// Half-width of the uniform heading offset from the path direction, rad (default π:
    /// any heading).
    pub heading_spread: f64,
}

impl Default for SpawnConfig {
    fn default() -> Self {
        Self {
            max_distance: 1000.0,
            along_track: [0.0, 0.2],
            heading_spread: PI,
        }
    }
}

/// How the ocean current of an episode is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentMode {
    /// No current (default).
    #[default]
    None,
    /// `speed` and `direction` every episode.
    Fixed,
    /// Speed ~ U(speed_range) and direction ~ U(direction_range), drawn per episode.
    Random,
}

/// Ocean current configuration (TOML table `[current]`). Directions follow
/// [`helmsman_vessel::Current`]: the direction the water flows **towards**, radians
/// clockwise from north (π/4: towards north-east).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurrentConfig {
    /// `"none"` (default), `"fixed"` or `"random"`.
    pub mode: CurrentMode,
    /// Fixed mode: speed V_c in m/s, at most 10 (default 0).
    pub speed: f64,
    /// Fixed mode: direction β_c in rad (default 0).
    pub direction: f64,
    /// Random mode: speed range in m/s, within [0, 10] (default [0, 1]).
    #[serde(deserialize_with = "crate::exact::array")]
    pub speed_range: [f64; 2],
    /// Random mode: direction range in rad (default [−π, π]).
    #[serde(deserialize_with = "crate::exact::array")]
    pub direction_range: [f64; 2],
}

impl Default for CurrentConfig {
    fn default() -> Self {
        Self {
            mode: CurrentMode::None,
            speed: 0.0,
            direction: 0.0,
            speed_range: [0.0, 1.0],
            direction_range: [-PI, PI],
        }
    }
}

/// When an episode ends as *terminated* (TOML table `[termination]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TerminationConfig {
    /// |y_e| above this ends the episode (diverged), m (default 3000: three spawn radii).
    pub max_cross_track: f64,
    /// Speed over ground below this ends the episode (speed collapse), m/s (default 0.5).
    pub min_speed: f64,
    /// End the episode when the vessel passes the end of the path (default true).
    pub end_of_path: bool,
}

impl Default for TerminationConfig {
    fn default() -> Self {
        Self {
            max_cross_track: 3000.0,
            min_speed: 0.5,
            end_of_path: true,
        }
    }
}

/// The whole environment configuration (one TOML file in `configs/envs/`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// `"mariner"` (default), `"tanker"` or `"container"`.
    pub vessel: VesselKind,
    /// Rudder actuator of the vessel model: `"mss"` (default; MSS's servo, rate-limited)
    /// or `"unlimited"` (the thesis's appendix rudder δ̇ = δ_c − δ without a rate limit,
    /// for comparison with its numbers; not MSS).
    pub rudder_actuator: RudderActuator,
    /// Control (and observation) interval dt in s (default 1).
    pub dt: f64,
    /// Largest RK4 integration step inside one dt, s, at most 1 (default 0.1; dt is
    /// split into ⌈dt / integration_step⌉ equal substeps).
    pub integration_step: f64,
    /// Steps per episode before truncation, 1 to 1 000 000 (default 1000).
    pub max_steps: usize,
    /// Path.
    pub path: PathConfig,
    /// Reward.
    pub reward: RewardConfig,
    /// Observation.
    pub observation: ObservationConfig,
    /// Random initial condition for `reset(seed)`.
    pub spawn: SpawnConfig,
    /// Ocean current.
    pub current: CurrentConfig,
    /// Termination thresholds.
    pub termination: TerminationConfig,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            vessel: VesselKind::Mariner,
            rudder_actuator: RudderActuator::Mss,
            dt: 1.0,
            integration_step: 0.1,
            max_steps: 1000,
            path: PathConfig::default(),
            reward: RewardConfig::default(),
            observation: ObservationConfig::default(),
            spawn: SpawnConfig::default(),
            current: CurrentConfig::default(),
            termination: TerminationConfig::default(),
        }
    }
}

/// Largest `integration_step`, s (the stable RK4 step of the vessel models).
pub const MAX_INTEGRATION_STEP: f64 = 1.0;
/// Largest `max_steps` (and `reset` option `max_steps`).
pub const MAX_STEPS: usize = 1_000_000;
/// Largest current speed, m/s (currents beyond 10 m/s are outside anything the models
/// were identified for): `current.speed`, `current.speed_range`, an evaluation
/// scenario's current and the `reset` option `current`.
pub const MAX_CURRENT_SPEED: f64 = 10.0;
const MAX_CURRENT: f64 = MAX_CURRENT_SPEED;

/// A step budget must be 1 to [`MAX_STEPS`]; the error names `field`. The one check of
/// `max_steps` and of the `reset` option `max_steps`.
///
/// # Errors
/// [`ConfigError::Count`] naming `field`.
pub fn check_max_steps(field: &'static str, n: usize) -> Result<(), ConfigError> {
    if n == 0 || n > MAX_STEPS {
        return Err(ConfigError::Count {
            field,
            value: n,
            allowed: "1 to 1 000 000 steps",
        });
    }
    Ok(())
}

/// A current speed must be 0 to [`MAX_CURRENT_SPEED`] m/s; the error names `field`.
/// The one check of `current.speed`, an evaluation scenario's current and the `reset`
/// option `current`.
///
/// # Errors
/// [`ConfigError::OutOfRange`] naming `field`.
pub fn check_current_speed(field: &'static str, speed: f64) -> Result<(), ConfigError> {
    ConfigError::check(
        field,
        speed,
        (0.0..=MAX_CURRENT_SPEED).contains(&speed),
        "0 to 10 m/s",
    )
}

/// A current must have a speed of 0 to 10 m/s (the bound of `current.speed`,
/// [`crate::check_current_speed`]) and a finite direction; the error names the key
/// (`keys`: speed, direction).
pub(crate) fn check_current(
    keys: (&'static str, &'static str),
    c: &helmsman_vessel::Current,
) -> Result<(), ConfigError> {
    crate::config::check_current_speed(keys.0, c.speed)?;
    ConfigError::check(keys.1, c.direction, c.direction.is_finite(), "finite")
}

/// `r` must be finite and ordered, and lie within `[lo, hi]` (`bounds` in words).
fn interval(
    field: &'static str,
    r: [f64; 2],
    (lo, hi): (f64, f64),
    bounds: &'static str,
) -> Result<(), ConfigError> {
    let ordered = r[0].is_finite() && r[1].is_finite() && r[0] <= r[1];
    if !ordered {
        return Err(ConfigError::Interval {
            field,
            lo: r[0],
            hi: r[1],
            allowed: "finite with lo <= hi",
        });
    }
    if r[0] < lo || r[1] > hi {
        return Err(ConfigError::Interval {
            field,
            lo: r[0],
            hi: r[1],
            allowed: bounds,
        });
    }
    Ok(())
}

impl EnvConfig {
    /// Parses a TOML document and validates it.
    ///
    /// # Errors
    /// [`EnvError::Parse`] for a syntax error, an unknown key or a wrong type,
    /// [`EnvError::Config`] for an invalid value.
    pub fn from_toml_str(s: &str) -> Result<Self, EnvError> {
        let c: Self = toml::from_str(s).map_err(|source| EnvError::Parse {
            what: "environment",
            source,
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Reads and parses a TOML file.
    ///
    /// # Errors
    /// [`EnvError::Io`] if the file cannot be read, [`EnvError::File`] (naming the file,
    /// with the error of [`EnvConfig::from_toml_str`] as its source) if it is invalid.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self, EnvError> {
        let p = path.as_ref();
        let s = std::fs::read_to_string(p).map_err(|source| EnvError::Io {
            path: p.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&s).map_err(|e| EnvError::File {
            path: p.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Serialises to TOML.
    ///
    /// # Errors
    /// [`EnvError::Serialize`] if serialisation fails.
    pub fn to_toml_string(&self) -> Result<String, EnvError> {
        Ok(toml::to_string(self)?)
    }

    /// Number of RK4 substeps per control interval.
    #[must_use]
    pub fn substeps(&self) -> usize {
        ((self.dt / self.integration_step).ceil() as usize).max(1)
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`EnvError::Config`] naming the first invalid key.
    pub fn validate(&self) -> Result<(), EnvError> {
        Ok(self.check()?)
    }

    fn check(&self) -> Result<(), ConfigError> {
        ConfigError::positive("dt", self.dt)?;
        ConfigError::positive("integration_step", self.integration_step)?;
        ConfigError::check(
            "integration_step",
            self.integration_step,
            self.integration_step <= MAX_INTEGRATION_STEP,
            "<= 1 s (beyond it RK4 leaves the vessel models' stability region)",
        )?;
        let ratio = self.dt / self.integration_step;
        ConfigError::check(
            "dt / integration_step",
            ratio,
            ratio <= 1.0e4,
            "<= 10000 substeps",
        )?;
        check_max_steps("max_steps", self.max_steps)?;
        ConfigError::positive("path.scale", self.path.scale)?;
        if let Some(r) = self.path.acceptance_radius {
            ConfigError::positive("path.acceptance_radius", r)?;
            if self.path.shape != PathShape::Straight {
                return Err(ConfigError::Conflict {
                    field: "path.acceptance_radius",
                    reason: "applies to straight paths only",
                });
            }
        }
        if self.path.builtin.is_none() && self.path.waypoints.len() < 2 {
            return Err(ConfigError::Count {
                field: "path.waypoints",
                value: self.path.waypoints.len(),
                allowed: ">= 2 waypoints (or set path.builtin)",
            });
        }
        self.reward.validate()?;
        self.observation.validate()?;
        self.check_spawn_current()?;
        let t = &self.termination;
        ConfigError::positive("termination.max_cross_track", t.max_cross_track)?;
        ConfigError::non_negative("termination.min_speed", t.min_speed)
    }

    fn check_spawn_current(&self) -> Result<(), ConfigError> {
        ConfigError::non_negative("spawn.max_distance", self.spawn.max_distance)?;
        if self.spawn.max_distance >= self.termination.max_cross_track {
            return Err(ConfigError::Conflict {
                field: "spawn.max_distance",
                reason: "must be below termination.max_cross_track, or every episode would \
                         end at its first step",
            });
        }
        interval(
            "spawn.along_track",
            self.spawn.along_track,
            (0.0, 1.0),
            "within [0, 1]",
        )?;
        ConfigError::non_negative("spawn.heading_spread", self.spawn.heading_spread)?;
        let c = &self.current;
        check_current_speed("current.speed", c.speed)?;
        ConfigError::check(
            "current.direction",
            c.direction,
            c.direction.is_finite(),
            "finite",
        )?;
        interval(
            "current.speed_range",
            c.speed_range,
            (0.0, MAX_CURRENT),
            "within [0, 10] m/s",
        )?;
        interval(
            "current.direction_range",
            c.direction_range,
            (f64::NEG_INFINITY, f64::INFINITY),
            "finite",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_and_validate() {
        let c = EnvConfig::default();
        c.validate().unwrap();
        let s = c.to_toml_string().unwrap();
        assert_eq!(EnvConfig::from_toml_str(&s).unwrap(), c);
        assert_eq!(c.substeps(), 10);
    }

    #[test]
    fn file_errors_keep_their_cause() {
        use std::error::Error as _;
        let dir = std::env::temp_dir().join(format!("helmsman-env-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.toml");
        let e = EnvConfig::from_file(&missing).unwrap_err();
        assert!(
            matches!(&e, EnvError::Io { path, .. } if *path == missing),
            "{e}"
        );
        let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>());
        assert_eq!(
            io.map(std::io::Error::kind),
            Some(std::io::ErrorKind::NotFound)
        );
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "max_steps = 0\n").unwrap();
        let e = EnvConfig::from_file(&bad).unwrap_err();
        let inner = e.source().and_then(|s| s.downcast_ref::<Box<EnvError>>());
        assert!(
            matches!(
                inner.map(|b| &**b),
                Some(EnvError::Config(ConfigError::Count {
                    field: "max_steps",
                    value: 0,
                    ..
                }))
            ),
            "{e}"
        );
        assert!(e.to_string().starts_with(&bad.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_values_are_errors() {
        assert!(matches!(
            EnvConfig::from_toml_str("dt = -1.0"),
            Err(EnvError::Config(ConfigError::OutOfRange {
                field: "dt",
                ..
            }))
        ));
        assert!(matches!(
            EnvConfig::from_toml_str("no_such_key = 1"),
            Err(EnvError::Parse { .. })
        ));
        let e = EnvConfig::from_toml_str("[spawn]\nalong_track = [0.5, 1.5]").unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid configuration: spawn.along_track = [0.5, 1.5] is not allowed: within [0, 1]"
        );
        assert!(EnvConfig::from_toml_str("no_such_key = 1").is_err());
        assert!(EnvConfig::from_toml_str("[reward]\nsigma = 0.0").is_err());
        assert!(EnvConfig::from_toml_str("[path]\nwaypoints = [[0.0, 0.0]]").is_err());
        assert!(EnvConfig::from_toml_str("[current]\nspeed_range = [1.0, 0.5]").is_err());
        // Arrays of another length are refused, not cut short.
        for (text, key) in [
            ("[current]\nspeed_range = [0.0, 1.0, 2.0]", "speed_range"),
            ("[spawn]\nalong_track = [0.1]", "along_track"),
            (
                "[path]\nwaypoints = [[0.0, 0.0, 1.0], [100.0, 0.0]]",
                "waypoints",
            ),
        ] {
            let e = EnvConfig::from_toml_str(text).unwrap_err().to_string();
            assert!(
                e.contains(key) && e.contains("invalid length"),
                "{text}: {e}"
            );
        }
        // Bounds named with their range.
        for (text, field) in [
            ("[spawn]\nmax_distance = 1e9", "spawn.max_distance"),
            ("integration_step = 5.0\ndt = 5.0", "integration_step"),
            ("max_steps = 2000000", "max_steps"),
            ("[current]\nspeed = 50.0", "current.speed"),
            (
                "[current]\nspeed_range = [0.0, 1e300]",
                "current.speed_range",
            ),
        ] {
            let e = EnvConfig::from_toml_str(text).unwrap_err().to_string();
            assert!(e.contains(field), "{text}: {e}");
        }
        assert!(EnvConfig::from_toml_str("[path]\nacceptance_radius = -5.0").is_err());
        assert!(EnvConfig::from_toml_str("[path]\nacceptance_radius = nan").is_err());
        let curved = "[path]\nshape = \"curved\"\nbuiltin = \"table3\"\nacceptance_radius = 300.0";
        assert!(EnvConfig::from_toml_str(curved).is_err());
        let ok = EnvConfig::from_toml_str("[path]\nacceptance_radius = 300.0").unwrap();
        assert_eq!(ok.path.acceptance_radius, Some(300.0));
        let c = EnvConfig::from_toml_str(
            "vessel = \"tanker\"\n[path]\nshape = \"curved\"\nbuiltin = \"table3\"\nscale = 2.0",
        )
        .unwrap();
        assert_eq!(c.vessel, VesselKind::Tanker);
        assert_eq!(c.path.builtin, Some(BuiltinPath::Table3));
    }
}
