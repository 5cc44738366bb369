//! Python bindings of Helmsman (`import helmsman`): the path-following environment as a
//! Gymnasium environment, a native vector environment that steps N environments in one
//! call, the MSS vessel models and the LOS autopilot.
//!
//! This crate is the compiled module `helmsman._core`; the Python package around it
//! (`python/helmsman/`) holds the `gymnasium.Env` and `gymnasium.vector.VectorEnv`
//! subclasses, the Gymnasium registration `helmsman/PathFollowing-v0` and the benchmark.
//! Build and install it with maturin (see `README.md` of this crate):
//!
//! ```text
//! pip install ./crates/helmsman-py    # the distribution `helmsman-marine`
//! ```
//!
//! ```text
//! import helmsman
//! env = helmsman.make_env(vessel="mariner", path="straight", observation="extended", seed=0)
//! obs, info = env.reset()
//! obs, reward, terminated, truncated, info = env.step([0.1])
//! ```
//!
//! Every error of the Rust core becomes a Python exception with the Rust message
//! ([`error`]); no panic crosses into Python. The crate depends on the environment
//! crates only (no libtorch).

mod env;
pub mod error;
mod info;
mod los;
mod render;
pub mod spec;
mod testing;
pub mod vector;
mod vessel;

use pyo3::prelude::*;

/// The compiled module `helmsman._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<env::PyEnv>()?;
    m.add_class::<vector::PyVecEnv>()?;
    m.add_class::<vessel::Mariner>()?;
    m.add_class::<vessel::Tanker>()?;
    m.add_class::<vessel::Container>()?;
    m.add_class::<los::PyLos>()?;
    m.add_function(wrap_pyfunction!(testing::rollout, m)?)?;
    m.add_function(wrap_pyfunction!(env::check_render_size, m)?)?;
    m.add("HelmsmanError", py.get_type::<error::HelmsmanError>())?;
    m.add("ConfigError", py.get_type::<error::ConfigError>())?;
    m.add("ActionError", py.get_type::<error::ActionError>())?;
    m.add("EpisodeError", py.get_type::<error::EpisodeError>())?;
    Ok(())
}
