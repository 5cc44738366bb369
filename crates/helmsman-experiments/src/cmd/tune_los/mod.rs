//! `helmsman tune-los`: a grid search of the LOS, ILOS and ALOS baselines' tunings on an
//! experiment's *training* distribution.
//!
//! Its options: `helmsman tune-los --help` ([`TuneLosArgs`]).
//!
//! For every law, vessel and training current of the experiment (default
//! `configs/experiments/straight-line.toml`) and every point of the law's grid
//! ([`crate::tuning::grid`]), the cascade runs the same fixed validation
//! episodes that select the learned agents (the training environment with its random
//! spawns and currents, never the benchmark path) and, for reference only, the
//! benchmark path in the evaluation conditions that the training current serves. Per
//! law and vessel the point with the best mean validation return over the training
//! currents is the one a user without access to the test would choose. Writes
//! `DIR/tune-los.csv` (one row per grid point and benchmark condition),
//! `DIR/tune-los.md` (the grids, the choices, the shipped `configs/los.toml` tuning and
//! each law's wall time) and `DIR/<law>-tuned.toml` (the choices, layout of
//! `configs/los.toml`).
//!
//! Ctrl-C (or SIGTERM) stops it between two sweeps with exit status 130: the sweeps
//! finished are kept beside `DIR` (in `.DIR.helmsman-partial/`) and the same command
//! run again resumes with the others; the result folder is written only when every
//! sweep is done.

mod args;
mod partial;
mod report;

use anyhow::Result;
use helmsman_env::VesselKind;
use helmsman_los::{GuidanceKind, LosConfig, LosVesselConfig};
use helmsman_vessel::Current;
use std::path::Path;
use std::time::Instant;

use crate::baselines::{los_config, vessel_tuning};
use crate::config::{ExperimentConfig, TrainCurrent};
use crate::evaluation::conditions;
use crate::plan::current_for;
use crate::report::FolderWriter;
use crate::report::provenance::git_revision;
use crate::tuning::file::{Chosen, tuned_file};
use crate::tuning::{
    GridPoint, Tuning, VesselScale, best_over_currents, identified, law_name, law_title, sweep,
    vessel_scale,
};
use crate::workspace::{LOS_CONFIG, resolve};
pub use args::{Bools, LONG_ABOUT, Laws, Numbers, TuneLosArgs};

/// A training current that serves evaluation conditions, with their currents.
#[derive(Debug, Clone)]
struct Served {
    current: TrainCurrent,
    conditions: Vec<Current>,
}

impl Served {
    /// The condition speeds, m/s.
    fn speeds(&self) -> Vec<f64> {
        self.conditions.iter().map(|c| c.speed).collect()
    }
}

/// What every law's sweep of a vessel shares.
#[derive(Debug, Clone)]
struct VesselSetup {
    vessel: VesselKind,
    /// The shipped tuning (`configs/los.toml`).
    shipped: LosVesselConfig,
    /// The same with its Nomoto model identified once.
    base: LosVesselConfig,
    scale: VesselScale,
    serves: Vec<Served>,
    /// The shipped tuning's scores, one per entry of `serves`.
    shipped_points: Vec<GridPoint>,
}

/// One law's sweeps of one vessel (one per served training current) and its choice.
#[derive(Debug, Clone)]
struct VesselSweeps {
    sweeps: Vec<Vec<GridPoint>>,
    chosen: usize,
}

/// The training currents of `cfg` that serve an evaluation condition.
fn served(cfg: &ExperimentConfig) -> Vec<Served> {
    let conds = conditions(cfg);
    cfg.train
        .currents
        .iter()
        .map(|&tc| Served {
            current: tc,
            conditions: conds
                .iter()
                .filter(|c| current_for(cfg, c.current.speed) == tc)
                .map(|c| c.current)
                .collect(),
        })
        .filter(|s| !s.conditions.is_empty())
        .collect()
}

/// A vessel's setup: its identified base tuning and the shipped tuning's scores.
fn setup(cfg: &ExperimentConfig, vessel: VesselKind, shipped: &LosConfig) -> Result<VesselSetup> {
    let ship = vessel_tuning(shipped, vessel);
    let base = identified(vessel, &ship)?;
    let at = Tuning {
        guidance: GuidanceKind::Los,
        lambda: ship.lambda,
        lookahead_lpp: ship.lookahead_lpp,
        gain: None,
        compensate_sideslip: false,
    };
    let serves = served(cfg);
    let mut shipped_points = Vec::with_capacity(serves.len());
    for s in &serves {
        let mut p = sweep(cfg, vessel, s.current, &s.conditions, &base, &[at])?;
        shipped_points.extend(p.pop());
    }
    Ok(VesselSetup {
        vessel,
        shipped: ship,
        base,
        scale: vessel_scale(vessel),
        serves,
        shipped_points,
    })
}

/// One law's sweeps of one vessel and the point chosen, and the seconds they took
/// (when they ran: a kept sweep counts the time it took then). Each sweep is taken from
/// `kept` when it holds it, else run and kept; a stop request is honoured before each.
fn sweep_vessel(
    cfg: &ExperimentConfig,
    v: &VesselSetup,
    points: &[Tuning],
    kept: &partial::Partial,
) -> Result<(VesselSweeps, f64)> {
    let mut sweeps = Vec::with_capacity(v.serves.len());
    let mut secs = 0.0;
    for s in &v.serves {
        let law = points[0].guidance;
        let block = format!("{}-{}-{}", law_name(law), v.vessel.name(), s.current.name());
        let key = crate::study::file::digest(&format!(
            "{}\n{cfg:?}\n{:?}\n{points:?}\n{:?}",
            env!("CARGO_PKG_VERSION"),
            v.base,
            s.conditions
        ));
        let what = format!(
            "{} {} with {} current, {} grid points",
            law_title(law),
            v.vessel.name(),
            s.current.name(),
            points.len()
        );
        if let Some(k) = kept.get(&block, &key, points, s.conditions.len()) {
            eprintln!("tune-los: {what}: kept from an interrupted run");
            secs += k.secs;
            sweeps.push(k.points);
            continue;
        }
        if crate::interrupt::requested() {
            return Err(crate::Error::Interrupted { what: "tune-los" }.into());
        }
        eprintln!("tune-los: {what}");
        let t0 = Instant::now();
        let points = sweep(cfg, v.vessel, s.current, &s.conditions, &v.base, points)?;
        let k = partial::Kept {
            points,
            secs: t0.elapsed().as_secs_f64(),
        };
        kept.put(&block, &key, &k)?;
        secs += k.secs;
        sweeps.push(k.points);
    }
    let refs: Vec<&[GridPoint]> = sweeps.iter().map(Vec::as_slice).collect();
    let chosen = best_over_currents(&refs)
        .ok_or_else(|| anyhow::anyhow!("no grid point of {} scored", v.vessel.name()))?;
    Ok((VesselSweeps { sweeps, chosen }, secs))
}

impl VesselSweeps {
    /// The choice, written with the shipped tuning's own Nomoto setting.
    fn chosen(&self, v: &VesselSetup) -> Chosen {
        let at = self.sweeps[0][self.chosen].at;
        let pts = self.sweeps.iter().map(|s| &s[self.chosen]);
        Chosen {
            vessel: v.vessel,
            scale: v.scale,
            at,
            config: at.config(&v.shipped, v.scale),
            validation: v
                .serves
                .iter()
                .zip(pts.clone())
                .map(|(s, p)| (s.current, p.validation))
                .collect(),
            benchmark: v
                .serves
                .iter()
                .zip(pts)
                .flat_map(|(s, p)| s.speeds().into_iter().zip(p.benchmark.clone()))
                .collect(),
        }
    }
}

/// What the files say about how they were made.
struct Note<'a> {
    /// The experiment's name (its config's file stem).
    experiment: String,
    /// The command line, `helmsman tune-los ...`.
    command: String,
    git: String,
    serves: &'a [Served],
}

/// Runs `helmsman tune-los`.
///
/// # Errors
/// Bad arguments, an unreadable config, or a failing sweep.
pub fn run(raw: TuneLosArgs) -> Result<()> {
    let mut a = raw.checked()?;
    crate::interrupt::install()?;
    let command = a.command_line();
    let config = resolve(&a.config);
    let cfg = ExperimentConfig::from_file(&config)?;
    if a.vessels.is_empty() {
        a.vessels.clone_from(&cfg.vessels);
    }
    let shipped = los_config(Path::new(LOS_CONFIG))?;
    let started = Instant::now();
    let setups = a
        .vessels
        .iter()
        .map(|&v| setup(&cfg, v, &shipped))
        .collect::<Result<Vec<_>>>()?;
    let serves = served(&cfg);
    let note = Note {
        experiment: a
            .config
            .file_stem()
            .map_or_else(|| "?".to_owned(), |s| s.to_string_lossy().into_owned()),
        command,
        git: git_revision(),
        serves: &serves,
    };
    // The folder is replaced as a whole: a kill leaves the old tuning or the new one.
    let folder = FolderWriter::begin(&a.out, |n| {
        ["tune-los.csv", "tune-los.md"].contains(&n) || n.ends_with("-tuned.toml")
    })?;
    let kept = partial::Partial::of(&a.out);
    let mut rep = report::Report::new(&note, &setups);
    for &law in &a.laws {
        let points = a.grid(law).points();
        anyhow::ensure!(!points.is_empty(), "the {} grid is empty", law_title(law));
        let swept = setups
            .iter()
            .map(|v| sweep_vessel(&cfg, v, &points, &kept))
            .collect::<Result<Vec<_>>>()
            .map_err(|e| stopped(e, &kept))?;
        let secs: f64 = swept.iter().map(|(_, s)| s).sum();
        let results: Vec<VesselSweeps> = swept.into_iter().map(|(r, _)| r).collect();
        rep.law(&a, law, &setups, &results, secs);
        let chosen: Vec<Chosen> = setups
            .iter()
            .zip(&results)
            .map(|(v, r)| r.chosen(v))
            .collect();
        let header = report::file_header(&note, &a, law, points.len(), secs);
        let name = format!("{}-tuned.toml", law_name(law));
        folder.write(&name, &tuned_file(&header, &shipped, &chosen)?)?;
        let file = folder.path(&name);
        eprintln!(
            "tune-los: {} took {secs:.0} s; wrote {}",
            law_title(law),
            file.display()
        );
    }
    rep.finish(started.elapsed().as_secs_f64());
    folder.write("tune-los.csv", &rep.csv)?;
    folder.write("tune-los.md", &rep.md)?;
    folder.commit()?;
    kept.clear()?;
    eprintln!("tune-los: wrote {}", a.out.join("tune-los.md").display());
    Ok(())
}

/// A stop between sweeps, said with what is kept; other errors as they are.
fn stopped(e: anyhow::Error, kept: &partial::Partial) -> anyhow::Error {
    if !crate::interrupt::requested() {
        return e;
    }
    e.context(format!(
        "tune-los: interrupted: {} finished sweep(s) kept in {}; run the same command again to resume",
        kept.count(),
        kept.dir().display()
    ))
}

super::run_from!("tune-los", TuneLos);

#[cfg(test)]
mod tests;
