//! The `info` dictionary of a step: the physical state of [`StepInfo`] as Python values.

use helmsman_env::StepInfo;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Builds a fresh `info` dict (new objects every call, as Gymnasium asks).
///
/// Keys, SI units and radians: `step`, `time`, `state` (raw MSS state, numpy array),
/// `north`, `east`, `psi`, `u`, `v`, `r`, `u_dot`, `v_dot`, `r_dot`, `speed`, `course`,
/// `course_rate`, `heading_error`, `course_error`, `rudder_angle`, `rudder_command`,
/// `rudder_rate`, `rudder_limit`, `rudder_sign`, `shaft_speed` (None for the Mariner),
/// `x_e`, `y_e`, `x_e_dot`, `y_e_dot`, `gamma_p`, `gamma_p_dot`, `omega`, `segment`
/// (None on a spline), `path_finished`, `current_speed`, `current_direction`,
/// `ssec_estimate`, `reward_path`, `reward_penalty`, `action_clipped`,
/// `clipped_actions`, `termination` (None, or why the episode ended), `episode_seed`.
pub fn info_dict<'py>(py: Python<'py>, i: &StepInfo, seed: u64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("step", i.step)?;
    d.set_item("time", i.time)?;
    d.set_item("state", PyArray1::from_slice(py, &i.state))?;
    d.set_item("north", i.pose.north)?;
    d.set_item("east", i.pose.east)?;
    d.set_item("psi", i.pose.psi)?;
    d.set_item("u", i.velocity.u)?;
    d.set_item("v", i.velocity.v)?;
    d.set_item("r", i.velocity.r)?;
    d.set_item("u_dot", i.acceleration.u)?;
    d.set_item("v_dot", i.acceleration.v)?;
    d.set_item("r_dot", i.acceleration.r)?;
    d.set_item("speed", i.speed)?;
    d.set_item("course", i.course)?;
    d.set_item("course_rate", i.course_rate)?;
    d.set_item("heading_error", i.heading_error)?;
    d.set_item("course_error", i.course_error)?;
    d.set_item("rudder_angle", i.rudder_angle)?;
    d.set_item("rudder_command", i.rudder_command)?;
    d.set_item("rudder_rate", i.rudder_rate)?;
    d.set_item("rudder_limit", i.rudder_limit)?;
    d.set_item("rudder_sign", i.rudder_sign)?;
    d.set_item("shaft_speed", i.shaft_speed)?;
    d.set_item("x_e", i.path.eps[0])?;
    d.set_item("y_e", i.path.eps[1])?;
    d.set_item("x_e_dot", i.path.eps_dot[0])?;
    d.set_item("y_e_dot", i.path.eps_dot[1])?;
    d.set_item("gamma_p", i.path.gamma_p)?;
    d.set_item("gamma_p_dot", i.path.gamma_p_dot)?;
    d.set_item("omega", i.path.omega)?;
    d.set_item("segment", i.path.segment)?;
    d.set_item("path_finished", i.path.finished)?;
    d.set_item("current_speed", i.current.speed)?;
    d.set_item("current_direction", i.current.direction)?;
    d.set_item("ssec_estimate", i.ssec_estimate)?;
    d.set_item("reward_path", i.reward_path)?;
    d.set_item("reward_penalty", i.reward_penalty)?;
    d.set_item("action_clipped", i.action_clipped)?;
    d.set_item("clipped_actions", i.clipped_actions)?;
    d.set_item(
        "termination",
        i.termination.as_ref().map(ToString::to_string),
    )?;
    d.set_item("episode_seed", seed)?;
    Ok(d)
}
