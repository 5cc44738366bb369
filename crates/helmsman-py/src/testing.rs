//! `helmsman._core.rollout`: an episode stepped entirely in Rust, for the tests that
//! check the Python environments against the Rust core bit for bit.

use helmsman_env::{Env as _, PathFollowingEnv};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::env::config_from_toml;
use crate::error::BindError;

/// Steps a `PathFollowingEnv` of the TOML configuration `config` from `seed` with
/// `actions` (one per step) in a plain Rust loop, until the actions run out or the
/// episode ends. Returns a dict of arrays: `obs` (T + 1, d), `state` (T + 1, n),
/// `reward`, `terminated`, `truncated` (T,).
#[pyfunction]
pub fn rollout<'py>(
    py: Python<'py>,
    config: &str,
    seed: u64,
    actions: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut env = PathFollowingEnv::new(config_from_toml(config)?).map_err(BindError::from)?;
    let (obs0, info0) = env.reset(seed).map_err(BindError::from)?;
    let mut obs = obs0;
    let mut state = info0.state;
    let (mut reward, mut terminated, mut truncated) = (Vec::new(), Vec::new(), Vec::new());
    for &a in actions.as_array() {
        let s = env.step(&[a]).map_err(BindError::from)?;
        obs.extend_from_slice(&s.observation);
        state.extend_from_slice(&s.info.state);
        reward.push(s.reward);
        terminated.push(s.terminated);
        truncated.push(s.truncated);
        if s.terminated || s.truncated {
            break;
        }
    }
    let rows = reward.len() + 1;
    let d = PyDict::new(py);
    let to_2d = |v: Vec<f64>| Array2::from_shape_vec((rows, v.len() / rows), v);
    let shape_err = |e: numpy::ndarray::ShapeError| {
        crate::error::HelmsmanError::new_err(format!("rollout arrays: {e}"))
    };
    d.set_item("obs", to_2d(obs).map_err(shape_err)?.into_pyarray(py))?;
    d.set_item("state", to_2d(state).map_err(shape_err)?.into_pyarray(py))?;
    d.set_item("reward", PyArray1::from_vec(py, reward))?;
    d.set_item("terminated", PyArray1::from_vec(py, terminated))?;
    d.set_item("truncated", PyArray1::from_vec(py, truncated))?;
    Ok(d)
}
