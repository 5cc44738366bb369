//! Evaluation: the fixed validation episodes that select agents and tunings, the
//! benchmark path of each vessel, evaluation runs, and the typed grid of their metrics
//! (one cell per controller row and vessel × condition column, one entry per seed).
//! [`suite`] runs every controller from many seeded starts and [`verdict`] holds its
//! statistics (paired 95 % intervals, win / tie / loss); [`combine`] merges the suites of
//! several runs for one verdict over all of them, and [`chosen`] reads back the rows an
//! earlier verdict chose.
//!
//! ```
//! use helmsman_experiments::evaluation::MetricsGrid;
//! let grid = MetricsGrid::new(vec!["LOS".into()], 2);
//! assert_eq!(grid.mean(0, 1, &|m| Some(m.duration)), None); // nothing evaluated yet
//! ```

use helmsman_env::{
    CurrentConfig, Env, EnvConfig, EvalMetrics, EvalResult, EvalScenario, PathConfig,
    PathFollowingEnv, Policy, SsecConfig, StepInfo, VesselKind, evaluate, vessel_model,
};
use helmsman_frames::deg;
use helmsman_vessel::Current;
use std::path::PathBuf;

use crate::config::{BenchmarkPath, ExperimentConfig};
use crate::error::{Error, Result};

pub mod chosen;
pub mod combine;
pub mod suite;
pub mod verdict;

pub use crate::config::VALIDATION_EPISODES;
/// Seeds of the validation episodes start here (training episodes use other seeds).
const VALIDATION_SEED: u64 = 0x5EED_0000_0000;
/// The first validation episode's seed, for planners that keep other sets apart.
pub const VALIDATION_SEED_BASE: u64 = VALIDATION_SEED;
/// Cross-track error (m) beyond which an evaluation run counts as diverged.
pub const EVAL_MAX_CROSS_TRACK: f64 = 10_000.0;

/// Mean return of `policy` over the fixed validation episodes of `env` (its random
/// spawns and currents drawn from fixed seeds).
///
/// # Errors
/// [`Error::Episode`] when an episode fails.
pub fn validate_policy(
    policy: &mut dyn Policy<StepInfo>,
    env: &mut PathFollowingEnv,
) -> Result<f64> {
    validate_over(policy, env, VALIDATION_EPISODES)
}

/// Mean return of `policy` over the first `episodes` fixed validation episodes of `env`
/// (the first [`VALIDATION_EPISODES`] are [`validate_policy`]'s; 0 for none).
///
/// # Errors
/// [`Error::Episode`] when an episode fails.
pub fn validate_over(
    policy: &mut dyn Policy<StepInfo>,
    env: &mut PathFollowingEnv,
    episodes: u64,
) -> Result<f64> {
    if episodes == 0 {
        return Ok(0.0);
    }
    let fail = |source| Error::Episode {
        what: "validation",
        source: Box::new(source),
    };
    let mut total = 0.0;
    for k in 0..episodes {
        policy.reset();
        let (mut obs, mut info) = env.reset(VALIDATION_SEED + k).map_err(fail)?;
        loop {
            let a = policy.act(&obs, &info);
            let s = env.step(&a).map_err(fail)?;
            total += s.reward;
            if s.terminated || s.truncated {
                break;
            }
            obs = s.observation;
            info = s.info;
        }
    }
    Ok(total / episodes as f64)
}

/// The benchmark path of a vessel: Table 2 or the Table 3 spline (`evaluate.path`), the
/// tanker's scaled by `evaluate.tanker_path_scale`, with the circle of acceptance of
/// `evaluate.acceptance_radius_lpp` ship lengths on the straight path.
#[must_use]
pub fn benchmark_path(cfg: &ExperimentConfig, vessel: VesselKind) -> PathConfig {
    let scale = if vessel == VesselKind::Tanker {
        cfg.evaluate.tanker_path_scale
    } else {
        1.0
    };
    match cfg.evaluate.path {
        BenchmarkPath::Table3 => PathConfig::table3(scale),
        BenchmarkPath::Table2 => PathConfig {
            acceptance_radius: cfg
                .evaluate
                .acceptance_radius_lpp
                .map(|k| k * vessel_model(vessel).length()),
            ..PathConfig::table2(scale)
        },
    }
}

/// An evaluation environment: the training config of a controller with the benchmark
/// path put in place of the training path.
///
/// # Errors
/// [`Error::Env`] for an environment that cannot be built.
pub fn eval_env(base: &EnvConfig, path: &PathConfig) -> Result<PathFollowingEnv> {
    let mut cfg = base.clone();
    cfg.path = path.clone();
    cfg.current = CurrentConfig::default();
    // The training threshold (three spawn radii) would end a benchmark run while a slow
    // vessel is still turning towards a path that starts 1 km away (the tanker on the ×2
    // spline); an evaluation only ends early for a vessel that is truly lost.
    cfg.termination.max_cross_track = cfg.termination.max_cross_track.max(EVAL_MAX_CROSS_TRACK);
    PathFollowingEnv::new(cfg).map_err(|source| Error::Env {
        path: PathBuf::from("(evaluation environment)"),
        source: Box::new(source),
    })
}

/// The evaluation environment of a learned run: [`eval_env`] with the run's residual
/// base attached when it has one.
///
/// # Errors
/// As [`eval_env`], and an unusable residual base.
pub fn learned_env(spec: &crate::plan::TrainSpec, path: &PathConfig) -> Result<PathFollowingEnv> {
    crate::baselines::residual::with_residual(eval_env(&spec.env, path)?, spec.residual.as_ref())
}

/// An evaluation scenario of the experiment settings.
#[must_use]
pub fn scenario(cfg: &ExperimentConfig, current: Current, ssec: bool) -> EvalScenario {
    EvalScenario {
        current,
        time_limit: cfg.evaluate.time_limit,
        ssec: ssec.then(|| SsecConfig {
            k_i: cfg.evaluate.ssec_gain,
            limit: cfg.evaluate.ssec_limit,
            ..SsecConfig::default()
        }),
        ..EvalScenario::default()
    }
}

/// Runs one evaluation.
///
/// # Errors
/// [`Error::Episode`].
pub fn run_eval(
    env: &mut PathFollowingEnv,
    policy: &mut dyn Policy<StepInfo>,
    sc: &EvalScenario,
) -> Result<EvalResult> {
    evaluate(env, policy, sc).map_err(|source| Error::Episode {
        what: "evaluation",
        source: Box::new(source),
    })
}

/// An evaluation condition: a constant current and its column label.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Column label, e.g. `0 m/s`, `0.9 m/s`.
    pub label: String,
    /// The current.
    pub current: Current,
}

impl Condition {
    /// The label as a folder or file name part: `0ms`, `0p9ms`.
    #[must_use]
    pub fn slug(&self) -> String {
        self.label.replace([' ', '/'], "").replace('.', "p")
    }
}

/// The evaluation conditions of an experiment (`evaluate.currents`).
#[must_use]
pub fn conditions(cfg: &ExperimentConfig) -> Vec<Condition> {
    cfg.evaluate
        .currents
        .iter()
        .map(|c| Condition {
            label: if c.speed == 0.0 {
                "0 m/s".to_owned()
            } else {
                format!("{} m/s", c.speed)
            },
            current: Current {
                speed: c.speed,
                direction: deg(c.direction_deg),
            },
        })
        .collect()
}

/// One evaluation run of a controller, placed in the grid.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Row (controller) of the grid.
    pub row: usize,
    /// Column (vessel × condition) of the grid.
    pub col: usize,
    /// Trajectory file, relative to the experiment's `eval/` folder.
    pub file: PathBuf,
    /// Extra provenance lines (`# ...\n`) of the trajectory file.
    pub note: String,
    /// Whether the run is drawn in the figures (the first seed's).
    pub shown: bool,
    /// The run.
    pub result: EvalResult,
}

/// Metrics of every evaluation run: `cells[row][col]` holds one entry per seed.
#[derive(Debug, Clone)]
pub struct MetricsGrid {
    /// Row labels (controllers).
    pub rows: Vec<String>,
    cells: Vec<Vec<Vec<EvalMetrics>>>,
}

impl MetricsGrid {
    /// An empty grid of `rows` × `columns`.
    #[must_use]
    pub fn new(rows: Vec<String>, columns: usize) -> Self {
        let cells = vec![vec![Vec::new(); columns]; rows.len()];
        Self { rows, cells }
    }

    /// A grid of the outcomes' metrics.
    #[must_use]
    pub fn from_outcomes(rows: Vec<String>, columns: usize, outcomes: &[Outcome]) -> Self {
        let mut g = Self::new(rows, columns);
        for o in outcomes {
            g.push(o.row, o.col, o.result.metrics.clone());
        }
        g
    }

    /// Adds one run's metrics to a cell (out-of-range cells are ignored).
    pub fn push(&mut self, row: usize, col: usize, m: EvalMetrics) {
        if let Some(cell) = self.cells.get_mut(row).and_then(|r| r.get_mut(col)) {
            cell.push(m);
        }
    }

    /// Number of columns.
    #[must_use]
    pub fn columns(&self) -> usize {
        self.cells.first().map_or(0, Vec::len)
    }

    /// Mean of `f` over the seeds of a cell; `None` for an empty cell or when `f` is
    /// `None` for any seed.
    #[must_use]
    pub fn mean(
        &self,
        row: usize,
        col: usize,
        f: &dyn Fn(&EvalMetrics) -> Option<f64>,
    ) -> Option<f64> {
        let v = self.values(row, col, f)?;
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }

    /// `f` of every seed of a cell; `None` when `f` is `None` for any seed.
    fn values(
        &self,
        row: usize,
        col: usize,
        f: &dyn Fn(&EvalMetrics) -> Option<f64>,
    ) -> Option<Vec<f64>> {
        self.cells.get(row)?.get(col)?.iter().map(f).collect()
    }

    /// Sample standard deviation of `f` over the seeds of a cell; `None` for fewer than
    /// two seeds or when `f` is `None` for any seed.
    #[must_use]
    pub fn spread(
        &self,
        row: usize,
        col: usize,
        f: &dyn Fn(&EvalMetrics) -> Option<f64>,
    ) -> Option<f64> {
        let v = self.values(row, col, f)?;
        if v.len() < 2 {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        Some((v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
    }

    /// One row's spreads ([`Self::spread`]), column by column.
    #[must_use]
    pub fn row_spreads(
        &self,
        row: usize,
        f: &dyn Fn(&EvalMetrics) -> Option<f64>,
    ) -> Vec<Option<f64>> {
        (0..self.columns())
            .map(|c| self.spread(row, c, f))
            .collect()
    }

    /// One row's means, column by column.
    #[must_use]
    pub fn row_means(
        &self,
        row: usize,
        f: &dyn Fn(&EvalMetrics) -> Option<f64>,
    ) -> Vec<Option<f64>> {
        (0..self.columns()).map(|c| self.mean(row, c, f)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Metrics of a real (10 s, rudder amidships) run with two fields set.
    fn metrics(reward: f64, settle: Option<f64>) -> EvalMetrics {
        struct Amidships;
        impl Policy<StepInfo> for Amidships {
            fn act(&mut self, _: &[f64], _: &StepInfo) -> Vec<f64> {
                vec![0.0]
            }
        }
        let mut env = eval_env(&EnvConfig::default(), &PathConfig::table2(1.0)).expect("env");
        let sc = EvalScenario {
            time_limit: 10.0,
            ..EvalScenario::default()
        };
        let mut m = run_eval(&mut env, &mut Amidships, &sc)
            .expect("run")
            .metrics;
        m.cumulative_gaussian_reward = reward;
        m.settle_time = settle;
        m
    }

    #[test]
    fn grid_spread_is_the_sample_standard_deviation_over_seeds() {
        let mut g = MetricsGrid::new(vec!["a".into()], 1);
        let f = |m: &EvalMetrics| Some(m.cumulative_gaussian_reward);
        g.push(0, 0, metrics(1.0, None));
        assert_eq!(g.spread(0, 0, &f), None, "one seed has no spread");
        g.push(0, 0, metrics(3.0, None));
        g.push(0, 0, metrics(8.0, None));
        // mean 4; squared deviations 9 + 1 + 16 = 26; / (3 − 1) = 13
        let sd = g.spread(0, 0, &f).expect("three seeds");
        assert!((sd - 13f64.sqrt()).abs() < 1e-12, "{sd}");
        assert_eq!(g.row_spreads(0, &f).len(), 1);
    }

    #[test]
    fn grid_means_over_seeds_and_leaves_unreached_cells_empty() {
        let mut g = MetricsGrid::new(vec!["LOS".into(), "DRL".into()], 2);
        g.push(0, 1, metrics(10.0, Some(100.0)));
        g.push(0, 1, metrics(20.0, None));
        g.push(1, 0, metrics(-4.0, Some(50.0)));
        g.push(5, 0, metrics(1.0, None)); // outside the grid: ignored
        let reward = |m: &EvalMetrics| Some(m.cumulative_gaussian_reward);
        assert_eq!(g.columns(), 2);
        assert_eq!(g.mean(0, 1, &reward), Some(15.0));
        assert_eq!(g.row_means(1, &reward), vec![Some(-4.0), None]);
        // A metric one seed never reached makes the cell's mean undefined.
        assert_eq!(g.mean(0, 1, &|m| m.settle_time), None);
        assert_eq!(g.mean(1, 0, &|m| m.settle_time), Some(50.0));
    }

    #[test]
    fn conditions_are_labelled_and_slugged_as_the_result_folders() {
        let cfg = ExperimentConfig::default();
        let c = conditions(&cfg);
        assert_eq!(c.len(), 2);
        assert_eq!(
            (c[0].label.as_str(), c[0].slug()),
            ("0 m/s", "0ms".to_owned())
        );
        assert_eq!(
            (c[1].label.as_str(), c[1].slug()),
            ("0.9 m/s", "0p9ms".to_owned())
        );
        assert!((c[1].current.direction - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    }
}
