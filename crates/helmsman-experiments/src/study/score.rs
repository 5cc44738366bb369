//! The episodes of a cell's start sets, and the scoring of one controller on a set.

use helmsman_env::{
    BatchEnv, Env, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy, StartPose,
    StepInfo, evaluate_batch,
};
use helmsman_los::{LosAutopilot, LosVesselConfig};
use helmsman_vessel::Current;
use std::path::Path;

use super::plan::{Cell, Job, Plan};
use crate::baselines::{LosPolicy, autopilot};
use crate::error::{Error, Result};
use crate::evaluation::suite::{RunScore, draw_starts};
use crate::evaluation::{eval_env, learned_env, run_eval};
use crate::training::load_policy;

/// One episode of a set: where the vessel starts and the current it meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episode {
    /// Start pose.
    pub start: StartPose,
    /// Current.
    pub current: Current,
}

/// The set an episode list belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Set {
    /// Episodes of the fitting distribution: tuning and the choice of the arm.
    Selection,
    /// Fresh starts on the benchmark path in the cell's current: the verdict.
    Report,
    /// The thesis's single start on the benchmark path: reported, never used to choose.
    ThesisStart,
}

impl Set {
    /// Name in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Selection => "selection",
            Self::Report => "report",
            Self::ThesisStart => "thesis-start",
        }
    }
}

/// The episodes of a cell's sets.
#[derive(Debug, Clone)]
pub struct CellEpisodes {
    /// Selection episodes (fitting distribution: its spawns and currents).
    pub selection: Vec<Episode>,
    /// Report starts, in the cell's current.
    pub report: Vec<Episode>,
}

/// Draws the selection and report episodes of a cell.
///
/// # Errors
/// An environment that cannot be built or reset.
pub fn cell_episodes(plan: &Plan, cell: &Cell) -> Result<CellEpisodes> {
    let sets = plan.sets;
    // The fitting environment draws each episode's spawn and current.
    let mut fit = PathFollowingEnv::new(cell.fitting.clone()).map_err(|source| Error::Env {
        path: "(fitting environment)".into(),
        source: Box::new(source),
    })?;
    let selection = (0..sets.selection as u64)
        .map(|k| {
            let (_, info) =
                fit.reset(sets.selection_seed + k)
                    .map_err(|source| Error::Episode {
                        what: "selection",
                        source: Box::new(source),
                    })?;
            Ok(Episode {
                start: StartPose {
                    north: info.pose.north,
                    east: info.pose.east,
                    psi: info.pose.psi,
                },
                current: info.current,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let report = draw_starts(&cell.fitting, &cell.path, sets.report, sets.report_seed)?
        .into_iter()
        .map(|start| Episode {
            start,
            current: cell.current,
        })
        .collect();
    Ok(CellEpisodes { selection, report })
}

/// The thesis's single start in a cell's current.
#[must_use]
pub fn thesis_episode(cell: &Cell) -> Episode {
    Episode {
        start: EvalScenario::default().start,
        current: cell.current,
    }
}

/// A controller of a cell.
pub enum Controller<'a> {
    /// A classical autopilot.
    Classical(LosAutopilot),
    /// A learned run.
    Learned(&'a Job),
}

/// A classical autopilot of a cell's vessel with `tuning`.
///
/// # Errors
/// The autopilot cannot be built.
pub fn classical(cell: &Cell, tuning: &LosVesselConfig, source: &Path) -> Result<LosAutopilot> {
    autopilot(cell.vessel, tuning, source)
}

/// Scores a controller on `episodes` of `set` in a cell: one [`RunScore`] per episode.
///
/// # Errors
/// An environment or policy that cannot be built, or a failed run.
pub fn score(
    plan: &Plan,
    cell: &Cell,
    controller: &Controller<'_>,
    set: Set,
    episodes: &[Episode],
) -> Result<Vec<RunScore>> {
    run_each(plan, cell, controller, set, episodes, |r| {
        RunScore::from(&r.metrics)
    })
}

/// Runs a controller on `episodes` of `set` in a cell (in lockstep, as [`run_on`]), and
/// keeps `keep` of each whole run, in episode order (its trajectory included; [`score`]
/// keeps the scores only).
///
/// # Errors
/// An environment or policy that cannot be built, or a failed run.
pub fn run_each<T>(
    plan: &Plan,
    cell: &Cell,
    controller: &Controller<'_>,
    set: Set,
    episodes: &[Episode],
    keep: impl FnMut(EvalResult) -> T,
) -> Result<Vec<T>> {
    let path = match set {
        Set::Selection => &cell.fitting.path,
        Set::Report | Set::ThesisStart => &cell.path,
    };
    let time_limit = match set {
        Set::Selection => plan.episodes.selection_time_limit,
        Set::Report | Set::ThesisStart => plan.episodes.report_time_limit,
    };
    let mut runs = run_on(
        plan,
        cell,
        controller,
        time_limit,
        &[(path, episodes)],
        keep,
    )?;
    Ok(runs.pop().unwrap_or_default())
}

/// Most episodes of one controller stepped together by [`run_on`], one sub-environment
/// of a [`BatchEnv`] and one policy each (4 vessels share a SIMD register; more lanes
/// keep the batch full while episodes of different lengths end).
pub const LANES: usize = 16;

/// Runs a controller on groups of episodes, each group on its own path, and keeps `keep`
/// of each run: one list per group, in episode order. The episodes of a group run in
/// lockstep, up to [`LANES`] at a time ([`run_on_lanes`]); a group of one episode runs
/// alone. The results have the bits of running the episodes one after the other.
///
/// # Errors
/// An environment or policy that cannot be built, or a failed run.
pub fn run_on<T>(
    plan: &Plan,
    cell: &Cell,
    controller: &Controller<'_>,
    time_limit: f64,
    groups: &[(&PathConfig, &[Episode])],
    keep: impl FnMut(EvalResult) -> T,
) -> Result<Vec<Vec<T>>> {
    run_on_lanes(plan, cell, controller, time_limit, groups, LANES, keep)
}

/// [`run_on`] with at most `lanes` episodes in lockstep: `lanes = 1` (or 0) runs them one
/// after the other on one environment with one policy, as [`run_eval`] does; wider, each
/// sub-environment of a [`BatchEnv`] gets its own policy (loaded or built once per
/// sub-environment: an autopilot's states are its own), reset at every episode start,
/// and starts a group's next episode when its own ends. `keep` is called once per
/// episode, in the order the episodes end; the lists are in episode order either way,
/// and equal bit for bit.
///
/// # Errors
/// An environment or policy that cannot be built, or a failed run (the first failed
/// episode's error, as one after the other).
pub fn run_on_lanes<T>(
    plan: &Plan,
    cell: &Cell,
    controller: &Controller<'_>,
    time_limit: f64,
    groups: &[(&PathConfig, &[Episode])],
    lanes: usize,
    mut keep: impl FnMut(EvalResult) -> T,
) -> Result<Vec<Vec<T>>> {
    let ssec = match controller {
        Controller::Classical(_) => false,
        Controller::Learned(job) => plan.arms[job.arm].ssec,
    };
    let env_on = |path: &PathConfig| match controller {
        Controller::Classical(_) => eval_env(&cell.fitting, path),
        Controller::Learned(job) => learned_env(&job.spec, path),
    };
    // Built on first need and kept over the groups (a learned run is loaded once per
    // sub-environment, not once per group).
    let mut policies: Vec<Box<dyn Policy<StepInfo> + Send>> = Vec::new();
    let mut out = Vec::with_capacity(groups.len());
    for (path, episodes) in groups {
        let scenarios: Vec<EvalScenario> = episodes
            .iter()
            .map(|e| EvalScenario {
                start: e.start,
                current: e.current,
                time_limit,
                ssec: ssec.then_some(plan.episodes.ssec),
                ..EvalScenario::default()
            })
            .collect();
        let width = lanes.min(scenarios.len()).max(1);
        let mut envs = (0..width)
            .map(|_| env_on(path))
            .collect::<Result<Vec<_>>>()?;
        while policies.len() < width {
            policies.push(match controller {
                Controller::Classical(ap) => Box::new(LosPolicy::for_env(*ap, envs[0].config().dt)),
                Controller::Learned(job) => Box::new(load_policy(
                    &job.spec.dir,
                    envs[0].observation_space().dim(),
                )?),
            });
        }
        let runs = if width == 1 {
            let (env, policy) = (&mut envs[0], &mut policies[0]);
            scenarios
                .iter()
                .map(|sc| run_eval(env, policy.as_mut(), sc).map(&mut keep))
                .collect::<Result<Vec<T>>>()?
        } else {
            let mut batch = BatchEnv::from_envs(envs).map_err(|source| Error::Env {
                path: "(evaluation environments)".into(),
                source: Box::new(source),
            })?;
            let mut slots: Vec<Option<T>> = std::iter::repeat_with(|| None)
                .take(scenarios.len())
                .collect();
            evaluate_batch(&mut batch, &mut policies[..width], &scenarios, |k, r| {
                slots[k] = Some(keep(r))
            })
            .map_err(|source| Error::Episode {
                what: "evaluation",
                source: Box::new(source),
            })?;
            // `evaluate_batch` reports every episode once when it succeeds.
            slots.into_iter().flatten().collect()
        };
        out.push(runs);
    }
    Ok(out)
}

/// Mean reward of runs (`-∞` for none, so that an empty score never wins).
#[must_use]
pub fn mean_reward(runs: &[RunScore]) -> f64 {
    if runs.is_empty() {
        return f64::NEG_INFINITY;
    }
    runs.iter().map(|r| r.reward).sum::<f64>() / runs.len() as f64
}

#[cfg(test)]
#[path = "score_tests.rs"]
mod tests;
