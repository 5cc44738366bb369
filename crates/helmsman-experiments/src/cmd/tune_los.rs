//! `helmsman tune-los`: a grid search of the LOS baseline's tuning on an experiment's
//! *training* distribution.
//!
//! ```text
//! helmsman tune-los [--config FILE] [--vessel NAME]... [--lambda L1,L2,...]
//!     [--lookahead-lpp D1,D2,...] --out DIR
//! ```
//!
//! For every vessel and training current of the experiment (default
//! `configs/experiments/straight-line.toml`) and every pair (λ, Δ/L_pp) of the grid, LOS
//! runs the same fixed validation episodes that select the learned agents (the training
//! environment with its random spawns and currents, never the benchmark path) and, for
//! reference only, the benchmark path in the evaluation condition that the training
//! current serves. The tuning with the best validation return is the one a user without
//! access to the test would choose. Writes `DIR/tune-los.csv` (one row per grid point)
//! and `DIR/tune-los.md` (per vessel and current: the grid, the chosen tuning and the
//! shipped `configs/los.toml` tuning).

use anyhow::{Context, Result, anyhow, bail};
use helmsman_env::{PathFollowingEnv, VesselKind, vessel_model};
use helmsman_frames::deg;
use helmsman_los::{LosConfig, LosVesselConfig};
use helmsman_vessel::Current;
use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::experiment::common::{
    LOS_CONFIG, LosPolicy, VALIDATION_EPISODES, benchmark_path, eval_env, run_eval, scenario,
    validate_policy, vessel_kind, vessel_title,
};
use crate::experiment::config::{ExperimentConfig, TrainCurrent};
use crate::experiment::resolve;
use crate::experiment::tables::{current_for, training_env};
use crate::meta::git_revision;

const USAGE: &str = "usage: helmsman tune-los [--config FILE] [--vessel NAME]... \
[--lambda L1,L2,...] [--lookahead-lpp D1,D2,...] --out DIR";

/// Default grid of the closed-loop heading pole λ, rad/s.
pub const DEFAULT_LAMBDAS: [f64; 5] = [0.05, 0.1, 0.15, 0.2, 0.3];
/// Default grid of the lookahead distance Δ in ship lengths L_pp.
pub const DEFAULT_LOOKAHEADS: [f64; 6] = [1.5, 2.0, 2.5, 3.0, 4.0, 6.0];

/// One grid point's scores.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Heading pole λ, rad/s.
    pub lambda: f64,
    /// Lookahead Δ / L_pp.
    pub lookahead_lpp: f64,
    /// Mean return over the validation episodes of the training environment.
    pub validation: f64,
    /// Cumulative Gaussian reward on the benchmark path in each evaluation condition
    /// (reference only).
    pub benchmark: Vec<f64>,
}

/// Parses a comma-separated list of positive finite numbers.
fn parse_list(name: &str, s: &str) -> Result<Vec<f64>> {
    let v = s
        .split(',')
        .map(|t| {
            let t = t.trim();
            let x: f64 = t
                .parse()
                .with_context(|| format!("{name}: `{t}` is not a number"))?;
            if !(x.is_finite() && x > 0.0) {
                bail!("{name}: `{t}` must be positive and finite");
            }
            Ok(x)
        })
        .collect::<Result<Vec<f64>>>()?;
    if v.is_empty() {
        bail!("{name}: empty list");
    }
    Ok(v)
}

/// Scores every grid point for one vessel and training current. `base` supplies the
/// feed-forward, integral and identification settings; λ and Δ are replaced.
pub fn sweep(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    current: TrainCurrent,
    conditions: &[Current],
    base: &LosVesselConfig,
    lambdas: &[f64],
    lookaheads: &[f64],
) -> Result<Vec<GridPoint>> {
    let variant = cfg
        .train
        .variants
        .first()
        .ok_or_else(|| anyhow!("the experiment has no observation variant"))?;
    let env_cfg = training_env(cfg, vessel, variant, current)?;
    let mut validation = PathFollowingEnv::new(env_cfg.clone()).map_err(|e| anyhow!("{e}"))?;
    let path = benchmark_path(cfg, vessel);
    let mut bench = eval_env(&env_cfg, &path)?;
    let model = vessel_model(vessel);
    let mut out = Vec::with_capacity(lambdas.len() * lookaheads.len());
    for &lambda in lambdas {
        for &lookahead_lpp in lookaheads {
            let tuning = LosVesselConfig {
                lambda,
                lookahead_lpp,
                ..*base
            };
            let los = crate::los_vessel::los_autopilot(model.as_ref(), &tuning).map_err(|e| {
                anyhow!(
                    "LOS for {} (λ {lambda}, Δ {lookahead_lpp}): {e}",
                    vessel.name()
                )
            })?;
            let score = validate_policy(&mut LosPolicy::new(los), &mut validation)
                .map_err(|e| anyhow!("validation: {e}"))?;
            let mut benchmark = Vec::with_capacity(conditions.len());
            for &c in conditions {
                let res = run_eval(
                    &mut bench,
                    &mut LosPolicy::new(los),
                    &scenario(cfg, c, false),
                )?;
                benchmark.push(res.metrics.cumulative_gaussian_reward);
            }
            out.push(GridPoint {
                lambda,
                lookahead_lpp,
                validation: score,
                benchmark,
            });
        }
    }
    Ok(out)
}

/// The grid point with the best validation return (the first of equals).
#[must_use]
pub fn best_by_validation(points: &[GridPoint]) -> Option<&GridPoint> {
    points
        .iter()
        .fold(None, |best: Option<&GridPoint>, p| match best {
            Some(b) if b.validation >= p.validation => Some(b),
            _ => Some(p),
        })
}

/// Benchmark scores joined by `/`, rounded.
fn scores(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.0}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Runs `helmsman tune-los`.
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let mut config = PathBuf::from("configs/experiments/straight-line.toml");
    let (mut vessels, mut out) = (Vec::<String>::new(), None::<PathBuf>);
    let mut lambdas = DEFAULT_LAMBDAS.to_vec();
    let mut lookaheads = DEFAULT_LOOKAHEADS.to_vec();
    while let Some(arg) = p.next()? {
        match arg {
            Long("config") => config = PathBuf::from(p.value()?),
            Long("vessel") => vessels.push(p.value()?.string()?),
            Long("lambda") => lambdas = parse_list("--lambda", &p.value()?.string()?)?,
            Long("lookahead-lpp") => {
                lookaheads = parse_list("--lookahead-lpp", &p.value()?.string()?)?;
            }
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
    let config = resolve(&config);
    let cfg = ExperimentConfig::from_file(&config)?;
    if vessels.is_empty() {
        vessels.clone_from(&cfg.vessels);
    }
    let shipped = LosConfig::load(&resolve(Path::new(LOS_CONFIG))).map_err(|e| anyhow!("{e}"))?;
    std::fs::create_dir_all(&out)?;
    let note = format!(
        "tune-los: config {}; {VALIDATION_EPISODES} validation episodes; git {}",
        config.display(),
        git_revision()
    );
    let mut csv = format!(
        "# {note}\nvessel,training_current,lambda,lookahead_lpp,validation_return,benchmark_current_speed,benchmark_return,shipped\n"
    );
    let mut md = format!(
        "# LOS tuning on the training distribution\n\n_{note}._\n\n\
         Each cell: mean return over the validation episodes of the training environment \
         (random spawns within the spawn range, any heading; the score that selects the \
         learned agents) / cumulative Gaussian reward on the benchmark path in each evaluation condition the training current serves (reference \
         only, not used to choose). Bold: best validation return. λ in rad/s, Δ in L_pp.\n"
    );
    for vname in &vessels {
        let vessel = vessel_kind(vname)?;
        let base = *shipped.vessel(vessel.name()).map_err(|e| anyhow!("{e}"))?;
        for &tc in &cfg.train.currents {
            // The evaluation conditions this training current serves.
            let conds: Vec<(f64, Current)> = cfg
                .evaluate
                .currents
                .iter()
                .filter(|c| current_for(&cfg, c.speed) == tc)
                .map(|c| {
                    (
                        c.speed,
                        Current {
                            speed: c.speed,
                            direction: deg(c.direction_deg),
                        },
                    )
                })
                .collect();
            if conds.is_empty() {
                continue;
            }
            let currents: Vec<Current> = conds.iter().map(|c| c.1).collect();
            eprintln!(
                "tune-los: {} with {} current, {} grid points",
                vessel.name(),
                tc.name(),
                lambdas.len() * lookaheads.len()
            );
            let points = sweep(&cfg, vessel, tc, &currents, &base, &lambdas, &lookaheads)?;
            // The shipped tuning: taken from the grid when it lies on it, else run once more.
            let shipped_point = match points
                .iter()
                .find(|q| q.lambda == base.lambda && q.lookahead_lpp == base.lookahead_lpp)
            {
                Some(q) => q.clone(),
                None => sweep(
                    &cfg,
                    vessel,
                    tc,
                    &currents,
                    &base,
                    &[base.lambda],
                    &[base.lookahead_lpp],
                )?
                .remove(0),
            };
            for q in points.iter().chain(std::iter::once(&shipped_point)) {
                let is_shipped = std::ptr::eq(q, &shipped_point);
                for ((speed, _), b) in conds.iter().zip(&q.benchmark) {
                    let _ = writeln!(
                        csv,
                        "{},{},{},{},{},{},{},{}",
                        vessel.name(),
                        tc.name(),
                        q.lambda,
                        q.lookahead_lpp,
                        q.validation,
                        speed,
                        b,
                        is_shipped
                    );
                }
            }
            let best = best_by_validation(&points).ok_or_else(|| anyhow!("empty grid"))?;
            let speeds = conds
                .iter()
                .map(|(s, _)| format!("{s} m/s"))
                .collect::<Vec<_>>()
                .join(", ");
            let _ = writeln!(
                md,
                "\n## {} — training current: {}; benchmark at {speeds}\n",
                vessel_title(vessel),
                tc.name(),
            );
            let _ = write!(md, "| λ \\ Δ |");
            for d in &lookaheads {
                let _ = write!(md, " {d} |");
            }
            let _ = write!(md, "\n|---|");
            for _ in &lookaheads {
                let _ = write!(md, "---:|");
            }
            md.push('\n');
            for (i, l) in lambdas.iter().enumerate() {
                let _ = write!(md, "| {l} |");
                for j in 0..lookaheads.len() {
                    let q = &points[i * lookaheads.len() + j];
                    let v = if std::ptr::eq(q, best) {
                        format!("**{:.0}**", q.validation)
                    } else {
                        format!("{:.0}", q.validation)
                    };
                    let _ = write!(md, " {v} / {} |", scores(&q.benchmark));
                }
                md.push('\n');
            }
            let summary = format!(
                "chosen by validation: λ = {}, Δ = {} L_pp (validation {:.0}, benchmark {}); \
                 shipped (`configs/los.toml`): λ = {}, Δ = {} L_pp (validation {:.0}, benchmark {})",
                best.lambda,
                best.lookahead_lpp,
                best.validation,
                scores(&best.benchmark),
                shipped_point.lambda,
                shipped_point.lookahead_lpp,
                shipped_point.validation,
                scores(&shipped_point.benchmark)
            );
            let _ = writeln!(md, "\n{}{}.", summary[..1].to_uppercase(), &summary[1..]);
            eprintln!("tune-los: {} {}: {summary}", vessel.name(), tc.name());
        }
    }
    std::fs::write(out.join("tune-los.csv"), csv)?;
    std::fs::write(out.join("tune-los.md"), md)?;
    eprintln!("tune-los: wrote {}", out.join("tune-los.md").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_are_parsed_and_bad_values_refused() {
        assert_eq!(
            parse_list("--x", "0.1, 2,3.5").unwrap(),
            vec![0.1, 2.0, 3.5]
        );
        assert!(parse_list("--x", "0.1,-2").is_err());
        assert!(parse_list("--x", "0.1,nan").is_err());
        assert!(parse_list("--x", "a").is_err());
        assert!(parse_list("--x", "").is_err());
    }

    #[test]
    fn shipped_point_scores_what_the_experiment_reports_for_los() {
        let mut cfg = ExperimentConfig::from_file(&resolve(Path::new(
            "configs/experiments/straight-line.toml",
        )))
        .expect("shipped config parses");
        cfg.make_quick();
        let shipped = LosConfig::load(&resolve(Path::new(LOS_CONFIG))).expect("los.toml");
        let base = *shipped.vessel("mariner").expect("mariner");
        let still = Current::default();
        let pts = sweep(
            &cfg,
            VesselKind::Mariner,
            TrainCurrent::None,
            &[still],
            &base,
            &[base.lambda, 0.05],
            &[base.lookahead_lpp],
        )
        .expect("sweep runs");
        assert_eq!(pts.len(), 2);
        // The benchmark score of the shipped tuning, as the tables compute it.
        let env_cfg = training_env(
            &cfg,
            VesselKind::Mariner,
            &cfg.train.variants[0],
            TrainCurrent::None,
        )
        .expect("env");
        let mut env = eval_env(&env_cfg, &benchmark_path(&cfg, VesselKind::Mariner)).expect("env");
        let mut los = LosPolicy::new(
            crate::experiment::common::los_autopilot(VesselKind::Mariner).expect("los"),
        );
        let direct = run_eval(&mut env, &mut los, &scenario(&cfg, still, false)).expect("eval");
        assert_eq!(
            pts[0].benchmark,
            vec![direct.metrics.cumulative_gaussian_reward]
        );
        // Returns are bounded by one point per step (quick: 200-step validation episodes,
        // 300 s benchmark), and the tuning matters.
        for p in &pts {
            assert!(p.validation.is_finite() && p.validation <= 200.0, "{p:?}");
            assert!((0.0..=301.0).contains(&p.benchmark[0]), "{p:?}");
        }
        assert_ne!(pts[0].validation, pts[1].validation);
    }

    #[test]
    fn best_is_the_highest_validation_return_first_of_equals() {
        let g = |l, v| GridPoint {
            lambda: l,
            lookahead_lpp: 1.0,
            validation: v,
            benchmark: vec![-v],
        };
        let pts = [g(0.1, 3.0), g(0.2, 7.0), g(0.3, 7.0), g(0.4, -1.0)];
        assert_eq!(best_by_validation(&pts).unwrap().lambda, 0.2);
        assert!(best_by_validation(&[]).is_none());
    }
}
