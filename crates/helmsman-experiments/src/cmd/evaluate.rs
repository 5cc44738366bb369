//! `helmsman evaluate`: one evaluation episode of a trained policy or of the LOS
//! baseline on a benchmark path.
//!
//! Its options: `helmsman evaluate --help` ([`EvaluateArgs`]). `--acceptance-radius`
//! (table2 only) switches to the next leg within that many metres of the active leg's
//! end waypoint. `--actuator unlimited` simulates the thesis's appendix rudder
//! (δ̇ = δ_c − δ, no rate limit) instead of MSS's rate-limited servo (`mss`, the default
//! for LOS; a policy keeps its run's recorded actuator unless the option is given).
//!
//! `RUN_DIR` is the output folder of `helmsman train` (or an experiment's
//! `runs/<name>/`). Writes `DIR/trajectory.csv`, `DIR/metrics.toml` and `DIR/plot.svg`.

use anyhow::{Context, Result, bail};
use helmsman_env::{
    Env, EnvConfig, EvalMetrics, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy,
    StepInfo, VesselKind,
};
use helmsman_vessel::RudderActuator;
use std::path::PathBuf;

use crate::baselines::residual::with_recorded_residual;
use crate::baselines::{LosPolicy, los_autopilot};
use crate::evaluation::{eval_env, run_eval};
use crate::report::figures::{comparison_figure, path_polyline, write_svg};
use crate::report::provenance::git_revision;
use crate::report::{write_text, write_trajectory};
use crate::run_store::RunDir;
use crate::training::load_policy;
use crate::vessels;

use super::bounds::{ACCEPTANCE_RADIUS, CURRENT_SPEED, PATH_SCALE, TIME_LIMIT};

/// A benchmark path of the thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchPath {
    /// The straight-line path of the thesis's Table 2.
    Table2,
    /// The curved path of the thesis's Table 3.
    Table3,
}

impl BenchPath {
    /// The name on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Table2 => "table2",
            Self::Table3 => "table3",
        }
    }
}

/// The rudder actuator simulated (`--actuator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Actuator {
    /// MSS's rate-limited servo.
    Mss,
    /// The thesis's appendix rudder: δ̇ = δ_c − δ, no rate limit.
    Unlimited,
}

impl From<Actuator> for RudderActuator {
    fn from(a: Actuator) -> Self {
        match a {
            Actuator::Mss => Self::Mss,
            Actuator::Unlimited => Self::Unlimited,
        }
    }
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
One evaluation episode of a trained policy (--policy RUN_DIR) or of the LOS baseline
(--los --vessel NAME) on a benchmark path.

RUN_DIR is the output folder of `helmsman train` (or an experiment's runs/<name>/).
Writes OUT/trajectory.csv, OUT/metrics.toml and OUT/plot.svg.";

/// The arguments of `helmsman evaluate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true, args_override_self = true,
    group = clap::ArgGroup::new("controller").required(true).args(["policy_dir", "los"])
)]
pub struct EvaluateArgs {
    /// The run folder of a finished training (`helmsman train --out`) whose policy to
    /// evaluate, on the vessel and environment its run recorded.
    #[arg(long = "policy", value_name = "RUN_DIR")]
    pub policy_dir: Option<PathBuf>,
    /// Evaluate the LOS autopilot (needs --vessel).
    #[arg(long, requires = "vessel")]
    pub los: bool,
    /// With --los: the vessel, mariner | tanker | container. Not with --policy: a policy
    /// is evaluated on the vessel its run was trained on (its env.toml).
    #[arg(long, value_name = "NAME", value_parser = super::vessel)]
    pub vessel: Option<VesselKind>,
    /// Run on the benchmark of a study, as its thesis-start row does: its path (with the
    /// study's tanker scale and circle of acceptance), time limit and, for LOS, its fitting
    /// environment; STUDY is a shipped study's name (straight-line: Table 4, curved:
    /// Table 5) or a study file. The numbers then compare with the study's tables.
    #[arg(long, value_name = "STUDY",
          conflicts_with_all = ["path", "scale", "acceptance_radius", "time_limit"])]
    pub benchmark: Option<String>,
    /// The benchmark path (without --benchmark).
    #[arg(long, value_enum, value_name = "PATH", default_value_t = BenchPath::Table2)]
    pub path: BenchPath,
    /// The factor on the path's waypoints (> 0; 1 is the thesis's path).
    #[arg(long, value_name = "S", default_value_t = 1.0,
          value_parser = PATH_SCALE.parser("--scale"))]
    pub scale: f64,
    /// Table2 only: switch to the next leg within this radius of the active leg's end
    /// waypoint, metres (m, > 0; not ship lengths, unlike the experiment config's
    /// evaluate.acceptance_radius_lpp) [default: none: switch only on passing the
    /// waypoint's normal line].
    #[arg(long, value_name = "M",
          value_parser = ACCEPTANCE_RADIUS.parser("--acceptance-radius"))]
    pub acceptance_radius: Option<f64>,
    /// Ocean current speed, m/s (0 to 10) [default: 0].
    #[arg(long, value_name = "M_S",
          value_parser = CURRENT_SPEED.parser("--current-speed"))]
    pub current_speed: Option<f64>,
    /// Direction the current flows towards, degrees (deg) clockwise from north; needs
    /// --current-speed [default: 0].
    #[arg(long, value_name = "DEG", requires = "current_speed", value_parser = super::number)]
    pub current_dir: Option<f64>,
    /// Apply steady-state error compensation (SSEC, thesis §4.1.3) with its default
    /// settings: the policy observes the cross-track error plus its integral estimate.
    #[arg(long)]
    pub ssec: bool,
    /// The episode's time limit, s (> 0, at most 1 000 000).
    #[arg(long, value_name = "S", default_value_t = 6000.0,
          value_parser = TIME_LIMIT.parser("--time-limit"))]
    pub time_limit: f64,
    /// The rudder actuator [default: mss for LOS; a policy keeps its run's recorded
    /// actuator].
    #[arg(long, value_enum, value_name = "NAME")]
    pub actuator: Option<Actuator>,
    /// Output folder: trajectory.csv, metrics.toml and plot.svg are written into it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The environment a finished run (trained by DDPG, or by random search) recorded, its
/// records checked: a DDPG run's against the digests saved with its final agent, a
/// random-search run's against its digested `ars-run.toml`.
fn finished_env(run: &RunDir) -> Result<EnvConfig> {
    // First: a DDPG run with a random-search policy added is refused naming the file.
    run.verify_finished()?;
    if crate::training::ars::is_search_run(run) {
        crate::training::ars::verify_finished(run)?;
        return run.recorded_env()?.context("the run records no env.toml");
    }
    Ok(run.finished_env()?)
}

/// What [`controller`] chooses: the environment, the policy, its label, its benchmark.
type Chosen = (
    PathFollowingEnv,
    Box<dyn Policy<StepInfo>>,
    String,
    OnVessel,
);

/// The controller to evaluate, its environment, its label and its benchmark: a finished run's policy
/// in the run's recorded environment, or LOS; `actuator`, when given, replaces the
/// environment's rudder actuator.
fn controller(
    policy_dir: Option<PathBuf>,
    los: bool,
    vessel: Option<VesselKind>,
    bench: &Bench,
    actuator: Option<RudderActuator>,
) -> Result<Chosen> {
    let with = |mut base: EnvConfig| {
        base.rudder_actuator = actuator.unwrap_or(base.rudder_actuator);
        base
    };
    Ok(match (policy_dir, los) {
        (Some(dir), false) => {
            let run = RunDir::new(&dir);
            let base = with(finished_env(&run)?);
            let on = bench.on(base.vessel)?;
            let env = with_recorded_residual(eval_env(&base, &on.path)?, &run)?;
            let pol = load_policy(&run, env.observation_space().dim())?;
            if matches!(pol, crate::baselines::residual::OrZero::ZeroCorrection) {
                eprintln!(
                    "{}: no checkpoint beat the residual base on the validation episodes; \
                     evaluating the base alone (a zero correction)",
                    dir.display()
                );
            }
            let learner = if crate::training::ars::is_search_run(&run) {
                "ARS"
            } else {
                "DRL"
            };
            (
                env,
                Box::new(pol),
                format!("{learner} ({})", dir.display()),
                on,
            )
        }
        (None, true) => {
            let kind = vessel.context("--los needs --vessel")?;
            let on = bench.on(kind)?;
            let base = with(on.los_env.clone());
            (
                eval_env(&base, &on.path)?,
                Box::new(LosPolicy::new(los_autopilot(kind)?)),
                "LOS".to_owned(),
                on,
            )
        }
        _ => bail!("give exactly one of --policy RUN_DIR and --los"),
    })
}

/// The benchmark an evaluation runs on: the options' path, or a study's.
enum Bench {
    /// `--path`, `--scale`, `--acceptance-radius`, `--time-limit`.
    Options(PathConfig, f64),
    /// `--benchmark STUDY`.
    Study(Box<crate::study::file::Resolved>),
}

/// What a benchmark is for one vessel, resolved once.
struct OnVessel {
    /// The environment LOS runs in: the study's fitting environment of the vessel, or
    /// the defaults.
    los_env: EnvConfig,
    /// The path the vessel runs on.
    path: PathConfig,
    /// The time limit of the run, s.
    time_limit: f64,
}

impl Bench {
    /// The benchmark of `vessel`.
    fn on(&self, vessel: VesselKind) -> Result<OnVessel> {
        match self {
            Self::Options(path, time_limit) => Ok(OnVessel {
                los_env: EnvConfig {
                    vessel,
                    ..EnvConfig::default()
                },
                path: path.clone(),
                time_limit: *time_limit,
            }),
            Self::Study(r) => {
                let b = crate::study::plan::benchmark(r, vessel)
                    .with_context(|| format!("--benchmark {}", r.file.display()))?;
                Ok(OnVessel {
                    los_env: b.env,
                    path: b.path,
                    time_limit: b.time_limit,
                })
            }
        }
    }

    /// How the note names it.
    fn describe(&self, path: &str, scale: f64) -> String {
        match self {
            Self::Options(..) => format!("path {path} ×{scale}"),
            Self::Study(r) => format!("the benchmark of study {}", r.file.display()),
        }
    }
}

/// The study `--benchmark` names: a shipped study's name, or a file.
fn benchmark_study(name: &str) -> Result<crate::study::file::Resolved> {
    let given = std::path::Path::new(name);
    let file = if given.extension().is_some_and(|e| e == "toml") || given.is_file() {
        given.to_path_buf()
    } else {
        crate::workspace::resolve(&crate::study::shipped(name))
    };
    crate::study::file::load(&file).with_context(|| {
        format!(
            "--benchmark {name}: not a study file, nor a shipped study ({})",
            crate::study::shipped_names().join(", ")
        )
    })
}

/// Why an evaluation episode is no result: the simulation failed (the vessel state
/// became non-finite, the model refused a state, the path tracking failed), with the
/// time it failed at; `None` for an episode that ran (whatever its score).
fn simulation_failure(res: &EvalResult) -> Option<String> {
    use helmsman_env::TerminationReason as T;
    let t = res.trajectory.last().map_or(0.0, |p| p.t);
    matches!(
        res.termination,
        T::NonFiniteState { .. } | T::VesselModel(_) | T::Tracking(_)
    )
    .then(|| {
        format!(
            "the simulation failed at t = {t:.1} s ({}): not an episode result",
            res.termination
        )
    })
}

/// `metrics.toml`: the note, then one `key = value` line per metric.
fn metrics_toml(note: &str, m: &EvalMetrics) -> String {
    format!(
        "{note}cumulative_gaussian_reward = {}\nmean_abs_cross_track_m = {}\nfinal_abs_cross_track_m = {}\nrudder_travel_rad = {}\nrudder_saturated_fraction = {}\nsettle_time_s = {}\nduration_s = {}\nreached_end = {}\n",
        m.cumulative_gaussian_reward,
        m.mean_abs_cross_track,
        m.final_abs_cross_track,
        m.rudder_travel,
        m.rudder_saturated_fraction,
        m.settle_time
            .map_or("\"never\"".to_owned(), |t| t.to_string()),
        m.duration,
        m.reached_end
    )
}

/// Runs `helmsman evaluate`.
///
/// # Errors
/// Options that do not apply, an unfinished or disagreeing run, a failed simulation, or
/// an unwritable output.
pub fn run(a: EvaluateArgs) -> Result<()> {
    let EvaluateArgs {
        policy_dir,
        los,
        vessel,
        path,
        scale,
        acceptance_radius: radius,
        current_speed: speed,
        current_dir: dir_deg,
        ssec,
        time_limit: limit,
        actuator,
        out,
        benchmark,
    } = a;
    let rudder = actuator.map(RudderActuator::from);
    super::output_folder(&out)?;
    // Options that do not apply are refused, not ignored.
    if policy_dir.is_some() && vessel.is_some() {
        bail!(
            "--vessel applies to --los only: a policy is evaluated on the vessel its run \
             was trained on (its env.toml)"
        );
    }
    let (speed, dir_deg) = (speed.unwrap_or(0.0), dir_deg.unwrap_or(0.0));
    let bench = match (benchmark, path) {
        (Some(name), _) => Bench::Study(Box::new(benchmark_study(&name)?)),
        (None, BenchPath::Table2) => Bench::Options(
            PathConfig {
                acceptance_radius: radius,
                ..PathConfig::table2(scale)
            },
            limit,
        ),
        (None, BenchPath::Table3) if radius.is_some() => {
            bail!("--acceptance-radius applies to table2 only")
        }
        (None, BenchPath::Table3) => Bench::Options(PathConfig::table3(scale), limit),
    };
    let (mut env, mut policy, label, on_vessel) =
        controller(policy_dir, los, vessel, &bench, rudder)?;
    let kind = env.config().vessel;
    let sc = EvalScenario {
        current: helmsman_vessel::Current {
            speed,
            direction: dir_deg.to_radians(),
        },
        time_limit: on_vessel.time_limit,
        ssec: ssec.then(helmsman_env::SsecConfig::default),
        ..EvalScenario::default()
    };
    let res = run_eval(&mut env, policy.as_mut(), &sc)?;
    let on = bench.describe(path.name(), scale);
    let path = path.name();
    let note = format!(
        "# evaluate: {label}; {on}; current {speed} m/s towards {dir_deg}°; ssec {ssec}; rudder actuator {}; git {}\n",
        env.config().rudder_actuator.name(),
        git_revision()
    );
    write_trajectory(&out.join("trajectory.csv"), &res, &note)?;
    let failure = simulation_failure(&res);
    let text = match &failure {
        // No scores that look like an episode's: the reason, and the trajectory so far.
        Some(why) => format!("{note}failed = {why:?}\n"),
        None => metrics_toml(&note, &res.metrics),
    };
    write_text(&out.join("metrics.toml"), &text)?;
    let poly = path_polyline(&on_vessel.path)?;
    let fig = comparison_figure(
        &format!("{label} on {path}"),
        &poly,
        &[(label.clone(), res.clone())],
        vessels::rudder_display_sign(kind),
    );
    write_svg(&fig, &out.join("plot.svg"))?;
    if let Some(why) = failure {
        bail!(
            "{label}: {why}; the trajectory so far is in {}",
            out.join("trajectory.csv").display()
        );
    }
    print!(
        "{}",
        text.lines()
            .skip(1)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    );
    Ok(())
}

super::run_from!("evaluate", Evaluate);

#[cfg(test)]
mod tests {
    use super::*;
    use helmsman_env::TerminationReason;

    fn result(termination: TerminationReason) -> EvalResult {
        EvalResult {
            trajectory: Vec::new(),
            metrics: EvalMetrics {
                cumulative_gaussian_reward: 0.0,
                cumulative_reward: 0.0,
                mean_abs_cross_track: 0.0,
                final_abs_cross_track: 0.0,
                max_abs_cross_track: 0.0,
                rudder_travel: 0.0,
                rudder_saturated_fraction: 0.0,
                settle_time: None,
                duration: 1.0,
                steps: 1,
                reached_end: false,
                clipped_actions: 0,
            },
            termination,
        }
    }

    /// A vessel whose simulation fails is no episode result; an episode that ends on
    /// the path's end, off the path or at the time limit is one.
    #[test]
    fn a_failed_simulation_is_reported_and_an_ended_episode_is_not() {
        let why = simulation_failure(&result(TerminationReason::NonFiniteState { index: 2 }))
            .expect("a failure");
        assert!(why.contains("non-finite state component 2"), "{why}");
        for ended in [
            TerminationReason::TimeLimit,
            TerminationReason::EndOfPath,
            TerminationReason::OffPath { y_e: 4000.0 },
            TerminationReason::SpeedCollapse { speed: 0.1 },
        ] {
            assert_eq!(simulation_failure(&result(ended.clone())), None, "{ended}");
        }
    }

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    /// Options that do not apply are refused before anything is read or written.
    #[test]
    fn options_that_do_not_apply_are_refused() {
        let out = std::env::temp_dir().join(format!("helmsman-eval-opts-{}", std::process::id()));
        let o = out.display();
        for (cmd, says) in [
            (
                format!("--policy no-such-run --vessel tanker --out {o}"),
                "--vessel applies to --los only",
            ),
            (
                format!("--los --vessel mariner --current-dir 90 --out {o}"),
                "--current-speed <M_S>",
            ),
        ] {
            let e = format!("{:#}", run_from(args(&cmd)).expect_err(&cmd));
            assert!(e.contains(says), "{cmd}: {e}");
        }
        let e = format!(
            "{:#}",
            run_from(["--los", "--vessel", "mariner", "--out", ""]).expect_err("empty --out")
        );
        assert!(e.contains("--out <DIR>"), "{e}");
        assert!(!out.exists(), "a refused evaluation wrote its folder");
    }

    /// `--benchmark STUDY` runs the study's thesis-start episode: LOS on the Mariner there
    /// scores what the shipped straight-line result's `LOS` row scored at 0 m/s, bit for
    /// bit; it refuses the options it replaces and a study it cannot find.
    #[test]
    fn the_benchmark_of_a_study_gives_its_thesis_start_row() {
        let out = std::env::temp_dir().join(format!("helmsman-eval-bench-{}", std::process::id()));
        let o = out.display().to_string();
        run_from(args(&format!(
            "--los --vessel mariner --benchmark straight-line --out {o}"
        )))
        .expect("evaluates");
        let metrics = std::fs::read_to_string(out.join("metrics.toml")).expect("metrics");
        let reward = metrics
            .lines()
            .find_map(|l| l.strip_prefix("cumulative_gaussian_reward = "))
            .expect("a reward");
        let shipped = std::fs::read_to_string(crate::workspace::resolve(
            "docs/results/straight-line/runs.csv".as_ref(),
        ))
        .expect("shipped runs.csv");
        let row = shipped
            .lines()
            .find(|l| l.starts_with("mariner-0ms,LOS,fixed,,thesis-start,0,"))
            .expect("the shipped LOS row");
        assert_eq!(Some(reward), row.split(',').nth(6), "{row}");
        for (cmd, says) in [
            (
                format!("--los --vessel mariner --benchmark curved --time-limit 10 --out {o}"),
                "--time-limit",
            ),
            (
                format!("--los --vessel mariner --benchmark no-such-study --out {o}-x"),
                "nor a shipped study",
            ),
        ] {
            let e = format!("{:#}", run_from(args(&cmd)).expect_err(&cmd));
            assert!(e.contains(says), "{cmd}: {e}");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
