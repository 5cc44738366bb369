//! `helmsman evaluate`: one evaluation episode of a trained policy or of the LOS
//! baseline on a benchmark path.
//!
//! ```text
//! helmsman evaluate (--policy RUN_DIR | --los --vessel NAME) [--path table2|table3]
//!     [--scale S] [--acceptance-radius M] [--current-speed M_S --current-dir DEG] [--ssec]
//!     [--time-limit S] [--actuator mss|unlimited] --out DIR
//!
//! `--acceptance-radius` (table2 only) switches to the next leg within M metres of the
//! active leg's end waypoint. `--actuator unlimited` simulates the thesis's appendix
//! rudder (δ̇ = δ_c − δ, no rate limit) instead of MSS's rate-limited servo (`mss`, the
//! default for LOS; a policy keeps its run's recorded actuator unless the option is
//! given).
//! ```
//!
//! `RUN_DIR` is the output folder of `helmsman train` (or an experiment's
//! `runs/<name>/`). Writes `DIR/trajectory.csv`, `DIR/metrics.toml` and `DIR/plot.svg`.

use anyhow::{Context, Result, bail};
use helmsman_env::{
    Env, EnvConfig, EvalMetrics, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy,
    StepInfo, VesselKind,
};
use helmsman_vessel::RudderActuator;
use std::ffi::OsString;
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

use super::bounds::{ACCEPTANCE_RADIUS, CURRENT_SPEED, PATH_SCALE, TIME_LIMIT, bounded};

const USAGE: &str = "usage: helmsman evaluate (--policy RUN_DIR | --los --vessel NAME) \
[--path table2|table3] [--scale S] [--acceptance-radius M] [--current-speed M_S --current-dir DEG] [--ssec] [--time-limit S] [--actuator mss|unlimited] --out DIR";

/// The rudder actuator of a name (`--actuator`).
fn actuator(name: &str) -> Result<RudderActuator> {
    [RudderActuator::Mss, RudderActuator::Unlimited]
        .into_iter()
        .find(|a| a.name() == name)
        .with_context(|| format!("--actuator: `{name}` is neither mss nor unlimited"))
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

/// The controller to evaluate, its environment and its label: a finished run's policy
/// in the run's recorded environment, or LOS; `actuator`, when given, replaces the
/// environment's rudder actuator.
fn controller(
    policy_dir: Option<PathBuf>,
    los: bool,
    vessel: Option<VesselKind>,
    bench: &PathConfig,
    actuator: Option<RudderActuator>,
) -> Result<(PathFollowingEnv, Box<dyn Policy<StepInfo>>, String)> {
    let with = |mut base: EnvConfig| {
        base.rudder_actuator = actuator.unwrap_or(base.rudder_actuator);
        base
    };
    Ok(match (policy_dir, los) {
        (Some(dir), false) => {
            let run = RunDir::new(&dir);
            let base = with(finished_env(&run)?);
            let env = with_recorded_residual(eval_env(&base, bench)?, &run)?;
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
            (env, Box::new(pol), format!("{learner} ({})", dir.display()))
        }
        (None, true) => {
            let kind = vessel.context("--los needs --vessel")?;
            let base = with(EnvConfig {
                vessel: kind,
                ..EnvConfig::default()
            });
            (
                eval_env(&base, bench)?,
                Box::new(LosPolicy::new(los_autopilot(kind)?)),
                "LOS".to_owned(),
            )
        }
        _ => bail!("give exactly one of --policy RUN_DIR and --los\n{USAGE}"),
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
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let (mut policy_dir, mut los, mut vessel, mut out) =
        (None::<PathBuf>, false, None::<VesselKind>, None::<PathBuf>);
    let (mut path, mut scale, mut radius) = ("table2".to_owned(), 1.0f64, None::<f64>);
    let (mut speed, mut dir_deg, mut ssec, mut limit) = (None, None, false, 6000.0f64);
    let mut rudder = None::<RudderActuator>;
    while let Some(arg) = p.next()? {
        match arg {
            Long("policy") => policy_dir = Some(PathBuf::from(p.value()?)),
            Long("los") => los = true,
            Long("vessel") => vessel = Some(vessels::parse(&p.value()?.string()?)?),
            Long("path") => path = p.value()?.string()?,
            Long("scale") => scale = bounded(&mut p, "--scale", &PATH_SCALE)?,
            Long("acceptance-radius") => {
                radius = Some(bounded(&mut p, "--acceptance-radius", &ACCEPTANCE_RADIUS)?);
            }
            Long("current-speed") => {
                speed = Some(bounded(&mut p, "--current-speed", &CURRENT_SPEED)?);
            }
            Long("current-dir") => dir_deg = Some(super::number(&mut p, "--current-dir")?),
            Long("ssec") => ssec = true,
            Long("time-limit") => limit = bounded(&mut p, "--time-limit", &TIME_LIMIT)?,
            Long("actuator") => rudder = Some(actuator(&p.value()?.string()?)?),
            Long("out") => out = Some(PathBuf::from(p.value()?)),
            Short('h') | Long("help") => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(other.unexpected().into()),
        }
    }
    let Some(out) = out else {
        bail!("--out is required\n{USAGE}")
    };
    super::output_folder(&out)?;
    // Options that do not apply are refused, not ignored.
    if dir_deg.is_some() && speed.is_none() {
        bail!("--current-dir needs --current-speed");
    }
    if policy_dir.is_some() && vessel.is_some() {
        bail!(
            "--vessel applies to --los only: a policy is evaluated on the vessel its run \
             was trained on (its env.toml)"
        );
    }
    let (speed, dir_deg) = (speed.unwrap_or(0.0), dir_deg.unwrap_or(0.0));
    let bench = match path.as_str() {
        "table2" => PathConfig {
            acceptance_radius: radius,
            ..PathConfig::table2(scale)
        },
        "table3" if radius.is_some() => bail!("--acceptance-radius applies to table2 only"),
        "table3" => PathConfig::table3(scale),
        other => bail!("unknown --path `{other}` (table2 or table3)"),
    };
    let sc = EvalScenario {
        current: helmsman_vessel::Current {
            speed,
            direction: dir_deg.to_radians(),
        },
        time_limit: limit,
        ssec: ssec.then(helmsman_env::SsecConfig::default),
        ..EvalScenario::default()
    };
    let (mut env, mut policy, label) = controller(policy_dir, los, vessel, &bench, rudder)?;
    let kind = env.config().vessel;
    let res = run_eval(&mut env, policy.as_mut(), &sc)?;
    let note = format!(
        "# evaluate: {label}; path {path} ×{scale}; current {speed} m/s towards {dir_deg}°; ssec {ssec}; rudder actuator {}; git {}\n",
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
    let poly = path_polyline(&bench)?;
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

    fn args(s: &str) -> Vec<OsString> {
        s.split_whitespace().map(OsString::from).collect()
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
                "--current-dir needs --current-speed",
            ),
        ] {
            let e = format!("{:#}", run(args(&cmd)).expect_err(&cmd));
            assert!(e.contains(says), "{cmd}: {e}");
        }
        let e = format!(
            "{:#}",
            run(vec![
                "--los".into(),
                "--vessel".into(),
                "mariner".into(),
                "--out".into(),
                "".into()
            ])
            .expect_err("empty --out")
        );
        assert!(e.contains("--out \"\""), "{e}");
        assert!(!out.exists(), "a refused evaluation wrote its folder");
    }
}
