//! `helmsman.LosAutopilot`: the classical baselines (LOS with sideslip compensation,
//! integral LOS or adaptive LOS guidance, cascaded with the pole-placed heading
//! autopilot), built for a vessel model as the experiments build them: the Nomoto model
//! from the tuning, or identified from a rudder step on the model.

use helmsman_env::vessel_model;
use helmsman_frames::wrap_to_pi;
use helmsman_los::{
    GuidanceKind, LosAutopilot, LosConfig, LosInput, LosVesselConfig, NomotoModel, PathErrors,
    StepResponse, VesselParams,
};
use helmsman_vessel::VesselModel;
use helmsman_vessel::maneuver::{ManeuverOptions, rudder_step};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use helmsman_env::{Policy, StepInfo};

use crate::error::{BindError, BindResult};
use crate::spec::vessel_kind;

/// Allowed guidance names.
pub const GUIDANCE: &str = "\"los\", \"ilos\" or \"alos\"";

/// The guidance law named `name`.
fn guidance_kind(name: &str) -> BindResult<GuidanceKind> {
    match name {
        "los" => Ok(GuidanceKind::Los),
        "ilos" => Ok(GuidanceKind::Ilos),
        "alos" => Ok(GuidanceKind::Alos),
        _ => Err(BindError::Choice {
            field: "guidance",
            value: name.to_owned(),
            allowed: GUIDANCE,
        }),
    }
}

/// The Nomoto model of `config`, or the fit of a rudder step of `config.identification`
/// from the model's cruise state (RK4, the yaw rate sampled every step).
fn nomoto_model(model: &dyn VesselModel, config: &LosVesselConfig) -> BindResult<NomotoModel> {
    if let Some(m) = config.nomoto {
        return Ok(m);
    }
    let id = &config.identification;
    id.validate()?;
    let opts = ManeuverOptions {
        duration: id.duration,
        dt: id.dt,
        sample: id.dt,
        ..ManeuverOptions::default()
    };
    let run = rudder_step(model, id.rudder, &opts)?;
    let response = StepResponse {
        time: run.records.iter().map(|r| r.t).collect(),
        yaw_rate: run.records.iter().map(|r| model.velocity(&r.x).r).collect(),
        rudder: id.rudder,
    };
    Ok(response.fit()?.model)
}

/// The cascade of `config` with guidance law `name` for `vessel`.
fn build(name: &str, vessel: &str, config: &LosVesselConfig) -> BindResult<LosAutopilot> {
    let mut config = *config;
    config.guidance = guidance_kind(name)?;
    config.validate()?;
    let model = vessel_model(vessel_kind(vessel)?);
    let params = VesselParams {
        length: model.length(),
        rudder_limit: model.rudder_limit(),
        rudder_rate_limit: model.rudder_rate_limit(),
    };
    let nomoto = nomoto_model(model.as_ref(), &config)?;
    Ok(LosAutopilot::from_config(&config, nomoto, &params)?)
}

/// The autopilot of `vessel` with guidance law `guidance` and the tuning of `config` (a
/// `configs/los.toml`-style file) or the built-in one.
pub fn autopilot(
    vessel: &str,
    guidance: &str,
    config: Option<std::path::PathBuf>,
) -> BindResult<LosAutopilot> {
    let c = vessel_config(vessel, config, None, None)?;
    build(guidance, vessel, &c)
}

/// The LOS autopilot as the environment's base controller of residual actions: the
/// normalised rudder action δ_c / δ_max from a step's info, as `LosAutopilot.act` computes
/// it in Python. A failed command gives a NaN action, which the environment reports as
/// its base-action error.
pub struct LosBase {
    /// The cascade.
    pub autopilot: LosAutopilot,
    /// The control interval, s (steps ILOS/ALOS integrators).
    pub dt: f64,
}

impl LosBase {
    fn input(info: &StepInfo) -> LosInput {
        LosInput {
            psi: info.pose.psi,
            r: info.velocity.r,
            beta: wrap_to_pi(info.course - info.pose.psi),
            path: PathErrors::from(&info.path),
        }
    }
}

impl Policy<StepInfo> for LosBase {
    fn act(&mut self, _observation: &[f64], info: &StepInfo) -> Vec<f64> {
        let input = Self::input(info);
        let rudder = if self.autopilot.is_memoryless() {
            self.autopilot.rudder(&input)
        } else {
            self.autopilot.step(&input, self.dt).map(|o| o.rudder)
        };
        vec![rudder.map_or(f64::NAN, |d| d / info.rudder_limit)]
    }

    fn reset(&mut self) {
        self.autopilot.reset();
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
    autopilot: LosAutopilot,
    /// The vessel it was built for (`act` refuses another vessel's info).
    vessel: String,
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
            autopilot: build(guidance, vessel, &c)?,
            vessel: vessel.to_owned(),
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
        // Memoryless plain LOS is the thesis's law as the experiments apply it; a cascade
        // with states (ILOS, ALOS, integral action, heading reference) is stepped.
        let rudder = if self.autopilot.is_memoryless() {
            self.autopilot.rudder(&input)
        } else {
            self.autopilot.step(&input, dt).map(|o| o.rudder)
        };
        Ok(rudder.map_err(BindError::from)?)
    }

    /// The environment action (shape (1,)) for a step's `info` dict: δ_c / rudder limit.
    /// An info of another vessel (its `vessel` key) is refused: a `ConfigError`.
    #[pyo3(signature = (info, dt = 1.0))]
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        info: &Bound<'py, PyDict>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if let Some(v) = info.get_item("vessel")? {
            let v: String = v.extract()?;
            if v != self.vessel {
                return Err(BindError::VesselMismatch {
                    autopilot: self.vessel.clone(),
                    info: v,
                }
                .into());
            }
        }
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
        self.autopilot.reset();
    }

    /// The vessel it was built for (`"mariner"`, `"container"` or `"tanker"`).
    #[getter]
    fn vessel(&self) -> &str {
        &self.vessel
    }

    /// Proportional gain K_p of the heading autopilot.
    #[getter]
    fn kp(&self) -> f64 {
        self.autopilot.autopilot().kp()
    }

    /// Derivative gain K_d, s.
    #[getter]
    fn kd(&self) -> f64 {
        self.autopilot.autopilot().kd()
    }

    /// Lookahead distance Δ, m.
    #[getter]
    fn lookahead(&self) -> f64 {
        self.autopilot.guidance().lookahead()
    }

    /// Nomoto gain K (1/s) and time constant T (s).
    #[getter]
    fn nomoto(&self) -> (f64, f64) {
        let m = self.autopilot.autopilot().nomoto();
        (m.k, m.t)
    }
}
