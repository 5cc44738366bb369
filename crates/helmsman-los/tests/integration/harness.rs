//! Where vessels and controllers meet: the rudder-step identification of a vessel
//! model and the closed-loop simulation of a vessel under a [`LosAutopilot`] along a
//! path tracker. Used by the integration tests and (through `#[path]`) the
//! `closed_loop` example; the crate itself knows no vessel model.

#![allow(dead_code)]

use helmsman_frames::body_to_ned;
use helmsman_los::nomoto::{NomotoFit, StepResponse};
use helmsman_los::{
    IdentificationConfig, LosAutopilot, LosInput, LosVesselConfig, PathErrors, VesselParams,
};
use helmsman_path::Tracker;
use helmsman_vessel::{Current, Integrator, Stepper, VesselModel};

/// Result type of the harness (any error of the crates it joins).
pub type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// A simulated step response together with its Nomoto fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The simulated response (yaw rate from the cruise state after the rudder step).
    pub response: StepResponse,
    /// The fit over the whole window.
    pub fit: NomotoFit,
}

/// A rudder step from the vessel's cruise state (RK4 at `settings.dt` for
/// `settings.duration` s, the yaw rate recorded every step), and its Nomoto fit.
pub fn identify(
    model: &dyn VesselModel,
    settings: &IdentificationConfig,
) -> Result<Identification> {
    settings.validate()?;
    let mut x = model.cruise_state();
    let mut ui = model.cruise_input();
    model.set_rudder_command(&mut ui, settings.rudder);
    let steps = (settings.duration / settings.dt).round() as usize;
    let mut time = vec![0.0];
    let mut yaw_rate = vec![model.velocity(&x).r];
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

/// Length and rudder limits of a vessel model.
pub fn params(model: &dyn VesselModel) -> VesselParams {
    VesselParams {
        length: model.length(),
        rudder_limit: model.rudder_limit(),
        rudder_rate_limit: model.rudder_rate_limit(),
    }
}

/// The cascade of `config` for `model`, identifying K and T unless the config fixes them.
pub fn autopilot(model: &dyn VesselModel, config: &LosVesselConfig) -> Result<LosAutopilot> {
    let nomoto = match config.nomoto {
        Some(m) => m,
        None => identify(model, &config.identification)?.fit.model,
    };
    Ok(LosAutopilot::from_config(config, nomoto, &params(model))?)
}

/// Settings of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopOptions {
    /// Control interval, s (the rudder command is held over it). Default 0.1.
    pub dt: f64,
    /// RK4 steps per control interval. Default 1.
    pub substeps: usize,
    /// Simulated time, s (the run also stops when the tracker reports the end of the
    /// path). Default 1500.
    pub duration: f64,
    /// Ocean current. Default none.
    pub current: Current,
    /// Whether the cascade gets the measured sideslip β (else β = 0: LOS without
    /// sideslip compensation). Default true.
    pub measured_sideslip: bool,
    /// Whether a memoryless cascade ([`LosAutopilot::is_memoryless`]) is called
    /// through [`LosAutopilot::command`] (as the experiments' LOS policy calls it:
    /// no rate limit on the command) instead of [`LosAutopilot::step`]. Default false.
    pub memoryless_command: bool,
}

impl Default for ClosedLoopOptions {
    fn default() -> Self {
        Self {
            dt: 0.1,
            substeps: 1,
            duration: 1500.0,
            current: Current::NONE,
            measured_sideslip: true,
            memoryless_command: false,
        }
    }
}

/// One recorded control interval.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClosedLoopSample {
    /// Time, s.
    pub t: f64,
    /// North position, m.
    pub north: f64,
    /// East position, m.
    pub east: f64,
    /// Heading ψ, rad.
    pub psi: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Actual rudder angle δ, rad.
    pub rudder: f64,
    /// Rudder command δ_c issued at this sample, rad.
    pub rudder_command: f64,
    /// Cross-track error y_e, m.
    pub y_e: f64,
    /// Desired heading ψ_d, rad.
    pub psi_d: f64,
}

/// Simulates `model` from raw state `x0` under `autopilot` along the tracker's path.
///
/// The autopilot's states are reset first. Each control interval: the tracker turns
/// position and NED velocity into a path frame, [`LosAutopilot::step`] gives δ_c, and
/// the cruise input with that command is held while RK4 advances the state. One sample
/// per interval, including `t = 0`.
pub fn simulate(
    model: &dyn VesselModel,
    x0: &[f64],
    tracker: &mut dyn Tracker,
    autopilot: &mut LosAutopilot,
    options: &ClosedLoopOptions,
) -> Result<Vec<ClosedLoopSample>> {
    let sub = options.substeps.max(1);
    autopilot.reset_at(model.rudder_angle(x0));
    let mut x = x0.to_vec();
    let mut ui = model.cruise_input();
    let mut stepper = Stepper::for_model(model, Integrator::Rk4, options.dt / sub as f64)?;
    let steps = (options.duration / options.dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        let pose = model.pose(&x);
        let nu = model.velocity(&x);
        let frame = tracker.update([pose.north, pose.east], body_to_ned(pose.psi, [nu.u, nu.v]))?;
        let input = LosInput {
            psi: pose.psi,
            r: nu.r,
            beta: if options.measured_sideslip {
                model.sideslip(&x)
            } else {
                0.0
            },
            path: PathErrors::from(&frame),
        };
        let cmd = if options.memoryless_command && autopilot.is_memoryless() {
            autopilot.command(&input)?
        } else {
            autopilot.step(&input, options.dt)?
        };
        out.push(ClosedLoopSample {
            t: i as f64 * options.dt,
            north: pose.north,
            east: pose.east,
            psi: pose.psi,
            r: nu.r,
            rudder: model.rudder_angle(&x),
            rudder_command: cmd.rudder,
            y_e: frame.eps[1],
            psi_d: cmd.setpoint.psi_d,
        });
        if frame.finished || i == steps {
            break;
        }
        model.set_rudder_command(&mut ui, cmd.rudder);
        for _ in 0..sub {
            stepper.step(model, &mut x, &ui, &options.current)?;
        }
    }
    Ok(out)
}

/// Convergence figures of a run that starts off the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    /// Initial cross-track error, m.
    pub initial: f64,
    /// First time |y_e| < band, s (`None` if never).
    pub first_within: Option<f64>,
    /// Time from which |y_e| stays below the band until the end of the run, s (`None`
    /// if the last sample is outside).
    pub settled: Option<f64>,
    /// Overshoot: largest excursion past the path to the side opposite the start, m (≥ 0).
    pub overshoot: f64,
    /// Largest |y_e| after `settled`, m (0 if never settled).
    pub max_after_settled: f64,
    /// |y_e| at the last sample, m.
    pub final_abs: f64,
}

/// Computes [`Convergence`] for a band of `band` metres. `None` for an empty run.
pub fn convergence(samples: &[ClosedLoopSample], band: f64) -> Option<Convergence> {
    let first = samples.first()?;
    let last = samples.last()?;
    let side = if first.y_e >= 0.0 { 1.0 } else { -1.0 };
    let first_within = samples.iter().find(|s| s.y_e.abs() < band).map(|s| s.t);
    let settled_idx = match samples.iter().rposition(|s| s.y_e.abs() >= band) {
        None => Some(0),
        Some(i) if i + 1 < samples.len() => Some(i + 1),
        Some(_) => None,
    };
    let overshoot = samples
        .iter()
        .map(|s| -side * s.y_e)
        .fold(0.0_f64, f64::max);
    let max_after_settled = settled_idx.map_or(0.0, |i| {
        samples[i..].iter().map(|s| s.y_e.abs()).fold(0.0, f64::max)
    });
    Some(Convergence {
        initial: first.y_e,
        first_within,
        settled: settled_idx.map(|i| samples[i].t),
        overshoot,
        max_after_settled,
        final_abs: last.y_e.abs(),
    })
}

/// Share of the samples whose actual rudder is hard over (|δ| ≥ 98 % of the limit,
/// the evaluation harness's level).
pub fn hard_over_share(samples: &[ClosedLoopSample], limit: f64) -> f64 {
    let n = samples
        .iter()
        .filter(|s| s.rudder.abs() >= 0.98 * limit)
        .count();
    n as f64 / samples.len().max(1) as f64
}
