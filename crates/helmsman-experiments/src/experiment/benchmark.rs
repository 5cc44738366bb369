//! The path-following benchmarks of the thesis: Table 4 (`straight-line`) and Table 5
//! (`curved`), with their figures.
//!
//! For every vessel, observation variant, training current and seed a DDPG agent is
//! trained (optionally transferred from another experiment's runs, optionally guided by
//! LOS). Every controller — LOS, each reference LOS tuning, each DRL variant, each DRL
//! variant with SSEC — is then evaluated on the benchmark path in each evaluation
//! condition. Policies trained without current are used in conditions without current,
//! policies trained with random currents in conditions with a current (as in the thesis);
//! where only one kind was trained it is used everywhere.
//!
//! Every controller then also runs the multi-start suite
//! ([`crate::evaluation::suite`]): `evaluate.suite_starts` seeded starts per vessel ×
//! condition, the same for every controller, written to `suite.csv` and `verdicts.csv`.

use anyhow::{Context, Result};
use helmsman_env::{Env, EnvConfig, EvalResult, PathFollowingEnv, VesselKind};
use helmsman_los::LosAutopilot;
use std::path::{Path, PathBuf};

use super::Prepared;
use crate::baselines::{LosPolicy, los_autopilot, los_autopilot_from};
use crate::config::ExperimentConfig;
use crate::evaluation::suite::{
    RunScore, SeedRuns, SuiteGrid, draw_starts, holdout_name, run_starts,
};
use crate::evaluation::{
    Condition, MetricsGrid, Outcome, benchmark_path, conditions, eval_env, learned_env, run_eval,
    scenario,
};
use crate::plan::{Job, benchmark_jobs, current_for};
use crate::report::benchmark::BenchmarkReport;
use crate::report::{Provenance, figures, write_trajectory};
use crate::training::{load_policy, train_all};
use crate::vessels;

/// Runs the experiment: trains what is missing, evaluates, writes tables and figures.
///
/// # Errors
/// A refused reuse, a failed training or evaluation, or an unwritable result.
pub fn run(exp: &Prepared) -> Result<()> {
    let (cfg, name, out) = (&exp.cfg, exp.name.as_str(), exp.out_dir());
    super::create_dir(&out)?;
    let prov = exp.provenance();
    let jobs = benchmark_jobs(cfg, &out)?;
    if let Some(seed) = exp.opts.holdout_suite {
        return holdout(cfg, &prov, &jobs, &out, seed);
    }
    let started = std::time::Instant::now();
    eprintln!(
        "{name}: {} training run(s) of {}, {}; results in {}",
        jobs.len(),
        cfg.train.budget_text(),
        cfg.schedule_text(),
        out.display()
    );
    if cfg.train.learner == crate::config::Learner::Ars {
        let threads = cfg.parallel * cfg.threads_per_training;
        crate::training::ars::train_all(jobs.iter().map(|j| &j.spec), threads, exp.opts.retrain)?;
    } else {
        train_all(
            jobs.iter().map(|j| &j.spec),
            crate::training::Schedule::of(cfg),
            exp.opts.retrain,
        )?;
    }
    let train_secs = started.elapsed().as_secs_f64();
    let conds = conditions(cfg);
    let rows = row_names(cfg);
    let mut grid = MetricsGrid::new(rows.clone(), cfg.vessels.len() * conds.len());
    let mut suite = SuiteGrid::new(rows, cell_names(cfg, &conds));
    for (vi, &vessel) in cfg.vessels.iter().enumerate() {
        let aps = vessel_autopilots(cfg, vessel)?;
        let outcomes = evaluate_vessel(cfg, &jobs, vessel, vi, &conds, &aps)?;
        write_vessel(exp, &prov, vessel, &conds, &outcomes, &grid.rows, &out)?;
        for o in &outcomes {
            grid.push(o.row, o.col, o.result.metrics.clone());
        }
        suite_vessel(cfg, &jobs, vessel, vi, &conds, &aps, &mut suite)?;
    }
    crate::report::suite::write(&out, &prov, &suite)?;
    let report = BenchmarkReport {
        name,
        cfg,
        prov: &prov,
        jobs: &jobs,
        conditions: conds.iter().map(|c| c.label.clone()).collect(),
        grid: &grid,
        train_secs,
    };
    report.write(&out)?;
    eprintln!("{name}: wrote {}", out.join("table.md").display());
    Ok(())
}

/// The folder of a holdout suite: `<out>-holdout-<seed>` beside the experiment's output
/// folder `out`.
#[must_use]
pub fn holdout_dir(out: &Path, seed: u64) -> PathBuf {
    let name = out
        .file_name()
        .map_or_else(|| "results".into(), |n| n.to_string_lossy().into_owned());
    out.with_file_name(holdout_name(&name, seed))
}

/// The multi-start suite again, on starts drawn from `seed` instead of
/// `evaluate.suite_seed`, for finished runs only: `suite.csv`, `verdicts.csv` and
/// `suite-runs.csv`, with a copy of the experiment's `table.csv`, in
/// [`holdout_dir`]. A check that a verdict holds on starts
/// that played no part in choosing the rows it compares.
fn holdout(
    cfg: &ExperimentConfig,
    prov: &crate::report::Provenance,
    jobs: &[Job],
    out: &Path,
    seed: u64,
) -> Result<()> {
    if seed == cfg.evaluate.suite_seed {
        anyhow::bail!(
            "--holdout-suite {seed} is the experiment's own suite_seed; choose another seed"
        );
    }
    let n = cfg.evaluate.suite_starts as u64;
    if seed.abs_diff(cfg.evaluate.suite_seed) < n {
        anyhow::bail!(
            "--holdout-suite {seed} shares starts with the suite of suite_seed {} ({n} starts); \
             choose a seed at least {n} away",
            cfg.evaluate.suite_seed
        );
    }
    if let Some(j) = jobs.iter().find(|j| !j.spec.dir.is_done(j.spec.episodes)) {
        anyhow::bail!(
            "{} has not finished its training; run the experiment without --holdout-suite first",
            j.spec.dir.path().display()
        );
    }
    let mut cfg = cfg.clone();
    cfg.evaluate.suite_seed = seed;
    let conds = conditions(&cfg);
    let mut suite = SuiteGrid::new(row_names(&cfg), cell_names(&cfg, &conds));
    for (vi, &vessel) in cfg.vessels.iter().enumerate() {
        let aps = vessel_autopilots(&cfg, vessel)?;
        suite_vessel(&cfg, jobs, vessel, vi, &conds, &aps, &mut suite)?;
    }
    let dir = holdout_dir(out, seed);
    super::create_dir(&dir)?;
    crate::report::suite::write(&dir, prov, &suite)?;
    // The thesis's single start does not depend on the suite's seed: the experiment's
    // own table goes beside the suite, so that `helmsman verdict --run` reads the folder
    // like any experiment's.
    let table = out.join("table.csv");
    std::fs::copy(&table, dir.join("table.csv"))
        .with_context(|| format!("cannot copy {} (run the experiment first)", table.display()))?;
    eprintln!(
        "holdout suite (seed {seed}): wrote {}",
        dir.join("verdicts.csv").display()
    );
    Ok(())
}

/// The controllers (rows): LOS, the reference tunings, DRL per variant, DRL + SSEC per
/// variant.
fn row_names(cfg: &ExperimentConfig) -> Vec<String> {
    let mut rows = vec!["LOS".to_owned()];
    rows.extend(cfg.evaluate.reference_los.iter().map(|r| r.name.clone()));
    let learned = cfg.train.learner.row_prefix();
    rows.extend(
        cfg.train
            .variants
            .iter()
            .map(|v| format!("{learned} {}", v.name)),
    );
    rows.extend(
        cfg.train
            .variants
            .iter()
            .map(|v| format!("{learned} {} + SSEC", v.name)),
    );
    rows
}

/// The LOS rows of one condition: the baseline, then each reference tuning.
fn evaluate_los(
    cfg: &ExperimentConfig,
    env: &mut PathFollowingEnv,
    aps: &[LosAutopilot],
    c: &Condition,
    col: usize,
) -> Result<Vec<Outcome>> {
    let mut out = Vec::with_capacity(aps.len());
    let dt = env.config().dt;
    for (k, ap) in aps.iter().enumerate() {
        let result = run_eval(
            env,
            &mut LosPolicy::for_env(*ap, dt),
            &scenario(cfg, c.current, false),
        )?;
        let (file, note) = match k.checked_sub(1) {
            None => ("los.csv".to_owned(), String::new()),
            Some(r) => {
                let rf = &cfg.evaluate.reference_los[r];
                (
                    format!("los-ref{k}.csv"),
                    format!("# {}: {}\n", rf.name, rf.file.display()),
                )
            }
        };
        out.push(Outcome {
            row: k,
            col,
            file: PathBuf::from(file),
            note,
            shown: true,
            result,
        });
    }
    Ok(out)
}

/// One DRL evaluation of a condition: its row, whether with SSEC, the variant's name
/// and the training run.
struct DrlRun<'a> {
    row: usize,
    ssec: bool,
    variant: &'a str,
    job: &'a Job,
}

/// The DRL runs of one condition: every variant's runs for the training current that
/// serves it, without and with SSEC, in row order (seeds in job order within a row).
fn drl_runs<'a>(
    cfg: &'a ExperimentConfig,
    jobs: &'a [Job],
    vessel: VesselKind,
    c: &Condition,
) -> Vec<DrlRun<'a>> {
    let tc = current_for(cfg, c.current.speed);
    let nvar = cfg.train.variants.len();
    let first_drl_row = 1 + cfg.evaluate.reference_los.len();
    let mut out = Vec::new();
    for ssec in [false, true] {
        for (ui, v) in cfg.train.variants.iter().enumerate() {
            let row = first_drl_row + ui + if ssec { nvar } else { 0 };
            out.extend(
                jobs.iter()
                    .filter(|j| {
                        j.vessel == vessel && j.setup == ui && j.current == Some(tc) && !j.scratch
                    })
                    .map(|job| DrlRun {
                        row,
                        ssec,
                        variant: &v.name,
                        job,
                    }),
            );
        }
    }
    out
}

/// The DRL rows of one condition (see [`drl_runs`]).
fn evaluate_drl(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    vessel: VesselKind,
    c: &Condition,
    col: usize,
) -> Result<Vec<Outcome>> {
    let path = benchmark_path(cfg, vessel);
    let mut out = Vec::new();
    for d in drl_runs(cfg, jobs, vessel, c) {
        let j = d.job;
        let mut env = learned_env(&j.spec, &path)?;
        let mut pol = load_policy(&j.spec.dir, env.observation_space().dim())?;
        let result = run_eval(&mut env, &mut pol, &scenario(cfg, c.current, d.ssec))?;
        let ssec = if d.ssec { "-ssec" } else { "" };
        let file = format!("drl-{}{ssec}-s{}.csv", d.variant, j.seed);
        out.push(Outcome {
            row: d.row,
            col,
            file: PathBuf::from(file),
            note: String::new(),
            shown: j.seed == cfg.seeds[0],
            result,
        });
    }
    Ok(out)
}

/// The suite's cell names, as the table columns: `Mariner 0 m/s`.
fn cell_names(cfg: &ExperimentConfig, conds: &[Condition]) -> Vec<String> {
    cfg.vessels
        .iter()
        .flat_map(|&v| {
            conds
                .iter()
                .map(move |c| format!("{} {}", vessels::title(v), c.label))
        })
        .collect()
}

/// The LOS autopilots of a vessel: the baseline, then each reference tuning. Identified
/// once per vessel (a 5000 s step-response simulation), used in every condition.
fn vessel_autopilots(cfg: &ExperimentConfig, vessel: VesselKind) -> Result<Vec<LosAutopilot>> {
    let mut aps = vec![los_autopilot(vessel)?];
    for r in &cfg.evaluate.reference_los {
        aps.push(los_autopilot_from(&r.file, vessel)?);
    }
    Ok(aps)
}

/// The environment LOS runs on: the first variant's (its observation does not matter).
fn base_env(jobs: &[Job], vessel: VesselKind) -> Result<&EnvConfig> {
    Ok(&jobs
        .iter()
        .find(|j| j.vessel == vessel && !j.scratch)
        .with_context(|| format!("no run for {}", vessel.name()))?
        .spec
        .env)
}

/// Every controller of one vessel from the suite's starts in every condition, into
/// `suite`.
fn suite_vessel(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    vessel: VesselKind,
    vi: usize,
    conds: &[Condition],
    aps: &[LosAutopilot],
    suite: &mut SuiteGrid,
) -> Result<()> {
    let (path, base) = (benchmark_path(cfg, vessel), base_env(jobs, vessel)?);
    let e = &cfg.evaluate;
    let starts = draw_starts(base, &path, e.suite_starts, e.suite_seed)?;
    for (ci, c) in conds.iter().enumerate() {
        let col = vi * conds.len() + ci;
        let mut env = eval_env(base, &path)?;
        let (sc, dt) = (scenario(cfg, c.current, false), env.config().dt);
        suite.set_starts(col, starts.clone());
        for (row, ap) in aps.iter().enumerate() {
            let runs = run_starts(&mut env, &mut LosPolicy::for_env(*ap, dt), &sc, &starts)?;
            suite.push(row, col, runs);
        }
        for d in drl_runs(cfg, jobs, vessel, c) {
            let mut env = learned_env(&d.job.spec, &path)?;
            let mut pol = load_policy(&d.job.spec.dir, env.observation_space().dim())?;
            let sc = scenario(cfg, c.current, d.ssec);
            let runs = run_starts(&mut env, &mut pol, &sc, &starts)?;
            let runs = SeedRuns {
                seed: Some(d.job.spec.seed),
                runs: runs.iter().map(RunScore::from).collect(),
            };
            suite.push_seed(d.row, col, runs);
        }
    }
    Ok(())
}

/// Every controller on one vessel's benchmark path in every condition.
fn evaluate_vessel(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    vessel: VesselKind,
    vi: usize,
    conds: &[Condition],
    aps: &[LosAutopilot],
) -> Result<Vec<Outcome>> {
    let base = base_env(jobs, vessel)?;
    let mut out = Vec::new();
    for (ci, c) in conds.iter().enumerate() {
        let col = vi * conds.len() + ci;
        let mut env = eval_env(base, &benchmark_path(cfg, vessel))?;
        out.extend(evaluate_los(cfg, &mut env, aps, c, col)?);
        out.extend(evaluate_drl(cfg, jobs, vessel, c, col)?);
    }
    Ok(out)
}

/// One vessel's trajectory files and one figure per condition.
fn write_vessel(
    exp: &Prepared,
    prov: &Provenance,
    vessel: VesselKind,
    conds: &[Condition],
    outcomes: &[Outcome],
    rows: &[String],
    out: &Path,
) -> Result<()> {
    let cfg = &exp.cfg;
    let poly = figures::path_polyline(&benchmark_path(cfg, vessel))?;
    for (ci, c) in conds.iter().enumerate() {
        let cond_dir = format!("{}-{}", vessel.name(), c.slug());
        let here: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| o.col % conds.len() == ci)
            .collect();
        for o in &here {
            let note = format!("{}{}", prov.csv_comment(), o.note);
            write_trajectory(
                &out.join("eval").join(&cond_dir).join(&o.file),
                &o.result,
                &note,
            )?;
        }
        let plotted: Vec<(String, EvalResult)> = here
            .iter()
            .filter(|o| o.shown)
            .map(|o| (rows[o.row].clone(), o.result.clone()))
            .collect();
        let title = format!(
            "{} on the {} path, current {} towards {:.0}° ({})",
            vessels::title(vessel),
            cfg.evaluate.path.title(),
            c.label,
            c.current.direction.to_degrees(),
            exp.name
        );
        let fig = figures::comparison_figure(
            &title,
            &poly,
            &plotted,
            vessels::rudder_display_sign(vessel),
        );
        super::create_dir(&out.join("plots"))?;
        figures::write_svg(&fig, &out.join("plots").join(format!("{cond_dir}.svg")))?;
    }
    Ok(())
}
