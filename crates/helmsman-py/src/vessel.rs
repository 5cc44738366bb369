//! `helmsman.Mariner`, `helmsman.Tanker`, `helmsman.Container`: the MSS vessel models
//! (MSS state and input order and units) for comparing with MSS or steering by hand.

use helmsman_vessel::{Current, Integrator, Stepper, VesselModel};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::error::{BindError, BindResult};

fn current_of(current: Option<(f64, f64)>) -> Current {
    current.map_or(Current::NONE, |(speed, direction)| Current {
        speed,
        direction,
    })
}

/// ẋ = f(x, ui, current) of any model.
pub fn derivatives(
    m: &dyn VesselModel,
    x: &[f64],
    ui: &[f64],
    current: Option<(f64, f64)>,
) -> BindResult<Vec<f64>> {
    let mut dx = vec![0.0; m.state_dim()];
    m.derivatives(x, ui, &current_of(current), &mut dx)?;
    Ok(dx)
}

/// Steps of one [`rk4`] call between two checks for Ctrl-C.
pub const RK4_CHUNK: usize = 10_000;

/// `steps` fixed RK4 steps of `h` s from `x`, the input held. `h` meets the bound of
/// the environment's `integration_step`: (0, 1] s, the stable RK4 step of the models.
pub fn rk4(
    m: &dyn VesselModel,
    x: &[f64],
    ui: &[f64],
    h: f64,
    steps: usize,
    current: Option<(f64, f64)>,
) -> BindResult<Vec<f64>> {
    if !(h > 0.0 && h <= helmsman_env::MAX_INTEGRATION_STEP) {
        return Err(BindError::Range {
            field: "h",
            value: h,
            allowed: "a step > 0 and ≤ 1 s (the stable RK4 step of the models)",
        });
    }
    let mut stepper = Stepper::for_model(m, Integrator::Rk4, h)?;
    let c = current_of(current);
    let mut x = x.to_vec();
    if x.len() != m.state_dim() {
        return Err(BindError::Shape {
            what: "x",
            got: vec![x.len()],
            expected: format!("({},)", m.state_dim()),
        });
    }
    for _ in 0..steps {
        stepper.step(m, &mut x, ui, &c)?;
    }
    Ok(x)
}

macro_rules! vessel_class {
    ($name:ident, $model:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "helmsman._core", frozen)]
        pub struct $name {
            model: $model,
        }

        #[pymethods]
        impl $name {
            #[new]
            fn new() -> Self {
                Self {
                    model: <$model>::new(),
                }
            }

            /// ẋ for state `x` and input `ui` (MSS order and units); `current` =
            /// (speed m/s, direction rad towards, clockwise from north).
            #[pyo3(signature = (x, ui, current = None))]
            fn derivatives<'py>(
                &self,
                py: Python<'py>,
                x: PyReadonlyArray1<'py, f64>,
                ui: PyReadonlyArray1<'py, f64>,
                current: Option<(f64, f64)>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let dx = derivatives(&self.model, x.as_slice()?, ui.as_slice()?, current)?;
                Ok(PyArray1::from_vec(py, dx))
            }

            /// The state after `steps` RK4 steps of `h` s with the input held.
            #[pyo3(signature = (x, ui, h, steps = 1, current = None))]
            fn rk4<'py>(
                &self,
                py: Python<'py>,
                x: PyReadonlyArray1<'py, f64>,
                ui: PyReadonlyArray1<'py, f64>,
                h: f64,
                steps: usize,
                current: Option<(f64, f64)>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                // In chunks, so that Ctrl-C (KeyboardInterrupt) stops a long call.
                let ui = ui.as_slice()?;
                let mut x = x.as_slice()?.to_vec();
                let mut left = steps;
                loop {
                    let n = left.min(crate::vessel::RK4_CHUNK);
                    x = rk4(&self.model, &x, ui, h, n, current)?;
                    left -= n;
                    if left == 0 {
                        break;
                    }
                    py.check_signals()?;
                }
                Ok(PyArray1::from_vec(py, x))
            }

            /// The cruise state (MSS order).
            fn cruise_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_vec(py, self.model.cruise_state())
            }

            /// The input that holds the cruise state with zero rudder.
            fn cruise_input<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_vec(py, self.model.cruise_input())
            }

            /// Model name.
            #[getter]
            fn name(&self) -> &'static str {
                self.model.name()
            }

            /// MSS names of the state components.
            #[getter]
            fn state_names(&self) -> Vec<&'static str> {
                self.model.state_names().to_vec()
            }

            /// MSS names of the input components.
            #[getter]
            fn input_names(&self) -> Vec<&'static str> {
                self.model.input_names().to_vec()
            }

            /// Length between perpendiculars, m.
            #[getter]
            fn length(&self) -> f64 {
                self.model.length()
            }

            /// Rudder angle limit, rad.
            #[getter]
            fn rudder_limit(&self) -> f64 {
                self.model.rudder_limit()
            }

            /// Rudder rate limit, rad/s.
            #[getter]
            fn rudder_rate_limit(&self) -> f64 {
                self.model.rudder_rate_limit()
            }
        }
    };
}

vessel_class!(
    Mariner,
    helmsman_vessel::Mariner,
    "The Mariner-class cargo vessel (MSS `mariner.m`): x = [u v r x y psi delta], ui = [delta_c]."
);
vessel_class!(
    Tanker,
    helmsman_vessel::Tanker,
    "The Esso Osaka tanker (MSS `tanker.m`): x = [u v r x y psi delta n], ui = [delta_c n_c h]."
);
vessel_class!(
    Container,
    helmsman_vessel::Container,
    "The container ship (MSS `container.m`): x = [u v r x y psi p phi delta n], ui = [delta_c n_c]."
);
