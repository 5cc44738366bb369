//! The multi-start suite: N seeded starts per vessel × current cell, drawn from the
//! training spawn distribution on the benchmark path, the same starts for every
//! controller; per controller and cell the mean cumulative Gaussian reward with its 95 %
//! interval (over starts and training seeds, [`super::verdict`]), and per cell the
//! verdict of the best learned controller against the best baseline.
//!
//! ```
//! use helmsman_env::{EnvConfig, PathConfig};
//! use helmsman_experiments::evaluation::suite::draw_starts;
//! let starts = draw_starts(&EnvConfig::default(), &PathConfig::table2(1.0), 3, 7)?;
//! assert_eq!(starts.len(), 3);
//! // Within `spawn.max_distance` (1 km) of the first Table 2 leg's line.
//! assert!(starts.iter().all(|s| s.north.abs() < 2e4));
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use helmsman_env::{
    Env, EnvConfig, EvalMetrics, EvalScenario, PathConfig, PathFollowingEnv, Policy, StartPose,
    StepInfo,
};

use super::verdict::{Interval, Verdict, mean_interval};
use super::{eval_env, run_eval};
use crate::error::{Error, Result};

/// The starts of a suite: start `k` is the pose the environment of `base` (with the
/// benchmark path `path`, no fixed start) spawns after `reset(seed + k)`.
///
/// # Errors
/// [`Error::Env`] for an environment that cannot be built, [`Error::Episode`] for a
/// failed reset.
pub fn draw_starts(
    base: &EnvConfig,
    path: &PathConfig,
    n: usize,
    seed: u64,
) -> Result<Vec<StartPose>> {
    let mut env = eval_env(base, path)?;
    (0..n as u64)
        .map(|k| {
            let (_, info) = env
                .reset(seed.wrapping_add(k))
                .map_err(|source| Error::Episode {
                    what: "suite start",
                    source: Box::new(source),
                })?;
            Ok(StartPose {
                north: info.pose.north,
                east: info.pose.east,
                psi: info.pose.psi,
            })
        })
        .collect()
}

/// Runs `policy` from every start with the scenario `sc` (its start replaced) and
/// returns the metrics of each run, in the order of `starts`.
///
/// # Errors
/// [`Error::Episode`] when a run fails.
pub fn run_starts(
    env: &mut PathFollowingEnv,
    policy: &mut dyn Policy<StepInfo>,
    sc: &EvalScenario,
    starts: &[StartPose],
) -> Result<Vec<EvalMetrics>> {
    starts
        .iter()
        .map(|&start| {
            let sc = EvalScenario { start, ..*sc };
            Ok(run_eval(env, policy, &sc)?.metrics)
        })
        .collect()
}

/// What the suite keeps of one run: the scores of its summary and verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunScore {
    /// Cumulative Gaussian reward (the suite's score).
    pub reward: f64,
    /// Mean |y_e| over the run, m.
    pub mean_abs_ye: f64,
    /// Rudder travel ∫|δ̇| dt, rad.
    pub rudder_travel: f64,
    /// Share of the run's time with the rudder hard over, in [0, 1].
    pub hard_over_fraction: f64,
    /// |y_e| at the run's end, m.
    pub final_abs_ye: f64,
}

impl From<&EvalMetrics> for RunScore {
    fn from(m: &EvalMetrics) -> Self {
        Self {
            reward: m.cumulative_gaussian_reward,
            mean_abs_ye: m.mean_abs_cross_track,
            rudder_travel: m.rudder_travel,
            hard_over_fraction: m.rudder_saturated_fraction,
            final_abs_ye: m.final_abs_cross_track,
        }
    }
}

/// One training seed's runs of a controller in a cell, start by start (a baseline has
/// one such list, without a seed).
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRuns {
    /// The training seed of a learned controller; `None` for a baseline.
    pub seed: Option<u64>,
    /// The runs, in the order of the cell's starts.
    pub runs: Vec<RunScore>,
}

/// The suite's runs: `cells[row][col]` holds one [`SeedRuns`] per training seed, one row
/// per controller, one column per vessel × current cell, with each column's starts.
#[derive(Debug, Clone)]
pub struct SuiteGrid {
    /// Controller names (rows), as in the tables.
    pub rows: Vec<String>,
    /// Cell names (columns), as the table columns: `Mariner 0 m/s`.
    pub columns: Vec<String>,
    cells: Vec<Vec<Vec<SeedRuns>>>,
    starts: Vec<Vec<StartPose>>,
}

impl SuiteGrid {
    /// An empty grid.
    #[must_use]
    pub fn new(rows: Vec<String>, columns: Vec<String>) -> Self {
        let cells = vec![vec![Vec::new(); columns.len()]; rows.len()];
        let starts = vec![Vec::new(); columns.len()];
        Self {
            rows,
            columns,
            cells,
            starts,
        }
    }

    /// Adds one seed's runs over the starts to a cell (out-of-range cells are ignored).
    pub fn push(&mut self, row: usize, col: usize, runs: Vec<EvalMetrics>) {
        let runs = runs.iter().map(RunScore::from).collect();
        self.push_seed(row, col, SeedRuns { seed: None, runs });
    }

    /// Adds one seed's runs to a cell (out-of-range cells are ignored).
    pub fn push_seed(&mut self, row: usize, col: usize, runs: SeedRuns) {
        if let Some(cell) = self.cells.get_mut(row).and_then(|r| r.get_mut(col)) {
            cell.push(runs);
        }
    }

    /// Records the starts of a column (out-of-range columns are ignored).
    pub fn set_starts(&mut self, col: usize, starts: Vec<StartPose>) {
        if let Some(s) = self.starts.get_mut(col) {
            *s = starts;
        }
    }

    /// The starts of a column (empty when not recorded).
    #[must_use]
    pub fn starts(&self, col: usize) -> &[StartPose] {
        self.starts.get(col).map_or(&[], Vec::as_slice)
    }

    /// A cell's runs, one entry per seed.
    #[must_use]
    pub fn cell(&self, row: usize, col: usize) -> &[SeedRuns] {
        self.cells
            .get(row)
            .and_then(|r| r.get(col))
            .map_or(&[], Vec::as_slice)
    }

    /// Empties every learned row's cell that holds fewer than `min` training seeds, so
    /// that such a row is no candidate for that cell's verdict ([`verdicts`]); baseline
    /// rows are kept whatever their count.
    pub fn drop_learned_below(&mut self, min: usize) {
        for (name, row) in self.rows.iter().zip(&mut self.cells) {
            if is_learned(name) {
                row.iter_mut()
                    .filter(|cell| cell.len() < min)
                    .for_each(Vec::clear);
            }
        }
    }

    /// Empties every cell for which `keep(row name, column name, (row, col))` is false,
    /// so that the row is no candidate in that column.
    pub fn retain(&mut self, mut keep: impl FnMut(&str, &str, (usize, usize)) -> bool) {
        for (r, (name, row)) in self.rows.iter().zip(&mut self.cells).enumerate() {
            for (c, (column, cell)) in self.columns.iter().zip(row.iter_mut()).enumerate() {
                if !keep(name, column, (r, c)) {
                    cell.clear();
                }
            }
        }
    }

    /// The summary of one cell (`None` for an empty cell).
    #[must_use]
    pub fn summary(&self, row: usize, col: usize) -> Option<SuiteSummary> {
        SuiteSummary::of(self.cell(row, col))
    }
}

/// The name of run `run`'s output scored on a hold-out suite drawn from `seed`
/// (the `--holdout-suite` of the older benchmark driver, whose result folders `verdict`
/// still reads): `RUN-holdout-SEED`.
#[must_use]
pub fn holdout_name(run: &str, seed: u64) -> String {
    format!("{run}-holdout-{seed}")
}

/// Settle band of [`SuiteSummary::settled_share`], m.
pub const SETTLE_BAND: f64 = 10.0;

/// One controller in one cell, over its seeds and starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuiteSummary {
    /// Mean cumulative Gaussian reward with its 95 % interval.
    pub reward: Interval,
    /// Mean |y_e| over the runs, m.
    pub mean_abs_ye: f64,
    /// Mean rudder travel, deg.
    pub rudder_travel_deg: f64,
    /// Mean share of the time with the rudder hard over, %.
    pub hard_over_percent: f64,
    /// Share of the runs whose final |y_e| ≤ [`SETTLE_BAND`].
    pub settled_share: f64,
}

impl SuiteSummary {
    /// The summary of one [`SeedRuns`] per seed; `None` without runs or with ragged
    /// seeds.
    #[must_use]
    pub fn of(seeds: &[SeedRuns]) -> Option<Self> {
        let rewards: Vec<Vec<f64>> = seeds
            .iter()
            .map(|r| r.runs.iter().map(|m| m.reward).collect())
            .collect();
        let reward = mean_interval(&rewards)?;
        let all: Vec<&RunScore> = seeds.iter().flat_map(|s| &s.runs).collect();
        let mean =
            |f: &dyn Fn(&RunScore) -> f64| all.iter().map(|m| f(m)).sum::<f64>() / all.len() as f64;
        Some(Self {
            reward,
            mean_abs_ye: mean(&|m| m.mean_abs_ye),
            rudder_travel_deg: mean(&|m| m.rudder_travel.to_degrees()),
            hard_over_percent: mean(&|m| 100.0 * m.hard_over_fraction),
            settled_share: mean(&|m| f64::from(u8::from(m.final_abs_ye <= SETTLE_BAND))),
        })
    }
}

/// The verdict of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellVerdict {
    /// Cell name.
    pub cell: String,
    /// Best baseline (highest suite mean).
    pub best_baseline: String,
    /// Best learned controller (highest suite mean).
    pub best_learned: String,
    /// Mean paired difference (learned − baseline) with its 95 % interval.
    pub diff: Interval,
    /// Each training seed's mean paired difference over the starts, in the cell's seed
    /// order (the seed is `None` where its run did not record one).
    pub seed_diffs: Vec<(Option<u64>, f64)>,
    /// Win, tie or loss.
    pub verdict: Verdict,
}

/// Whether a row is a learned controller: its name starts with `DRL` (deep
/// reinforcement learning) or `ARS` (augmented random search).
#[must_use]
pub fn is_learned(name: &str) -> bool {
    name.starts_with("DRL") || name.starts_with("ARS")
}

/// The verdict of every cell that has both a baseline and a learned controller: the
/// paired difference of the best learned (by suite mean) minus the best baseline over
/// the same starts, seed by seed of the learned controller (a baseline with one seed
/// serves every seed).
#[must_use]
pub fn verdicts(grid: &SuiteGrid) -> Vec<CellVerdict> {
    (0..grid.columns.len())
        .filter_map(|col| cell_verdict(grid, col))
        .collect()
}

fn best_row(grid: &SuiteGrid, col: usize, learned: bool) -> Option<(usize, f64)> {
    (0..grid.rows.len())
        .filter(|&r| is_learned(&grid.rows[r]) == learned)
        .filter_map(|r| Some((r, grid.summary(r, col)?.reward.mean)))
        .fold(None, |best, (r, m)| match best {
            Some((_, b)) if b >= m => best,
            _ => Some((r, m)),
        })
}

fn cell_verdict(grid: &SuiteGrid, col: usize) -> Option<CellVerdict> {
    let (b, _) = best_row(grid, col, false)?;
    let (l, _) = best_row(grid, col, true)?;
    let base = grid.cell(b, col);
    let diffs: Vec<Vec<f64>> = grid
        .cell(l, col)
        .iter()
        .enumerate()
        .map(|(s, runs)| {
            let bs = &base[s.min(base.len() - 1)].runs;
            runs.runs
                .iter()
                .zip(bs)
                .map(|(x, y)| x.reward - y.reward)
                .collect()
        })
        .collect();
    let diff = mean_interval(&diffs)?;
    let seed_diffs = grid
        .cell(l, col)
        .iter()
        .zip(&diffs)
        .map(|(runs, d)| (runs.seed, d.iter().sum::<f64>() / d.len() as f64))
        .collect();
    Some(CellVerdict {
        cell: grid.columns[col].clone(),
        best_baseline: grid.rows[b].clone(),
        best_learned: grid.rows[l].clone(),
        diff,
        seed_diffs,
        verdict: diff.verdict(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::{LosPolicy, los_autopilot};
    use helmsman_env::VesselKind;

    fn tiny_suite(seed: u64) -> Vec<EvalMetrics> {
        let base = EnvConfig::default();
        let path = PathConfig::table2(1.0);
        let starts = draw_starts(&base, &path, 3, seed).expect("starts");
        let mut env = eval_env(&base, &path).expect("env");
        let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
        let sc = EvalScenario {
            time_limit: 60.0,
            ..EvalScenario::default()
        };
        run_starts(&mut env, &mut los, &sc, &starts).expect("runs")
    }

    #[test]
    fn suite_is_deterministic_and_starts_differ() {
        let base = EnvConfig::default();
        let path = PathConfig::table2(1.0);
        let a = draw_starts(&base, &path, 5, 11).expect("starts");
        assert_eq!(a, draw_starts(&base, &path, 5, 11).expect("starts"));
        // Distinct seeds give distinct starts, each a different heading.
        for w in a.windows(2) {
            assert!(w[0] != w[1], "{w:?}");
        }
        assert_eq!(tiny_suite(11), tiny_suite(11));
        assert_ne!(tiny_suite(11), tiny_suite(12));
    }

    #[test]
    fn starts_follow_the_spawn_distribution() {
        // Default spawn: within `spawn.max_distance` = 1 km of the path, any heading.
        // The tracker's cross-track error at t = 0 of a run from each start measures it.
        let (base, path) = (EnvConfig::default(), PathConfig::table2(1.0));
        let starts = draw_starts(&base, &path, 40, 3).expect("starts");
        let mut env = eval_env(&base, &path).expect("env");
        let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
        for &start in &starts {
            let sc = EvalScenario {
                start,
                time_limit: 1.0,
                ..EvalScenario::default()
            };
            let y0 = run_eval(&mut env, &mut los, &sc).expect("run").trajectory[0].y_e;
            assert!(y0.abs() <= 1000.0 + 1e-6, "{start:?}: y_e = {y0}");
        }
        let widest = starts.iter().map(|s| s.psi.abs()).fold(0.0_f64, f64::max);
        assert!(widest > 2.5 && widest <= std::f64::consts::PI, "{widest}");
        let far = starts
            .iter()
            .filter(|s| s.north.hypot(s.east) > 100.0)
            .count();
        assert!(far > 30, "starts should spread along and across the path");
    }

    fn metrics_with(reward: f64, final_ye: f64) -> EvalMetrics {
        let mut m = tiny_suite(1)[0].clone();
        m.cumulative_gaussian_reward = reward;
        m.final_abs_cross_track = final_ye;
        m
    }

    #[test]
    fn verdict_compares_the_best_rows_paired() {
        // LOS scores 10, 20, 30 on three starts; a second baseline is worse; DRL adds
        // 5 ± 0.1 on every start (a clear win), DRL bad loses 1 ± 0.1.
        let rows = ["LOS", "LOS worse", "DRL good", "DRL bad"].map(String::from);
        let mut g = SuiteGrid::new(rows.to_vec(), vec!["Mariner 0 m/s".into()]);
        let runs = |v: [f64; 3]| v.iter().map(|&r| metrics_with(r, 5.0)).collect::<Vec<_>>();
        g.push(0, 0, runs([10.0, 20.0, 30.0]));
        g.push(1, 0, runs([0.0, 0.0, 0.0]));
        g.push(2, 0, runs([15.1, 24.9, 35.0]));
        g.push(2, 0, runs([15.0, 25.1, 34.9]));
        g.push(3, 0, runs([9.1, 18.9, 29.0]));
        let v = verdicts(&g);
        assert_eq!(v.len(), 1);
        assert_eq!(
            (v[0].best_baseline.as_str(), v[0].best_learned.as_str()),
            ("LOS", "DRL good")
        );
        assert!((v[0].diff.mean - 5.0).abs() < 1e-12);
        assert_eq!(v[0].diff.n, 6);
        assert_eq!(v[0].verdict, Verdict::Win);
        let s = g.summary(0, 0).expect("summary");
        assert!((s.reward.mean - 20.0).abs() < 1e-12 && s.settled_share == 1.0);
        // Without the good agent the best learned one loses.
        let mut g2 = SuiteGrid::new(vec!["LOS".into(), "DRL bad".into()], g.columns.clone());
        g2.push(0, 0, runs([10.0, 20.0, 30.0]));
        g2.push(1, 0, runs([9.1, 18.9, 29.0]));
        assert_eq!(verdicts(&g2)[0].verdict, Verdict::Loss);
        // A cell without a learned row gets no verdict.
        let g3 = SuiteGrid::new(vec!["LOS".into()], g.columns.clone());
        assert!(verdicts(&g3).is_empty());
    }

    #[test]
    fn settled_share_counts_final_errors_within_the_band() {
        let runs = [9.9, 10.0, 10.1, 500.0].map(|y| RunScore::from(&metrics_with(1.0, y)));
        let seeds = [SeedRuns {
            seed: None,
            runs: runs.to_vec(),
        }];
        let s = SuiteSummary::of(&seeds).expect("summary");
        assert!((s.settled_share - 0.5).abs() < 1e-15);
        assert_eq!((s.reward.low, s.reward.high), (1.0, 1.0));
    }
}
