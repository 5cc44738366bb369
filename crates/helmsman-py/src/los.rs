//! `helmsman.LosAutopilot`: the classical baseline (LOS guidance with sideslip
//! compensation cascaded with the pole-placed PD heading autopilot), built for a vessel
//! model exactly as the experiments build it.
//!
//! The guidance law is chosen by name (`guidance = "los"`); further laws are added as
//! variants of [`Guidance`] and names in [`GUIDANCE`].

use helmsman_env::vessel_model;
use helmsman_frames::wrap_to_pi;
use helmsman_los::{LosAutopilot, LosConfig, LosInput, LosVesselConfig, PathErrors};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{BindError, BindResult};
use crate::spec::vessel_kind;

/// Allowed guidance names.
pub const GUIDANCE: &str = "\"los\"";

/// A guidance law with its heading autopilot.
#[derive(Debug, Clone, Copy)]
enum Guidance {
    /// Lookahead LOS (thesis eqs. 3.8–3.10).
    Los(LosAutopilot),
}

impl Guidance {
    fn build(name: &str, vessel: &str, config: &LosVesselConfig) -> BindResult<Self> {
        let model = vessel_model(vessel_kind(vessel)?);
        match name {
            "los" => Ok(Self::Los(LosAutopilot::from_config(
                model.as_ref(),
                config,
            )?)),
            _ => Err(BindError::Choice {
                field: "guidance",
                value: name.to_owned(),
                allowed: GUIDANCE,
            }),
        }
    }

    fn rudder(&mut self, input: &LosInput, dt: f64) -> BindResult<f64> {
        match self {
            Self::Los(a) => Ok(a.step(input, dt)?.rudder),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Los(a) => a.reset(),
        }
    }

    fn autopilot(&self) -> &LosAutopilot {
        match self {
            Self::Los(a) => a,
        }
    }
}

fn vessel_config(
    vessel: &str,
    config: Option<std::path::PathBuf>,
    lambda: Option<f64>,
    lookahead_lpp: Option<f64>,
) -> BindResult<LosVesselConfig> {
    vessel_kind(vessel)?;
    let mut c = match config {
        Some(p) => *LosConfig::load(&p)?.vessel(vessel)?,
        None => LosVesselConfig::for_vessel(vessel)?,
    };
    if let Some(l) = lambda {
        c.lambda = l;
    }
    if let Some(d) = lookahead_lpp {
        c.lookahead_lpp = d;
    }
    c.validate()?;
    Ok(c)
}

fn get(info: &Bound<'_, PyDict>, key: &'static str) -> PyResult<f64> {
    match info.get_item(key)? {
        Some(v) => v.extract(),
        None => Err(BindError::Choice {
            field: "info",
            value: format!("a dict without {key:?}"),
            allowed: "the info dict of a helmsman environment",
        }
        .into()),
    }
}

/// The LOS autopilot of a vessel (used as `helmsman.LosAutopilot`).
#[pyclass(module = "helmsman._core", name = "LosAutopilot")]
pub struct PyLos {
    guidance: Guidance,
}

#[pymethods]
impl PyLos {
    /// The autopilot of `vessel` with the tuning of `config` (a `configs/los.toml`-style
    /// file; default: the built-in tuning, which equals `configs/los.toml`), optionally
    /// overriding λ (rad/s) and the lookahead Δ / L_pp. The Nomoto model is identified
    /// from a 5° rudder step unless the tuning fixes it.
    #[new]
    #[pyo3(signature = (vessel = "mariner", guidance = "los", config = None, lambda_ = None, lookahead_lpp = None))]
    fn new(
        vessel: &str,
        guidance: &str,
        config: Option<std::path::PathBuf>,
        lambda_: Option<f64>,
        lookahead_lpp: Option<f64>,
    ) -> PyResult<Self> {
        let c = vessel_config(vessel, config, lambda_, lookahead_lpp)?;
        Ok(Self {
            guidance: Guidance::build(guidance, vessel, &c)?,
        })
    }

    /// Rudder command δ_c (rad, the model's sign convention, saturated) for heading ψ,
    /// yaw rate r, sideslip β and the path errors; advances the integrator (if any) by
    /// `dt` s.
    #[pyo3(signature = (psi, r, beta, y_e, y_e_dot = 0.0, gamma_p = 0.0, gamma_p_dot = 0.0, dt = 1.0))]
    #[allow(clippy::too_many_arguments)]
    fn command(
        &mut self,
        psi: f64,
        r: f64,
        beta: f64,
        y_e: f64,
        y_e_dot: f64,
        gamma_p: f64,
        gamma_p_dot: f64,
        dt: f64,
    ) -> PyResult<f64> {
        let input = LosInput {
            psi,
            r,
            beta,
            path: PathErrors {
                y_e,
                y_e_dot,
                gamma_p,
                gamma_p_dot,
            },
        };
        Ok(self.guidance.rudder(&input, dt)?)
    }

    /// The environment action (shape (1,)) for a step's `info` dict: δ_c / rudder limit.
    #[pyo3(signature = (info, dt = 1.0))]
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        info: &Bound<'py, PyDict>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let psi = get(info, "psi")?;
        let beta = wrap_to_pi(get(info, "course")? - psi);
        let rudder = self.command(
            psi,
            get(info, "r")?,
            beta,
            get(info, "y_e")?,
            get(info, "y_e_dot")?,
            get(info, "gamma_p")?,
            get(info, "gamma_p_dot")?,
            dt,
        )?;
        Ok(PyArray1::from_vec(
            py,
            vec![rudder / get(info, "rudder_limit")?],
        ))
    }

    /// Clears the integrator (start of an episode).
    fn reset(&mut self) {
        self.guidance.reset();
    }

    /// Proportional gain K_p of the heading autopilot.
    #[getter]
    fn kp(&self) -> f64 {
        self.guidance.autopilot().autopilot().kp()
    }

    /// Derivative gain K_d, s.
    #[getter]
    fn kd(&self) -> f64 {
        self.guidance.autopilot().autopilot().kd()
    }

    /// Lookahead distance Δ, m.
    #[getter]
    fn lookahead(&self) -> f64 {
        self.guidance.autopilot().guidance().lookahead()
    }

    /// Nomoto gain K (1/s) and time constant T (s).
    #[getter]
    fn nomoto(&self) -> (f64, f64) {
        let m = self.guidance.autopilot().autopilot().nomoto();
        (m.k, m.t)
    }
}
