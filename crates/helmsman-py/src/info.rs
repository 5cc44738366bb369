//! The `info` of a step: the physical state of [`StepInfo`] as Python values, one dict
//! per environment ([`info_dict`]) or, for the vector environment, one numpy array per
//! key over the sub-environments ([`infos_dict`]).

use helmsman_env::StepInfo;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A key of the info and how its value is read off a [`StepInfo`].
type Field<T> = (&'static str, fn(&StepInfo) -> T);

/// The real-valued keys (SI units, radians).
const REAL: &[Field<f64>] = &[
    ("time", |i| i.time),
    ("north", |i| i.pose.north),
    ("east", |i| i.pose.east),
    ("psi", |i| i.pose.psi),
    ("u", |i| i.velocity.u),
    ("v", |i| i.velocity.v),
    ("r", |i| i.velocity.r),
    ("u_dot", |i| i.acceleration.u),
    ("v_dot", |i| i.acceleration.v),
    ("r_dot", |i| i.acceleration.r),
    ("speed", |i| i.speed),
    ("course", |i| i.course),
    ("course_rate", |i| i.course_rate),
    ("heading_error", |i| i.heading_error),
    ("course_error", |i| i.course_error),
    ("rudder_angle", |i| i.rudder_angle),
    ("rudder_command", |i| i.rudder_command),
    ("rudder_rate", |i| i.rudder_rate),
    ("rudder_limit", |i| i.rudder_limit),
    ("rudder_sign", |i| i.rudder_sign),
    ("x_e", |i| i.path.eps[0]),
    ("y_e", |i| i.path.eps[1]),
    ("x_e_dot", |i| i.path.eps_dot[0]),
    ("y_e_dot", |i| i.path.eps_dot[1]),
    ("gamma_p", |i| i.path.gamma_p),
    ("gamma_p_dot", |i| i.path.gamma_p_dot),
    ("omega", |i| i.path.omega),
    ("current_speed", |i| i.current.speed),
    ("current_direction", |i| i.current.direction),
    ("ssec_estimate", |i| i.ssec_estimate),
    ("reward_path", |i| i.reward_path),
    ("reward_penalty", |i| i.reward_penalty),
];

/// The integer keys.
const COUNT: &[Field<u64>] = &[
    ("step", |i| i.step as u64),
    ("clipped_actions", |i| i.clipped_actions as u64),
];

/// The boolean keys.
const FLAG: &[Field<bool>] = &[
    ("path_finished", |i| i.path.finished),
    ("action_clipped", |i| i.action_clipped),
];

/// Builds a fresh `info` dict (new objects every call, as Gymnasium asks).
///
/// Keys, SI units and radians: `step`, `time`, `state` (raw MSS state, numpy array),
/// `north`, `east`, `psi`, `u`, `v`, `r`, `u_dot`, `v_dot`, `r_dot`, `speed`, `course`,
/// `course_rate`, `heading_error`, `course_error`, `rudder_angle`, `rudder_command`,
/// `rudder_rate`, `rudder_limit`, `rudder_sign`, `shaft_speed` (None for the Mariner),
/// `x_e`, `y_e`, `x_e_dot`, `y_e_dot`, `gamma_p`, `gamma_p_dot`, `omega`, `segment`
/// (None on a spline), `path_finished`, `current_speed`, `current_direction`,
/// `ssec_estimate`, `reward_path`, `reward_penalty`, `action_clipped`,
/// `clipped_actions`, `termination` (None, or why the episode ended), `episode_seed`,
/// `vessel` (the model's name: `"mariner"`, `"container"` or `"tanker"`).
pub fn info_dict<'py>(
    py: Python<'py>,
    i: &StepInfo,
    seed: u64,
    vessel: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("vessel", vessel)?;
    d.set_item("state", PyArray1::from_slice(py, &i.state))?;
    for (key, get) in REAL {
        d.set_item(key, get(i))?;
    }
    for (key, get) in COUNT {
        d.set_item(key, get(i))?;
    }
    for (key, get) in FLAG {
        d.set_item(key, get(i))?;
    }
    d.set_item("shaft_speed", i.shaft_speed)?;
    d.set_item("segment", i.path.segment)?;
    d.set_item(
        "termination",
        i.termination.as_ref().map(ToString::to_string),
    )?;
    d.set_item("episode_seed", seed)?;
    Ok(d)
}

/// The `infos` of a vector step in Gymnasium's vector layout: for every numeric key of
/// [`info_dict`] (all but `state`, `shaft_speed`, `segment` and `termination`) a numpy
/// array over the sub-environments (float64, uint64 or bool), `episode_seed`, and for
/// each key `_key`, a bool array that is true for every sub-environment (each has an
/// info at every call: that of its step, or of its reset on an autoreset call).
pub fn infos_dict<'py>(py: Python<'py>, infos: &[(StepInfo, u64)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let all = vec![true; infos.len()];
    let put = |key: &str, array: Bound<'py, PyAny>| -> PyResult<()> {
        d.set_item(key, array)?;
        d.set_item(format!("_{key}"), PyArray1::from_slice(py, &all))
    };
    for (key, get) in REAL {
        let v: Vec<f64> = infos.iter().map(|(i, _)| get(i)).collect();
        put(key, PyArray1::from_vec(py, v).into_any())?;
    }
    for (key, get) in COUNT {
        let v: Vec<u64> = infos.iter().map(|(i, _)| get(i)).collect();
        put(key, PyArray1::from_vec(py, v).into_any())?;
    }
    for (key, get) in FLAG {
        let v: Vec<bool> = infos.iter().map(|(i, _)| get(i)).collect();
        put(key, PyArray1::from_vec(py, v).into_any())?;
    }
    let seeds: Vec<u64> = infos.iter().map(|(_, s)| *s).collect();
    put("episode_seed", PyArray1::from_vec(py, seeds).into_any())?;
    Ok(d)
}
