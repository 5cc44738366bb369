//! Standard maneuvers: rudder step, zig-zag δ/ψ and turning circle.
//!
//! Each maneuver starts from [`ManeuverOptions::initial_state`] (default: the model's
//! cruise state) with the input [`ManeuverOptions::input`] (default: the cruise input),
//! and sets only the rudder-command component of the input, to the value given — the
//! value MSS's model receives (so a positive command turns the Mariner and the container
//! ship to starboard and the tanker to port). The rudder is executed at t = 0.
//!
//! The output is a [`Trajectory`]: one [`Record`] every [`ManeuverOptions::sample`]
//! seconds, the first at t = 0 holding x(0); [`Trajectory::write_csv`] writes it with
//! columns `t`, the raw state with MSS's names, and `U`.
//!
//! ```
//! use helmsman_vessel::maneuver::{turning_circle, ManeuverOptions};
//! use helmsman_vessel::{Mariner, VesselModel};
//!
//! let ship = Mariner::new();
//! let opts = ManeuverOptions { duration: 400.0, ..ManeuverOptions::default() };
//! let tc = turning_circle(&ship, 20f64.to_radians(), &opts).unwrap();
//! let d = tc.tactical_diameter.expect("heading changed by 180 deg");
//! assert!(d > 3.0 * ship.length() && d < 8.0 * ship.length());
//! ```

use std::io::Write;

use crate::common::{check_len, sign};
use crate::{Current, Integrator, Stepper, VesselError, VesselModel};

/// Options shared by the maneuvers.
#[derive(Debug, Clone, PartialEq)]
pub struct ManeuverOptions {
    /// Simulated time, s (default 600).
    pub duration: f64,
    /// Integration step, s (default 0.1).
    pub dt: f64,
    /// Integration scheme (default RK4).
    pub integrator: Integrator,
    /// Output sampling interval, s (default 1); a positive multiple of `dt`.
    pub sample: f64,
    /// Ocean current (default none).
    pub current: Current,
    /// Initial raw state (default `None`: the model's cruise state).
    pub initial_state: Option<Vec<f64>>,
    /// Raw input whose rudder component the maneuver drives (default `None`: the
    /// model's cruise input, e.g. 80 rpm and 200 m depth for the tanker).
    pub input: Option<Vec<f64>>,
}

impl Default for ManeuverOptions {
    fn default() -> Self {
        Self {
            duration: 600.0,
            dt: 0.1,
            integrator: Integrator::Rk4,
            sample: 1.0,
            current: Current::NONE,
            initial_state: None,
            input: None,
        }
    }
}

/// One output sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time, s.
    pub t: f64,
    /// Raw state in MSS order and units.
    pub x: Vec<f64>,
    /// Speed over ground U, m/s.
    pub speed: f64,
    /// Rudder command held from `t` to the next integration step, rad (raw input value).
    pub rudder_command: f64,
}

/// A sampled maneuver.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Model name.
    pub model: &'static str,
    /// MSS names of the state components.
    pub state_names: &'static [&'static str],
    /// Samples, the first at t = 0.
    pub records: Vec<Record>,
}

impl Trajectory {
    /// The CSV header: `t`, the state names, `U`.
    #[must_use]
    pub fn csv_header(&self) -> String {
        let mut h = String::from("t");
        for n in self.state_names {
            h.push(',');
            h.push_str(n);
        }
        h.push_str(",U");
        h
    }

    /// Writes the header and one row per record (shortest round-trip decimal numbers;
    /// time rounded to the nanosecond).
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", self.csv_header())?;
        for r in &self.records {
            write!(w, "{}", (r.t * 1e9).round() / 1e9)?;
            for v in &r.x {
                write!(w, ",{v}")?;
            }
            writeln!(w, ",{}", r.speed)?;
        }
        w.flush()
    }

    /// The time series of the state component `name` (MSS name), `t`, `U` or
    /// `delta_c` (the rudder command); `None` for an unknown name.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let pick: Box<dyn Fn(&Record) -> f64> = match name {
            "t" => Box::new(|r| r.t),
            "U" => Box::new(|r| r.speed),
            "delta_c" => Box::new(|r| r.rudder_command),
            _ => {
                let i = self.state_names.iter().position(|n| *n == name)?;
                Box::new(move |r| r.x[i])
            }
        };
        Some(self.records.iter().map(pick).collect())
    }
}

/// Result of a zig-zag maneuver.
#[derive(Debug, Clone, PartialEq)]
pub struct ZigZag {
    /// The sampled motion.
    pub trajectory: Trajectory,
    /// Sign of the yaw rate a positive rudder command produces (+1 or −1).
    pub turn_sign: f64,
    /// Times at which the rudder command was reversed, s.
    pub switch_times: Vec<f64>,
    /// Overshoot angles, rad: for each completed half-cycle, how far the heading
    /// deviation went beyond the switching angle after the reversal (the extreme over
    /// the integration steps).
    pub overshoots: Vec<f64>,
}

/// Result of a turning-circle maneuver. Distances are measured from the position at
/// rudder execute (t = 0) in the frame of the initial heading, positive towards the
/// turn, over the ground (with a current the circle drifts with the water); `None`
/// where the heading change was not reached within the duration.
#[derive(Debug, Clone, PartialEq)]
pub struct TurningCircle {
    /// The sampled motion.
    pub trajectory: Trajectory,
    /// Sign of the yaw rate a positive rudder command produces (+1 or −1).
    pub turn_sign: f64,
    /// Advance: distance along the initial heading when the heading has changed by 90°, m.
    pub advance: Option<f64>,
    /// Transfer: lateral distance when the heading has changed by 90°, m.
    pub transfer: Option<f64>,
    /// Tactical diameter: lateral distance when the heading has changed by 180°, m.
    pub tactical_diameter: Option<f64>,
    /// Turning radius U/|r| at the end of the run, m (the steady radius once settled).
    pub final_radius: f64,
}

/// What a maneuver does at each integration step.
trait Pilot {
    /// The rudder command for the step starting at `t` from state `x`.
    fn command(&mut self, t: f64, x: &[f64]) -> f64;
    /// Called after each step with the new time and state.
    fn observe(&mut self, _t: f64, _x: &[f64]) {}
}

/// Number of whole steps of `dt` in `span` (tolerating rounding in the quotient).
fn steps_in(span: f64, dt: f64) -> usize {
    let q = span / dt;
    let r = q.round();
    let k = if (q - r).abs() <= 1e-9 * r.max(1.0) {
        r
    } else {
        q.ceil()
    };
    // `k` is finite, ≥ 0 and checked against a bound by the caller.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    {
        k as usize
    }
}

/// Largest RK4 step of a maneuver, s (`maneuver zigzag --vessel container --dt 1`
/// still agrees with `--dt 0.1` to a tenth of a degree of overshoot).
const MAX_DT_RK4: f64 = 1.0;
/// Largest Euler step, s (the container ship's roll diverges with Euler at 1 s, not at
/// 0.5 s).
const MAX_DT_EULER: f64 = 0.5;
/// Most output rows of a maneuver.
const MAX_ROWS: f64 = 1.0e6;

fn validate(opts: &ManeuverOptions) -> Result<(usize, usize), VesselError> {
    let bad = |name, value, allowed| {
        Err(VesselError::OutOfRange {
            name,
            value,
            allowed,
        })
    };
    let (max_dt, allowed) = match opts.integrator {
        Integrator::Rk4 => (
            MAX_DT_RK4,
            "in (0, 1] s with rk4 (larger steps are unstable)",
        ),
        Integrator::Euler => (
            MAX_DT_EULER,
            "in (0, 0.5] s with euler (larger steps are unstable for the container ship's roll)",
        ),
    };
    if !(opts.dt.is_finite() && opts.dt > 0.0 && opts.dt <= max_dt) {
        return bad("maneuver dt", opts.dt, allowed);
    }
    if !(opts.duration.is_finite() && opts.duration >= 0.0) {
        return bad("maneuver duration", opts.duration, "finite and >= 0 s");
    }
    if !(opts.sample.is_finite() && opts.sample > 0.0) {
        return bad("maneuver sample", opts.sample, "finite and > 0 s");
    }
    if opts.duration / opts.dt > 1e8 {
        return bad(
            "maneuver duration / dt",
            opts.duration / opts.dt,
            "<= 1e8 steps",
        );
    }
    if opts.duration / opts.sample > MAX_ROWS {
        return bad(
            "maneuver duration / sample",
            opts.duration / opts.sample,
            "<= 1e6 output rows",
        );
    }
    let stride = steps_in(opts.sample, opts.dt);
    #[allow(clippy::cast_precision_loss)]
    let back = stride as f64 * opts.dt;
    if stride == 0 || (back - opts.sample).abs() > 1e-9 * opts.sample {
        return bad(
            "maneuver sample",
            opts.sample,
            "a positive whole multiple of dt",
        );
    }
    Ok((steps_in(opts.duration, opts.dt), stride))
}

fn initial<M: VesselModel + ?Sized>(
    model: &M,
    opts: &ManeuverOptions,
) -> Result<(Vec<f64>, Vec<f64>), VesselError> {
    let x = opts
        .initial_state
        .clone()
        .unwrap_or_else(|| model.cruise_state());
    let ui = opts.input.clone().unwrap_or_else(|| model.cruise_input());
    check_len("initial state", x.len(), model.state_dim())?;
    check_len("input", ui.len(), model.input_dim())?;
    Ok((x, ui))
}

fn simulate<M: VesselModel + ?Sized>(
    model: &M,
    opts: &ManeuverOptions,
    pilot: &mut dyn Pilot,
) -> Result<Trajectory, VesselError> {
    let (steps, stride) = validate(opts)?;
    let (mut x, mut ui) = initial(model, opts)?;
    let mut stepper = Stepper::for_model(model, opts.integrator, opts.dt)?;
    let mut records = Vec::with_capacity(steps / stride + 1);
    let cmd = pilot.command(0.0, &x);
    // Validate the initial point (domain, finiteness) before recording it.
    let mut dx = vec![0.0; model.state_dim()];
    model.set_rudder_command(&mut ui, cmd);
    model.derivatives(&x, &ui, &opts.current, &mut dx)?;
    records.push(Record {
        t: 0.0,
        x: x.clone(),
        speed: model.speed(&x),
        rudder_command: cmd,
    });
    for k in 0..steps {
        #[allow(clippy::cast_precision_loss)]
        let t = k as f64 * opts.dt;
        let cmd = pilot.command(t, &x);
        model.set_rudder_command(&mut ui, cmd);
        if let Err(cause) = stepper.step(model, &mut x, &ui, &opts.current) {
            // The stepper leaves the state of time t as it was.
            return Err(diverged(model, t, &x, cmd, cause, records));
        }
        #[allow(clippy::cast_precision_loss)]
        let t1 = (k + 1) as f64 * opts.dt;
        if let Err(cause) = plausible(model, &x) {
            return Err(diverged(model, t1, &x, cmd, cause, records));
        }
        pilot.observe(t1, &x);
        if (k + 1) % stride == 0 {
            let next = pilot.command(t1, &x);
            records.push(Record {
                t: t1,
                x: x.clone(),
                speed: model.speed(&x),
                rudder_command: next,
            });
        }
    }
    Ok(Trajectory {
        model: model.name(),
        state_names: model.state_names(),
        records,
    })
}

/// A state rolled beyond [`crate::CAPSIZE_ROLL`] has capsized; one whose speed over
/// ground no vessel reaches has diverged.
fn plausible<M: VesselModel + ?Sized>(model: &M, x: &[f64]) -> Result<(), VesselError> {
    let roll = model.state_layout().roll.map(|r| x[r.phi]);
    if let Some(phi) = roll.filter(|phi| phi.abs() > crate::CAPSIZE_ROLL) {
        return Err(VesselError::OutOfRange {
            name: "roll angle φ",
            value: phi,
            allowed: "within ±π/2 rad (beyond it the vessel lies on its side: capsized)",
        });
    }
    let speed = model.speed(x);
    if speed <= crate::MAX_PLAUSIBLE_SPEED {
        Ok(())
    } else {
        Err(VesselError::OutOfRange {
            name: "speed over ground U",
            value: speed,
            allowed: "<= 100 m/s for any modelled vessel",
        })
    }
}

/// The divergence of a maneuver at time `t`, whose last finite state `x` ends the
/// trajectory so far.
fn diverged<M: VesselModel + ?Sized>(
    model: &M,
    t: f64,
    x: &[f64],
    cmd: f64,
    cause: VesselError,
    mut records: Vec<Record>,
) -> VesselError {
    if records.last().is_none_or(|r| r.t < t) {
        records.push(Record {
            t,
            x: x.to_vec(),
            speed: model.speed(x),
            rudder_command: cmd,
        });
    }
    VesselError::Diverged(Box::new(crate::Divergence {
        model: model.name(),
        time: t,
        roll: model.state_layout().roll.map(|r| x[r.phi]),
        cause,
        trajectory: Trajectory {
            model: model.name(),
            state_names: model.state_names(),
            records,
        },
    }))
}

/// Holds a constant rudder command.
struct Constant(f64);

impl Pilot for Constant {
    fn command(&mut self, _t: f64, _x: &[f64]) -> f64 {
        self.0
    }
}

/// Sign (+1 or −1) of the yaw rate that a positive rudder command produces for `model`
/// from its cruise state and input.
///
/// Found by simulation: 30 s with half the rudder limit against 30 s with zero rudder
/// (the difference removes the tanker's and Mariner's turning at zero rudder).
pub fn turn_direction<M: VesselModel + ?Sized>(model: &M) -> Result<f64, VesselError> {
    turn_direction_from(model, &ManeuverOptions::default())
}

fn turn_direction_from<M: VesselModel + ?Sized>(
    model: &M,
    opts: &ManeuverOptions,
) -> Result<f64, VesselError> {
    let probe = ManeuverOptions {
        duration: 30.0,
        dt: 0.1,
        integrator: Integrator::Rk4,
        sample: 30.0,
        current: Current::NONE,
        ..opts.clone()
    };
    let heading = |cmd: f64| -> Result<f64, VesselError> {
        let tr = simulate(model, &probe, &mut Constant(cmd))?;
        let last = tr.records.last().map_or(0.0, |r| model.pose(&r.x).psi);
        Ok(last)
    };
    let d = heading(0.5 * model.rudder_limit())? - heading(0.0)?;
    let s = sign(d);
    if s == 0.0 {
        return Err(VesselError::RudderIneffective {
            model: model.name(),
            command: 0.5 * model.rudder_limit(),
        });
    }
    Ok(s)
}

/// Rudder step: the command `rudder` (rad, the model's raw input value) from t = 0.
pub fn rudder_step<M: VesselModel + ?Sized>(
    model: &M,
    rudder: f64,
    opts: &ManeuverOptions,
) -> Result<Trajectory, VesselError> {
    check_command(rudder)?;
    simulate(model, opts, &mut Constant(rudder))
}

fn check_command(rudder: f64) -> Result<(), VesselError> {
    if rudder.is_finite() {
        Ok(())
    } else {
        Err(VesselError::NonFinite {
            what: "rudder command",
            index: 0,
            value: rudder,
        })
    }
}

struct ZigZagPilot {
    rudder: f64,
    switch: f64,
    /// +1: turning the way the first command turns.
    dir: f64,
    psi0: f64,
    phase: f64,
    switch_times: Vec<f64>,
    overshoots: Vec<f64>,
    /// Largest of −phase·e since the last reversal.
    peak: f64,
    psi_index: usize,
}

impl ZigZagPilot {
    fn deviation(&self, x: &[f64]) -> f64 {
        self.dir * (x[self.psi_index] - self.psi0)
    }
}

impl Pilot for ZigZagPilot {
    fn command(&mut self, t: f64, x: &[f64]) -> f64 {
        let e = self.deviation(x);
        let reverse =
            (self.phase > 0.0 && e >= self.switch) || (self.phase < 0.0 && e <= -self.switch);
        if reverse {
            if !self.switch_times.is_empty() {
                self.overshoots.push(self.peak - self.switch);
            }
            self.phase = -self.phase;
            self.switch_times.push(t);
            self.peak = -self.phase * e;
        }
        self.phase * self.rudder
    }
    fn observe(&mut self, _t: f64, x: &[f64]) {
        if !self.switch_times.is_empty() {
            self.peak = self.peak.max(-self.phase * self.deviation(x));
        }
    }
}

/// Zig-zag δ/ψ: command `rudder` (rad, raw input value, ≠ 0), reversed each time the
/// heading deviation from the initial heading reaches `heading` (rad, > 0) in the
/// direction of the turn.
///
/// The switching condition is checked at every integration step, before the step. The
/// direction of the turn is the sign of the yaw rate that a positive command produces
/// for this vessel ([`turn_direction`]), times the sign of `rudder`: the tanker turns to
/// port on a positive command, the Mariner and the container ship to starboard.
pub fn zigzag<M: VesselModel + ?Sized>(
    model: &M,
    rudder: f64,
    heading: f64,
    opts: &ManeuverOptions,
) -> Result<ZigZag, VesselError> {
    check_command(rudder)?;
    if rudder == 0.0 {
        return Err(VesselError::OutOfRange {
            name: "zig-zag rudder command",
            value: rudder,
            allowed: "non-zero rad",
        });
    }
    if !(heading.is_finite() && heading > 0.0) {
        return Err(VesselError::OutOfRange {
            name: "zig-zag switching heading",
            value: heading,
            allowed: "finite and > 0 rad",
        });
    }
    validate(opts)?;
    let (x0, _) = initial(model, opts)?;
    let turn_sign = turn_direction_from(model, opts)?;
    let psi_index = psi_index(model);
    let mut pilot = ZigZagPilot {
        rudder,
        switch: heading,
        dir: turn_sign * sign(rudder),
        psi0: x0[psi_index],
        phase: 1.0,
        switch_times: Vec::new(),
        overshoots: Vec::new(),
        peak: f64::NEG_INFINITY,
        psi_index,
    };
    let trajectory = simulate(model, opts, &mut pilot)?;
    // A last half-cycle whose extreme has been passed.
    if let Some(last) = trajectory.records.last() {
        if !pilot.switch_times.is_empty() && -pilot.phase * pilot.deviation(&last.x) < pilot.peak {
            pilot.overshoots.push(pilot.peak - pilot.switch);
        }
    }
    Ok(ZigZag {
        trajectory,
        turn_sign,
        switch_times: pilot.switch_times,
        overshoots: pilot.overshoots,
    })
}

/// Index of ψ in the raw state (named `psi` in every model).
fn psi_index<M: VesselModel + ?Sized>(model: &M) -> usize {
    model
        .state_names()
        .iter()
        .position(|n| *n == "psi")
        .unwrap_or(5)
}

struct CirclePilot<'a, M: ?Sized> {
    model: &'a M,
    rudder: f64,
    dir: f64,
    origin: [f64; 3],
    prev: Option<[f64; 3]>,
    advance: Option<f64>,
    transfer: Option<f64>,
    tactical: Option<f64>,
}

impl<M: VesselModel + ?Sized> CirclePilot<'_, M> {
    /// (heading change towards the turn, advance, transfer) of state `x`.
    fn measure(&self, x: &[f64]) -> [f64; 3] {
        let p = self.model.pose(x);
        let (s0, c0) = self.origin[2].sin_cos();
        let (dn, de) = (p.north - self.origin[0], p.east - self.origin[1]);
        [
            self.dir * (p.psi - self.origin[2]),
            dn * c0 + de * s0,
            self.dir * (-dn * s0 + de * c0),
        ]
    }
}

impl<M: VesselModel + ?Sized> Pilot for CirclePilot<'_, M> {
    fn command(&mut self, _t: f64, _x: &[f64]) -> f64 {
        self.rudder
    }
    fn observe(&mut self, _t: f64, x: &[f64]) {
        let cur = self.measure(x);
        if let Some(prev) = self.prev {
            let cross = |level: f64| -> Option<[f64; 2]> {
                (prev[0] < level && cur[0] >= level).then(|| {
                    let f = (level - prev[0]) / (cur[0] - prev[0]);
                    [
                        prev[1] + f * (cur[1] - prev[1]),
                        prev[2] + f * (cur[2] - prev[2]),
                    ]
                })
            };
            if self.advance.is_none() {
                if let Some([a, tr]) = cross(std::f64::consts::FRAC_PI_2) {
                    self.advance = Some(a);
                    self.transfer = Some(tr);
                }
            }
            if self.tactical.is_none() {
                if let Some([_, tr]) = cross(std::f64::consts::PI) {
                    self.tactical = Some(tr);
                }
            }
        }
        self.prev = Some(cur);
    }
}

/// Turning circle: the command `rudder` (rad, raw input value, ≠ 0) held from t = 0;
/// reports advance and transfer at 90° heading change and the tactical diameter
/// (transfer at 180°), interpolated linearly between integration steps.
pub fn turning_circle<M: VesselModel + ?Sized>(
    model: &M,
    rudder: f64,
    opts: &ManeuverOptions,
) -> Result<TurningCircle, VesselError> {
    check_command(rudder)?;
    if rudder == 0.0 {
        return Err(VesselError::OutOfRange {
            name: "turning-circle rudder command",
            value: rudder,
            allowed: "non-zero rad",
        });
    }
    validate(opts)?;
    let (x0, _) = initial(model, opts)?;
    let turn_sign = turn_direction_from(model, opts)?;
    let p0 = model.pose(&x0);
    let mut pilot = CirclePilot {
        model,
        rudder,
        dir: turn_sign * sign(rudder),
        origin: [p0.north, p0.east, p0.psi],
        prev: None,
        advance: None,
        transfer: None,
        tactical: None,
    };
    pilot.prev = Some(pilot.measure(&x0));
    let trajectory = simulate(model, opts, &mut pilot)?;
    let final_radius = trajectory.records.last().map_or(f64::INFINITY, |r| {
        let nu = model.velocity(&r.x);
        r.speed / nu.r.abs()
    });
    Ok(TurningCircle {
        trajectory,
        turn_sign,
        advance: pilot.advance,
        transfer: pilot.transfer,
        tactical_diameter: pilot.tactical,
        final_radius,
    })
}
