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

use anyhow::{Context, Result, bail};
use helmsman_env::VesselKind;
use helmsman_los::{LosConfig, LosVesselConfig, MAX_LAMBDA, MAX_LOOKAHEAD_LPP};
use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::baselines::tuning::{
    DEFAULT_LAMBDAS, DEFAULT_LOOKAHEADS, Grid, GridPoint, best_by_validation, sweep,
};
use crate::baselines::{los_config, vessel_tuning};
use crate::config::{ExperimentConfig, TrainCurrent};
use crate::evaluation::{VALIDATION_EPISODES, conditions};
use crate::plan::current_for;
use crate::report::provenance::git_revision;
use crate::report::write_text;
use crate::vessels;
use crate::workspace::{LOS_CONFIG, resolve};

const USAGE: &str = "usage: helmsman tune-los [--config FILE] [--vessel NAME]... \
[--lambda L1,L2,...] [--lookahead-lpp D1,D2,...] --out DIR";

/// Parsed arguments.
#[derive(Debug)]
struct Args {
    config: PathBuf,
    vessels: Vec<VesselKind>,
    lambdas: Vec<f64>,
    lookaheads: Vec<f64>,
    out: PathBuf,
}

/// Parses a comma-separated list of numbers in `(0, max]`; `unit` names their unit in
/// the error.
fn parse_list(name: &str, s: &str, max: f64, unit: &str) -> Result<Vec<f64>> {
    let v = s
        .split(',')
        .map(|t| {
            let t = t.trim();
            let x: f64 = t
                .parse()
                .with_context(|| format!("{name}: `{t}` is not a number"))?;
            if !(x.is_finite() && x > 0.0 && x <= max) {
                bail!("{name}: `{t}` is outside the allowed range (0, {max}] {unit}");
            }
            Ok(x)
        })
        .collect::<Result<Vec<f64>>>()?;
    if v.is_empty() {
        bail!("{name}: empty list");
    }
    Ok(v)
}

/// Parses the arguments; `Ok(None)` when help was asked for.
fn parse(args: Vec<OsString>) -> Result<Option<Args>> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let mut config = PathBuf::from("configs/experiments/straight-line.toml");
    let (mut vessels, mut out) = (Vec::new(), None::<PathBuf>);
    let mut lambdas = DEFAULT_LAMBDAS.to_vec();
    let mut lookaheads = DEFAULT_LOOKAHEADS.to_vec();
    while let Some(arg) = p.next()? {
        match arg {
            Long("config") => config = PathBuf::from(p.value()?),
            Long("vessel") => vessels.push(vessels::parse(&p.value()?.string()?)?),
            Long("lambda") => {
                lambdas = parse_list("--lambda", &p.value()?.string()?, MAX_LAMBDA, "rad/s")?;
            }
            Long("lookahead-lpp") => {
                let v = p.value()?.string()?;
                lookaheads = parse_list("--lookahead-lpp", &v, MAX_LOOKAHEAD_LPP, "L_pp")?;
            }
            Long("out") => out = Some(PathBuf::from(p.value()?)),
            Short('h') | Long("help") => return Ok(None),
            other => return Err(other.unexpected().into()),
        }
    }
    let Some(out) = out else {
        bail!("--out is required\n{USAGE}")
    };
    super::output_folder(&out)?;
    Ok(Some(Args {
        config,
        vessels,
        lambdas,
        lookaheads,
        out,
    }))
}

/// Benchmark scores joined by `/`, rounded.
fn scores(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.0}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The sweep of one vessel and training current with the shipped tuning's scores.
struct Sweep {
    vessel: VesselKind,
    current: TrainCurrent,
    /// Evaluation condition speeds the training current serves, m/s.
    speeds: Vec<f64>,
    points: Vec<GridPoint>,
    shipped: GridPoint,
}

/// Runs one sweep; `None` when the training current serves no evaluation condition.
fn run_sweep(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    tc: TrainCurrent,
    base: &LosVesselConfig,
    grid: Grid<'_>,
) -> Result<Option<Sweep>> {
    let conds: Vec<_> = conditions(cfg)
        .into_iter()
        .filter(|c| current_for(cfg, c.current.speed) == tc)
        .collect();
    if conds.is_empty() {
        return Ok(None);
    }
    let currents: Vec<_> = conds.iter().map(|c| c.current).collect();
    eprintln!(
        "tune-los: {} with {} current, {} grid points",
        vessel.name(),
        tc.name(),
        grid.lambdas.len() * grid.lookaheads.len()
    );
    let points = sweep(cfg, vessel, tc, &currents, base, grid)?;
    // The shipped tuning: taken from the grid when it lies on it, else run once more.
    let on_grid = points
        .iter()
        .find(|q| q.lambda == base.lambda && q.lookahead_lpp == base.lookahead_lpp)
        .cloned();
    let shipped = match on_grid {
        Some(q) => q,
        None => {
            let one = Grid {
                lambdas: &[base.lambda],
                lookaheads: &[base.lookahead_lpp],
            };
            sweep(cfg, vessel, tc, &currents, base, one)?.remove(0)
        }
    };
    Ok(Some(Sweep {
        vessel,
        current: tc,
        speeds: conds.iter().map(|c| c.current.speed).collect(),
        points,
        shipped,
    }))
}

impl Sweep {
    /// The CSV rows: every grid point, then the shipped tuning.
    fn csv(&self, csv: &mut String) {
        let rows = self
            .points
            .iter()
            .map(|q| (q, false))
            .chain([(&self.shipped, true)]);
        for (q, is_shipped) in rows {
            for (speed, b) in self.speeds.iter().zip(&q.benchmark) {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{speed},{b},{is_shipped}",
                    self.vessel.name(),
                    self.current.name(),
                    q.lambda,
                    q.lookahead_lpp,
                    q.validation,
                );
            }
        }
    }

    /// The Markdown section: the grid table and the chosen and shipped tunings.
    fn markdown(&self, grid: Grid<'_>, md: &mut String) -> Result<String> {
        let best = best_by_validation(&self.points).context("empty grid")?;
        let speeds: Vec<String> = self.speeds.iter().map(|s| format!("{s} m/s")).collect();
        let _ = writeln!(
            md,
            "\n## {} — training current: {}; benchmark at {}\n",
            vessels::title(self.vessel),
            self.current.name(),
            speeds.join(", ")
        );
        let _ = write!(md, "| λ \\ Δ |");
        for d in grid.lookaheads {
            let _ = write!(md, " {d} |");
        }
        let _ = writeln!(md, "\n|---|{}", "---:|".repeat(grid.lookaheads.len()));
        for (i, l) in grid.lambdas.iter().enumerate() {
            let _ = write!(md, "| {l} |");
            for q in &self.points[i * grid.lookaheads.len()..(i + 1) * grid.lookaheads.len()] {
                let v = format!("{:.0}", q.validation);
                let v = if std::ptr::eq(q, best) {
                    format!("**{v}**")
                } else {
                    v
                };
                let _ = write!(md, " {v} / {} |", scores(&q.benchmark));
            }
            md.push('\n');
        }
        let s = &self.shipped;
        let summary = format!(
            "chosen by validation: λ = {}, Δ = {} L_pp (validation {:.0}, benchmark {}); \
             shipped (`configs/los.toml`): λ = {}, Δ = {} L_pp (validation {:.0}, benchmark {})",
            best.lambda,
            best.lookahead_lpp,
            best.validation,
            scores(&best.benchmark),
            s.lambda,
            s.lookahead_lpp,
            s.validation,
            scores(&s.benchmark)
        );
        let _ = writeln!(md, "\n{}{}.", summary[..1].to_uppercase(), &summary[1..]);
        Ok(summary)
    }
}

/// Runs `helmsman tune-los`.
///
/// # Errors
/// Bad arguments, an unreadable config, or a failing sweep.
pub fn run(args: Vec<OsString>) -> Result<()> {
    let Some(mut a) = parse(args)? else {
        println!("{USAGE}");
        return Ok(());
    };
    let config = resolve(&a.config);
    let cfg = ExperimentConfig::from_file(&config)?;
    if a.vessels.is_empty() {
        a.vessels.clone_from(&cfg.vessels);
    }
    let shipped: LosConfig = los_config(Path::new(LOS_CONFIG))?;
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
    let grid = Grid {
        lambdas: &a.lambdas,
        lookaheads: &a.lookaheads,
    };
    for &vessel in &a.vessels {
        let base = vessel_tuning(&shipped, vessel);
        for &tc in &cfg.train.currents {
            let Some(s) = run_sweep(&cfg, vessel, tc, &base, grid)? else {
                continue;
            };
            s.csv(&mut csv);
            let summary = s.markdown(grid, &mut md)?;
            eprintln!("tune-los: {} {}: {summary}", vessel.name(), tc.name());
        }
    }
    write_text(&a.out.join("tune-los.csv"), &csv)?;
    write_text(&a.out.join("tune-los.md"), &md)?;
    eprintln!("tune-los: wrote {}", a.out.join("tune-los.md").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::{LosPolicy, los_autopilot};
    use crate::evaluation::{benchmark_path, eval_env, run_eval, scenario};
    use crate::plan::training_env;
    use helmsman_vessel::Current;

    #[test]
    fn lists_are_parsed_and_bad_values_refused() {
        let list = |s: &str| parse_list("--x", s, 10.0, "rad/s");
        assert_eq!(list("0.1, 2,3.5").unwrap(), vec![0.1, 2.0, 3.5]);
        assert!(list("0.1,-2").is_err());
        assert!(list("0.1,nan").is_err());
        assert!(list("a").is_err());
        assert!(list("").is_err());
        let e = list("0.1,1e300").unwrap_err().to_string();
        assert_eq!(e, "--x: `1e300` is outside the allowed range (0, 10] rad/s");
    }

    #[test]
    fn shipped_point_scores_what_the_experiment_reports_for_los() {
        let mut cfg = ExperimentConfig::from_file(&resolve(Path::new(
            "configs/experiments/straight-line.toml",
        )))
        .expect("shipped config parses");
        cfg.make_quick();
        let shipped = los_config(Path::new(LOS_CONFIG)).expect("los.toml");
        let base = vessel_tuning(&shipped, VesselKind::Mariner);
        let still = Current::default();
        let grid = Grid {
            lambdas: &[base.lambda, 0.05],
            lookaheads: &[base.lookahead_lpp],
        };
        let pts = sweep(
            &cfg,
            VesselKind::Mariner,
            TrainCurrent::None,
            &[still],
            &base,
            grid,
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
        let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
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
}
