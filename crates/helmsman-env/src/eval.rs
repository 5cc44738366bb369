//! The evaluation harness: one fixed episode per scenario, a trajectory for plots and the
//! thesis's metrics, identical for every controller behind [`Policy`].

use helmsman_vessel::{Current, Pose};
use serde::{Deserialize, Serialize};

use crate::env::PathFollowingEnv;
use crate::info::{EpisodeOptions, StepInfo, TerminationReason};
use crate::reward::gaussian_reward;
use crate::ssec::SsecConfig;
use crate::{BatchEnv, ConfigError, Env, EnvConfig, EnvError, Policy, Step};

/// A fixed start pose (TOML inline table `{ north, east, psi }`), m, m, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartPose {
    /// North position, m (default 0).
    pub north: f64,
    /// East position, m (default 0).
    pub east: f64,
    /// Heading ψ, rad (default 0: due north).
    pub psi: f64,
}

/// One evaluation episode (TOML table, e.g. `[scenario]` of an experiment file).
///
/// Default: start at the NED origin heading north (ψ = 0) at the vessel's cruise state —
/// 355 m from the first Table 2 segment (710 m on the ×2 path) and 126° off its direction,
/// so every controller must first converge — no current, a 6000 s limit, no SSEC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalScenario {
    /// Start pose (default origin, heading north).
    pub start: StartPose,
    /// Ocean current: speed m/s and direction the water flows towards, rad clockwise from
    /// north, as [`helmsman_vessel::Current`] (default none). The thesis's "0.9 m/s at 45°"
    /// is `{ speed = 0.9, direction = 0.7853981633974483 }` (towards north-east).
    pub current: Current,
    /// Time limit, s, at most 1 000 000 (default 6000); the episode also ends at the end
    /// of the path.
    pub time_limit: f64,
    /// Steady-state error compensation (default off).
    pub ssec: Option<SsecConfig>,
    /// Band for the settling time: the time after which |y_e| stays ≤ band, m (default 10).
    pub settle_band: f64,
    /// σ of the cumulative Gaussian reward metric (Tables 4/5), m (default 10).
    pub metric_sigma: f64,
    /// Seed passed to `reset` (default 0; the fixed start makes it irrelevant unless the
    /// environment draws a random current).
    pub seed: u64,
}

impl Default for EvalScenario {
    fn default() -> Self {
        Self {
            start: StartPose::default(),
            current: Current::NONE,
            time_limit: 6000.0,
            ssec: None,
            settle_band: 10.0,
            metric_sigma: 10.0,
            seed: 0,
        }
    }
}

impl EvalScenario {
    /// The default scenario with a current of `speed` m/s flowing towards `direction` rad.
    #[must_use]
    pub fn with_current(speed: f64, direction: f64) -> Self {
        Self {
            current: Current { speed, direction },
            ..Self::default()
        }
    }

    /// Parses a TOML document (the keys of [`EvalScenario`]) and validates it.
    ///
    /// # Errors
    /// [`EnvError::Parse`] for a syntax error, an unknown key or a wrong type,
    /// [`EnvError::Config`] for an invalid value.
    pub fn from_toml_str(s: &str) -> Result<Self, EnvError> {
        let c: Self = toml::from_str(s).map_err(|source| EnvError::Parse {
            what: "scenario",
            source,
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`EnvError::Config`] naming the invalid field.
    pub fn validate(&self) -> Result<(), EnvError> {
        let s = &self.start;
        for (field, v) in [
            ("scenario.start.north", s.north),
            ("scenario.start.east", s.east),
            ("scenario.start.psi", s.psi),
        ] {
            ConfigError::check(field, v, v.is_finite(), "finite")?;
        }
        let keys = ("scenario.current.speed", "scenario.current.direction");
        crate::config::check_current(keys, &self.current)?;
        ConfigError::positive("scenario.time_limit", self.time_limit)?;
        ConfigError::check(
            "scenario.time_limit",
            self.time_limit,
            self.time_limit <= MAX_TIME_LIMIT,
            "at most 1 000 000 s (the trajectory keeps every step)",
        )?;
        ConfigError::positive("scenario.settle_band", self.settle_band)?;
        ConfigError::positive("scenario.metric_sigma", self.metric_sigma)?;
        if let Some(c) = &self.ssec {
            c.validate()?;
        }
        Ok(())
    }
}

/// Longest evaluation episode (`scenario.time_limit`), s: the trajectory keeps every step.
pub const MAX_TIME_LIMIT: f64 = 1.0e6;

/// One row of an evaluation trajectory (SI units, radians). Serialises to a flat record
/// (CSV-friendly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Time, s.
    pub t: f64,
    /// North position x, m.
    pub x: f64,
    /// East position y, m.
    pub y: f64,
    /// Heading ψ, rad.
    pub psi: f64,
    /// Surge speed u, m/s.
    pub u: f64,
    /// Sway speed v, m/s.
    pub v: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Speed over ground, m/s.
    pub speed: f64,
    /// Course over ground χ, rad.
    pub chi: f64,
    /// Along-track error x_e, m.
    pub x_e: f64,
    /// Cross-track error y_e, m.
    pub y_e: f64,
    /// Cross-track rate ẏ_e, m/s.
    pub y_e_dot: f64,
    /// Path angle γ_p, rad.
    pub gamma_p: f64,
    /// Path parameter ω.
    pub omega: f64,
    /// Heading error ψ̃, rad.
    pub psi_tilde: f64,
    /// Course error χ̃, rad.
    pub chi_tilde: f64,
    /// Rudder angle δ, rad.
    pub delta: f64,
    /// Commanded rudder δ_c, rad.
    pub delta_c: f64,
    /// Mean rudder rate over the step, rad/s.
    pub delta_dot: f64,
    /// Shaft speed, rpm (NaN for the Mariner, which has none).
    pub n: f64,
    /// SSEC estimate ê, m.
    pub ssec: f64,
    /// Environment reward of the step (0 for the initial row).
    pub reward: f64,
    /// Gaussian metric reward of the step (0 for the initial row).
    pub gaussian: f64,
}

impl TrajectorySample {
    fn from_info(info: &StepInfo, reward: f64, gaussian: f64) -> Self {
        Self {
            t: info.time,
            x: info.pose.north,
            y: info.pose.east,
            psi: info.pose.psi,
            u: info.velocity.u,
            v: info.velocity.v,
            r: info.velocity.r,
            speed: info.speed,
            chi: info.course,
            x_e: info.path.eps[0],
            y_e: info.path.eps[1],
            y_e_dot: info.path.eps_dot[1],
            gamma_p: info.path.gamma_p,
            omega: info.path.omega,
            psi_tilde: info.heading_error,
            chi_tilde: info.course_error,
            delta: info.rudder_angle,
            delta_c: info.rudder_command,
            delta_dot: info.rudder_rate,
            n: info.shaft_speed.unwrap_or(f64::NAN),
            ssec: info.ssec_estimate,
            reward,
            gaussian,
        }
    }
}

/// Scalar scores of one evaluation episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalMetrics {
    /// Σ over steps of exp(−y_e²/(2σ²)) (0 unless |ψ̃| < π/2), σ = `metric_sigma`: the
    /// thesis's Table 4/5 measure.
    pub cumulative_gaussian_reward: f64,
    /// Σ of the environment's own reward (its configured reward and penalty).
    pub cumulative_reward: f64,
    /// Mean |y_e| over the steps, m.
    pub mean_abs_cross_track: f64,
    /// |y_e| at the last step, m.
    pub final_abs_cross_track: f64,
    /// Largest |y_e| over the steps, m.
    pub max_abs_cross_track: f64,
    /// Rudder travel Σ|δ̇|·dt = Σ|δ_k − δ_{k−1}|, rad.
    pub rudder_travel: f64,
    /// Fraction of the steps ending with the rudder hard over, |δ| ≥
    /// [`SATURATION_LEVEL`] · δ_max (bang-bang control shows as a large fraction).
    pub rudder_saturated_fraction: f64,
    /// Time from which |y_e| stays ≤ `settle_band` to the end, s (`None` if the last
    /// sample is outside the band).
    pub settle_time: Option<f64>,
    /// Simulated duration, s.
    pub duration: f64,
    /// Steps taken.
    pub steps: usize,
    /// Whether the episode ended at the end of the path.
    pub reached_end: bool,
    /// Clipped actions.
    pub clipped_actions: usize,
}

/// Share of the rudder limit from which [`EvalMetrics::rudder_saturated_fraction`]
/// counts the rudder as hard over.
pub const SATURATION_LEVEL: f64 = 0.98;

/// The outcome of [`evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct EvalResult {
    /// One sample at reset (t = 0) and one per step.
    pub trajectory: Vec<TrajectorySample>,
    /// Scores.
    pub metrics: EvalMetrics,
    /// Why the episode ended.
    pub termination: TerminationReason,
}

/// Runs `policy` for one episode of `scenario` on `env` and scores it.
///
/// The policy is reset, the environment is reset with the scenario's fixed start,
/// current, step budget ⌈time_limit/dt⌉ and SSEC, and the policy acts until the episode
/// is terminated (end of path, divergence) or truncated (time limit).
///
/// # Errors
/// [`EnvError::Config`] for an invalid scenario; any error of `reset`/`step` (e.g. a
/// non-finite action from the policy).
pub fn evaluate(
    env: &mut PathFollowingEnv,
    policy: &mut dyn Policy<StepInfo>,
    scenario: &EvalScenario,
) -> Result<EvalResult, EnvError> {
    let mut run = Run::begin(env, policy, scenario)?;
    loop {
        let action = policy.act(&run.obs, &run.info);
        let step = env.step(&action)?;
        if let Some(result) = run.record(step) {
            return Ok(result);
        }
    }
}

/// Runs the episodes of `scenarios` as [`evaluate`] runs each, stepped in lockstep on
/// `batch`: sub-environment `i` acts with `policies[i]` (one per sub-environment, so
/// that a policy with states, an ILOS integral or an autopilot's, keeps its own), and a
/// sub-environment whose episode ends starts the next episode not yet begun. Every
/// result has the bits of `evaluate` on one environment of the batch's configuration
/// (the batch's steps have the scalar steps' bits, and each episode starts from its
/// scenario alone, whichever sub-environment runs it).
///
/// `done(k, result)` receives episode `k`'s result when it ends, in the order the
/// episodes end (not their order in `scenarios`).
///
/// # Errors
/// [`EnvError::Config`] unless there is one policy per sub-environment; else the error
/// [`evaluate`] would give first, scenario by scenario: that of the failed episode with
/// the lowest index (the episodes after it may have been run, or not).
pub fn evaluate_batch<P: Policy<StepInfo>>(
    batch: &mut BatchEnv,
    policies: &mut [P],
    scenarios: &[EvalScenario],
    mut done: impl FnMut(usize, EvalResult),
) -> Result<(), EnvError> {
    let n = batch.len();
    if policies.len() != n {
        return Err(ConfigError::Count {
            field: "policies",
            value: policies.len(),
            allowed: "one per sub-environment of the batch",
        }
        .into());
    }
    let mut lanes: Vec<Option<(usize, Run)>> = (0..n).map(|_| None).collect();
    let mut next = 0;
    // The failed episode of the lowest index, and its error.
    let mut failed: Option<(usize, EnvError)> = None;
    let fail = |failed: &mut Option<(usize, EnvError)>, k: usize, e: EnvError| {
        if failed.as_ref().is_none_or(|(f, _)| k < *f) {
            *failed = Some((k, e));
        }
    };
    let mut actions = vec![0.0; n];
    let mut which = vec![false; n];
    loop {
        for (i, lane) in lanes.iter_mut().enumerate() {
            // Episodes after a failed one are not begun: `evaluate` would not reach them.
            while lane.is_none() && next < scenarios.len() && failed.is_none() {
                let k = next;
                next += 1;
                match Run::begin(batch.env_mut(i), &mut policies[i], &scenarios[k]) {
                    Ok(run) => *lane = Some((k, run)),
                    Err(e) => fail(&mut failed, k, e),
                }
            }
            if let (Some((k, _)), Some((f, _))) = (&*lane, &failed)
                && k > f
            {
                *lane = None;
            }
        }
        if lanes.iter().all(Option::is_none) {
            break;
        }
        for (i, lane) in lanes.iter_mut().enumerate() {
            which[i] = false;
            let Some((k, run)) = lane else {
                continue;
            };
            let action = policies[i].act(&run.obs, &run.info);
            if let [a] = action[..] {
                (actions[i], which[i]) = (a, true);
                continue;
            }
            // Not one component: the sub-environment's own step refuses it.
            let k = *k;
            match batch.env_mut(i).step(&action) {
                Ok(step) => {
                    if let Some(result) = run.record(step) {
                        done(k, result);
                        *lane = None;
                    }
                }
                Err(e) => {
                    fail(&mut failed, k, e);
                    *lane = None;
                }
            }
        }
        if !which.iter().any(|&w| w) {
            continue;
        }
        let steps = batch.step(&actions, Some(&which))?;
        for (lane, step) in lanes.iter_mut().zip(steps) {
            let (Some((k, run)), Some(step)) = (lane.as_mut(), step) else {
                continue;
            };
            let k = *k;
            match step {
                Ok(step) => {
                    if let Some(result) = run.record(step) {
                        done(k, result);
                        *lane = None;
                    }
                }
                Err(e) => {
                    fail(&mut failed, k, e);
                    *lane = None;
                }
            }
        }
    }
    match failed {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}

/// One evaluation episode under way: the policy's next input and the sums of its
/// metrics, added step by step in the same order by [`evaluate`] and
/// [`evaluate_batch`].
struct Run {
    obs: Vec<f64>,
    info: StepInfo,
    settle_band: f64,
    metric_sigma: f64,
    trajectory: Vec<TrajectorySample>,
    gauss_sum: f64,
    reward_sum: f64,
    abs_sum: f64,
    abs_max: f64,
    travel: f64,
    saturated: usize,
    prev_delta: f64,
}

impl Run {
    /// Checks the scenario, resets the policy and resets `env` to the scenario's start.
    fn begin(
        env: &mut PathFollowingEnv,
        policy: &mut dyn Policy<StepInfo>,
        scenario: &EvalScenario,
    ) -> Result<Self, EnvError> {
        scenario.validate()?;
        let dt = env.config().dt;
        let max_steps = ((scenario.time_limit / dt).ceil() as usize).max(1);
        let s = scenario.start;
        let options = EpisodeOptions {
            start: Some(Pose {
                north: s.north,
                east: s.east,
                psi: s.psi,
            }),
            current: Some(scenario.current),
            max_steps: Some(max_steps),
            ssec: scenario.ssec,
            ..EpisodeOptions::default()
        };
        policy.reset();
        let (obs, info) = env.reset_with(scenario.seed, &options)?;
        let mut trajectory = Vec::with_capacity(max_steps.min(100_000) + 1);
        trajectory.push(TrajectorySample::from_info(&info, 0.0, 0.0));
        Ok(Self {
            obs,
            prev_delta: info.rudder_angle,
            info,
            settle_band: scenario.settle_band,
            metric_sigma: scenario.metric_sigma,
            trajectory,
            gauss_sum: 0.0,
            reward_sum: 0.0,
            abs_sum: 0.0,
            abs_max: 0.0,
            travel: 0.0,
            saturated: 0,
        })
    }

    /// Adds a step; the episode's result when it ended there.
    fn record(&mut self, step: Step<StepInfo>) -> Option<EvalResult> {
        let i = &step.info;
        let y = i.path.eps[1];
        let g = gaussian_reward(y, i.heading_error, self.metric_sigma, 1.0);
        self.gauss_sum += g;
        self.reward_sum += step.reward;
        self.abs_sum += y.abs();
        self.abs_max = self.abs_max.max(y.abs());
        self.travel += (i.rudder_angle - self.prev_delta).abs();
        if i.rudder_angle.abs() >= SATURATION_LEVEL * i.rudder_limit {
            self.saturated += 1;
        }
        self.prev_delta = i.rudder_angle;
        self.trajectory
            .push(TrajectorySample::from_info(i, step.reward, g));
        self.obs = step.observation;
        self.info = step.info;
        if !(step.terminated || step.truncated) {
            return None;
        }
        let termination = self
            .info
            .termination
            .clone()
            .unwrap_or(TerminationReason::TimeLimit);
        Some(self.finish(termination))
    }

    /// The scores of the ended episode (its trajectory moved out).
    fn finish(&mut self, termination: TerminationReason) -> EvalResult {
        let trajectory = std::mem::take(&mut self.trajectory);
        let steps = trajectory.len() - 1;
        let band = self.settle_band;
        let settle_time = if trajectory.last().is_some_and(|t| t.y_e.abs() <= band) {
            let first_in = trajectory
                .iter()
                .rposition(|t| t.y_e.abs() > band)
                .map_or(0, |k| k + 1);
            Some(trajectory[first_in].t)
        } else {
            None
        };
        let metrics = EvalMetrics {
            cumulative_gaussian_reward: self.gauss_sum,
            cumulative_reward: self.reward_sum,
            mean_abs_cross_track: self.abs_sum / steps.max(1) as f64,
            final_abs_cross_track: trajectory.last().map_or(0.0, |t| t.y_e.abs()),
            max_abs_cross_track: self.abs_max,
            rudder_travel: self.travel,
            rudder_saturated_fraction: self.saturated as f64 / steps.max(1) as f64,
            settle_time,
            duration: self.info.time,
            steps,
            reached_end: termination == TerminationReason::EndOfPath,
            clipped_actions: self.info.clipped_actions,
        };
        EvalResult {
            trajectory,
            metrics,
            termination,
        }
    }
}

/// Builds the environment of `config` and runs [`evaluate`] on it.
///
/// # Errors
/// As [`PathFollowingEnv::new`] and [`evaluate`].
pub fn evaluate_config(
    config: &EnvConfig,
    policy: &mut dyn Policy<StepInfo>,
    scenario: &EvalScenario,
) -> Result<EvalResult, EnvError> {
    let mut env = PathFollowingEnv::new(config.clone())?;
    evaluate(&mut env, policy, scenario)
}
