//! Comparison experiments: several training setups ("arms") per vessel, compared on
//! their training curves (`training`, thesis Fig. 24), their rudder activity
//! (`rudder-penalty`, Figs. 25–26) or their cross-track convergence (`convergence`,
//! Fig. 27). Arms are listed as `[[arms]]` in the experiment file.

use anyhow::{Context, Result};
use helmsman_env::{Env, EvalResult, VesselKind};
use helmsman_plot::Panel;
use helmsman_vessel::Current;
use std::fmt::Write as _;
use std::path::PathBuf;

use super::Prepared;
use crate::config::ExperimentConfig;
use crate::evaluation::{MetricsGrid, Outcome, benchmark_path, learned_env, run_eval, scenario};
use crate::plan::{Job, arm_jobs};
use crate::report::comparison::{self, EvalFigure};
use crate::report::{runs_summary, write_text, write_trajectory};
use crate::training::{load_policy, train_all};

/// Plans and trains the arms; returns the jobs and the summary's head.
fn train_arms(exp: &Prepared) -> Result<(Vec<Job>, String)> {
    let (cfg, name, out) = (&exp.cfg, exp.name.as_str(), exp.out_dir());
    super::create_dir(&out.join("plots"))?;
    let jobs = arm_jobs(cfg, &out)?;
    eprintln!(
        "{name}: {} training run(s) of {}, {}; results in {}",
        jobs.len(),
        cfg.train.budget_text(),
        cfg.schedule_text(),
        out.display()
    );
    let started = std::time::Instant::now();
    train_all(
        jobs.iter().map(|j| &j.spec),
        crate::training::Schedule::of(cfg),
        exp.opts.retrain,
    )?;
    let mut md = format!("# {name}\n\n{}\n", exp.provenance().markdown());
    let _ = write!(
        md,
        "Training (as configured): {} per run, {} run(s), {:.0} s of training wall time in this invocation.\n\n",
        cfg.train.budget_text(),
        jobs.len(),
        started.elapsed().as_secs_f64()
    );
    md.push_str(&runs_summary(jobs.iter().map(|j| &j.spec))?);
    Ok((jobs, md))
}

/// Writes the summary.
fn finish(exp: &Prepared, md: &str) -> Result<()> {
    let path = exp.out_dir().join("summary.md");
    write_text(&path, md)?;
    eprintln!("{}: wrote {}", exp.name, path.display());
    Ok(())
}

/// `training`: arms compared on their training curves.
///
/// # Errors
/// A refused reuse, a failed training, or an unwritable result.
pub fn run_training(exp: &Prepared) -> Result<()> {
    let (jobs, mut md) = train_arms(exp)?;
    comparison::training_outputs(&exp.cfg, &jobs, &exp.out_dir(), &mut md)?;
    finish(exp, &md)
}

/// `rudder-penalty` and `convergence`: arms evaluated on the benchmark path in the first
/// evaluation condition, compared on a figure and on tables.
///
/// # Errors
/// A refused reuse, a failed training or evaluation, or an unwritable result.
pub fn run_evaluated(exp: &Prepared, kind: EvalFigure) -> Result<()> {
    let (jobs, mut md) = train_arms(exp)?;
    let cfg = &exp.cfg;
    let labels = row_labels(cfg);
    let mut grid = MetricsGrid::new(labels.clone(), cfg.vessels.len());
    let mut panels: Vec<Panel> = Vec::new();
    let note = exp.provenance().csv_comment();
    for (vi, &vessel) in cfg.vessels.iter().enumerate() {
        let outcomes = evaluate_vessel(cfg, &jobs, vessel, vi)?;
        for o in &outcomes {
            write_trajectory(&exp.out_dir().join("eval").join(&o.file), &o.result, &note)?;
            grid.push(o.row, o.col, o.result.metrics.clone());
        }
        let shown: Vec<(String, EvalResult)> = outcomes
            .into_iter()
            .filter(|o| o.shown)
            .map(|o| (labels[o.row].clone(), o.result))
            .collect();
        panels.extend(comparison::vessel_panels(kind, vessel, &shown));
    }
    comparison::eval_outputs(kind, &exp.name, cfg, &grid, panels, &exp.out_dir(), &mut md)?;
    finish(exp, &md)
}

/// The rows: each arm, and each arm evaluated with SSEC where it asks for it.
fn row_labels(cfg: &ExperimentConfig) -> Vec<String> {
    let mut labels = Vec::new();
    for arm in &cfg.arms {
        labels.push(arm.name.clone());
        if arm.with_ssec {
            labels.push(format!("{} + SSEC", arm.name));
        }
    }
    labels
}

/// Every arm's runs of one vessel on its benchmark path in the first condition.
fn evaluate_vessel(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    vessel: VesselKind,
    col: usize,
) -> Result<Vec<Outcome>> {
    let c0 = cfg
        .evaluate
        .currents
        .first()
        .context("evaluate.currents is empty")?;
    let current = Current {
        speed: c0.speed,
        direction: c0.direction_deg.to_radians(),
    };
    let path = benchmark_path(cfg, vessel);
    let mut out = Vec::new();
    let mut row = 0;
    for (ai, arm) in cfg.arms.iter().enumerate() {
        for ssec in [false, true].into_iter().filter(|s| !s || arm.with_ssec) {
            for j in jobs.iter().filter(|j| j.vessel == vessel && j.setup == ai) {
                let mut env = learned_env(&j.spec, &path)?;
                let mut pol = load_policy(&j.spec.dir, env.observation_space().dim())?;
                let result = run_eval(&mut env, &mut pol, &scenario(cfg, current, ssec))?;
                let file = format!(
                    "{}-{}{}-s{}.csv",
                    vessel.name(),
                    arm.name,
                    if ssec { "-ssec" } else { "" },
                    j.seed
                );
                let shown = j.seed == cfg.seeds[0];
                out.push(Outcome {
                    row,
                    col,
                    file: PathBuf::from(file),
                    note: String::new(),
                    shown,
                    result,
                });
            }
            row += 1;
        }
    }
    Ok(out)
}
