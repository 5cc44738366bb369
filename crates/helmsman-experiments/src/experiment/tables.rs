//! The path-following benchmarks of the thesis: Table 4 (`straight-line`) and Table 5
//! (`curved`), with their figures.
//!
//! For every vessel, observation variant, training current and seed a DDPG agent is
//! trained (optionally transferred from another experiment's runs, optionally guided by
//! LOS). Every controller — LOS, each DRL variant, each DRL variant with SSEC — is then
//! evaluated on the benchmark path in each evaluation condition. Policies trained without
//! current are used in conditions without current, policies trained with random
//! currents in conditions with a current (as in the thesis); where only one kind was
//! trained it is used everywhere.

use anyhow::{Context, Result, anyhow};
use helmsman_ddpg::TransferMapping;
use helmsman_env::{Env, EnvConfig, EvalMetrics, VesselKind};
use helmsman_frames::deg;
use helmsman_plot::{Figure, Panel, Series};
use helmsman_vessel::Current;
use std::path::{Path, PathBuf};

use super::common::{
    LosPolicy, TrainSpec, benchmark_path, check_reusable, comparison_figure, eval_env, load_agent,
    load_env, load_policy, los_autopilot, los_autopilot_from, mean_std, path_polyline,
    read_returns, rudder_display_sign, run_eval, run_training, scenario, vessel_kind, vessel_title,
    write_trajectory,
};
use super::config::{ExperimentConfig, TrainCurrent, Variant};
use super::{Options, resolve};
use crate::meta::Provenance;
use crate::runner::{Job, run_jobs};
use crate::table::Table;

/// The thesis's published numbers (cumulative Gaussian reward), rows LOS, DRL minimal,
/// DRL extended; columns Mariner, Container, Tanker × (0 m/s, 0.9 m/s).
pub const THESIS_TABLE4: [(&str, [f64; 6]); 3] = [
    ("LOS", [1885.0, 1137.0, 1128.0, 1138.0, 1597.0, 1022.0]),
    (
        "DRL minimal",
        [2174.0, 1783.0, 1397.0, 157.0, 1252.0, 735.0],
    ),
    (
        "DRL extended",
        [2136.0, 1606.0, 1281.0, 1291.0, 1056.0, 685.0],
    ),
];
/// Table 5 of the thesis, same layout.
pub const THESIS_TABLE5: [(&str, [f64; 6]); 3] = [
    ("LOS", [161.0, 499.0, 807.0, 829.0, 65.0, 62.0]),
    ("DRL minimal", [1250.0, 1249.0, 2495.0, 1492.0, 176.0, 34.0]),
    (
        "DRL extended",
        [3264.0, 3134.0, 2430.0, 2763.0, 1010.0, 819.0],
    ),
];

/// One training run of the experiment.
#[derive(Debug, Clone)]
struct Run {
    vessel: VesselKind,
    variant: usize,
    current: TrainCurrent,
    seed: u64,
    scratch: bool,
    spec: TrainSpec,
}

fn run_name(
    vessel: VesselKind,
    variant: &str,
    current: TrainCurrent,
    seed: u64,
    scratch: bool,
) -> String {
    format!(
        "{}-{variant}-{}{}-s{seed}",
        vessel.name(),
        current.name(),
        if scratch { "-scratch" } else { "" }
    )
}

/// The training environment of one vessel, observation variant and training current.
pub(crate) fn training_env(
    cfg: &ExperimentConfig,
    vessel: VesselKind,
    variant: &Variant,
    current: TrainCurrent,
) -> Result<EnvConfig> {
    let mut env = load_env(&resolve(&variant.env))?;
    env.vessel = vessel;
    env.max_steps = cfg.train.budget_for(vessel.name()).steps_per_episode;
    env.observation.normalize = cfg.train.normalize_observations;
    if vessel == VesselKind::Tanker && env.path.builtin.is_some() {
        env.path.scale = cfg.evaluate.tanker_path_scale;
    }
    env.current = match current {
        TrainCurrent::None => helmsman_env::CurrentConfig::default(),
        TrainCurrent::Random => helmsman_env::CurrentConfig {
            mode: helmsman_env::CurrentMode::Random,
            speed_range: [0.0, cfg.train.random_current_max_speed],
            ..helmsman_env::CurrentConfig::default()
        },
    };
    Ok(env)
}

fn plan(cfg: &ExperimentConfig, out: &Path) -> Result<Vec<Run>> {
    let agent_base = load_agent(&resolve(&cfg.train.agent))?;
    let mut runs = Vec::new();
    for vname in &cfg.vessels {
        let vessel = vessel_kind(vname)?;
        let budget = cfg.train.budget_for(vname);
        for (vi, variant) in cfg.train.variants.iter().enumerate() {
            for &current in &cfg.train.currents {
                let env = training_env(cfg, vessel, variant, current)?;
                for &seed in &cfg.seeds {
                    let scratch_too = cfg.train.transfer_from.is_some()
                        && cfg.train.scratch_baseline.iter().any(|v| v == vname);
                    for scratch in [false, true] {
                        if scratch && !scratch_too {
                            continue;
                        }
                        let name = run_name(vessel, &variant.name, current, seed, scratch);
                        let init_from = match (&cfg.train.transfer_from, scratch) {
                            (Some(from), false) => {
                                let src = resolve(from).join("runs").join(run_name(
                                    vessel,
                                    &variant.name,
                                    current,
                                    seed,
                                    false,
                                ));
                                let old_dim = source_obs_dim(&src)?;
                                let new_dim = env.observation.dim();
                                Some((src, TransferMapping::append(old_dim, new_dim)))
                            }
                            _ => None,
                        };
                        let guided = cfg.train.guide.vessels.iter().any(|v| v == vname);
                        let agent = helmsman_ddpg::DdpgConfig {
                            seed,
                            threads: cfg.threads_per_training,
                            ..agent_base.clone()
                        };
                        runs.push(Run {
                            vessel,
                            variant: vi,
                            current,
                            seed,
                            scratch,
                            spec: TrainSpec {
                                dir: out.join("runs").join(&name),
                                name,
                                env: env.clone(),
                                agent,
                                episodes: budget.episodes as u64,
                                checkpoint_every: budget.checkpoint_every as u64,
                                seed,
                                guide: guided.then(|| cfg.train.guide.clone()),
                                init_from,
                            },
                        });
                    }
                }
            }
        }
    }
    Ok(runs)
}

/// Observation width of a finished source run (for transfer), from its saved env config.
fn source_obs_dim(src: &Path) -> Result<usize> {
    let env = super::common::finished_run_env(src).with_context(|| {
        format!(
            "transfer source {} has no finished training; run its experiment first \
             (e.g. `cargo xtask experiment straight-line`, with the same --quick setting)",
            src.display()
        )
    })?;
    Ok(env.observation.dim())
}

/// Which training current serves an evaluation condition.
pub(crate) fn current_for(cfg: &ExperimentConfig, speed: f64) -> TrainCurrent {
    let want = if speed > 0.0 {
        TrainCurrent::Random
    } else {
        TrainCurrent::None
    };
    if cfg.train.currents.contains(&want) {
        want
    } else {
        cfg.train.currents[0]
    }
}

/// Mean of metrics over seeds.
fn mean_metric(ms: &[EvalMetrics], f: impl Fn(&EvalMetrics) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = ms.iter().filter_map(&f).collect();
    (!v.is_empty() && v.len() == ms.len()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Runs the experiment: trains what is missing, evaluates, writes tables and figures.
pub fn run(name: &str, cfg: &ExperimentConfig, opts: &Options, config_path: &Path) -> Result<()> {
    let out = resolve(
        &cfg.output
            .clone()
            .unwrap_or_else(|| PathBuf::from("results").join(name)),
    );
    std::fs::create_dir_all(&out)?;
    let prov = Provenance::new(name, config_path, &cfg.seeds, opts.quick);
    let runs = plan(cfg, &out)?;
    let started = std::time::Instant::now();
    eprintln!(
        "{name}: {} training run(s) of {}, {} at a time; results in {}",
        runs.len(),
        cfg.train.budget_text(),
        cfg.parallel,
        out.display()
    );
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

    // Evaluation.
    let conds: Vec<(String, Current)> = cfg
        .evaluate
        .currents
        .iter()
        .map(|c| {
            let label = if c.speed == 0.0 {
                "0 m/s".to_owned()
            } else {
                format!("{} m/s", c.speed)
            };
            (
                label,
                Current {
                    speed: c.speed,
                    direction: deg(c.direction_deg),
                },
            )
        })
        .collect();
    let mut row_names = vec!["LOS".to_owned()];
    let refs = &cfg.evaluate.reference_los;
    row_names.extend(refs.iter().map(|r| r.name.clone()));
    for v in &cfg.train.variants {
        row_names.push(format!("DRL {}", v.name));
    }
    for v in &cfg.train.variants {
        row_names.push(format!("DRL {} + SSEC", v.name));
    }
    // metrics[row][column] over seeds
    let ncol = cfg.vessels.len() * conds.len();
    let mut metrics: Vec<Vec<Vec<EvalMetrics>>> = vec![vec![Vec::new(); ncol]; row_names.len()];
    for (vi, vname) in cfg.vessels.iter().enumerate() {
        let vessel = vessel_kind(vname)?;
        let path = benchmark_path(cfg, vessel);
        let poly = path_polyline(&path)?;
        // Identified once per vessel (a 5000 s step-response simulation), used in every condition.
        let los_vessel = los_autopilot(vessel)?;
        let los_refs = refs
            .iter()
            .map(|r| los_autopilot_from(&r.file, vessel))
            .collect::<Result<Vec<_>>>()?;
        for (ci, (label, current)) in conds.iter().enumerate() {
            let col = vi * conds.len() + ci;
            let tc = current_for(cfg, current.speed);
            let cond_dir = format!(
                "{}-{}",
                vessel.name(),
                label.replace([' ', '/'], "").replace('.', "p")
            );
            let mut plotted = Vec::new();
            // LOS on the first variant's environment (its observation does not matter).
            let base = &runs
                .iter()
                .find(|r| r.vessel == vessel && !r.scratch)
                .ok_or_else(|| anyhow!("no run for {vname}"))?
                .spec
                .env;
            let mut env = eval_env(base, &path)?;
            let mut los = LosPolicy::new(los_vessel);
            let res = run_eval(&mut env, &mut los, &scenario(cfg, *current, false))?;
            write_trajectory(
                &out.join("eval").join(&cond_dir).join("los.csv"),
                &res,
                &prov.csv_comment(),
            )?;
            metrics[0][col].push(res.metrics.clone());
            plotted.push(("LOS".to_owned(), res));
            for (k, (r, ap)) in refs.iter().zip(&los_refs).enumerate() {
                let res = run_eval(
                    &mut env,
                    &mut LosPolicy::new(*ap),
                    &scenario(cfg, *current, false),
                )?;
                write_trajectory(
                    &out.join("eval")
                        .join(&cond_dir)
                        .join(format!("los-ref{}.csv", k + 1)),
                    &res,
                    &format!("{}# {}: {}\n", prov.csv_comment(), r.name, r.file.display()),
                )?;
                metrics[1 + k][col].push(res.metrics.clone());
                plotted.push((r.name.clone(), res));
            }
            for ssec in [false, true] {
                for (ui, v) in cfg.train.variants.iter().enumerate() {
                    let row = 1 + refs.len() + ui + if ssec { cfg.train.variants.len() } else { 0 };
                    for r in runs.iter().filter(|r| {
                        r.vessel == vessel && r.variant == ui && r.current == tc && !r.scratch
                    }) {
                        let mut env = eval_env(&r.spec.env, &path)?;
                        let mut pol = load_policy(&r.spec.dir, env.observation_space().dim())?;
                        let res = run_eval(&mut env, &mut pol, &scenario(cfg, *current, ssec))?;
                        let file = format!(
                            "drl-{}{}-s{}.csv",
                            v.name,
                            if ssec { "-ssec" } else { "" },
                            r.seed
                        );
                        write_trajectory(
                            &out.join("eval").join(&cond_dir).join(file),
                            &res,
                            &prov.csv_comment(),
                        )?;
                        metrics[row][col].push(res.metrics.clone());
                        if r.seed == cfg.seeds[0] {
                            plotted.push((row_names[row].clone(), res));
                        }
                    }
                }
            }
            let title = format!(
                "{} on the {} path, current {} towards {:.0}° ({name})",
                vessel_title(vessel),
                if cfg.evaluate.path == "table3" {
                    "Table 3"
                } else {
                    "Table 2"
                },
                label,
                current.direction.to_degrees()
            );
            std::fs::create_dir_all(out.join("plots"))?;
            comparison_figure(&title, &poly, &plotted, rudder_display_sign(vessel))
                .write_svg(out.join("plots").join(format!("{cond_dir}.svg")))
                .map_err(|e| anyhow!("{e}"))?;
        }
    }

    // Tables.
    let groups: Vec<(String, usize)> = cfg
        .vessels
        .iter()
        .map(|v| Ok((vessel_title(vessel_kind(v)?).to_owned(), conds.len())))
        .collect::<Result<_>>()?;
    let columns: Vec<String> = cfg
        .vessels
        .iter()
        .flat_map(|_| conds.iter().map(|c| c.0.clone()))
        .collect();
    let mk = |title: &str,
              decimals: usize,
              lower: bool,
              f: &dyn Fn(&EvalMetrics) -> Option<f64>| Table {
        title: title.to_owned(),
        groups: groups.clone(),
        columns: columns.clone(),
        rows: row_names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                (
                    n.clone(),
                    metrics[i].iter().map(|ms| mean_metric(ms, f)).collect(),
                )
            })
            .collect(),
        decimals,
        mark_best: true,
        lower_is_better: lower,
    };
    let tables = [
        (
            "cumulative_gaussian_reward",
            mk(
                "Cumulative Gaussian reward (σ = 10 m; higher is better)",
                0,
                false,
                &|m| Some(m.cumulative_gaussian_reward),
            ),
        ),
        (
            "mean_abs_cross_track_m",
            mk("Mean |y_e| [m] (lower is better)", 1, true, &|m| {
                Some(m.mean_abs_cross_track)
            }),
        ),
        (
            "settle_time_s",
            mk(
                "Time until |y_e| stays within 10 m [s] (– : never)",
                0,
                true,
                &|m| m.settle_time,
            ),
        ),
        (
            "rudder_travel_deg",
            mk(
                "Rudder travel Σ|δ̇|·dt [deg] (lower is better)",
                0,
                true,
                &|m| Some(m.rudder_travel.to_degrees()),
            ),
        ),
        (
            "rudder_saturated_percent",
            mk(
                "Time with the rudder hard over (|δ| ≥ 98 % of its limit) [%] (lower is better)",
                0,
                true,
                &|m| Some(100.0 * m.rudder_saturated_fraction),
            ),
        ),
    ];
    let thesis = if cfg.evaluate.path == "table3" {
        &THESIS_TABLE5
    } else {
        &THESIS_TABLE4
    };
    let mut md = format!(
        "# {name}: path following on the {} path\n\n{}\n",
        if cfg.evaluate.path == "table3" {
            "Table 3 (curved)"
        } else {
            "Table 2 (straight-line)"
        },
        prov.markdown()
    );
    md.push_str(&format!(
        "Training (as configured): {} per run, {} run(s), {:.0} s of training wall time in this invocation.\n\n",
        cfg.train.budget_text(),
        runs.len(),
        train_secs
    ));
    for (_, t) in &tables {
        md.push_str(&t.markdown());
        md.push('\n');
    }
    md.push_str(&runs_summary(
        &runs.iter().map(|r| &r.spec).collect::<Vec<_>>(),
    )?);
    if cfg.vessels == ["mariner", "container", "tanker"] && conds.len() == 2 {
        let t = Table {
            title: format!(
                "The thesis's {} (for comparison)",
                if cfg.evaluate.path == "table3" {
                    "Table 5"
                } else {
                    "Table 4"
                }
            ),
            groups: groups.clone(),
            columns: columns.clone(),
            rows: thesis
                .iter()
                .map(|(n, v)| ((*n).to_owned(), v.iter().map(|x| Some(*x)).collect()))
                .collect(),
            decimals: 0,
            mark_best: true,
            lower_is_better: false,
        };
        md.push_str(&t.markdown());
        md.push('\n');
    }
    md.push_str("Figures: `plots/<vessel>-<current>.svg` (path, cross-track error, rudder); training curves: `plots/training.svg`. Trajectories: `eval/`.\n");
    std::fs::write(out.join("table.md"), md)?;
    let mut csv = prov.csv_comment();
    for (metric, t) in &tables {
        for (i, line) in t.csv().lines().enumerate() {
            if i == 0 && metric != &tables[0].0 {
                continue;
            }
            if i == 0 {
                csv.push_str("metric,");
            } else {
                csv.push_str(metric);
                csv.push(',');
            }
            csv.push_str(line);
            csv.push('\n');
        }
    }
    std::fs::write(out.join("table.csv"), csv)?;
    training_figure(name, &runs, cfg, &out)?;
    eprintln!("{name}: wrote {}", out.join("table.md").display());
    Ok(())
}

/// Training curves: return per episode, one panel per vessel, mean ± sd over seeds.
fn training_figure(name: &str, runs: &[Run], cfg: &ExperimentConfig, out: &Path) -> Result<()> {
    let mut panels = Vec::new();
    for vname in &cfg.vessels {
        let vessel = vessel_kind(vname)?;
        let mut panel = Panel::new(
            &format!("{} — training return per episode", vessel_title(vessel)),
            "episode [-]",
            "return [-]",
        );
        let mut color = 0;
        for (vi, v) in cfg.train.variants.iter().enumerate() {
            for &c in &cfg.train.currents {
                for scratch in [false, true] {
                    let curves: Vec<Vec<f64>> = runs
                        .iter()
                        .filter(|r| {
                            r.vessel == vessel
                                && r.variant == vi
                                && r.current == c
                                && r.scratch == scratch
                        })
                        .map(|r| read_returns(&r.spec.dir))
                        .collect::<Result<_>>()?;
                    if curves.is_empty() {
                        continue;
                    }
                    let (m, s) = mean_std(&curves, 10);
                    let x: Vec<f64> = (0..m.len()).map(|i| i as f64).collect();
                    let label = format!(
                        "{} {}{}{}",
                        v.name,
                        c.name(),
                        if scratch {
                            " (scratch)"
                        } else if cfg.train.transfer_from.is_some() {
                            " (transfer)"
                        } else {
                            ""
                        },
                        if curves.len() > 1 {
                            format!(", mean ± sd of {}", curves.len())
                        } else {
                            String::new()
                        }
                    );
                    if curves.len() > 1 {
                        let lo: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a - b).collect();
                        let hi: Vec<f64> = m.iter().zip(&s).map(|(a, b)| a + b).collect();
                        panel = panel.with(Series::band("", &x, &lo, &hi).color(color));
                    }
                    panel = panel.with(Series::line(&label, &x, &m).color(color));
                    color += 1;
                }
            }
        }
        panels.push(panel);
    }
    std::fs::create_dir_all(out.join("plots"))?;
    Figure::new(panels)
        .caption(&format!(
            "{name}: training return per episode (moving average of 10 episodes)"
        ))
        .write_svg(out.join("plots").join("training.svg"))
        .map_err(|e| anyhow!("{e}"))
}

/// A Markdown list of the training runs: episodes trained and the agent selected.
pub fn runs_summary(specs: &[&super::common::TrainSpec]) -> Result<String> {
    let mut md = String::from(
        "**Training runs** (episodes trained; agent used: best greedy validation return at a checkpoint; LOS: the guide's tuning, or `configs/los.toml` for an unguided run, on the same validation episodes)\n\n| run | episodes | guided | agent used | validation return | LOS |\n|---|---:|---|---|---:|---:|\n",
    );
    for s in specs {
        let episodes = read_returns(&s.dir)?.len();
        let best = std::fs::read_to_string(s.dir.join(super::common::BEST_SCORE_FILE)).ok();
        let field = |k: &str| {
            best.as_deref().and_then(|t| {
                t.lines()
                    .find_map(|l| l.strip_prefix(k))
                    .map(|v| v.trim().to_owned())
            })
        };
        let (agent, score) = match (field("episode = "), field("score = ")) {
            (Some(e), Some(v)) => (
                format!("best/ (episode {e})"),
                v.parse::<f64>().map_or(v, |x| crate::table::fixed(x, 0)),
            ),
            _ => ("final/".to_owned(), "–".to_owned()),
        };
        // The LOS reference of the validation log (the same at every checkpoint).
        let los = std::fs::read_to_string(s.dir.join(super::common::VALIDATION_FILE))
            .ok()
            .and_then(|t| {
                t.lines()
                    .nth(1)
                    .and_then(|l| l.split(',').nth(2))
                    .and_then(|v| v.trim().parse::<f64>().ok())
            })
            .map_or("–".to_owned(), |x| crate::table::fixed(x, 0));
        md.push_str(&format!(
            "| {} | {episodes} | {} | {agent} | {score} | {los} |\n",
            s.name,
            if s.guide.is_some() { "yes" } else { "no" }
        ));
    }
    md.push('\n');
    Ok(md)
}

/// Reads an environment file (used by the other experiments).
pub fn base_env(path: &Path) -> Result<EnvConfig> {
    load_env(&resolve(path))
}
