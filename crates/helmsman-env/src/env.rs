//! [`PathFollowingEnv`]: a vessel model, a path, a reward and an observation layout
//! composed from an [`EnvConfig`].

use std::fmt;

use helmsman_frames::{body_to_ned, wrap_to_pi};
use helmsman_vessel::{
    BodyVelocity, Current, Integrator, Pose, RudderActuator, Stepper, VesselError, VesselModel,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::{CurrentMode, EnvConfig, VesselKind, check_current};
use crate::info::{EpisodeOptions, StepInfo, TerminationReason};
use crate::observation::Kinematics;
use crate::residual::ResidualBase;
use crate::ssec::{Ssec, SsecConfig};
use crate::tracking::PathGeometry;
use crate::{BoxSpace, ConfigError, Env, EnvError, Step};
use helmsman_path::{PathFrame, PathTracker, Tracker};

/// Builds the vessel model of a kind with its default (cruise) parameters and MSS's
/// rudder actuator.
#[must_use]
pub fn vessel_model(kind: VesselKind) -> Box<dyn VesselModel> {
    vessel_model_with(kind, RudderActuator::Mss)
}

/// Builds the vessel model of a kind with its default (cruise) parameters and the
/// rudder actuator `actuator`.
#[must_use]
pub fn vessel_model_with(kind: VesselKind, actuator: RudderActuator) -> Box<dyn VesselModel> {
    use helmsman_vessel::{Container, Mariner, Tanker};
    match kind {
        VesselKind::Mariner => Box::new(Mariner::new().with_actuator(actuator)),
        VesselKind::Tanker => Box::new(Tanker::new().with_actuator(actuator)),
        VesselKind::Container => Box::new(Container::new().with_actuator(actuator)),
    }
}

/// One RK4 step of `h` seconds with [`Stepper`]; a non-finite result is reported as
/// [`TerminationReason::NonFiniteState`], any other model failure as
/// [`TerminationReason::VesselModel`]. On error `x` is unchanged.
fn rk4_substep(
    stepper: &mut Stepper,
    m: &dyn VesselModel,
    x: &mut [f64],
    ui: &[f64],
    c: &Current,
) -> Result<(), TerminationReason> {
    stepper.step(m, x, ui, c).map_err(substep_failure)
}

/// Why an episode ends when an integration substep fails with `e`.
pub(crate) fn substep_failure(e: VesselError) -> TerminationReason {
    match e {
        VesselError::NonFinite {
            what: "next state",
            index,
            ..
        } => TerminationReason::NonFiniteState { index },
        e => TerminationReason::VesselModel(e),
    }
}

/// The path-following environment of thesis §3.2 (see the crate docs).
pub struct PathFollowingEnv {
    config: EnvConfig,
    vessel: Box<dyn VesselModel>,
    /// Whether `vessel` is `config.vessel`'s model with `config.rudder_actuator`
    /// ([`PathFollowingEnv::new`]), so that a [`crate::BatchEnv`] may step it.
    standard_vessel: bool,
    geometry: PathGeometry,
    observation_space: BoxSpace,
    action_space: BoxSpace,
    substeps: usize,
    rk4: Stepper,
    x: Vec<f64>,
    x_prev: Vec<f64>,
    ui: Vec<f64>,
    delta_c: f64,
    rudder_sign: f64,
    dx: Vec<f64>,
    probe: Vec<f64>,
    tracker: PathTracker,
    current: Current,
    ssec: Option<Ssec>,
    reset_ssec: Option<SsecConfig>,
    max_steps: usize,
    steps: usize,
    clipped: usize,
    /// Whether the action of the step in progress was clipped.
    clipped_now: bool,
    running: bool,
    last: Option<StepInfo>,
    obs: Vec<f64>,
    residual: Option<ResidualBase>,
}

impl fmt::Debug for PathFollowingEnv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PathFollowingEnv")
            .field("vessel", &self.vessel.name())
            .field("config", &self.config)
            .field("steps", &self.steps)
            .field("running", &self.running)
            .field("residual", &self.residual)
            .finish_non_exhaustive()
    }
}

/// +1 if a positive raw rudder command turns `m` to starboard, −1 if to port.
fn probe_rudder_sign(m: &dyn VesselModel) -> Result<f64, EnvError> {
    let vessel_err = |source| EnvError::Vessel {
        model: m.name(),
        source,
    };
    let mut rk = Stepper::new(Integrator::Rk4, 0.2, m.state_dim()).map_err(vessel_err)?;
    let mut yaw = [0.0; 2];
    for (k, cmd) in [0.1, -0.1].into_iter().enumerate() {
        let (mut x, mut ui) = cruise(m)?;
        m.set_rudder_command(&mut ui, cmd * m.rudder_limit());
        for _ in 0..100 {
            rk.step(m, &mut x, &ui, &Current::NONE)
                .map_err(vessel_err)?;
        }
        yaw[k] = m.velocity(&x).r;
    }
    let d = yaw[0] - yaw[1];
    if d.is_finite() && d != 0.0 {
        Ok(d.signum())
    } else {
        Err(EnvError::RudderIneffective {
            model: m.name(),
            rudder_limit: m.rudder_limit(),
            yaw_rates: yaw,
        })
    }
}

/// The model's cruise state and input, checked against its dimensions.
fn cruise(m: &dyn VesselModel) -> Result<(Vec<f64>, Vec<f64>), EnvError> {
    let (x, ui) = (m.cruise_state(), m.cruise_input());
    if x.len() != m.state_dim() || ui.len() != m.input_dim() {
        return Err(EnvError::CruiseDimension {
            model: m.name(),
            state: x.len(),
            input: ui.len(),
            state_dim: m.state_dim(),
            input_dim: m.input_dim(),
        });
    }
    Ok((x, ui))
}

fn empty_frame() -> PathFrame {
    PathFrame {
        omega: 0.0,
        p_d: [0.0, 0.0],
        gamma_p: 0.0,
        dgamma_domega: 0.0,
        path_speed: 0.0,
        eps: [0.0, 0.0],
        eps_dot: [0.0, 0.0],
        omega_dot: 0.0,
        gamma_p_dot: 0.0,
        segment: None,
        finished: false,
    }
}

fn finite(field: &'static str, v: f64) -> Result<(), ConfigError> {
    ConfigError::check(field, v, v.is_finite(), "finite")
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

impl PathFollowingEnv {
    /// Builds the environment of a configuration with the configured vessel model.
    ///
    /// # Errors
    /// As [`PathFollowingEnv::with_model`].
    pub fn new(config: EnvConfig) -> Result<Self, EnvError> {
        let vessel = vessel_model_with(config.vessel, config.rudder_actuator);
        let mut env = Self::with_model(config, vessel)?;
        env.standard_vessel = true;
        Ok(env)
    }

    /// Parses a TOML configuration and builds the environment.
    ///
    /// # Errors
    /// As [`EnvConfig::from_toml_str`] and [`PathFollowingEnv::new`].
    pub fn from_toml_str(s: &str) -> Result<Self, EnvError> {
        Self::new(EnvConfig::from_toml_str(s)?)
    }

    /// Builds the environment around any vessel model (`config.vessel` is ignored).
    ///
    /// # Errors
    /// [`EnvError::Config`] for an invalid configuration, [`EnvError::Path`] for an
    /// invalid path, [`EnvError::RudderLimit`], [`EnvError::RudderIneffective`],
    /// [`EnvError::CruiseDimension`] or [`EnvError::Vessel`] for an unusable model.
    pub fn with_model(config: EnvConfig, vessel: Box<dyn VesselModel>) -> Result<Self, EnvError> {
        config.validate()?;
        let lim = vessel.rudder_limit();
        if !(lim.is_finite() && lim > 0.0) {
            return Err(EnvError::RudderLimit {
                model: vessel.name(),
                rudder_limit: lim,
            });
        }
        let geometry = PathGeometry::from_config(&config.path)?;
        let rudder_sign = probe_rudder_sign(vessel.as_ref())?;
        let n = vessel.state_dim();
        let (x, ui) = cruise(vessel.as_ref())?;
        let h = config.dt / config.substeps() as f64;
        let rk4 = Stepper::new(Integrator::Rk4, h, n).map_err(|source| EnvError::Vessel {
            model: vessel.name(),
            source,
        })?;
        Ok(Self {
            observation_space: config.observation.space(),
            action_space: BoxSpace {
                low: vec![-1.0],
                high: vec![1.0],
            },
            substeps: config.substeps(),
            rk4,
            x_prev: x.clone(),
            x,
            ui,
            delta_c: 0.0,
            rudder_sign,
            dx: vec![0.0; n],
            probe: vec![0.0; n],
            tracker: geometry.tracker()?,
            current: Current::NONE,
            ssec: None,
            reset_ssec: None,
            max_steps: config.max_steps,
            steps: 0,
            clipped: 0,
            clipped_now: false,
            running: false,
            last: None,
            obs: Vec::with_capacity(config.observation.dim()),
            residual: None,
            vessel,
            standard_vessel: false,
            geometry,
            config,
        })
    }

    /// The same environment with its actions taken as corrections to `base`'s (see
    /// [`crate::residual`]); replaces any base attached before.
    #[must_use]
    pub fn with_residual_base(mut self, base: ResidualBase) -> Self {
        self.running = false;
        self.residual = Some(base);
        self
    }

    /// The same environment with steady-state error compensation ([`crate::ssec`]) in
    /// every episode that [`Env::reset`] starts, so that a generic learner trains and
    /// validates with the integrator in the loop. [`PathFollowingEnv::reset_with`] still
    /// takes its options as given (its `ssec` alone decides there).
    ///
    /// Meant for learners whose episodes carry no action noise (random search scores
    /// deterministic candidates); with exploration noise the integrator would integrate
    /// the noise too.
    ///
    /// # Errors
    /// [`EnvError::Config`] for invalid SSEC parameters.
    pub fn with_reset_ssec(mut self, ssec: SsecConfig) -> Result<Self, EnvError> {
        ssec.validate()?;
        self.running = false;
        self.reset_ssec = Some(ssec);
        Ok(self)
    }

    /// The SSEC of the episodes [`Env::reset`] starts, if any
    /// ([`PathFollowingEnv::with_reset_ssec`]).
    #[must_use]
    pub fn reset_ssec(&self) -> Option<&SsecConfig> {
        self.reset_ssec.as_ref()
    }

    /// The residual base controller, if one is attached.
    #[must_use]
    pub fn residual_base(&self) -> Option<&ResidualBase> {
        self.residual.as_ref()
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The vessel model.
    #[must_use]
    pub fn vessel(&self) -> &dyn VesselModel {
        self.vessel.as_ref()
    }

    /// The path geometry.
    #[must_use]
    pub fn geometry(&self) -> &PathGeometry {
        &self.geometry
    }

    /// Rudder command δ_c (rad, the model's own sign convention) of a normalised action
    /// `a` (clipped to [−1, 1]): `a · rudder_limit`.
    #[must_use]
    pub fn rudder_command(&self, action: f64) -> f64 {
        action.clamp(-1.0, 1.0) * self.vessel.rudder_limit()
    }

    /// The normalised action that gives the rudder command `delta_c` (rad, the model's
    /// convention), clipped to [−1, 1]: `delta_c / rudder_limit`.
    #[must_use]
    pub fn action_for_rudder(&self, delta_c: f64) -> f64 {
        (delta_c / self.vessel.rudder_limit()).clamp(-1.0, 1.0)
    }

    /// Turning sense of the rudder: +1 if a positive action (raw command) turns the
    /// vessel to starboard (r > 0; Mariner, Container), −1 if to port (Tanker, as in MSS).
    /// Found once at construction by simulating ±10 % of the rudder limit for 20 s from
    /// the cruise state.
    #[must_use]
    pub fn rudder_sign(&self) -> f64 {
        self.rudder_sign
    }

    /// Whether an episode is running (reset called and not ended).
    #[must_use]
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// The info of the latest reset or step.
    #[must_use]
    pub fn last_info(&self) -> Option<&StepInfo> {
        self.last.as_ref()
    }

    /// Starts an episode from `seed` with optional fixed start, current, step budget and
    /// steady-state error compensation. Random draws (spawn, current) come from a ChaCha8
    /// generator seeded with `seed`, in a fixed order, so the same seed and options give
    /// a bitwise-identical episode.
    ///
    /// # Errors
    /// [`EnvError::Config`] for invalid options, [`EnvError::Path`] if the tracker
    /// cannot be started at the spawn, [`EnvError::InitialState`] if the initial state
    /// cannot be evaluated by the vessel model or tracked on the path.
    pub fn reset_with(
        &mut self,
        seed: u64,
        options: &EpisodeOptions,
    ) -> Result<(Vec<f64>, StepInfo), EnvError> {
        self.running = false;
        self.last = None;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Spawn (always drawn, so the current draws do not depend on `start`).
        let sp = self.config.spawn;
        let path = self.geometry.path();
        let (lo, hi) = path.range();
        let frac = uniform(&mut rng, sp.along_track[0], sp.along_track[1]);
        let offset = uniform(&mut rng, -sp.max_distance, sp.max_distance);
        let dpsi = uniform(&mut rng, -sp.heading_spread, sp.heading_spread);
        let omega = lo + frac * (hi - lo);
        let pt = path.eval(omega);
        let gamma = pt.gamma_p();
        let normal = [-gamma.sin(), gamma.cos()];
        let spawn = Pose {
            north: pt.position[0] + offset * normal[0],
            east: pt.position[1] + offset * normal[1],
            psi: wrap_to_pi(gamma + dpsi),
        };
        let c = self.config.current;
        let drawn = match c.mode {
            CurrentMode::None => Current::NONE,
            CurrentMode::Fixed => Current {
                speed: c.speed,
                direction: c.direction,
            },
            CurrentMode::Random => {
                let speed = uniform(&mut rng, c.speed_range[0], c.speed_range[1]);
                let direction = uniform(&mut rng, c.direction_range[0], c.direction_range[1]);
                Current { speed, direction }
            }
        };
        let current = options.current.unwrap_or(drawn);
        check_current(
            ("options.current.speed", "options.current.direction"),
            &current,
        )?;
        if let Some(s) = &options.ssec {
            s.validate()?;
        }
        let max_steps = options.max_steps.unwrap_or(self.config.max_steps);
        // The bound of `max_steps`, through the same check.
        crate::config::check_max_steps("options.max_steps", max_steps)?;
        self.tracker.reset();
        let pose = match options.start {
            Some(p) => {
                finite("options.start.north", p.north)?;
                finite("options.start.east", p.east)?;
                finite("options.start.psi", p.psi)?;
                p
            }
            None => {
                self.warm_start(omega)?;
                spawn
            }
        };

        let mut x = self.vessel.cruise_state();
        let nu0 = self.vessel.velocity(&x);
        let nu = options.velocity.unwrap_or(BodyVelocity {
            u: nu0.u,
            v: 0.0,
            r: 0.0,
        });
        finite("options.velocity.u", nu.u)?;
        finite("options.velocity.v", nu.v)?;
        finite("options.velocity.r", nu.r)?;
        self.vessel.set_pose_velocity(&mut x, pose, nu);
        self.x.copy_from_slice(&x);
        self.x_prev.copy_from_slice(&x);
        self.ui = self.vessel.cruise_input();
        self.delta_c = 0.0;
        self.vessel.set_rudder_command(&mut self.ui, 0.0);
        self.current = current;
        self.ssec = options.ssec.map(Ssec::new);
        self.max_steps = max_steps;
        self.steps = 0;
        self.clipped = 0;
        if let Some(r) = &mut self.residual {
            r.reset();
        }

        let (info, reason) = self.evaluate_state(0.0, false)?;
        if let Some(reason) = reason {
            return Err(EnvError::InitialState { reason });
        }
        // The bound of the spawn (`spawn.max_distance` below
        // `termination.max_cross_track`) holds for a start given here too.
        let off = info.path.eps[1];
        let inside = off.abs() < self.config.termination.max_cross_track;
        if options.start.is_some() && !inside {
            return Err(ConfigError::Conflict {
                field: "options.start",
                reason: "its cross-track distance must be below termination.max_cross_track \
                         (as spawn.max_distance), or the episode would end at its first step",
            }
            .into());
        }
        self.running = true;
        let obs = self.obs.clone();
        self.last = Some(info.clone());
        Ok((obs, info))
    }

    /// Points the tracker at the path parameter `omega` of a spawn: the projection
    /// tracker warm-starts Newton there, the waypoint tracker starts on the segment that
    /// contains `omega`.
    fn warm_start(&mut self, omega: f64) -> Result<(), EnvError> {
        Ok(self.tracker.warm_start(omega)?)
    }

    /// Computes kinematics, path frame, reward terms and the observation (into
    /// `self.obs`) for the current state. Returns the info and, if the state is outside
    /// the domain (tracking failure, model error at the new state), a reason.
    fn evaluate_state(
        &mut self,
        rudder_rate: f64,
        clipped_now: bool,
    ) -> Result<(StepInfo, Option<TerminationReason>), EnvError> {
        let m = self.vessel.as_ref();
        let mut reason = None;
        let pose = m.pose(&self.x);
        let nu = m.velocity(&self.x);
        // Body acceleration: directional derivative of ν(x) along ẋ (central difference;
        // exact for the models' linear velocity maps up to rounding).
        let acc = match m.derivatives(&self.x, &self.ui, &self.current, &mut self.dx) {
            Ok(()) => {
                let h = 1e-3;
                for i in 0..self.x.len() {
                    self.probe[i] = self.x[i] + h * self.dx[i];
                }
                let a = m.velocity(&self.probe);
                for i in 0..self.x.len() {
                    self.probe[i] = self.x[i] - h * self.dx[i];
                }
                let b = m.velocity(&self.probe);
                BodyVelocity {
                    u: (a.u - b.u) / (2.0 * h),
                    v: (a.v - b.v) / (2.0 * h),
                    r: (a.r - b.r) / (2.0 * h),
                }
            }
            Err(e) => {
                reason = Some(TerminationReason::VesselModel(e));
                BodyVelocity::default()
            }
        };
        let p_dot = body_to_ned(pose.psi, [nu.u, nu.v]);
        let path = match self.tracker.update([pose.north, pose.east], p_dot) {
            Ok(s) => s,
            Err(e) => {
                return Ok((
                    self.info_for(
                        pose,
                        nu,
                        acc,
                        self.last.as_ref().map_or_else(empty_frame, |l| l.path),
                        rudder_rate,
                        clipped_now,
                    ),
                    Some(TerminationReason::Tracking(e)),
                ));
            }
        };
        let k = Kinematics {
            y_e: path.eps[1],
            y_e_dot: path.eps_dot[1],
            psi: pose.psi,
            gamma_p: path.gamma_p,
            gamma_p_dot: path.gamma_p_dot,
            u: nu.u,
            v: nu.v,
            r: nu.r,
            u_dot: acc.u,
            v_dot: acc.v,
        };
        let ssec = match &mut self.ssec {
            Some(s) => s.update(
                path.eps[1],
                path.eps_dot[1],
                if self.steps == 0 { 0.0 } else { self.config.dt },
            ),
            None => 0.0,
        };
        self.config.observation.write(&k, ssec, &mut self.obs);
        let info = self.info_for(pose, nu, acc, path, rudder_rate, clipped_now);
        Ok((info, reason))
    }

    fn info_for(
        &self,
        pose: Pose,
        velocity: BodyVelocity,
        acceleration: BodyVelocity,
        path: PathFrame,
        rudder_rate: f64,
        action_clipped: bool,
    ) -> StepInfo {
        let m = self.vessel.as_ref();
        let k = Kinematics {
            psi: pose.psi,
            gamma_p: path.gamma_p,
            gamma_p_dot: path.gamma_p_dot,
            u: velocity.u,
            v: velocity.v,
            r: velocity.r,
            u_dot: acceleration.u,
            v_dot: acceleration.v,
            ..Kinematics::default()
        };
        let a = k.angles();
        let reward_path = self.config.reward.path_term(path.eps[1], a.psi_tilde);
        let reward_penalty = self.config.reward.rudder_penalty(rudder_rate);
        StepInfo {
            step: self.steps,
            time: self.steps as f64 * self.config.dt,
            state: self.x.clone(),
            pose,
            velocity,
            acceleration,
            speed: velocity.u.hypot(velocity.v),
            course: a.chi,
            course_rate: a.chi_dot,
            heading_error: a.psi_tilde,
            course_error: a.chi_tilde,
            rudder_angle: m.rudder_angle(&self.x),
            rudder_command: self.delta_c,
            rudder_rate,
            rudder_limit: m.rudder_limit(),
            rudder_sign: self.rudder_sign,
            shaft_speed: m.shaft_speed(&self.x),
            path,
            current: self.current,
            ssec_estimate: self.ssec.map_or(0.0, |s| s.estimate()),
            reward_path,
            reward_penalty,
            action_clipped,
            clipped_actions: self.clipped,
            termination: None,
        }
    }
}

impl PathFollowingEnv {
    /// The first phase of a step: checks the action, composes it with a residual base,
    /// sets the rudder command and keeps the state before the step.
    pub(crate) fn begin_step(&mut self, action: &[f64]) -> Result<(), EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        if action.len() != 1 {
            return Err(EnvError::ActionDimension {
                got: action.len(),
                expected: 1,
            });
        }
        let a = action[0];
        if !a.is_finite() {
            return Err(EnvError::NonFiniteAction { index: 0, value: a });
        }
        let clipped_now = !(-1.0..=1.0).contains(&a);
        self.clipped_now = clipped_now;
        if clipped_now {
            self.clipped += 1;
        }
        let a = match (&mut self.residual, &self.last) {
            (Some(r), Some(info)) => r.compose(a, &self.obs, info)?,
            _ => a,
        };
        let delta_c = self.rudder_command(a);
        self.vessel.set_rudder_command(&mut self.ui, delta_c);
        self.delta_c = delta_c;
        self.x_prev.copy_from_slice(&self.x);
        Ok(())
    }

    /// The second phase: the vessel's substeps over one step; the reason the episode
    /// ends if one fails.
    fn integrate(&mut self) -> Option<TerminationReason> {
        let mut reason = None;
        for _ in 0..self.substeps {
            if let Err(r) = rk4_substep(
                &mut self.rk4,
                self.vessel.as_ref(),
                &mut self.x,
                &self.ui,
                &self.current,
            ) {
                reason = Some(r);
                break;
            }
        }
        reason
    }

    /// The last phase, after the substeps (failed with `reason`, if any): tracking,
    /// observation, reward and the episode's end.
    pub(crate) fn finish_step(
        &mut self,
        reason: Option<TerminationReason>,
    ) -> Result<Step<StepInfo>, EnvError> {
        if reason.is_some() {
            // Keep the last finite state: the episode ends on it.
            self.x.copy_from_slice(&self.x_prev);
        }
        self.steps += 1;
        let m = self.vessel.as_ref();
        let rudder_rate = if reason.is_some() {
            0.0
        } else {
            (m.rudder_angle(&self.x) - m.rudder_angle(&self.x_prev)) / self.config.dt
        };
        let (mut info, state_reason) = self.evaluate_state(rudder_rate, self.clipped_now)?;
        let reason = reason.or(state_reason);
        let t = self.config.termination;
        let reason = reason.or_else(|| {
            if info.path.eps[1].abs() > t.max_cross_track {
                Some(TerminationReason::OffPath {
                    y_e: info.path.eps[1],
                })
            } else if info.speed < t.min_speed {
                Some(TerminationReason::SpeedCollapse { speed: info.speed })
            } else if t.end_of_path && info.path.finished {
                Some(TerminationReason::EndOfPath)
            } else {
                None
            }
        });
        let fatal = matches!(
            reason,
            Some(
                TerminationReason::VesselModel(_)
                    | TerminationReason::NonFiniteState { .. }
                    | TerminationReason::Tracking(_)
            )
        );
        let mut reward = info.reward_path + info.reward_penalty;
        if fatal || !reward.is_finite() {
            reward = 0.0;
        }
        let mut observation = self.obs.clone();
        if fatal || observation.iter().any(|v| !v.is_finite()) {
            // Never hand a NaN on: fall back to the previous observation.
            if let Some(prev) = &self.last {
                observation = self.config.observation.observe(
                    &Kinematics {
                        y_e: prev.path.eps[1],
                        y_e_dot: prev.path.eps_dot[1],
                        psi: prev.pose.psi,
                        gamma_p: prev.path.gamma_p,
                        gamma_p_dot: prev.path.gamma_p_dot,
                        u: prev.velocity.u,
                        v: prev.velocity.v,
                        r: prev.velocity.r,
                        u_dot: prev.acceleration.u,
                        v_dot: prev.acceleration.v,
                    },
                    prev.ssec_estimate,
                );
            }
        }
        let terminated = reason.is_some();
        let truncated = !terminated && self.steps >= self.max_steps;
        info.termination = if truncated {
            Some(TerminationReason::TimeLimit)
        } else {
            reason
        };
        if terminated || truncated {
            self.running = false;
        }
        self.last = Some(info.clone());
        Ok(Step {
            observation,
            reward,
            terminated,
            truncated,
            info,
        })
    }

    /// The batched path's view of a step in progress: the state (to overwrite with the
    /// state after the substeps), the input and the current held over it.
    pub(crate) fn vessel_io(&mut self) -> (&mut [f64], &[f64], Current) {
        (&mut self.x, &self.ui, self.current)
    }

    /// Whether the vessel is the configuration's own model (built by
    /// [`PathFollowingEnv::new`]).
    pub(crate) fn standard_vessel(&self) -> bool {
        self.standard_vessel
    }

    /// The number of integration substeps per step.
    pub(crate) fn substeps(&self) -> usize {
        self.substeps
    }
}

impl Env for PathFollowingEnv {
    type Info = StepInfo;

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    /// An episode with the default options, with the SSEC of
    /// [`PathFollowingEnv::with_reset_ssec`] when one is set.
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, StepInfo), EnvError> {
        let options = EpisodeOptions {
            ssec: self.reset_ssec,
            ..EpisodeOptions::default()
        };
        self.reset_with(seed, &options)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<StepInfo>, EnvError> {
        self.begin_step(action)?;
        let reason = self.integrate();
        self.finish_step(reason)
    }
}
