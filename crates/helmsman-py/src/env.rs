//! `helmsman._core.Env`: one [`PathFollowingEnv`] behind the Python `gymnasium.Env`
//! subclass `helmsman.PathFollowingEnv`.

use helmsman_env::{Env as _, EnvConfig, EpisodeOptions, PathFollowingEnv, ResidualBase};
use helmsman_vessel::{BodyVelocity, Current, Pose};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{BindError, BindResult};
use crate::info::info_dict;
use crate::render::{self, FrameSize};
use crate::spec;

/// Builds the configuration of the keyword form (see `helmsman.make_env`).
pub fn config_from_keywords(
    vessel: &str,
    path: &str,
    observation: &str,
    current: &str,
    current_speed: f64,
    current_direction: f64,
    max_steps: Option<usize>,
) -> BindResult<EnvConfig> {
    let choice = spec::current_choice(current, current_speed, current_direction)?;
    let mut config = spec::keyword_config(vessel, path, observation, choice)?;
    if let Some(n) = max_steps {
        config.max_steps = n;
    }
    config.validate()?;
    Ok(config)
}

/// Parses a TOML document into a validated configuration.
pub fn config_from_toml(text: &str) -> BindResult<EnvConfig> {
    Ok(EnvConfig::from_toml_str(text)?)
}

/// Checks that an action array holds exactly `expected` components in shape `(expected,)`
/// and returns them.
pub fn action_values(
    action: &PyReadonlyArrayDyn<'_, f64>,
    expected: usize,
) -> BindResult<Vec<f64>> {
    let shape = action.shape();
    if shape != [expected] {
        return Err(BindError::Shape {
            what: "action",
            got: shape.to_vec(),
            expected: format!("({expected},)"),
        });
    }
    Ok(action.as_array().iter().copied().collect())
}

/// Checks a frame size of `render_mode="rgb_array"` (pixels per side, 16–4096).
#[pyfunction]
pub fn check_render_size(width: usize, height: usize) -> PyResult<()> {
    FrameSize::new(width, height)?;
    Ok(())
}

/// One path-following environment of the Rust core (used through
/// `helmsman.PathFollowingEnv`).
#[pyclass(module = "helmsman._core", name = "Env")]
pub struct PyEnv {
    env: PathFollowingEnv,
    seed: u64,
    /// The positions [north, east] of the episode so far, for the rendered trail.
    trail: Vec<[f64; 2]>,
    /// The vessel's last pose; `None` before the first reset.
    pose: Option<Pose>,
}

impl PyEnv {
    fn build(config: EnvConfig) -> BindResult<Self> {
        Ok(Self {
            env: PathFollowingEnv::new(config)?,
            seed: 0,
            trail: Vec::new(),
            pose: None,
        })
    }
}

#[pymethods]
impl PyEnv {
    /// An environment from the keyword form (see `helmsman.make_env`).
    #[staticmethod]
    #[pyo3(signature = (vessel, path, observation, current, current_speed = 0.0, current_direction = 0.0, max_steps = None))]
    fn from_keywords(
        vessel: &str,
        path: &str,
        observation: &str,
        current: &str,
        current_speed: f64,
        current_direction: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let c = config_from_keywords(
            vessel,
            path,
            observation,
            current,
            current_speed,
            current_direction,
            max_steps,
        )?;
        Ok(Self::build(c)?)
    }

    /// An environment from a TOML document (the format of `configs/envs/`).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self::build(config_from_toml(text)?)?)
    }

    /// Makes the action a correction to the LOS autopilot's (`guidance` = "los", "ilos"
    /// or "alos", tuned by `config`, a `configs/los.toml`-style file, or built in): the
    /// applied rudder action is clip(u_los + authority·a, −1, 1). Before the first reset.
    #[pyo3(signature = (guidance = "los", authority = 0.5, config = None))]
    fn set_residual_los(
        &mut self,
        guidance: &str,
        authority: f64,
        config: Option<std::path::PathBuf>,
    ) -> PyResult<()> {
        let base = crate::los::LosBase {
            autopilot: crate::los::autopilot(self.env.vessel().name(), guidance, config)?,
            dt: self.env.config().dt,
        };
        let base =
            ResidualBase::new(Box::new(base), authority).map_err(|e| BindError::Env(e.into()))?;
        let env = PathFollowingEnv::new(self.env.config().clone()).map_err(BindError::from)?;
        self.env = env.with_residual_base(base);
        self.pose = None;
        self.trail.clear();
        Ok(())
    }

    /// The configuration as TOML.
    fn config_toml(&self) -> PyResult<String> {
        Ok(self
            .env
            .config()
            .to_toml_string()
            .map_err(BindError::from)?)
    }

    /// Lower bounds of the observation space.
    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.env.observation_space().low)
    }

    /// Upper bounds of the observation space.
    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.env.observation_space().high)
    }

    /// Names of the observation components, in order.
    fn observation_names(&self) -> Vec<&'static str> {
        self.env.config().observation.layout.names().to_vec()
    }

    /// Names of the raw state components (MSS order).
    fn state_names(&self) -> Vec<&'static str> {
        self.env.vessel().state_names().to_vec()
    }

    /// The vessel's name.
    #[getter]
    fn vessel(&self) -> &'static str {
        self.env.vessel().name()
    }

    /// Control interval dt, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.env.config().dt
    }

    /// Steps per episode before truncation.
    #[getter]
    fn max_steps(&self) -> usize {
        self.env.config().max_steps
    }

    /// Rudder limit, rad (|action| = 1 ↦ this angle).
    #[getter]
    fn rudder_limit(&self) -> f64 {
        self.env.vessel().rudder_limit()
    }

    /// +1 if a positive action turns the vessel to starboard, −1 if to port.
    #[getter]
    fn rudder_sign(&self) -> f64 {
        self.env.rudder_sign()
    }

    /// Starts an episode from `seed` (`start` = (north, east, ψ), `velocity` = (u, v, r),
    /// `current` = (speed, direction) override the random draws; `max_steps` the budget).
    #[pyo3(signature = (seed, start = None, velocity = None, current = None, max_steps = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        start: Option<(f64, f64, f64)>,
        velocity: Option<(f64, f64, f64)>,
        current: Option<(f64, f64)>,
        max_steps: Option<usize>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let options = EpisodeOptions {
            start: start.map(|(north, east, psi)| Pose { north, east, psi }),
            velocity: velocity.map(|(u, v, r)| BodyVelocity { u, v, r }),
            current: current.map(|(speed, direction)| Current { speed, direction }),
            max_steps,
            ssec: None,
        };
        let (obs, info) = self
            .env
            .reset_with(seed, &options)
            .map_err(BindError::from)?;
        self.seed = seed;
        self.trail.clear();
        self.trail.push([info.pose.north, info.pose.east]);
        self.pose = Some(info.pose);
        Ok((
            PyArray1::from_vec(py, obs),
            info_dict(py, &info, seed, self.env.vessel().name())?,
        ))
    }

    /// Applies `action` (float64 array of shape (1,)) for one control interval; returns
    /// (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action_values(&action, 1)?;
        let s = self.env.step(&a).map_err(BindError::from)?;
        self.trail.push([s.info.pose.north, s.info.pose.east]);
        self.pose = Some(s.info.pose);
        Ok((
            PyArray1::from_vec(py, s.observation),
            s.reward,
            s.terminated,
            s.truncated,
            info_dict(py, &s.info, self.seed, self.env.vessel().name())?,
        ))
    }

    /// The frame of the episode so far: a `(height, width, 3)` `uint8` RGB array of the
    /// path, the trail and the vessel's outline, north up (see `render` in the crate).
    #[pyo3(signature = (width = 640, height = 480))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let size = FrameSize::new(width, height)?;
        let pose = self
            .pose
            .ok_or(BindError::Env(helmsman_env::EnvError::NotRunning))?;
        let buf = render::frame(
            self.env.geometry(),
            &self.trail,
            &pose,
            self.env.vessel().length(),
            size,
        )?;
        PyArray1::from_vec(py, buf).reshape([height, width, 3])
    }
}
