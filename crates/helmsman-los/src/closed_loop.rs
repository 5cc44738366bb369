//! Closed-loop simulation of a vessel under the [`LosAutopilot`], and convergence
//! figures of a run (used by the tests, the `closed_loop` example and experiments).

use crate::error::LosError;
use crate::{LosAutopilot, LosInput, PathErrors};
use helmsman_frames::body_to_ned;
use helmsman_path::Tracker;
use helmsman_vessel::{Current, Integrator, Stepper, VesselModel};

/// Settings of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopOptions {
    /// Control and RK4 time step, s (the rudder command is held over a step). Default 0.1.
    pub dt: f64,
    /// Simulated time, s (the run also stops when the tracker reports the end of the
    /// path). Default 1500.
    pub duration: f64,
    /// Ocean current. Default none.
    pub current: Current,
}

impl Default for ClosedLoopOptions {
    fn default() -> Self {
        Self {
            dt: 0.1,
            duration: 1500.0,
            current: Current::NONE,
        }
    }
}

/// One recorded time step.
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
/// The autopilot's integrator is reset first. Each step: the tracker turns position and
/// NED velocity into a path frame, [`LosAutopilot::step`] gives δ_c, the cruise input with that rudder command is held for `dt`
/// while RK4 advances the state. Returns one sample per step, including `t = 0`.
pub fn simulate(
    model: &dyn VesselModel,
    x0: &[f64],
    tracker: &mut dyn Tracker,
    autopilot: &mut LosAutopilot,
    options: &ClosedLoopOptions,
) -> Result<Vec<ClosedLoopSample>, LosError> {
    if !(options.dt.is_finite() && options.dt > 0.0 && options.duration.is_finite()) {
        return Err(LosError::InvalidParameter(format!(
            "closed loop needs dt > 0 and a finite duration, got {options:?}"
        )));
    }
    autopilot.reset();
    let mut x = x0.to_vec();
    let mut ui = model.cruise_input();
    let mut stepper = Stepper::for_model(model, Integrator::Rk4, options.dt)?;
    let steps = (options.duration / options.dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        let pose = model.pose(&x);
        let nu = model.velocity(&x);
        let frame = tracker.update([pose.north, pose.east], body_to_ned(pose.psi, [nu.u, nu.v]))?;
        let input = LosInput::from_vessel(model, &x, PathErrors::from(&frame));
        let cmd = autopilot.step(&input, options.dt)?;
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
        stepper.step(model, &mut x, &ui, &options.current)?;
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

/// Computes [`Convergence`] for a band of `band` metres. Returns `None` for an empty run.
#[must_use]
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
