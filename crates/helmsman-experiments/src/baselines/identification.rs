//! Where a vessel model meets the LOS baseline: the rudder-step identification of its
//! Nomoto model, and the LOS cascade built for it (`helmsman-los` knows no vessel model).

use helmsman_los::nomoto::{NomotoFit, StepResponse};
use helmsman_los::{IdentificationConfig, LosAutopilot, LosVesselConfig, VesselParams};
use helmsman_vessel::{Current, Integrator, Stepper, VesselModel};

pub use crate::error::IdentifyError;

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
/// first-order Nomoto model over the whole window, K per radian of the rudder the model
/// holds (the command saturated at its rudder limit).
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
    // The model saturates the command at its rudder limit: the step the response
    // answers is the saturated one (a command beyond the limit would divide K by the
    // ratio of the two).
    let limit = model.rudder_limit();
    let response = StepResponse {
        time,
        yaw_rate,
        rudder: settings.rudder.clamp(-limit, limit),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A command beyond the rudder limit is saturated by the model, so the response is
    /// that of the limit and so is K: the fit divides by the rudder the model holds.
    #[test]
    fn a_command_beyond_the_rudder_limit_identifies_the_same_k_as_the_limit() {
        let model = helmsman_vessel::Mariner::new();
        let limit = model.rudder_limit();
        let at = |rudder: f64| {
            let settings = IdentificationConfig {
                rudder,
                duration: 300.0,
                dt: 0.5,
            };
            identify(&model, &settings).expect("identified")
        };
        let (held, beyond) = (at(limit), at(1.5 * limit));
        assert_eq!(held.response.yaw_rate, beyond.response.yaw_rate);
        assert_eq!(beyond.response.rudder, limit);
        let (k_held, k_beyond) = (held.fit.model.k, beyond.fit.model.k);
        assert!(
            (k_beyond - k_held).abs() <= 1e-9 * k_held.abs(),
            "K {k_beyond} at 1.5 × the limit, {k_held} at the limit"
        );
    }
}
