//! `helmsman tune-los`: a grid search of the LOS, ILOS and ALOS baselines' tunings on a
//! study's selection episodes.
//!
//! Its options: `helmsman tune-los --help` ([`TuneLosArgs`]).
//!
//! For every law and cell of the study (default `straight-line`; a cell is a vessel in
//! one current) and every point of the law's grid ([`crate::tuning::grid`]), the
//! cascade runs the cell's selection episodes — the fitting distribution's spawns and
//! currents that tune the study's own baselines and choose among its arms, never the
//! benchmark path — and, for reference only, the thesis's start on the cell's benchmark
//! path. Per law and vessel the point with the best mean selection return over the
//! vessel's cells is the one a user without access to the test would choose. Writes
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
use std::path::Path;
use std::time::Instant;

use crate::baselines::{los_config, vessel_tuning};
use crate::error::Result as LibResult;
use crate::report::FolderWriter;
use crate::report::provenance::git_revision;
use crate::study::plan::{Cell, Plan};
use crate::study::score::{
    CellEpisodes, Controller, Set, cell_episodes, classical, mean_reward, score, thesis_episode,
};
use crate::tuning::file::{Chosen, tuned_file};
use crate::tuning::{
    GRID, GridPoint, Tuning, VesselScale, best_over_currents, identified, law_name, law_title,
    vessel_scale,
};
use crate::workspace::LOS_CONFIG;
pub use args::{Bools, LONG_ABOUT, Laws, Numbers, TuneLosArgs};

/// A cell of the study that a vessel's tuning is chosen on, with its episodes.
#[derive(Debug, Clone)]
struct Served {
    /// Index into the plan's cells.
    cell: usize,
    /// The cell's current in words (`0.9 m/s`).
    name: String,
    /// The cell's current speed, m/s.
    speed: f64,
    /// The cell's selection episodes.
    episodes: CellEpisodes,
}

impl Served {
    /// The benchmark current speeds scored, m/s (the cell's).
    fn speeds(&self) -> Vec<f64> {
        vec![self.speed]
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

/// One law's sweeps of one vessel (one per served cell) and its choice.
#[derive(Debug, Clone)]
struct VesselSweeps {
    sweeps: Vec<Vec<GridPoint>>,
    chosen: usize,
}

/// Scores every point in one cell: `base` supplies everything but the point's law, λ, Δ
/// and gain. A point's validation score is its mean reward on the cell's selection
/// episodes (the episodes that tune the study's baselines and choose among its arms);
/// its benchmark score, for reference only, is its reward from the thesis's start on
/// the cell's benchmark path. The cascade runs as the studies run it
/// ([`crate::baselines::LosPolicy::for_env`]: ILOS and ALOS advance their state every
/// control interval and start each episode cleared).
fn sweep(
    plan: &Plan,
    cell: &Cell,
    episodes: &CellEpisodes,
    base: &LosVesselConfig,
    points: &[Tuning],
) -> LibResult<Vec<GridPoint>> {
    let scale = vessel_scale(cell.vessel);
    let thesis = [thesis_episode(cell)];
    let mut out = Vec::with_capacity(points.len());
    for &at in points {
        let ap = classical(cell, &at.config(base, scale), Path::new(GRID))?;
        let c = Controller::Classical(ap);
        let selection = score(plan, cell, &c, Set::Selection, &episodes.selection)?;
        let benchmark = score(plan, cell, &c, Set::ThesisStart, &thesis)?;
        out.push(GridPoint {
            at,
            validation: mean_reward(&selection),
            benchmark: vec![mean_reward(&benchmark)],
        });
    }
    Ok(out)
}

/// The cells of `vessel` in the plan, with their selection episodes.
fn served(plan: &Plan, vessel: VesselKind) -> LibResult<Vec<Served>> {
    plan.cells
        .iter()
        .enumerate()
        .filter(|(_, c)| c.vessel == vessel)
        .map(|(i, c)| {
            Ok(Served {
                cell: i,
                name: format!("{} m/s", c.current.speed),
                speed: c.current.speed,
                episodes: cell_episodes(plan, c)?,
            })
        })
        .collect()
}

/// A vessel's setup: its identified base tuning and the shipped tuning's scores.
fn setup(plan: &Plan, vessel: VesselKind, shipped: &LosConfig) -> Result<VesselSetup> {
    let ship = vessel_tuning(shipped, vessel);
    let base = identified(vessel, &ship)?;
    let at = Tuning {
        guidance: GuidanceKind::Los,
        lambda: ship.lambda,
        lookahead_lpp: ship.lookahead_lpp,
        gain: None,
        compensate_sideslip: false,
    };
    let serves = served(plan, vessel)?;
    let mut shipped_points = Vec::with_capacity(serves.len());
    for s in &serves {
        let mut p = sweep(plan, &plan.cells[s.cell], &s.episodes, &base, &[at])?;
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
    plan: &Plan,
    v: &VesselSetup,
    points: &[Tuning],
    kept: &partial::Partial,
) -> Result<(VesselSweeps, f64)> {
    let mut sweeps = Vec::with_capacity(v.serves.len());
    let mut secs = 0.0;
    for s in &v.serves {
        let cell = &plan.cells[s.cell];
        let law = points[0].guidance;
        let block = format!("{}-{}", law_name(law), cell.slug);
        let key = crate::study::file::digest(&format!(
            "{}\n{}\n{:?}\n{:?}\n{}\n{}\n{:?}\n{points:?}",
            env!("CARGO_PKG_VERSION"),
            plan.digest,
            plan.sets,
            plan.episodes,
            plan.quick,
            cell.slug,
            v.base,
        ));
        let what = format!(
            "{} {}, {} grid points",
            law_title(law),
            cell.title,
            points.len()
        );
        if let Some(k) = kept.get(&block, &key, points, 1) {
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
        let points = sweep(plan, cell, &s.episodes, &v.base, points)?;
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
                .map(|(s, p)| (s.name.clone(), p.validation))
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
    /// The study's plan (its name: the file's stem, `-quick` under `--quick`).
    plan: &'a Plan,
    /// The command line, `helmsman tune-los ...`.
    command: String,
    git: String,
}

/// Runs `helmsman tune-los`.
///
/// # Errors
/// Bad arguments, an unreadable config, or a failing sweep.
pub fn run(raw: TuneLosArgs) -> Result<()> {
    let mut a = raw.checked()?;
    crate::interrupt::install()?;
    let command = a.command_line();
    let plan = a.plan()?;
    let in_study: Vec<VesselKind> = plan.cells.iter().map(|c| c.vessel).collect();
    if a.vessels.is_empty() {
        a.vessels = in_study.clone();
        a.vessels.dedup();
    }
    if let Some(v) = a.vessels.iter().find(|v| !in_study.contains(v)) {
        anyhow::bail!(
            "--vessel {}: the study `{}` has no cell of that vessel",
            v.name(),
            plan.name
        );
    }
    let shipped = los_config(Path::new(LOS_CONFIG))?;
    let started = Instant::now();
    let setups = a
        .vessels
        .iter()
        .map(|&v| setup(&plan, v, &shipped))
        .collect::<Result<Vec<_>>>()?;
    let note = Note {
        plan: &plan,
        command,
        git: git_revision(),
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
            .map(|v| sweep_vessel(&plan, v, &points, &kept))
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
