//! Where a vessel model meets the LOS baseline: the rudder-step identification of its
//! Nomoto model, and the LOS cascade built for it (`helmsman-los` knows no vessel model).

use helmsman_los::nomoto::{NomotoFit, StepResponse};
use helmsman_los::{IdentificationConfig, LosAutopilot, LosError, LosVesselConfig, VesselParams};
use helmsman_vessel::{Current, Integrator, Stepper, VesselError, VesselModel};

/// Why an identification or the cascade built on it failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The identification settings or the fit were rejected.
    #[error("identification settings or fit")]
    Los(#[from] LosError),
    /// The rudder-step simulation failed.
    #[error("the rudder-step simulation failed")]
    Simulation(#[from] VesselError),
}

/// A simulated step response together with its Nomoto fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The yaw rate from the cruise state after the rudder step.
    pub response: StepResponse,
    /// The fit over the whole window.
    pub fit: NomotoFit,
}

/// Simulates a rudder step of `settings.rudder` from the vessel's cruise state (RK4 at
/// `settings.dt` for `settings.duration` s, the yaw rate recorded every step) and fits a
/// first-order Nomoto model over the whole window.
///
/// # Errors
/// [`IdentifyError`] for invalid settings, a failed simulation step or a failed fit.
pub fn identify(
    model: &dyn VesselModel,
    settings: &IdentificationConfig,
) -> Result<Identification, IdentifyError> {
    settings.validate()?;
    let mut x = model.cruise_state();
    let mut ui = model.cruise_input();
    model.set_rudder_command(&mut ui, settings.rudder);
    let steps = (settings.duration / settings.dt).round() as usize;
    let mut time = Vec::with_capacity(steps + 1);
    let mut yaw_rate = Vec::with_capacity(steps + 1);
    time.push(0.0);
    yaw_rate.push(model.velocity(&x).r);
    let mut stepper = Stepper::for_model(model, Integrator::Rk4, settings.dt)?;
    for i in 1..=steps {
        stepper.step(model, &mut x, &ui, &Current::NONE)?;
        time.push(i as f64 * settings.dt);
        yaw_rate.push(model.velocity(&x).r);
    }
    let response = StepResponse {
        time,
        yaw_rate,
        rudder: settings.rudder,
    };
    let fit = response.fit()?;
    Ok(Identification { response, fit })
}

/// The LOS cascade of `config` for `model`: its Nomoto model from `config.nomoto` or, when
/// absent, identified with `config.identification`; the vessel's length and rudder limits.
///
/// # Errors
/// As [`identify`], or [`IdentifyError::Los`] when the cascade rejects the tuning.
pub fn los_autopilot(
    model: &dyn VesselModel,
    config: &LosVesselConfig,
) -> Result<LosAutopilot, IdentifyError> {
    let nomoto = match config.nomoto {
        Some(m) => m,
        None => identify(model, &config.identification)?.fit.model,
    };
    let vessel = VesselParams {
        length: model.length(),
        rudder_limit: model.rudder_limit(),
        rudder_rate_limit: model.rudder_rate_limit(),
    };
    Ok(LosAutopilot::from_config(config, nomoto, &vessel)?)
}
