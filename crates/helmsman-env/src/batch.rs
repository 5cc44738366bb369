//! [`BatchEnv`]: N episodes of one configuration in lockstep, their vessels integrated
//! together by a [`VesselBatch`].

use helmsman_vessel::{
    BatchModel, Container, Integrator, Mariner, RudderActuator, Tanker, VesselBatch, VesselError,
};

use crate::config::{EnvConfig, VesselKind};
use crate::env::substep_failure;
use crate::info::TerminationReason;
use crate::{ConfigError, EnvError, PathFollowingEnv, Step, StepInfo};

/// The model a [`VesselBatch`] steps for a configuration's vessel and actuator (the
/// model [`crate::vessel_model_with`] builds).
fn batch_model(kind: VesselKind, actuator: RudderActuator) -> BatchModel {
    match kind {
        VesselKind::Mariner => Mariner::new().with_actuator(actuator).into(),
        VesselKind::Tanker => Tanker::new().with_actuator(actuator).into(),
        VesselKind::Container => Container::new().with_actuator(actuator).into(),
    }
}

/// Each sub-environment's outcome of a [`BatchEnv::step`]: `None` where it was not
/// stepped, else what its own [`crate::Env::step`] returns.
pub type BatchSteps = Vec<Option<Result<Step<StepInfo>, EnvError>>>;

/// N path-following episodes stepped in lockstep: each sub-environment is a
/// [`PathFollowingEnv`] that resets, tracks the path, observes and rewards as it would
/// alone, while the vessels' RK4 substeps of all sub-environments that step run
/// together in SIMD lanes. Every step equals the sub-environment's own
/// [`Env::step`](crate::Env::step) bit for bit: observations, rewards, terminations, waypoint switches,
/// infos and errors.
///
/// ```
/// use helmsman_env::{BatchEnv, Env, EnvConfig, PathFollowingEnv};
///
/// let mut batch = BatchEnv::new(EnvConfig::default(), 3)?;
/// let mut alone = PathFollowingEnv::new(EnvConfig::default())?;
/// for i in 0..3 {
///     batch.env_mut(i).reset(i as u64)?;
/// }
/// alone.reset(2)?;
/// let steps = batch.step(&[0.1, -0.2, 0.3], None)?;
/// let s = steps[2].as_ref().unwrap().as_ref().unwrap();
/// assert_eq!(s, &alone.step(&[0.3])?);
/// # Ok::<(), helmsman_env::EnvError>(())
/// ```
pub struct BatchEnv {
    envs: Vec<PathFollowingEnv>,
    vessels: VesselBatch,
    state: Vec<f64>,
    stepping: Vec<bool>,
    errors: Vec<Option<VesselError>>,
}

impl std::fmt::Debug for BatchEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchEnv")
            .field("envs", &self.envs.len())
            .field("vessels", &self.vessels)
            .finish_non_exhaustive()
    }
}

impl BatchEnv {
    /// `num_envs` (≥ 1) sub-environments of `config`.
    ///
    /// # Errors
    /// [`EnvError::Config`] for `num_envs = 0`, and as [`PathFollowingEnv::new`].
    pub fn new(config: EnvConfig, num_envs: usize) -> Result<Self, EnvError> {
        let envs = (0..num_envs)
            .map(|_| PathFollowingEnv::new(config.clone()))
            .collect::<Result<Vec<_>, _>>()?;
        Self::from_envs(envs)
    }

    /// Steps the given sub-environments in lockstep (each keeps its residual base, reset
    /// SSEC and episode).
    ///
    /// # Errors
    /// [`EnvError::Config`] unless there is at least one, all built by
    /// [`PathFollowingEnv::new`] (not around another model) with the same vessel,
    /// rudder actuator, step and integration step.
    pub fn from_envs(envs: Vec<PathFollowingEnv>) -> Result<Self, EnvError> {
        let Some(first) = envs.first() else {
            return Err(ConfigError::Count {
                field: "num_envs",
                value: 0,
                allowed: ">= 1",
            }
            .into());
        };
        let c = first.config();
        let same = |e: &PathFollowingEnv| {
            let d = e.config();
            e.standard_vessel()
                && d.vessel == c.vessel
                && d.rudder_actuator == c.rudder_actuator
                && d.dt.to_bits() == c.dt.to_bits()
                && e.substeps() == first.substeps()
        };
        if !envs.iter().all(same) {
            return Err(ConfigError::Conflict {
                field: "envs",
                reason: "a batch steps environments of one vessel model (built from their \
                         configuration), rudder actuator, dt and integration step",
            }
            .into());
        }
        let h = c.dt / first.substeps() as f64;
        let n = envs.len();
        let vessels = VesselBatch::new(
            batch_model(c.vessel, c.rudder_actuator),
            Integrator::Rk4,
            h,
            n,
        )
        .map_err(|source| EnvError::Vessel {
            model: c.vessel.name(),
            source,
        })?;
        Ok(Self {
            state: vec![0.0; first.vessel().state_dim()],
            envs,
            vessels,
            stepping: vec![false; n],
            errors: vec![None; n],
        })
    }

    /// Number of sub-environments.
    #[must_use]
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there is no sub-environment (never: a batch holds at least one).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The sub-environments.
    #[must_use]
    pub fn envs(&self) -> &[PathFollowingEnv] {
        &self.envs
    }

    /// Sub-environment `i`, to reset (or step alone, or inspect). Panics, like slice
    /// indexing, for `i ≥ len`.
    pub fn env_mut(&mut self, i: usize) -> &mut PathFollowingEnv {
        &mut self.envs[i]
    }

    /// The sub-environments, to step or reset one at a time.
    pub fn envs_mut(&mut self) -> &mut [PathFollowingEnv] {
        &mut self.envs
    }

    /// The sub-environments, to hand back (the vessels' batch is only scratch).
    #[must_use]
    pub fn into_envs(self) -> Vec<PathFollowingEnv> {
        self.envs
    }

    /// One step of every sub-environment `i` where `which[i]` (all when `None`), with
    /// the one-component action `actions[i]`; the others are left alone and get `None`.
    /// Entry `i` is what `self.env_mut(i).step(&[actions[i]])` returns.
    ///
    /// # Errors
    /// [`EnvError::ActionDimension`] unless `actions` (and `which`) have one entry per
    /// sub-environment; nothing is stepped then.
    pub fn step(
        &mut self,
        actions: &[f64],
        which: Option<&[bool]>,
    ) -> Result<BatchSteps, EnvError> {
        let n = self.envs.len();
        for got in [Some(actions.len()), which.map(<[bool]>::len)]
            .into_iter()
            .flatten()
        {
            if got != n {
                return Err(EnvError::ActionDimension { got, expected: n });
            }
        }
        let mut out: BatchSteps = (0..n).map(|_| None).collect();
        for i in 0..n {
            let wanted = which.is_none_or(|w| w[i]);
            self.stepping[i] = false;
            self.errors[i] = None;
            if !wanted {
                continue;
            }
            match self.begin(i, actions[i]) {
                Ok(()) => self.stepping[i] = true,
                Err(e) => out[i] = Some(Err(e)),
            }
        }
        let reasons = self.integrate();
        for (i, reason) in reasons.into_iter().enumerate() {
            if self.stepping[i] {
                out[i] = Some(self.finish(i, reason));
            }
        }
        Ok(out)
    }

    /// Starts sub-environment `i`'s step and loads its vessel into the batch.
    fn begin(&mut self, i: usize, action: f64) -> Result<(), EnvError> {
        let env = &mut self.envs[i];
        env.begin_step(&[action])?;
        let model = env.vessel().name();
        let (x, ui, current) = env.vessel_io();
        let vessel = |source| EnvError::Vessel { model, source };
        self.vessels.set_state(i, x).map_err(vessel)?;
        self.vessels.set_input(i, ui).map_err(vessel)?;
        self.vessels.set_current(i, current).map_err(vessel)?;
        Ok(())
    }

    /// The substeps of every stepping vessel; the reason each failed one's episode ends.
    fn integrate(&mut self) -> Vec<Option<TerminationReason>> {
        let substeps = self.envs[0].substeps();
        let mut active = self.stepping.clone();
        for _ in 0..substeps {
            if let Err(e) = self.vessels.step(&mut active, &mut self.errors) {
                // The slices are the batch's own length: never reached.
                for (a, err) in active.iter_mut().zip(&mut self.errors) {
                    if *a {
                        *a = false;
                        *err = Some(e.clone());
                    }
                }
            }
        }
        self.errors
            .iter_mut()
            .map(|e| e.take().map(substep_failure))
            .collect()
    }

    /// Hands sub-environment `i` its vessel's state and finishes its step.
    fn finish(
        &mut self,
        i: usize,
        reason: Option<TerminationReason>,
    ) -> Result<Step<StepInfo>, EnvError> {
        let env = &mut self.envs[i];
        if reason.is_none() {
            let model = env.vessel().name();
            self.vessels
                .state(i, &mut self.state)
                .map_err(|source| EnvError::Vessel { model, source })?;
            env.vessel_io().0.copy_from_slice(&self.state);
        }
        env.finish_step(reason)
    }
}
