//! N vessels of one model stepped together, four at a time in SIMD lanes.
//!
//! A [`VesselBatch`] holds the states, inputs and currents of N vessels of one model in
//! structure-of-arrays chunks of four (each state component of four vessels side by
//! side), and advances the vessels it is told to by one RK4 or Euler step. The lanes
//! evaluate MSS's equations in the scalar models' operation order, IEEE-754 arithmetic
//! and square roots being correctly rounded in SIMD as in scalar code, and with
//! [`LaneMath::Exact`] (the default) the sines, cosines and arc tangents are std's, lane
//! by lane: a batched step equals [`Stepper::step`](crate::Stepper::step) on each
//! vessel bit for bit. A lane whose step fails, or might (a state outside the model's
//! domain, a non-finite input or result), is stepped again by the scalar stepper, so
//! its outcome, error included, is the scalar path's.
//!
//! ```
//! use helmsman_vessel::{Current, Integrator, Mariner, Stepper, VesselBatch, VesselModel};
//!
//! let ship = Mariner::new();
//! let mut batch = VesselBatch::new(ship.clone(), Integrator::Rk4, 0.1, 6)?;
//! let current = Current::from_degrees(0.5, 90.0);
//! for i in 0..6 {
//!     batch.set_input(i, &[(i as f64).to_radians()])?;
//!     batch.set_current(i, current)?;
//! }
//! let mut active = [true; 6];
//! let mut errors = vec![None; 6];
//! batch.step(&mut active, &mut errors)?;
//!
//! // Vessel 5, stepped alone by the scalar stepper, lands on the same bits.
//! let mut x = ship.cruise_state();
//! let mut stepper = Stepper::for_model(&ship, Integrator::Rk4, 0.1)?;
//! stepper.step(&ship, &mut x, &[5f64.to_radians()], &current)?;
//! let mut y = vec![0.0; 7];
//! batch.state(5, &mut y)?;
//! assert_eq!(x, y);
//! assert!(errors.iter().all(Option::is_none));
//! # Ok::<(), helmsman_vessel::VesselError>(())
//! ```

mod container;
mod core;
mod current;
mod lanes;
mod mariner;
mod tanker;
#[cfg(test)]
mod tests;

use self::core::Core;
pub use self::core::LaneMath;
use crate::{Container, Current, Integrator, Mariner, Tanker, VesselError, VesselModel};

/// A model a [`VesselBatch`] can step.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BatchModel {
    /// The Mariner.
    Mariner(Mariner),
    /// The tanker.
    Tanker(Tanker),
    /// The container ship.
    Container(Container),
}

impl From<Mariner> for BatchModel {
    fn from(m: Mariner) -> Self {
        Self::Mariner(m)
    }
}
impl From<Tanker> for BatchModel {
    fn from(m: Tanker) -> Self {
        Self::Tanker(m)
    }
}
impl From<Container> for BatchModel {
    fn from(m: Container) -> Self {
        Self::Container(m)
    }
}

#[derive(Debug, Clone)]
enum Inner {
    Mariner(Core<Mariner, 7, 1>),
    Tanker(Core<Tanker, 8, 3>),
    Container(Core<Container, 10, 2>),
}

/// Calls `$body` with `$c` bound to the model's core.
macro_rules! each {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            Inner::Mariner($c) => $body,
            Inner::Tanker($c) => $body,
            Inner::Container($c) => $body,
        }
    };
}

/// N vessels of one model, stepped together (see the [module docs](self)).
///
/// Every vessel starts at the model's cruise state and input, in still water.
#[derive(Debug, Clone)]
pub struct VesselBatch {
    inner: Inner,
}

impl VesselBatch {
    /// `len` vessels of `model`, stepped by `integrator` with time step `dt` (s, finite,
    /// > 0).
    ///
    /// # Errors
    /// [`VesselError::OutOfRange`] for a bad `dt`.
    pub fn new(
        model: impl Into<BatchModel>,
        integrator: Integrator,
        dt: f64,
        len: usize,
    ) -> Result<Self, VesselError> {
        let inner = match model.into() {
            BatchModel::Mariner(m) => Inner::Mariner(Core::new(m, integrator, dt, len)?),
            BatchModel::Tanker(m) => Inner::Tanker(Core::new(m, integrator, dt, len)?),
            BatchModel::Container(m) => Inner::Container(Core::new(m, integrator, dt, len)?),
        };
        Ok(Self { inner })
    }

    /// This batch with the transcendental functions `math` (default [`LaneMath::Exact`]).
    #[must_use]
    pub fn with_math(mut self, math: LaneMath) -> Self {
        each!(&mut self.inner, c => c.set_math(math));
        self
    }

    /// The transcendental functions the lanes use.
    #[must_use]
    pub fn math(&self) -> LaneMath {
        each!(&self.inner, c => c.math())
    }

    /// The model.
    #[must_use]
    pub fn model(&self) -> &dyn VesselModel {
        each!(&self.inner, c => c.model())
    }

    /// Number of vessels.
    #[must_use]
    pub fn len(&self) -> usize {
        each!(&self.inner, c => c.len())
    }

    /// Whether the batch holds no vessel.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The time step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        each!(&self.inner, c => c.dt())
    }

    /// The integration scheme.
    #[must_use]
    pub fn integrator(&self) -> Integrator {
        each!(&self.inner, c => c.integrator())
    }

    /// Sets vessel `i`'s raw state (MSS order, [`VesselModel::state_dim`] long).
    ///
    /// # Errors
    /// [`VesselError::Dimension`] for a wrong length or an index ≥ [`Self::len`].
    pub fn set_state(&mut self, i: usize, x: &[f64]) -> Result<(), VesselError> {
        each!(&mut self.inner, c => c.set_state(i, x))
    }

    /// Copies vessel `i`'s raw state into `x`.
    ///
    /// # Errors
    /// [`VesselError::Dimension`] for a wrong length or an index ≥ [`Self::len`].
    pub fn state(&self, i: usize, x: &mut [f64]) -> Result<(), VesselError> {
        each!(&self.inner, c => c.state(i, x))
    }

    /// Sets vessel `i`'s raw input (MSS order, [`VesselModel::input_dim`] long), held
    /// over the following steps.
    ///
    /// # Errors
    /// [`VesselError::Dimension`] for a wrong length or an index ≥ [`Self::len`].
    pub fn set_input(&mut self, i: usize, ui: &[f64]) -> Result<(), VesselError> {
        each!(&mut self.inner, c => c.set_input(i, ui))
    }

    /// Sets vessel `i`'s current.
    ///
    /// # Errors
    /// [`VesselError::NonFinite`] or [`VesselError::OutOfRange`] for a non-finite or
    /// negative current, [`VesselError::Dimension`] for an index ≥ [`Self::len`].
    pub fn set_current(&mut self, i: usize, current: Current) -> Result<(), VesselError> {
        each!(&mut self.inner, c => c.set_current(i, current))
    }

    /// Advances every vessel `i` with `active[i]` by one step, its input and current
    /// held. A vessel whose step fails keeps its state, and gets the error the scalar
    /// [`Stepper`](crate::Stepper) reports in `errors[i]` and `active[i] = false`; other
    /// slots of `errors` are left as they are.
    ///
    /// # Errors
    /// [`VesselError::Dimension`] unless both slices have [`Self::len`] elements.
    pub fn step(
        &mut self,
        active: &mut [bool],
        errors: &mut [Option<VesselError>],
    ) -> Result<(), VesselError> {
        each!(&mut self.inner, c => c.step(active, errors))
    }
}
