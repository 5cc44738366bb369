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
    Env, EnvConfig, EvalMetrics, EvalScenario, PathConfig, PathFollowingEnv, Policy, StepInfo,
    VesselKind,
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

const USAGE: &str = "usage: helmsman evaluate (--policy RUN_DIR | --los --vessel NAME) \
[--path table2|table3] [--scale S] [--acceptance-radius M] [--current-speed M_S --current-dir DEG] [--ssec] [--time-limit S] [--actuator mss|unlimited] --out DIR";

/// The rudder actuator of a name (`--actuator`).
fn actuator(name: &str) -> Result<RudderActuator> {
    [RudderActuator::Mss, RudderActuator::Unlimited]
        .into_iter()
        .find(|a| a.name() == name)
        .with_context(|| format!("--actuator: `{name}` is neither mss nor unlimited"))
}

/// The environment a finished run (trained by DDPG, or by random search) recorded.
fn finished_env(run: &RunDir) -> Result<EnvConfig> {
    if crate::training::ars::is_search_run(run) {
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
    let (mut speed, mut dir_deg, mut ssec, mut limit) = (0.0f64, 0.0f64, false, 6000.0f64);
    let mut rudder = None::<RudderActuator>;
    while let Some(arg) = p.next()? {
        match arg {
            Long("policy") => policy_dir = Some(PathBuf::from(p.value()?)),
            Long("los") => los = true,
            Long("vessel") => vessel = Some(vessels::parse(&p.value()?.string()?)?),
            Long("path") => path = p.value()?.string()?,
            Long("scale") => scale = super::number(&mut p, "--scale")?,
            Long("acceptance-radius") => {
                radius = Some(super::number(&mut p, "--acceptance-radius")?);
            }
            Long("current-speed") => speed = super::number(&mut p, "--current-speed")?,
            Long("current-dir") => dir_deg = super::number(&mut p, "--current-dir")?,
            Long("ssec") => ssec = true,
            Long("time-limit") => limit = super::number(&mut p, "--time-limit")?,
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
    let text = metrics_toml(&note, &res.metrics);
    write_text(&out.join("metrics.toml"), &text)?;
    let poly = path_polyline(&bench)?;
    let fig = comparison_figure(
        &format!("{label} on {path}"),
        &poly,
        &[(label.clone(), res.clone())],
        vessels::rudder_display_sign(kind),
    );
    write_svg(&fig, &out.join("plot.svg"))?;
    print!(
        "{}",
        text.lines()
            .skip(1)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    );
    Ok(())
}
