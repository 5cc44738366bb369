//! Validation and actuator helpers shared by the models.

use crate::{Current, VesselError};

/// Fails with [`VesselError::Dimension`] unless `got == expected`.
pub(crate) fn check_len(
    what: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), VesselError> {
    if got == expected {
        Ok(())
    } else {
        Err(VesselError::Dimension {
            what,
            got,
            expected,
        })
    }
}

/// Fails with [`VesselError::NonFinite`] at the first NaN or infinite component.
pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<(), VesselError> {
    match v.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(index) => Err(VesselError::NonFinite {
            what,
            index,
            value: v[index],
        }),
    }
}

/// Checks a current: finite speed and direction, speed ≥ 0.
pub(crate) fn check_current(c: &Current) -> Result<(), VesselError> {
    check_finite("current", &[c.speed, c.direction])?;
    if c.speed < 0.0 {
        return Err(VesselError::OutOfRange {
            name: "current speed",
            value: c.speed,
            allowed: ">= 0 m/s",
        });
    }
    Ok(())
}

/// MSS's rudder servo: the command is saturated at `max` (rad), the servo is a unit-gain
/// first-order lag `δ̇ = δ_c − δ` (time constant 1 s) whose *rate* is saturated at
/// `rate_max` (rad/s). Returns δ̇.
///
/// The comparison uses `>=` and MATLAB's `sign`, exactly as in the `.m` files.
pub(crate) fn rudder_servo(delta_c: f64, delta: f64, max: f64, rate_max: f64) -> f64 {
    let mut delta_c = delta_c;
    if delta_c.abs() >= max {
        delta_c = sign(delta_c) * max;
    }
    let mut delta_dot = delta_c - delta;
    if delta_dot.abs() >= rate_max {
        delta_dot = sign(delta_dot) * rate_max;
    }
    delta_dot
}

/// MATLAB's `sign`: 0 for 0 (f64::signum gives ±1 for ±0).
pub(crate) fn sign(a: f64) -> f64 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else {
        0.0
    }
}
