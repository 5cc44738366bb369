//! Fixed-step integrators with the input held over a step.

use std::str::FromStr;

use crate::common::{check_finite, check_len};
use crate::{Current, VesselError, VesselModel};

/// The integration scheme of a [`Stepper`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Classic fourth-order Runge–Kutta (4 derivative evaluations per step). Default.
    #[default]
    Rk4,
    /// Forward Euler (1 evaluation per step), as MSS's `euler2`.
    Euler,
}

impl Integrator {
    /// `"rk4"` or `"euler"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Euler => "euler",
        }
    }
}

impl FromStr for Integrator {
    type Err = VesselError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "rk4" => Ok(Self::Rk4),
            "euler" => Ok(Self::Euler),
            _ => Err(VesselError::UnknownIntegrator { name: s.to_owned() }),
        }
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A fixed-step integrator for one state dimension, owning its scratch buffers:
/// [`Stepper::step`] allocates nothing.
///
/// The input `ui` and the current are held constant over the step (zero-order hold).
/// A step either succeeds and overwrites the state, or fails and leaves the state as
/// it was: a non-finite intermediate or final state is reported as an error, never
/// written.
///
/// ```
/// use helmsman_vessel::{Current, Integrator, Mariner, Stepper, VesselModel};
/// let ship = Mariner::new();
/// let mut x = ship.cruise_state();
/// let ui = [10f64.to_radians()];
/// let mut stepper = Stepper::for_model(&ship, Integrator::Rk4, 0.1).unwrap();
/// for _ in 0..100 {
///     stepper.step(&ship, &mut x, &ui, &Current::NONE).unwrap();
/// }
/// assert!(x[2] > 0.0); // a positive command turns the Mariner to starboard
/// ```
#[derive(Debug, Clone)]
pub struct Stepper {
    integrator: Integrator,
    dt: f64,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Stepper {
    /// A stepper for states of length `state_dim` with time step `dt` (s, finite, > 0).
    pub fn new(integrator: Integrator, dt: f64, state_dim: usize) -> Result<Self, VesselError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(VesselError::OutOfRange {
                name: "time step dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        let z = vec![0.0; state_dim];
        Ok(Self {
            integrator,
            dt,
            k1: z.clone(),
            k2: z.clone(),
            k3: z.clone(),
            k4: z.clone(),
            stage: z,
        })
    }

    /// A stepper sized for `model`.
    pub fn for_model<M: VesselModel + ?Sized>(
        model: &M,
        integrator: Integrator,
        dt: f64,
    ) -> Result<Self, VesselError> {
        Self::new(integrator, dt, model.state_dim())
    }

    /// The time step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The integration scheme.
    #[must_use]
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The state length this stepper was sized for.
    #[must_use]
    pub fn state_dim(&self) -> usize {
        self.k1.len()
    }

    /// Advances `x` by one step of `dt` seconds with input `ui` and `current` held.
    ///
    /// Errors: wrong lengths ([`VesselError::Dimension`]), non-finite state or input, a
    /// state outside the model's domain at any stage, a non-finite result. On error `x`
    /// is unchanged.
    #[allow(clippy::needless_range_loop)]
    pub fn step<M: VesselModel + ?Sized>(
        &mut self,
        model: &M,
        x: &mut [f64],
        ui: &[f64],
        current: &Current,
    ) -> Result<(), VesselError> {
        let n = self.k1.len();
        check_len("state", x.len(), model.state_dim())?;
        check_len("stepper buffers", n, model.state_dim())?;
        let dt = self.dt;
        match self.integrator {
            Integrator::Euler => {
                model.derivatives(x, ui, current, &mut self.k1)?;
                for i in 0..n {
                    self.stage[i] = x[i] + dt * self.k1[i];
                }
            }
            Integrator::Rk4 => {
                model.derivatives(x, ui, current, &mut self.k1)?;
                for i in 0..n {
                    self.stage[i] = x[i] + 0.5 * dt * self.k1[i];
                }
                model.derivatives(&self.stage, ui, current, &mut self.k2)?;
                for i in 0..n {
                    self.stage[i] = x[i] + 0.5 * dt * self.k2[i];
                }
                model.derivatives(&self.stage, ui, current, &mut self.k3)?;
                for i in 0..n {
                    self.stage[i] = x[i] + dt * self.k3[i];
                }
                model.derivatives(&self.stage, ui, current, &mut self.k4)?;
                for i in 0..n {
                    self.stage[i] = x[i]
                        + dt / 6.0
                            * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
                }
            }
        }
        check_finite("next state", &self.stage)?;
        x.copy_from_slice(&self.stage);
        Ok(())
    }
}
