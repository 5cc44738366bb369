//! The episodes of a cell's start sets, and the scoring of one controller on a set.

use helmsman_env::{
    Env, EvalResult, EvalScenario, PathConfig, PathFollowingEnv, Policy, StartPose, StepInfo,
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

/// Runs a controller on `episodes` of `set` in a cell, one after the other, and keeps
/// `keep` of each whole run (its trajectory included; [`score`] keeps the scores only).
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

/// Runs a controller on groups of episodes, each group on its own path (the policy is
/// loaded once), and keeps `keep` of each run: one list per group.
///
/// # Errors
/// An environment or policy that cannot be built, or a failed run.
pub fn run_on<T>(
    plan: &Plan,
    cell: &Cell,
    controller: &Controller<'_>,
    time_limit: f64,
    groups: &[(&PathConfig, &[Episode])],
    mut keep: impl FnMut(EvalResult) -> T,
) -> Result<Vec<Vec<T>>> {
    let mut policy: Option<Box<dyn Policy<StepInfo> + Send>> = None;
    let mut out = Vec::with_capacity(groups.len());
    for (path, episodes) in groups {
        let (mut env, ssec) = match controller {
            Controller::Classical(_) => (eval_env(&cell.fitting, path)?, false),
            Controller::Learned(job) => (learned_env(&job.spec, path)?, plan.arms[job.arm].ssec),
        };
        let policy = match &mut policy {
            Some(p) => p,
            None => policy.insert(match controller {
                Controller::Classical(ap) => Box::new(LosPolicy::for_env(*ap, env.config().dt)),
                Controller::Learned(job) => {
                    Box::new(load_policy(&job.spec.dir, env.observation_space().dim())?)
                }
            }),
        };
        let runs = episodes
            .iter()
            .map(|e| {
                let sc = EvalScenario {
                    start: e.start,
                    current: e.current,
                    time_limit,
                    ssec: ssec.then_some(plan.episodes.ssec),
                    ..EvalScenario::default()
                };
                run_eval(&mut env, policy.as_mut(), &sc).map(&mut keep)
            })
            .collect::<Result<Vec<T>>>()?;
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
