//! The environment configurations the keyword form of `make_env` names: the shipped
//! training environments of `configs/envs/` with the vessel and the current chosen by
//! keyword.

use std::f64::consts::PI;

use helmsman_env::{CurrentMode, EnvConfig, PathConfig, PathShape, VesselKind};

use crate::error::{BindError, BindResult};

const STRAIGHT_MINIMAL: &str = include_str!("../../../configs/envs/straight-minimal.toml");
const STRAIGHT_EXTENDED: &str = include_str!("../../../configs/envs/straight-extended.toml");
const CURVED_MINIMAL: &str = include_str!("../../../configs/envs/curved-minimal.toml");
const CURVED_EXTENDED: &str = include_str!("../../../configs/envs/curved-extended.toml");

/// Allowed vessel names.
pub const VESSELS: &str = "\"mariner\", \"tanker\", \"container\"";
/// Allowed path names.
pub const PATHS: &str = "\"straight\", \"curved\", \"table2\"";
/// Allowed observation names.
pub const OBSERVATIONS: &str = "\"minimal\", \"extended\"";
/// Allowed current modes.
pub const CURRENTS: &str = "\"none\", \"random\", \"fixed\"";

/// The ocean current of the keyword form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurrentChoice {
    /// Still water.
    None,
    /// Speed and direction drawn per episode from the configuration's ranges
    /// (0–1 m/s, any direction).
    Random,
    /// A fixed current: speed m/s, direction (towards) rad clockwise from north.
    Fixed {
        /// Speed, m/s (≥ 0).
        speed: f64,
        /// Direction the water flows towards, rad.
        direction: f64,
    },
}

/// Parses a vessel name.
pub fn vessel_kind(name: &str) -> BindResult<VesselKind> {
    match name {
        "mariner" => Ok(VesselKind::Mariner),
        "tanker" => Ok(VesselKind::Tanker),
        "container" => Ok(VesselKind::Container),
        _ => Err(BindError::Choice {
            field: "vessel",
            value: name.to_owned(),
            allowed: VESSELS,
        }),
    }
}

/// Parses a current mode; `speed` and `direction` are used by `"fixed"` only.
pub fn current_choice(mode: &str, speed: f64, direction: f64) -> BindResult<CurrentChoice> {
    match mode {
        "none" => Ok(CurrentChoice::None),
        "random" => Ok(CurrentChoice::Random),
        "fixed" => {
            if !(speed.is_finite() && speed >= 0.0) {
                return Err(BindError::Range {
                    field: "current_speed",
                    value: speed,
                    allowed: "a finite speed ≥ 0 m/s",
                });
            }
            if !direction.is_finite() {
                return Err(BindError::Range {
                    field: "current_direction",
                    value: direction,
                    allowed: "a finite angle in rad",
                });
            }
            Ok(CurrentChoice::Fixed { speed, direction })
        }
        _ => Err(BindError::Choice {
            field: "current",
            value: mode.to_owned(),
            allowed: CURRENTS,
        }),
    }
}

/// The configuration of a vessel × path × observation × current: the shipped
/// `configs/envs/<path>-<observation>.toml` with `vessel` set (and, on the curved path,
/// the tanker's Table 3 spline scaled by 2 as in the thesis). `"table2"` is the straight
/// environment on the thesis's straight benchmark path, the Table 2 waypoints (the curved
/// environment's path already is the curved benchmark, the Table 3 spline).
pub fn keyword_config(
    vessel: &str,
    path: &str,
    observation: &str,
    current: CurrentChoice,
) -> BindResult<EnvConfig> {
    let text = match (path, observation) {
        ("straight" | "table2", "minimal") => STRAIGHT_MINIMAL,
        ("straight" | "table2", "extended") => STRAIGHT_EXTENDED,
        ("curved", "minimal") => CURVED_MINIMAL,
        ("curved", "extended") => CURVED_EXTENDED,
        ("straight" | "curved" | "table2", _) => {
            return Err(BindError::Choice {
                field: "observation",
                value: observation.to_owned(),
                allowed: OBSERVATIONS,
            });
        }
        _ => {
            return Err(BindError::Choice {
                field: "path",
                value: path.to_owned(),
                allowed: PATHS,
            });
        }
    };
    let mut config = EnvConfig::from_toml_str(text)?;
    config.vessel = vessel_kind(vessel)?;
    if path == "table2" {
        config.path = PathConfig::benchmark(PathShape::Straight, config.vessel);
    }
    if config.vessel == VesselKind::Tanker && config.path.shape == PathShape::Curved {
        config.path.scale = 2.0;
    }
    match current {
        CurrentChoice::None => config.current.mode = CurrentMode::None,
        CurrentChoice::Random => {
            config.current.mode = CurrentMode::Random;
            config.current.speed_range = [0.0, 1.0];
            config.current.direction_range = [-PI, PI];
        }
        CurrentChoice::Fixed { speed, direction } => {
            config.current.mode = CurrentMode::Fixed;
            config.current.speed = speed;
            config.current.direction = direction;
        }
    }
    config.validate()?;
    Ok(config)
}
