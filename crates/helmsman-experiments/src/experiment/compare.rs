//! Comparison experiments: several training setups ("arms") per vessel, compared on
//! their training curves (`training`, thesis Fig. 24), their rudder activity
//! (`rudder-penalty`, Figs. 25–26) or their cross-track convergence (`convergence`,
//! Fig. 27). Arms are listed as `[[arms]]` in the experiment file.

use anyhow::{Result, anyhow, bail};
use helmsman_env::{EvalMetrics, EvalResult, VesselKind};
use helmsman_plot::{Figure, Panel, Series};
use helmsman_vessel::Current;
use std::path::{Path, PathBuf};

use super::common::{
    TrainSpec, benchmark_path, check_reusable, eval_env, load_agent, load_env, load_policy,
    mean_std, read_returns, rudder_display_sign, run_eval, run_training, scenario, vessel_kind,
    vessel_title, write_trajectory,
};
use super::config::ExperimentConfig;
use super::{Options, resolve};
use crate::meta::Provenance;
use crate::runner::{Job, run_jobs};
use crate::table::Table;
use helmsman_env::Env;

struct ArmRun {
    vessel: VesselKind,
    arm: usize,
    seed: u64,
    spec: TrainSpec,
}

fn plan(cfg: &ExperimentConfig, out: &Path) -> Result<Vec<ArmRun>> {
    if cfg.arms.is_empty() {
        bail!("this experiment needs at least one [[arms]] entry in its config");
    }
    let agent_base = load_agent(&resolve(&cfg.train.agent))?;
    let mut runs = Vec::new();
    for vname in &cfg.vessels {
        let vessel = vessel_kind(vname)?;
        let budget = cfg.train.budget_for(vname);
        for (ai, arm) in cfg.arms.iter().enumerate() {
            let mut env = load_env(&resolve(&arm.env))?;
            env.vessel = vessel;
            env.max_steps = budget.steps_per_episode;
            env.observation.normalize = cfg.train.normalize_observations;
            if let Some(k) = arm.reward {
                env.reward.kind = k;
            }
            if let Some(c) = arm.rudder_rate_weight {
                env.reward.rudder_rate_weight = c;
            }
            for &seed in &cfg.seeds {
                let name = format!("{}-{}-s{seed}", vessel.name(), arm.name);
                runs.push(ArmRun {
                    vessel,
                    arm: ai,
                    seed,
                    spec: TrainSpec {
                        dir: out.join("runs").join(&name),
                        name,
                        env: env.clone(),
                        agent: helmsman_ddpg::DdpgConfig {
                            seed,
                            threads: cfg.threads_per_training,
                            ..agent_base.clone()
                        },
                        episodes: budget.episodes as u64,
                        checkpoint_every: budget.checkpoint_every as u64,
                        seed,
                        guide: arm.guided.then(|| cfg.train.guide.clone()),
                        init_from: None,
                    },
                });
            }
        }
    }
    Ok(runs)
}

/// Half-height of the zoomed cross-track panel of the convergence figure, m.
const ZOOM_BAND: f64 = 25.0;

/// Which figure and table an experiment produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Training curves (Fig. 24).
    Training,
    /// Rudder angle and command (Figs. 25–26).
    RudderPenalty,
    /// Cross-track error (Fig. 27).
    Convergence,
}

/// Runs a comparison experiment.
pub fn run(
    name: &str,
    kind: Kind,
    cfg: &ExperimentConfig,
    opts: &Options,
    config_path: &Path,
) -> Result<()> {
    let out = resolve(
        &cfg.output
            .clone()
            .unwrap_or_else(|| PathBuf::from("results").join(name)),
    );
    std::fs::create_dir_all(out.join("plots"))?;
    let prov = Provenance::new(name, config_path, &cfg.seeds, opts.quick);
    let runs = plan(cfg, &out)?;
    eprintln!(
        "{name}: {} training run(s) of {}, {} at a time; results in {}",
        runs.len(),
        cfg.train.budget_text(),
        cfg.parallel,
        out.display()
    );
    let started = std::time::Instant::now();
    let jobs: Vec<Job<'_>> = runs
        .iter()
        .map(|r| Job {
            name: r.spec.name.clone(),
            dir: r.spec.dir.clone(),
            len: r.spec.episodes,
            run: Box::new(move |bar| run_training(&r.spec, bar)),
        })
        .collect();
    check_reusable(runs.iter().map(|r| &r.spec), opts.retrain)?;
    run_jobs(jobs, cfg.parallel, opts.retrain)?;
    let train_secs = started.elapsed().as_secs_f64();
    let mut md = format!("# {name}\n\n{}\n", prov.markdown());
    md.push_str(&format!(
        "Training (as configured): {} per run, {} run(s), {:.0} s of training wall time in this invocation.\n\n",
        cfg.train.budget_text(),
        runs.len(),
        train_secs
    ));
    md.push_str(&super::tables::runs_summary(
        &runs.iter().map(|r| &r.spec).collect::<Vec<_>>(),
    )?);
    match kind {
        Kind::Training => training_outputs(cfg, &runs, &out, &mut md)?,
        Kind::RudderPenalty | Kind::Convergence => {
            eval_outputs(kind, name, cfg, &runs, &out, &prov, &mut md)?
        }
    }
    std::fs::write(out.join("summary.md"), md)?;
    eprintln!("{name}: wrote {}", out.join("summary.md").display());
    Ok(())
}

fn training_outputs(
    cfg: &ExperimentConfig,
    runs: &[ArmRun],
    out: &Path,
    md: &mut String,
) -> Result<()> {
    let mut panels = Vec::new();
    let columns: Vec<String> = cfg
        .vessels
        .iter()
        .map(|v| Ok(vessel_title(vessel_kind(v)?).to_owned()))
        .collect::<Result<_>>()?;
    let mut final_rows = Vec::new();
    let mut reach_rows = Vec::new();
    let mut csv = String::from("vessel,arm,seed,episode,return\n");
    for (ai, arm) in cfg.arms.iter().enumerate() {
        let mut finals = Vec::new();
        let mut reach = Vec::new();
        for vname in &cfg.vessels {
            let vessel = vessel_kind(vname)?;
            let curves: Vec<Vec<f64>> = runs
                .iter()
                .filter(|r| r.vessel == vessel && r.arm == ai)
                .map(|r| {
                    let c = read_returns(&r.spec.dir)?;
                    for (e, v) in c.iter().enumerate() {
                        csv.push_str(&format!(
                            "{},{},{},{e},{v}\n",
                            vessel.name(),
                            arm.name,
                            r.seed
                        ));
                    }
                    Ok(c)
                })
                .collect::<Result<_>>()?;
            let (m, _) = mean_std(&curves, 10);
            let tail = (m.len() / 5).max(1);
            finals.push(
                (!m.is_empty()).then(|| m[m.len() - tail..].iter().sum::<f64>() / tail as f64),
            );
            // First episode whose smoothed mean return reaches half of the best smoothed value.
            let best = m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            reach.push(if best > 0.0 {
                m.iter().position(|&v| v >= 0.5 * best).map(|e| e as f64)
            } else {
                None
            });
        }
        final_rows.push((arm.name.clone(), finals));
        reach_rows.push((arm.name.clone(), reach));
    }
    for vname in &cfg.vessels {
        let vessel = vessel_kind(vname)?;
        let mut panel = Panel::new(
            vessel_title(vessel),
            "episode [-]",
            "return per episode [-]",
        );
        for (ai, arm) in cfg.arms.iter().enumerate() {
            let curves: Vec<Vec<f64>> = runs
                .iter()
                .filter(|r| r.vessel == vessel && r.arm == ai)
                .map(|r| read_returns(&r.spec.dir))
                .collect::<Result<_>>()?;
            let (m, s) = mean_std(&curves, 10);
            let x: Vec<f64> = (0..m.len()).map(|i| i as f64).collect();
            let lo: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a - b).collect();
            let hi: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a + b).collect();
            panel = panel.with(Series::band("", &x, &lo, &hi).color(ai)).with(
                Series::line(
                    &format!("{} (mean ± sd of {} seeds)", arm.name, curves.len()),
                    &x,
                    &m,
                )
                .color(ai),
            );
        }
        panels.push(panel);
    }
    Figure::new(panels)
        .caption("Training return per episode, moving average of 10 episodes (thesis Fig. 24)")
        .write_svg(out.join("plots").join("training.svg"))
        .map_err(|e| anyhow!("{e}"))?;
    std::fs::write(out.join("training.csv"), csv)?;
    let t1 = Table {
        title: "Mean return over the last 20 % of episodes (higher is better)".into(),
        groups: Vec::new(),
        columns: columns.clone(),
        rows: final_rows,
        decimals: 0,
        mark_best: true,
        lower_is_better: false,
    };
    let t2 = Table {
        title: "First episode whose smoothed return reaches half of the best (lower is faster)"
            .into(),
        groups: Vec::new(),
        columns,
        rows: reach_rows,
        decimals: 0,
        mark_best: true,
        lower_is_better: true,
    };
    md.push_str(&t1.markdown());
    md.push('\n');
    md.push_str(&t2.markdown());
    md.push_str("\nFigure: `plots/training.svg`; per-episode returns: `training.csv`.\n");
    Ok(())
}

fn eval_outputs(
    kind: Kind,
    name: &str,
    cfg: &ExperimentConfig,
    runs: &[ArmRun],
    out: &Path,
    prov: &Provenance,
    md: &mut String,
) -> Result<()> {
    let c0 = cfg
        .evaluate
        .currents
        .first()
        .ok_or_else(|| anyhow!("evaluate.currents is empty"))?;
    let current = Current {
        speed: c0.speed,
        direction: c0.direction_deg.to_radians(),
    };
    let columns: Vec<String> = cfg
        .vessels
        .iter()
        .map(|v| Ok(vessel_title(vessel_kind(v)?).to_owned()))
        .collect::<Result<_>>()?;
    let mut labels = Vec::new();
    for arm in &cfg.arms {
        labels.push(arm.name.clone());
        if arm.with_ssec {
            labels.push(format!("{} + SSEC", arm.name));
        }
    }
    let mut metrics: Vec<Vec<Vec<EvalMetrics>>> =
        vec![vec![Vec::new(); cfg.vessels.len()]; labels.len()];
    let mut panels = Vec::new();
    for (vi, vname) in cfg.vessels.iter().enumerate() {
        let vessel = vessel_kind(vname)?;
        let sign = rudder_display_sign(vessel);
        let path = benchmark_path(cfg, vessel);
        let mut shown: Vec<(String, EvalResult)> = Vec::new();
        let mut li = 0;
        for (ai, arm) in cfg.arms.iter().enumerate() {
            for ssec in [false, true] {
                if ssec && !arm.with_ssec {
                    continue;
                }
                for r in runs.iter().filter(|r| r.vessel == vessel && r.arm == ai) {
                    let mut env = eval_env(&r.spec.env, &path)?;
                    let mut pol = load_policy(&r.spec.dir, env.observation_space().dim())?;
                    let res = run_eval(&mut env, &mut pol, &scenario(cfg, current, ssec))?;
                    let file = format!(
                        "{}-{}{}-s{}.csv",
                        vessel.name(),
                        arm.name,
                        if ssec { "-ssec" } else { "" },
                        r.seed
                    );
                    write_trajectory(&out.join("eval").join(file), &res, &prov.csv_comment())?;
                    metrics[li][vi].push(res.metrics.clone());
                    if r.seed == cfg.seeds[0] {
                        shown.push((labels[li].clone(), res));
                    }
                }
                li += 1;
            }
        }
        match kind {
            Kind::RudderPenalty => {
                for (i, (label, res)) in shown.iter().enumerate() {
                    let t: Vec<f64> = res.trajectory.iter().map(|p| p.t).collect();
                    let d: Vec<f64> = res
                        .trajectory
                        .iter()
                        .map(|p| sign * p.delta.to_degrees())
                        .collect();
                    let dc: Vec<f64> = res
                        .trajectory
                        .iter()
                        .map(|p| p.delta_c.to_degrees())
                        .collect();
                    panels.push(
                        Panel::new(
                            &format!("{} — {label}", vessel_title(vessel)),
                            "time [s]",
                            "rudder [deg]",
                        )
                        .with(Series::line("rudder angle δ", &t, &d).color(2 * i))
                        .with(Series::dashed("command δ_c", &t, &dc).color(2 * i + 1)),
                    );
                }
            }
            Kind::Convergence | Kind::Training => {
                // The whole run, and a zoom on the band around the path where a
                // steady-state error shows (thesis Fig. 27 is about that band).
                let mut p = Panel::new(vessel_title(vessel), "time [s]", "y_e [m]");
                let mut zoom = Panel::new(
                    &format!(
                        "{} — zoom: |y_e| ≤ {ZOOM_BAND} m (steady-state error)",
                        vessel_title(vessel)
                    ),
                    "time [s]",
                    "y_e [m]",
                )
                .y_range(-ZOOM_BAND, ZOOM_BAND);
                for (i, (label, res)) in shown.iter().enumerate() {
                    let t: Vec<f64> = res.trajectory.iter().map(|p| p.t).collect();
                    let y: Vec<f64> = res.trajectory.iter().map(|p| p.y_e).collect();
                    p = p.with(Series::line(label, &t, &y).color(i));
                    zoom = zoom.with(Series::line(label, &t, &y).color(i));
                }
                panels.push(p);
                panels.push(zoom);
            }
        }
    }
    let (caption, file) = match kind {
        Kind::RudderPenalty => (
            "Rudder angle δ and command δ_c with and without the rudder-rate penalty (thesis Figs. 25–26); δ shown in the command's sign convention",
            "rudder.svg",
        ),
        _ => (
            "Cross-track error on the straight-line path (thesis Fig. 27)",
            "cross-track.svg",
        ),
    };
    let cols = if kind == Kind::RudderPenalty {
        cfg.arms.len().max(1)
    } else {
        2
    };
    Figure::new(panels)
        .columns(cols)
        .caption(&format!("{caption} ({name})"))
        .write_svg(out.join("plots").join(file))
        .map_err(|e| anyhow!("{e}"))?;
    let mean = |ms: &Vec<EvalMetrics>, f: &dyn Fn(&EvalMetrics) -> Option<f64>| -> Option<f64> {
        let v: Vec<f64> = ms.iter().filter_map(f).collect();
        (!v.is_empty() && v.len() == ms.len()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let table =
        |title: &str, dec: usize, lower: bool, f: &dyn Fn(&EvalMetrics) -> Option<f64>| Table {
            title: title.into(),
            groups: Vec::new(),
            columns: columns.clone(),
            rows: labels
                .iter()
                .enumerate()
                .map(|(i, l)| (l.clone(), metrics[i].iter().map(|ms| mean(ms, f)).collect()))
                .collect(),
            decimals: dec,
            mark_best: true,
            lower_is_better: lower,
        };
    let mut tables = vec![
        table(
            "Cumulative Gaussian reward (higher is better)",
            0,
            false,
            &|m| Some(m.cumulative_gaussian_reward),
        ),
        table("Final |y_e| [m]", 2, true, &|m| {
            Some(m.final_abs_cross_track)
        }),
        table("Mean |y_e| [m]", 1, true, &|m| Some(m.mean_abs_cross_track)),
    ];
    if kind == Kind::RudderPenalty {
        tables.insert(
            0,
            table(
                "Rudder travel Σ|δ̇|·dt [deg] (lower is smoother)",
                0,
                true,
                &|m| Some(m.rudder_travel.to_degrees()),
            ),
        );
        tables.insert(
            1,
            table(
                "Time with the rudder hard over (|δ| ≥ 98 % of its limit) [%]",
                0,
                true,
                &|m| Some(100.0 * m.rudder_saturated_fraction),
            ),
        );
        tables.push(table("Evaluation run length [s]", 0, false, &|m| {
            Some(m.duration)
        }));
    } else {
        tables.push(table(
            "Time until |y_e| stays within 10 m [s] (– : never)",
            0,
            true,
            &|m| m.settle_time,
        ));
    }
    for t in &tables {
        md.push_str(&t.markdown());
        md.push('\n');
    }
    md.push_str(&format!("Figure: `plots/{file}`; trajectories: `eval/`.\n"));
    Ok(())
}
