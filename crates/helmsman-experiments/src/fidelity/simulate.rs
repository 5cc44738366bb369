//! One benchmark run of the LOS cascade per [`SimKey`]: the environment's vessel
//! dynamics (MSS models, RK4, 1 s control interval) under a variant's start, current and
//! rudder, steered by LOS on the variant's path and tracker, and scored against the
//! benchmark path with every [`Reward`] and [`TimeLimit`] at once (a shorter limit is a
//! prefix of the longest run).
//!
//! Under [`Variant::PROJECT`] a run is the project's own LOS evaluation
//! (`evaluation::run_eval` with `baselines::LosPolicy`), step for step: the tests check
//! that.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use helmsman_env::reward::{gaussian_reward, heading_ok};
use helmsman_env::{
    Env, EnvConfig, EpisodeOptions, PathConfig, PathFollowingEnv, StepInfo, VesselKind,
    vessel_model,
};
use helmsman_frames::{Vec2, body_to_ned, wrap_to_pi};
use helmsman_los::{LosAutopilot, LosInput, PathErrors};
use helmsman_path::{PathFrame, Tracker, WaypointPath, WaypointTracker};
use helmsman_vessel::{Current, Pose, RudderActuator};

use super::variant::{
    CurrentSense, PATH_END_CAP, Reward, Rudder, Sideslip, Start, Steering, Switching,
    TankerStraight, TimeLimit, Tuning, Variant,
};
use super::{CURRENT_DIRECTION_DEG, CURRENT_SPEED, Cell, FidelityError, RunError, Table};
use crate::baselines::los_autopilot_from;
use crate::evaluation::eval_env;
use crate::workspace::LOS_CONFIG;

/// The tuning file of [`Tuning::Thesis`].
pub const LOS_THESIS_CONFIG: &str = "configs/los-thesis.toml";
/// The project's time limit on Table 2, s (the studies' `benchmark.time_limit` default).
pub const PROJECT_LIMIT_STRAIGHT: f64 = 3000.0;
/// The time limit on the Table 3 spline of the project's first curved benchmark, s (a
/// declared variant of the search; the curved study keeps the default 3000 s).
pub const PROJECT_LIMIT_CURVED: f64 = 6000.0;
/// Circle of acceptance and MSS's R_switch, in ship lengths (the project's
/// `acceptance_radius_lpp` of `straight-line.toml`, Fossen's rule of thumb 2 L_pp).
pub const SWITCH_RADIUS_LPP: f64 = 2.0;
/// σ and b of the thesis's reward, m (§3.2.2: "b = 10 m and σ = 10 m").
pub const SIGMA: f64 = 10.0;

/// What decides one benchmark run: the variant's axes that can change it in this cell
/// (the others are set to their first value, so variants that differ only there share
/// the run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SimKey {
    /// The cell.
    pub cell: Cell,
    /// LOS tuning.
    pub tuning: Tuning,
    /// Rudder equation.
    pub rudder: Rudder,
    /// Start pose.
    pub start: Start,
    /// Leg switching (on a waypoint path; [`Switching::Circle`] when none is steered).
    pub switching: Switching,
    /// Sideslip subtracted ([`Sideslip::Ground`] for [`Sideslip::Water`] without current).
    pub sideslip: Sideslip,
    /// Sense of the current ([`CurrentSense::Towards`] without one).
    pub current: CurrentSense,
    /// Steering on the spline ([`Steering::Spline`] on Table 2).
    pub steering: Steering,
    /// The tanker's Table 2 doubled (false elsewhere).
    pub doubled: bool,
}

impl SimKey {
    /// The run of `variant` in `cell`.
    #[must_use]
    pub fn of(variant: &Variant, cell: Cell) -> Self {
        let steering = match cell.table {
            Table::Straight => Steering::Spline,
            Table::Curved => variant.steering,
        };
        let switching = match (cell.table, steering) {
            (Table::Curved, Steering::Spline) => Switching::Circle,
            _ => variant.switching,
        };
        let (sideslip, current) = if cell.current {
            (variant.sideslip, variant.current)
        } else {
            let s = match variant.sideslip {
                Sideslip::Water => Sideslip::Ground,
                s => s,
            };
            (s, CurrentSense::Towards)
        };
        let doubled = cell.table == Table::Straight
            && cell.vessel == VesselKind::Tanker
            && variant.tanker_straight == TankerStraight::Doubled;
        Self {
            cell,
            tuning: variant.tuning,
            rudder: variant.rudder,
            start: variant.start,
            switching,
            sideslip,
            current,
            steering,
            doubled,
        }
    }

    /// The path scale: 2 for the tanker on the spline (§4.1.5) and on a doubled Table 2.
    #[must_use]
    pub fn scale(&self) -> f64 {
        let tanker = self.cell.vessel == VesselKind::Tanker;
        if (tanker && self.cell.table == Table::Curved) || self.doubled {
            2.0
        } else {
            1.0
        }
    }
}

impl std::fmt::Display for SimKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "tuning={} rudder={} start={} switching={} sideslip={} current={} steering={} scale={}",
            self.tuning.name(),
            self.rudder.name(),
            self.start.name(),
            self.switching.name(),
            self.sideslip.name(),
            self.current.name(),
            self.steering.name(),
            self.scale()
        )
    }
}

/// The step budgets of one table, in the order of [`TimeLimit::ALL`].
#[must_use]
pub fn limits(table: Table) -> [usize; 3] {
    let project = match table {
        Table::Straight => PROJECT_LIMIT_STRAIGHT,
        Table::Curved => PROJECT_LIMIT_CURVED,
    };
    // 1 s steps (the environment's default control interval).
    [project as usize, 1000, PATH_END_CAP as usize]
}

/// The cumulative rewards of one run: `scores[reward][limit]` in the orders of
/// [`Reward::ALL`] and [`TimeLimit::ALL`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunScores {
    /// Cumulative reward per reward form and time limit.
    pub scores: [[f64; 3]; 3],
    /// Steps run (up to the longest limit).
    pub steps: usize,
    /// Whether the run reached the end of the path.
    pub reached_end: bool,
}

impl RunScores {
    /// The score of a reward form under a time limit.
    #[must_use]
    pub fn score(&self, reward: Reward, limit: TimeLimit) -> f64 {
        let r = Reward::ALL.iter().position(|&x| x == reward).unwrap_or(0);
        let l = TimeLimit::ALL.iter().position(|&x| x == limit).unwrap_or(0);
        self.scores[r][l]
    }
}

/// The per-step reward of each form for cross-track error `y_e` (m) and heading error
/// `psi_tilde` (rad), in the order of [`Reward::ALL`] (0 when |ψ̃| ≥ π/2).
#[must_use]
pub fn rewards(y_e: f64, psi_tilde: f64) -> [f64; 3] {
    if !heading_ok(psi_tilde) {
        return [0.0; 3];
    }
    let off = y_e - SIGMA;
    [
        gaussian_reward(y_e, psi_tilde, SIGMA, 1.0),
        (-(off * off) / (2.0 * SIGMA * SIGMA)).exp(),
        (-(y_e * y_e) / (2.0 * SIGMA)).exp(),
    ]
}

/// A waypoint tracker under one of the switching rules.
#[derive(Debug, Clone)]
enum StraightTracker {
    /// The path crate's tracker (normal line, optionally a circle of acceptance).
    Project(WaypointTracker),
    /// MSS's rule: switch once d − x_e < R, after the step's output.
    Mss {
        path: WaypointPath,
        radius: f64,
        segment: usize,
    },
}

/// The frame a steering or scoring tracker gives: path errors and whether the path is
/// finished.
#[derive(Debug, Clone, Copy)]
struct Frame {
    errors: PathErrors,
    finished: bool,
}

impl From<&PathFrame> for Frame {
    fn from(f: &PathFrame) -> Self {
        Self {
            errors: PathErrors::from(f),
            finished: f.finished,
        }
    }
}

impl StraightTracker {
    fn new(waypoints: Vec<Vec2>, rule: Switching, radius: f64) -> Result<Self, RunError> {
        let path = WaypointPath::new(waypoints)?;
        Ok(match rule {
            Switching::Circle => Self::Project(WaypointTracker::new(path, Some(radius))?),
            Switching::Normal => Self::Project(WaypointTracker::new(path, None)?),
            Switching::Mss => Self::Mss {
                path,
                radius,
                segment: 0,
            },
        })
    }

    fn update(&mut self, p: Vec2, p_dot: Vec2) -> Result<Frame, RunError> {
        match self {
            Self::Project(t) => Ok(Frame::from(&t.update(p, p_dot)?)),
            Self::Mss {
                path,
                radius,
                segment,
            } => {
                let segs = path.segments();
                let last = segs.len() - 1;
                let seg = &segs[*segment];
                let eps = seg.errors(p);
                let eps_dot = helmsman_frames::ned_to_path(seg.gamma_p, p_dot);
                let frame = Frame {
                    errors: PathErrors {
                        y_e: eps[1],
                        y_e_dot: eps_dot[1],
                        gamma_p: seg.gamma_p,
                        gamma_p_dot: 0.0,
                    },
                    // MSS never ends (it holds the last bearing); the run ends on passing
                    // the final waypoint's normal line, as under the other rules.
                    finished: *segment == last && eps[0] >= seg.length,
                };
                if seg.length - eps[0] < *radius && *segment < last {
                    *segment += 1;
                }
                Ok(frame)
            }
        }
    }
}

/// The LOS autopilot of every tuning and vessel, built once (identification included).
#[derive(Debug, Clone)]
pub struct Autopilots(HashMap<(Tuning, &'static str), LosAutopilot>);

impl Autopilots {
    /// Builds the autopilots of `tunings` for `vessels` from the shipped files.
    ///
    /// # Errors
    /// [`FidelityError::Tuning`] for an unreadable file or a failed identification.
    pub fn build(tunings: &[Tuning], vessels: &[VesselKind]) -> Result<Self, FidelityError> {
        let mut m = HashMap::new();
        for &t in tunings {
            let file = match t {
                Tuning::Shipped => LOS_CONFIG,
                Tuning::Thesis => LOS_THESIS_CONFIG,
            };
            for &v in vessels {
                let ap = los_autopilot_from(Path::new(file), v)
                    .map_err(|e| FidelityError::Tuning(Box::new(e)))?;
                m.insert((t, v.name()), ap);
            }
        }
        Ok(Self(m))
    }

    fn get(&self, tuning: Tuning, vessel: VesselKind) -> Option<&LosAutopilot> {
        self.0.get(&(tuning, vessel.name()))
    }
}

/// The 0.9 m/s current of a sense, or none.
fn current_of(key: &SimKey) -> Current {
    if !key.cell.current {
        return Current::NONE;
    }
    let deg = match key.current {
        CurrentSense::Towards => CURRENT_DIRECTION_DEG,
        CurrentSense::From => CURRENT_DIRECTION_DEG + 180.0,
    };
    Current::from_degrees(CURRENT_SPEED, deg)
}

/// The sideslip the LOS law subtracts.
fn sideslip(mode: Sideslip, info: &StepInfo, current: &Current) -> f64 {
    match mode {
        Sideslip::Ground => wrap_to_pi(info.course - info.pose.psi),
        Sideslip::Water => {
            let c = current.body(info.pose.psi);
            (info.velocity.v - c[1]).atan2(info.velocity.u - c[0])
        }
        Sideslip::None => 0.0,
    }
}

fn position(info: &StepInfo) -> (Vec2, Vec2) {
    let p = [info.pose.north, info.pose.east];
    let p_dot = body_to_ned(info.pose.psi, [info.velocity.u, info.velocity.v]);
    (p, p_dot)
}

/// The benchmark path the run is scored against (and, in the environment, tracked on).
fn scoring_path(key: &SimKey, length: f64) -> PathConfig {
    match key.cell.table {
        Table::Straight => PathConfig {
            acceptance_radius: Some(SWITCH_RADIUS_LPP * length),
            ..PathConfig::table2(key.scale())
        },
        Table::Curved => PathConfig::table3(key.scale()),
    }
}

/// The waypoint path LOS steers on: Table 2, or the chords between the Table 3 points;
/// `None` when it steers on the spline.
fn steering_waypoints(key: &SimKey) -> Option<Vec<Vec2>> {
    let s = key.scale();
    let w: &[Vec2] = match (key.cell.table, key.steering) {
        (Table::Straight, _) => &helmsman_path::THESIS_TABLE2,
        (Table::Curved, Steering::Chords) => &helmsman_path::THESIS_TABLE3_WAYPOINTS,
        (Table::Curved, Steering::Spline) => return None,
    };
    Some(w.iter().map(|p| [p[0] * s, p[1] * s]).collect())
}

/// Runs one benchmark run of `key` with `autopilot` for the step budgets `limits` (in
/// the order of [`TimeLimit::ALL`]; the run lasts the longest).
///
/// # Errors
/// [`RunError`] when the environment, the tracker or the LOS cascade fails.
pub fn simulate(
    key: &SimKey,
    autopilot: &LosAutopilot,
    limits: [usize; 3],
) -> Result<RunScores, RunError> {
    let kind = key.cell.vessel;
    let length = vessel_model(kind).length();
    let mut base = EnvConfig {
        vessel: kind,
        rudder_actuator: match key.rudder {
            Rudder::Mss => RudderActuator::Mss,
            Rudder::Unlimited => RudderActuator::Unlimited,
        },
        ..EnvConfig::default()
    };
    // The run ends where the scoring tracker says the path ends, checked below.
    base.termination.end_of_path = false;
    let mut env: PathFollowingEnv =
        eval_env(&base, &scoring_path(key, length)).map_err(|e| RunError::Setup(Box::new(e)))?;
    let start = match key.start {
        Start::OriginNorth => Pose {
            north: 0.0,
            east: 0.0,
            psi: 0.0,
        },
        Start::FirstWaypoint => {
            let path = env.geometry().path();
            let pt = path.eval(path.range().0);
            Pose {
                north: pt.position[0],
                east: pt.position[1],
                psi: pt.gamma_p(),
            }
        }
    };
    let current = current_of(key);
    let longest = limits.iter().copied().max().unwrap_or(1).max(1);
    let options = EpisodeOptions {
        start: Some(start),
        current: Some(current),
        max_steps: Some(longest),
        ..EpisodeOptions::default()
    };
    let mut straight = steering_waypoints(key)
        .map(|w| StraightTracker::new(w, key.switching, SWITCH_RADIUS_LPP * length))
        .transpose()?;
    let (_, mut info) = env.reset_with(0, &options)?;
    let mut steer = match &mut straight {
        Some(t) => {
            let (p, v) = position(&info);
            t.update(p, v)?
        }
        None => Frame::from(&info.path),
    };
    let mut out = RunScores {
        scores: [[0.0; 3]; 3],
        steps: 0,
        reached_end: false,
    };
    loop {
        let input = LosInput {
            psi: info.pose.psi,
            r: info.velocity.r,
            beta: sideslip(key.sideslip, &info, &current),
            path: steer.errors,
        };
        let rudder = autopilot.rudder(&input)?;
        let step = env.step(&[rudder / info.rudder_limit])?;
        info = step.info;
        out.steps += 1;
        steer = match &mut straight {
            Some(t) => {
                let (p, v) = position(&info);
                t.update(p, v)?
            }
            None => Frame::from(&info.path),
        };
        // Table 2 is scored on the tracker that steers; the spline on its projection.
        let (y_e, psi_tilde, finished) = match key.cell.table {
            Table::Straight => (
                steer.errors.y_e,
                wrap_to_pi(info.pose.psi - steer.errors.gamma_p),
                steer.finished,
            ),
            Table::Curved => (info.path.eps[1], info.heading_error, info.path.finished),
        };
        let r = rewards(y_e, psi_tilde);
        for (i, &n) in limits.iter().enumerate() {
            if out.steps <= n {
                for (k, rk) in r.iter().enumerate() {
                    out.scores[k][i] += rk;
                }
            }
        }
        if finished {
            out.reached_end = true;
        }
        if finished || step.terminated || step.truncated {
            return Ok(out);
        }
    }
}

/// Finished runs between two writes of the kept runs.
pub const KEEP_EVERY: usize = 25;

/// Runs every key once, `threads` at a time, printing a progress line to stderr every
/// `progress_every` runs (0: never). The result follows the order of `keys`.
///
/// With `kept`, a run it holds is taken from it, every finished run is kept in it
/// (written every [`KEEP_EVERY`] runs), and a stop request (Ctrl-C) lets the running
/// runs finish, starts no other, writes the kept runs and returns
/// [`FidelityError::Interrupted`].
///
/// # Errors
/// [`FidelityError::Run`] for the first run that failed (in the order of `keys`);
/// [`FidelityError::Interrupted`] when stopped.
pub fn run_all(
    keys: &[SimKey],
    autopilots: &Autopilots,
    threads: usize,
    progress_every: usize,
    limits_of: &(dyn Fn(Table) -> [usize; 3] + Sync),
    kept: Option<&super::kept::KeptRuns>,
) -> Result<Vec<RunScores>, FidelityError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunScores, RunError>>>> =
        Mutex::new(keys.iter().map(|_| None).collect());
    let started = std::time::Instant::now();
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(key) = keys.get(i) else { break };
                    let limits = limits_of(key.cell.table);
                    let name = super::kept::name(key, limits);
                    let res = if let Some(r) = kept.and_then(|k| k.get(&name)) {
                        Ok(r)
                    } else if crate::interrupt::requested() {
                        continue; // stopped: the runs not started stay undone
                    } else {
                        match autopilots.get(key.tuning, key.cell.vessel) {
                            Some(ap) => simulate(key, ap, limits),
                            None => Err(RunError::NoAutopilot {
                                tuning: key.tuning.name(),
                                vessel: key.cell.vessel.name(),
                            }),
                        }
                    };
                    if let (Some(k), Ok(r)) = (kept, &res) {
                        k.put(name, *r);
                    }
                    if let Ok(mut r) = results.lock() {
                        r[i] = Some(res);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(k) = kept
                        && d.is_multiple_of(KEEP_EVERY)
                        && let Err(e) = k.save()
                    {
                        eprintln!("fidelity: could not keep the finished runs: {e}");
                    }
                    if progress_every > 0 && (d.is_multiple_of(progress_every) || d == keys.len()) {
                        eprintln!(
                            "fidelity: {d}/{} benchmark runs ({:.0} %), {:.0} s",
                            keys.len(),
                            100.0 * d as f64 / keys.len() as f64,
                            started.elapsed().as_secs_f64()
                        );
                    }
                }
            });
        }
    });
    let results = results
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(k) = kept
        && results.iter().any(Option::is_none)
        && crate::interrupt::requested()
    {
        k.save().map_err(|e| FidelityError::Write(Box::new(e)))?;
        return Err(FidelityError::Interrupted {
            kept: k.count(),
            dir: k.dir().to_path_buf(),
        });
    }
    keys.iter()
        .zip(results)
        .map(|(key, r)| {
            let fail = |source| FidelityError::Run {
                cell: key.cell.to_string(),
                run: key.to_string(),
                source: Box::new(source),
            };
            r.unwrap_or(Err(RunError::Lost)).map_err(fail)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::{LosPolicy, los_autopilot};
    use crate::evaluation::run_eval;
    use helmsman_env::EvalScenario;

    #[test]
    fn the_project_variant_is_the_project_evaluation_step_for_step() {
        // Mariner on Table 2 with the 0.9 m/s current, 400 s, started on the first
        // waypoint (the project's own start needs longer to reach the path): the
        // evaluation harness with the shipped LOS policy from the same pose must give the
        // same cumulative reward, to rounding.
        let cell = Cell {
            table: Table::Straight,
            vessel: VesselKind::Mariner,
            current: true,
        };
        let variant = Variant {
            start: Start::FirstWaypoint,
            ..Variant::PROJECT
        };
        let key = SimKey::of(&variant, cell);
        let ap = los_autopilot(VesselKind::Mariner).expect("los");
        let ours = simulate(&key, &ap, [400, 100, 400]).expect("run");
        let base = EnvConfig::default();
        let mut env = eval_env(&base, &scoring_path(&key, 160.93)).expect("env");
        // Table 2's first leg: from (0, 600) m towards (−3880, −4680) m.
        let psi = (-4680.0f64 - 600.0).atan2(-3880.0);
        let sc = EvalScenario {
            start: helmsman_env::StartPose {
                north: 0.0,
                east: 600.0,
                psi,
            },
            current: current_of(&key),
            time_limit: 400.0,
            ..EvalScenario::default()
        };
        let truth = run_eval(&mut env, &mut LosPolicy::new(ap), &sc).expect("eval");
        let want = truth.metrics.cumulative_gaussian_reward;
        assert_eq!(ours.steps, 400);
        assert!(want > 100.0, "the run stays near the path: {want}");
        let got = ours.score(Reward::Centred, TimeLimit::Project);
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        // The 100-step budget is the first 100 steps of the same run.
        let head: f64 = truth.trajectory[1..=100].iter().map(|t| t.gaussian).sum();
        let got = ours.score(Reward::Centred, TimeLimit::Steps1000);
        assert!((got - head).abs() < 1e-9, "{got} vs {head}");
    }

    #[test]
    fn reward_forms_by_hand() {
        // y_e = 10 m, ψ̃ = 0: centred e^{−1/2}; offset (centred at 10 m) 1; narrow
        // (σ = 10 m², not squared) e^{−100/20} = e^{−5}.
        let r = rewards(10.0, 0.0);
        assert!((r[0] - (-0.5f64).exp()).abs() < 1e-15);
        assert!((r[1] - 1.0).abs() < 1e-15);
        assert!((r[2] - (-5.0f64).exp()).abs() < 1e-15);
        // Heading against the path: nothing.
        assert_eq!(rewards(0.0, 2.0), [0.0; 3]);
    }

    #[test]
    fn mss_switching_comes_after_the_output() {
        // L-shaped path: 1000 m north, then 1000 m east; R = 100 m. At x_e = 950 m
        // (50 m left < R) the step still reports leg 1 (γ_p = 0) and then switches; the
        // next step reports leg 2 (γ_p = π/2). The project's circle rule with the same
        // radius switches at once (within 100 m of the corner: 50 m).
        let w = vec![[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0]];
        let mut mss = StraightTracker::new(w.clone(), Switching::Mss, 100.0).expect("mss");
        let f = mss.update([950.0, 0.0], [5.0, 0.0]).expect("update");
        assert_eq!(f.errors.gamma_p, 0.0);
        let f = mss.update([950.0, 0.0], [5.0, 0.0]).expect("update");
        assert!((f.errors.gamma_p - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Leg 2 runs east from (1000, 0); the vessel at (950, 0) is 50 m south of it,
        // to starboard: y_e = +50 m.
        assert!((f.errors.y_e - 50.0).abs() < 1e-9, "{}", f.errors.y_e);
        let mut circle = StraightTracker::new(w.clone(), Switching::Circle, 100.0).expect("c");
        let f = circle.update([950.0, 0.0], [5.0, 0.0]).expect("update");
        assert!((f.errors.gamma_p - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // 150 m short with a 200 m offset: neither switches (MSS: 150 m left ≥ R;
        // circle: hypot(150, 200) = 250 m > R): both stay on leg 1.
        let mut mss = StraightTracker::new(w.clone(), Switching::Mss, 100.0).expect("mss");
        mss.update([850.0, 200.0], [5.0, 0.0]).expect("update");
        let f = mss.update([850.0, 200.0], [5.0, 0.0]).expect("update");
        assert_eq!(f.errors.gamma_p, 0.0);
        // 950 m along, 500 m off: MSS switches (50 m left), the circle does not
        // (hypot(50, 500) > 100 m) — the two rules differ far off the path.
        let mut mss = StraightTracker::new(w.clone(), Switching::Mss, 100.0).expect("mss");
        mss.update([950.0, 500.0], [5.0, 0.0]).expect("update");
        let f = mss.update([950.0, 500.0], [5.0, 0.0]).expect("update");
        assert!(f.errors.gamma_p > 1.0);
        let mut circle = StraightTracker::new(w, Switching::Circle, 100.0).expect("c");
        let f = circle.update([950.0, 500.0], [5.0, 0.0]).expect("update");
        assert_eq!(f.errors.gamma_p, 0.0);
    }

    #[test]
    fn keys_share_runs_only_where_the_axis_cannot_matter() {
        let mut v = Variant::PROJECT;
        v.sideslip = Sideslip::Water;
        v.current = CurrentSense::From;
        v.steering = Steering::Chords;
        let still = Cell {
            table: Table::Straight,
            vessel: VesselKind::Mariner,
            current: false,
        };
        // Without current the water-relative sideslip is the ground one and the sense
        // is moot; Table 2 has no spline to steer on.
        assert_eq!(SimKey::of(&v, still), SimKey::of(&Variant::PROJECT, still));
        let drift = Cell {
            current: true,
            ..still
        };
        assert_ne!(SimKey::of(&v, drift), SimKey::of(&Variant::PROJECT, drift));
        let curved = Cell {
            table: Table::Curved,
            ..still
        };
        let mut w = Variant::PROJECT;
        w.switching = Switching::Mss;
        assert_eq!(
            SimKey::of(&w, curved),
            SimKey::of(&Variant::PROJECT, curved)
        );
        w.steering = Steering::Chords;
        assert_ne!(
            SimKey::of(&w, curved),
            SimKey::of(&Variant::PROJECT, curved)
        );
        let tanker = Cell {
            vessel: VesselKind::Tanker,
            ..still
        };
        let mut d = Variant::PROJECT;
        d.tanker_straight = TankerStraight::Doubled;
        assert_eq!(SimKey::of(&d, tanker).scale(), 2.0);
        assert_eq!(SimKey::of(&d, still).scale(), 1.0);
    }
}
