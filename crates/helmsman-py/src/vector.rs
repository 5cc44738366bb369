//! `helmsman._core.VecEnv`: N path-following environments stepped in one call, numpy
//! arrays in and out, behind the Python `gymnasium.vector.VectorEnv` subclass
//! `helmsman.PathFollowingVectorEnv`.
//!
//! Autoreset is Gymnasium's `NEXT_STEP`: a sub-environment whose episode ended on the
//! previous call (the caller passes `autoreset[i] = true`) is reset from `seeds[i]` by
//! this call instead of stepped; its action is ignored, its reward is 0 and it is neither
//! terminated nor truncated.
//!
//! The sub-environments that step do so in lockstep through a [`BatchEnv`]: their
//! vessels' RK4 substeps run together in SIMD lanes, with the same bits as each
//! environment stepped alone.

use helmsman_env::{BatchEnv, EnvConfig, StepInfo};
use numpy::ndarray::{Array1, Array2, ArrayView1};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::env::{config_from_keywords, config_from_toml};
use crate::error::{BindError, BindResult};
use crate::info::infos_dict;

/// Arrays of one vector step: observations (N, d), rewards, terminated, truncated (N,).
pub struct Batch {
    /// Observations, one row per sub-environment.
    pub obs: Array2<f64>,
    /// Rewards.
    pub reward: Array1<f64>,
    /// Terminated flags.
    pub terminated: Array1<bool>,
    /// Truncated flags.
    pub truncated: Array1<bool>,
}

/// Most sub-environments of one vector environment (`make_vec_env(num_envs)`): beyond
/// it the environments' memory grows without a useful gain, and a typing slip (10**9)
/// would end the interpreter instead of raising an error.
pub const MAX_NUM_ENVS: usize = 10_000;

/// The estimated memory of one sub-environment with observations of `dim` components,
/// bytes: the environment itself, its latest observation (twice: the core's and the
/// array handed to Python) and info.
fn env_bytes(dim: usize) -> u64 {
    let fixed = std::mem::size_of::<helmsman_env::PathFollowingEnv>()
        + std::mem::size_of::<(StepInfo, u64)>();
    (fixed as u64).saturating_add((dim as u64).saturating_mul(16))
}

/// N environments of one configuration.
pub struct VecCore {
    envs: BatchEnv,
    last_obs: Array2<f64>,
    /// Each sub-environment's latest info (of its last step or reset) and episode seed;
    /// empty before the first reset.
    last_info: Vec<(StepInfo, u64)>,
}

impl VecCore {
    /// `num_envs` environments of `config`.
    ///
    /// # Errors
    /// [`BindError::Range`] for `num_envs` outside 1 to [`MAX_NUM_ENVS`],
    /// [`BindError::Memory`] for environments above the memory limit, or the
    /// environment's own errors.
    pub fn new(config: &EnvConfig, num_envs: usize) -> BindResult<Self> {
        if num_envs == 0 || num_envs > MAX_NUM_ENVS {
            return Err(BindError::Range {
                field: "num_envs",
                value: num_envs as f64,
                allowed: "an integer from 1 to 10 000",
            });
        }
        let dim = config.observation.dim();
        // Estimated and refused above the memory limit before anything is allocated.
        helmsman_env::memory::check_memory(
            || format!("make_vec_env({num_envs}) ({dim} observations each)"),
            (num_envs as u64).saturating_mul(env_bytes(dim)),
        )?;
        let envs = BatchEnv::new(config.clone(), num_envs)?;
        Ok(Self {
            envs,
            last_obs: Array2::zeros((num_envs, dim)),
            last_info: Vec::new(),
        })
    }

    fn check_len(&self, what: &'static str, got: &[usize]) -> BindResult<()> {
        if got != [self.envs.len()] {
            return Err(BindError::Shape {
                what,
                got: got.to_vec(),
                expected: format!("({},)", self.envs.len()),
            });
        }
        Ok(())
    }

    fn reset_one(&mut self, i: usize, seed: u64) -> BindResult<()> {
        let (obs, info) = self
            .envs
            .env_mut(i)
            .reset_with(seed, &Default::default())
            .map_err(|source| BindError::SubEnv { env: i, source })?;
        self.last_obs.row_mut(i).assign(&ArrayView1::from(&obs[..]));
        self.set_info(i, info, seed);
        Ok(())
    }

    fn set_info(&mut self, i: usize, info: StepInfo, seed: u64) {
        if self.last_info.len() == self.envs.len() {
            self.last_info[i] = (info, seed);
        } else {
            // the first reset resets every sub-environment in order
            self.last_info.push((info, seed));
        }
    }

    /// Each sub-environment's latest info and episode seed (empty before the first
    /// reset).
    #[must_use]
    pub fn infos(&self) -> &[(StepInfo, u64)] {
        &self.last_info
    }

    /// Resets the sub-environments where `mask` is true (all when `None`) from `seeds`;
    /// returns every sub-environment's observation.
    pub fn reset(
        &mut self,
        seeds: ArrayView1<'_, u64>,
        mask: Option<ArrayView1<'_, bool>>,
    ) -> BindResult<Array2<f64>> {
        self.check_len("seeds", seeds.shape())?;
        if let Some(m) = &mask {
            self.check_len("reset_mask", m.shape())?;
            let partial = m.iter().filter(|&&b| b).count();
            if self.last_info.is_empty() && partial < self.envs.len() {
                return Err(BindError::Range {
                    field: "reset_mask",
                    value: partial as f64,
                    allowed: "every sub-environment on the first reset",
                });
            }
        }
        for i in 0..self.envs.len() {
            if mask.as_ref().is_none_or(|m| m[i]) {
                self.reset_one(i, seeds[i])?;
            }
        }
        Ok(self.last_obs.clone())
    }

    /// One NEXT_STEP call: `actions` of shape (N,) or (N, 1) (only their values matter
    /// where `autoreset` is false; those must be finite).
    pub fn step(
        &mut self,
        actions: &[f64],
        autoreset: ArrayView1<'_, bool>,
        seeds: ArrayView1<'_, u64>,
    ) -> BindResult<Batch> {
        let n = self.envs.len();
        self.check_len("autoreset", autoreset.shape())?;
        self.check_len("seeds", seeds.shape())?;
        if let Some(env) = (0..n).find(|&i| !autoreset[i] && !actions[i].is_finite()) {
            return Err(BindError::NonFiniteAction {
                env,
                value: actions[env],
            });
        }
        let mut batch = Batch {
            obs: Array2::zeros(self.last_obs.raw_dim()),
            reward: Array1::zeros(n),
            terminated: Array1::from_elem(n, false),
            truncated: Array1::from_elem(n, false),
        };
        for i in (0..n).filter(|&i| autoreset[i]) {
            self.reset_one(i, seeds[i])?;
        }
        let stepping: Vec<bool> = autoreset.iter().map(|&r| !r).collect();
        let steps = self.envs.step(actions, Some(&stepping))?;
        for (i, s) in steps.into_iter().enumerate() {
            let Some(s) = s else { continue };
            let s = s.map_err(|source| BindError::SubEnv { env: i, source })?;
            self.last_obs
                .row_mut(i)
                .assign(&ArrayView1::from(&s.observation[..]));
            batch.reward[i] = s.reward;
            batch.terminated[i] = s.terminated;
            batch.truncated[i] = s.truncated;
            let seed = self.last_info[i].1;
            self.set_info(i, s.info, seed);
        }
        batch.obs.assign(&self.last_obs);
        Ok(batch)
    }
}

/// Checks an action batch of shape (N,) or (N, 1) and returns it flat.
fn action_batch(actions: &PyReadonlyArrayDyn<'_, f64>, n: usize) -> BindResult<Vec<f64>> {
    let shape = actions.shape();
    if shape != [n] && shape != [n, 1] {
        return Err(BindError::Shape {
            what: "actions",
            got: shape.to_vec(),
            expected: format!("({n}, 1) or ({n},)"),
        });
    }
    Ok(actions.as_array().iter().copied().collect())
}

/// N path-following environments of the Rust core (used through
/// `helmsman.PathFollowingVectorEnv`).
#[pyclass(module = "helmsman._core", name = "VecEnv")]
pub struct PyVecEnv {
    core: VecCore,
}

type StepArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

#[pymethods]
impl PyVecEnv {
    /// `num_envs` environments of the keyword form (see `helmsman.make_env`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, vessel, path, observation, current, current_speed = 0.0, current_direction = 0.0, max_steps = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_keywords(
        num_envs: usize,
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
        Ok(Self {
            core: VecCore::new(&c, num_envs)?,
        })
    }

    /// `num_envs` environments of a TOML document.
    #[staticmethod]
    fn from_toml(num_envs: usize, text: &str) -> PyResult<Self> {
        Ok(Self {
            core: VecCore::new(&config_from_toml(text)?, num_envs)?,
        })
    }

    /// Number of sub-environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.core.envs.len()
    }

    /// Resets the sub-environments where `reset_mask` is true (all when None) from
    /// `seeds` (uint64, shape (N,)); returns the observations (N, d).
    #[pyo3(signature = (seeds, reset_mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: PyReadonlyArray1<'py, u64>,
        reset_mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let seeds = seeds.as_array();
        let mask = reset_mask.as_ref().map(|m| m.as_array());
        Ok(self.core.reset(seeds, mask)?.into_pyarray(py))
    }

    /// The sub-environments' infos after the latest reset or step, in Gymnasium's
    /// vector layout (one array per key, and `_key` masks; see `infos_dict`).
    fn infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        infos_dict(py, self.core.infos())
    }

    /// One NEXT_STEP call (see the module docs): returns (obs, rewards, terminated,
    /// truncated).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f64>,
        autoreset: PyReadonlyArray1<'py, bool>,
        seeds: PyReadonlyArray1<'py, u64>,
    ) -> PyResult<StepArrays<'py>> {
        let a = action_batch(&actions, self.core.envs.len())?;
        let autoreset = autoreset.as_array().to_owned();
        let seeds = seeds.as_array().to_owned();
        // The sub-environments step without the interpreter lock.
        let core = &mut self.core;
        let b = py.detach(move || core.step(&a, autoreset.view(), seeds.view()))?;
        Ok((
            b.obs.into_pyarray(py),
            b.reward.into_pyarray(py),
            b.terminated.into_pyarray(py),
            b.truncated.into_pyarray(py),
        ))
    }
}
