//! DDPG training on libtorch (the `ddpg` feature): the reuse checks of DDPG runs, their
//! scheduling into single runs and populations, one run's training loop and the loading
//! of a finished run's agent.

use helmsman_ddpg::{ActorPolicy, DdpgAgent, LoadOptions};
use helmsman_env::{Policy, StepInfo};
use helmsman_rl::{EpisodeMetrics, TrainHooks, TrainerState, train};
use indicatif::ProgressBar;

use super::records::Records;
use super::setup::{Prepared, Tunings, prepare, save_final};
use super::{LearnedPolicy, Schedule, TrainingError, population, runner};
use crate::baselines::residual::OrZero;
use crate::error::{Error, Result};
use crate::run_store::{RunDir, Selection, check_reusable};
use crate::spec::TrainSpec;

/// Checks the reuse rules of every spec's run (see [`crate::run_store`]).
///
/// # Errors
/// [`Error::Refused`] listing every run that may not be reused, or an unreadable record.
pub fn check_specs<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    retrain: bool,
) -> Result<()> {
    let specs: Vec<&TrainSpec> = specs.into_iter().collect();
    let tunings = specs
        .iter()
        .map(|s| Tunings::read(s))
        .collect::<Result<Vec<_>>>()?;
    check_reusable(
        specs
            .iter()
            .zip(&tunings)
            .map(|(s, t)| (&s.dir, t.expected(s))),
        retrain,
    )
}

/// The specs in groups of at most `max` that may share a population
/// ([`population::population_key`]), in the order of their first member: the runs of
/// one key split into as few groups as `max` allows, of sizes differing by at most one
/// (6 runs at `max` = 4 make 3 + 3, not 4 + 2).
fn groups(specs: Vec<&TrainSpec>, max: usize) -> Result<Vec<Vec<&TrainSpec>>> {
    let mut keyed: Vec<(String, Vec<&TrainSpec>)> = Vec::new();
    for s in specs {
        let key = population::population_key(s)?;
        match keyed.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.push(s),
            None => keyed.push((key, vec![s])),
        }
    }
    Ok(keyed
        .into_iter()
        .flat_map(|(_, g)| balanced(g, max.max(1)))
        .collect())
}

/// `items` in order, cut into `ceil(n / max)` parts whose sizes differ by at most one.
fn balanced<T>(items: Vec<T>, max: usize) -> Vec<Vec<T>> {
    let n = items.len();
    let parts = n.div_ceil(max).max(1);
    let mut out: Vec<Vec<T>> = Vec::with_capacity(parts);
    let mut it = items.into_iter();
    for k in 0..parts {
        let size = n / parts + usize::from(k < n % parts);
        out.push(it.by_ref().take(size).collect());
    }
    out.retain(|p| !p.is_empty());
    out
}

/// Sorts `jobs` by `work`, largest first, so that the last job to start is a short one
/// and the workers finish close together; equal jobs keep their order.
fn largest_first<T>(jobs: &mut [T], work: impl Fn(&T) -> u64) {
    jobs.sort_by_key(|j| std::cmp::Reverse(work(j)));
}

/// Environment steps a group trains from scratch: members × episodes × steps per episode.
fn work(group: &[&TrainSpec]) -> u64 {
    group
        .iter()
        .map(|s| s.episodes.saturating_mul(s.env.max_steps as u64))
        .fold(0, u64::saturating_add)
}

/// The progress-bar label of a group.
fn label(group: &[&TrainSpec]) -> String {
    match group {
        [one] => one.name.clone(),
        [first, rest @ ..] => format!("{} +{} (population)", first.name, rest.len()),
        [] => String::new(),
    }
}

/// Checks the reuse rules of every run, then trains (or resumes, or continues) those
/// that have not reached their budget, finished ones reused. Runs that fit together
/// train as populations of up to `schedule.population` members, `schedule.parallel`
/// jobs at a time.
///
/// # Errors
/// A refused reuse (before anything trains), or the failures of the runs that failed.
pub fn train_all<'a>(
    specs: impl IntoIterator<Item = &'a TrainSpec>,
    schedule: Schedule,
    retrain: bool,
) -> anyhow::Result<()> {
    let specs: Vec<&TrainSpec> = specs.into_iter().collect();
    check_specs(specs.iter().copied(), retrain)?;
    let todo = runner::pending(specs, retrain, |s| &s.name, |s| &s.dir, |s| s.episodes)?;
    let mut groups = groups(todo, schedule.population)?;
    largest_first(&mut groups, |g| work(g));
    let jobs = groups
        .into_iter()
        .map(|g| runner::Job {
            name: label(&g),
            dirs: g.iter().map(|s| s.dir.clone()).collect(),
            len: g[0].episodes,
            // The runner holds the run folders' locks around the job.
            run: Box::new(move |bar| Ok(train_locked(&g, bar)?)),
        })
        .collect();
    runner::run_jobs(jobs, schedule.parallel, "episodes")?;
    Ok(())
}

/// Trains one run alone, or several as populations, for a caller holding the locks.
fn train_locked(group: &[&TrainSpec], bar: &ProgressBar) -> Result<(), TrainingError> {
    let say = |l: String| runner::note(bar, l);
    let runs = group
        .iter()
        .map(|s| prepare(s, group.len(), &say))
        .collect::<Result<Vec<_>, _>>()?;
    if runs.len() == 1 {
        let Some((run, agent)) = runs.into_iter().next() else {
            return Ok(());
        };
        return train_one(run, agent, bar);
    }
    population::train_group(runs, bar)
}

/// Runs (or resumes) one training under the run folder's lock; writes the run's records,
/// `checkpoint/`, `best/`, `final/` and `training.csv`.
///
/// # Errors
/// Another process holds the lock, a record cannot be written, a refused resume, or a
/// failing trainer.
pub fn run_training(spec: &TrainSpec, bar: &ProgressBar) -> Result<(), TrainingError> {
    let _lock = spec.dir.lock()?;
    train_locked(&[spec], bar)
}

/// The progress output and records of a run trained alone.
struct Hooks<'a> {
    bar: &'a ProgressBar,
    records: Records,
}

impl TrainHooks<DdpgAgent> for Hooks<'_> {
    fn on_episode(&mut self, m: &EpisodeMetrics) {
        let (mean, k) = self.records.episode(m);
        self.bar.set_position(m.episode + 1);
        if self.bar.is_hidden() && (m.episode + 1).is_multiple_of(10) {
            // No terminal (a log file, CI): a line every ten episodes instead of a bar.
            eprintln!(
                "{}: episode {} of {}, mean return of the last {k}: {mean:.0}",
                self.bar.prefix(),
                m.episode + 1,
                self.bar.length().unwrap_or(0)
            );
        }
        self.bar.set_message(format!(
            "return {:.0} (mean of last {k}: {mean:.0})",
            m.episode_return
        ));
    }

    fn on_checkpoint(&mut self, agent: &DdpgAgent, state: &TrainerState) -> Result<(), String> {
        // The trainer's hook interface carries a message; keep the whole chain in it.
        let score = self
            .records
            .checkpoint(agent, state)
            .map_err(|e| crate::chain::describe(&e))?;
        let best = self.records.best().unwrap_or(score);
        if self.bar.is_hidden() {
            eprintln!(
                "{}: validation return {score:.0} after episode {} (best so far {best:.0}; LOS {:.0})",
                self.bar.prefix(),
                state.episode,
                self.records.los_score()
            );
        }
        self.bar
            .set_message(format!("validation {score:.0} (best {best:.0})"));
        Ok(())
    }

    fn stop_requested(&mut self) -> bool {
        self.records.failed() || crate::interrupt::requested()
    }
}

/// Saves the resumable checkpoint of a run stopped on request at `state` (no
/// validation, so the records stay those of an uninterrupted run).
///
/// # Errors
/// [`Error::Agent`] when the checkpoint cannot be written.
pub(super) fn save_interrupted(
    run: &RunDir,
    agent: &DdpgAgent,
    state: &TrainerState,
) -> Result<()> {
    let what = "could not save the checkpoint of the interrupted training in";
    run.save_checkpoint(agent, state, what)
}

/// One run trained alone, the single-agent path.
fn train_one(
    run: Prepared<'_>,
    mut agent: DdpgAgent,
    bar: &ProgressBar,
) -> Result<(), TrainingError> {
    let Prepared {
        spec,
        mut env,
        mut state,
        records,
        mut guide,
        trainer,
    } = run;
    runner::resume_at(bar, state.episode);
    let mut hooks = Hooks { bar, records };
    let guide: Option<&mut dyn Policy<StepInfo>> =
        guide.as_mut().map(|l| l as &mut dyn Policy<StepInfo>);
    let trained = train(
        &mut env, &mut agent, guide, &trainer, &mut state, &mut hooks,
    );
    hooks.records.take_failure()?;
    match trained {
        Ok(_) => {}
        Err(helmsman_rl::TrainError::Stopped { .. }) => {
            save_interrupted(&spec.dir, &agent, &state)?;
            return Err(TrainingError::Interrupted {
                run: spec.dir.path().to_path_buf(),
                episode: state.episode,
            });
        }
        Err(source) => {
            return Err(TrainingError::Trainer {
                run: spec.dir.path().to_path_buf(),
                source: Box::new(source),
            });
        }
    }
    save_final(spec, &agent, &state)?;
    Ok(())
}

/// The DDPG policy of finished run `run` (its records verified by the caller).
///
/// # Errors
/// [`Error::Agent`] when the agent cannot be loaded, or an unreadable record.
pub(super) fn load_agent_policy(run: &RunDir, obs_dim: usize) -> Result<LearnedPolicy> {
    let dir = match run.selection()? {
        Selection::Agent(dir) => dir,
        Selection::Base { .. } => return Ok(OrZero::ZeroCorrection),
    };
    let opts = LoadOptions {
        threads: Some(1),
        expect_obs_dim: Some(obs_dim),
        ..LoadOptions::default()
    };
    // The actor alone: evaluation needs no critics, optimiser state or replay buffer.
    let policy = ActorPolicy::load_checkpoint(&dir, &opts).map_err(|source| Error::Agent {
        what: "cannot load the trained policy in",
        path: run.path().to_path_buf(),
        source,
    })?;
    Ok(OrZero::Policy(Box::new(policy)))
}

#[cfg(test)]
mod tests {
    use super::{balanced, largest_first};

    #[test]
    fn the_largest_jobs_start_first_and_equal_ones_keep_their_order() {
        // (name, steps): the shipped thesis-budget experiment's three runs, and two
        // equal jobs.
        let mut jobs = vec![
            ("mariner", 400_000),
            ("container", 300_000),
            ("tanker", 800_000),
        ];
        largest_first(&mut jobs, |j| j.1);
        let names: Vec<&str> = jobs.iter().map(|j| j.0).collect();
        assert_eq!(names, ["tanker", "mariner", "container"]);
        let mut equal = vec![("a", 300_000), ("b", 300_000), ("c", 800_000)];
        largest_first(&mut equal, |j| j.1);
        assert_eq!(equal, [("c", 800_000), ("a", 300_000), ("b", 300_000)]);
    }

    #[test]
    fn groups_are_balanced_and_keep_the_order() {
        let sizes = |n: usize, max| -> Vec<usize> {
            balanced((0..n).collect(), max)
                .iter()
                .map(Vec::len)
                .collect()
        };
        assert_eq!(sizes(12, 4), [4, 4, 4]);
        assert_eq!(sizes(6, 4), [3, 3]);
        assert_eq!(sizes(7, 4), [4, 3]);
        assert_eq!(sizes(3, 8), [3]);
        assert_eq!(sizes(5, 1), [1, 1, 1, 1, 1]);
        assert!(sizes(0, 4).is_empty());
        let flat: Vec<usize> = balanced((0..7).collect(), 3).concat();
        assert_eq!(flat, (0..7).collect::<Vec<_>>());
    }
}
