//! The plan of a study: the only reader of [`Study`]. It expands the study once into
//! typed cells (vessel × current, with the benchmark path and the fitting
//! distribution), typed rows (fixed and tuned baselines, learned arms), the seeded start
//! sets and the training jobs; every later stage takes the plan.

use helmsman_ddpg::DdpgConfig;
use helmsman_env::{
    CurrentConfig, CurrentMode, EnvConfig, ObservationLayout, PathConfig, SsecConfig, VesselKind,
    vessel_model,
};
use helmsman_frames::deg;
use helmsman_los::{GuidanceKind, LosConfig, LosVesselConfig};
use helmsman_vessel::Current;
use std::path::{Path, PathBuf};

use super::file::{FigureKind, Learner, Observation, ResidualBase, Resolved, Study, VerdictRule};
use crate::baselines::los_config;
use crate::config::{BenchmarkPath, GuideConfig, ResidualConfig};
use crate::error::{Error, Result};
use crate::run_store::RunDir;
use crate::spec::{TrainSpec, load_agent, load_env};
use crate::tuning::parse_law;
use crate::workspace::resolve;

/// First seed of the selection episodes (validation uses `0x5EED_0000_0000 + k`,
/// training episodes draw random 64-bit seeds).
pub const SELECTION_SEED: u64 = 0x5E1E_C700_0000_0000;
/// Report sets start at `REPORT_SEED_BASE + (low 32 bits of the digest) · 2¹⁶`.
pub const REPORT_SEED_BASE: u64 = 0x7000_0000_0000_0000;
/// Most starts of one set (they take the low 16 bits of the seed).
const MAX_STARTS: u64 = 1 << 16;
/// Held-out path `k` draws its waypoint offsets from `HELD_OUT_SEED + k`, and its starts
/// are the spawns of `reset(HELD_OUT_SEED + (k + 1) · 2¹⁶ + j)`.
pub const HELD_OUT_SEED: u64 = 0x4E1D_0000_0000_0000;
/// Most held-out paths (`held_out.paths ≤ 100`, checked when the study is read).
const MAX_HELD_OUT: u64 = 128;

/// One cell: a vessel in one current, on its benchmark path.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The vessel.
    pub vessel: VesselKind,
    /// Title, e.g. `Mariner 0.9 m/s`.
    pub title: String,
    /// File-name form, e.g. `mariner-0p9ms`.
    pub slug: String,
    /// The benchmark current.
    pub current: Current,
    /// The benchmark path.
    pub path: PathConfig,
    /// The fitting distribution's environment (minimal observation; arms set theirs).
    pub fitting: EnvConfig,
    /// Where the tuning stage writes the cell's chosen base tuning (layout of
    /// `configs/los.toml`).
    pub base_file: PathBuf,
    /// The held-out paths of the benchmark path's family (see [`held_out_paths`]).
    pub held_out: Vec<PathConfig>,
}

/// What a row of a cell is.
#[derive(Debug, Clone, PartialEq)]
pub enum RowKind {
    /// A classical controller with a fixed tuning.
    Fixed(Box<LosConfig>),
    /// A classical law, tuned per cell on the selection episodes.
    Tuned(GuidanceKind),
    /// A learned arm (index into [`Plan::arms`]), one run per seed.
    Learned(usize),
}

/// A row: its name and kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Name in tables.
    pub name: String,
    /// Kind.
    pub kind: RowKind,
}

impl Row {
    /// Whether the row is a baseline (fixed or tuned).
    #[must_use]
    pub fn is_baseline(&self) -> bool {
        !matches!(self.kind, RowKind::Learned(_))
    }
}

/// One arm as planned.
#[derive(Debug, Clone)]
pub struct ArmPlan {
    /// Name.
    pub name: String,
    /// `ars` or `ddpg`.
    pub learner: &'static str,
    /// The base it corrects.
    pub residual: ResidualBase,
    /// Evaluated (and trained) with SSEC.
    pub ssec: bool,
    /// Training seeds.
    pub seeds: Vec<u64>,
    /// Training effort in fitting episodes per run.
    pub episodes_per_run: u64,
}

/// One training run: which cell, arm and seed.
#[derive(Debug, Clone)]
pub struct Job {
    /// Index into [`Plan::cells`].
    pub cell: usize,
    /// Index into [`Plan::arms`].
    pub arm: usize,
    /// Seed.
    pub seed: u64,
    /// The run.
    pub spec: TrainSpec,
}

/// The seeded start sets of every cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StartSets {
    /// Selection episode `k` is the fitting environment's `reset(selection_seed + k)`.
    pub selection_seed: u64,
    /// Selection episodes per cell.
    pub selection: usize,
    /// Report start `k` is the spawn of `reset(report_seed + k)` on the benchmark path.
    pub report_seed: u64,
    /// Report starts per cell.
    pub report: usize,
    /// Starts per held-out path (see [`HELD_OUT_SEED`]).
    pub held_out: usize,
}

/// How benchmark episodes run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episodes {
    /// Time limit of a selection episode, s (the fitting episode length).
    pub selection_time_limit: f64,
    /// Time limit of a report run and of the thesis's start, s.
    pub report_time_limit: f64,
    /// SSEC of the arms that use it.
    pub ssec: SsecConfig,
}

/// The whole plan of a study.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Study name (its file's stem, `-quick` added under `--quick`).
    pub name: String,
    /// The question.
    pub question: String,
    /// Digest of the resolved study.
    pub digest: String,
    /// The resolved study's text.
    pub resolved: String,
    /// The study file.
    pub file: PathBuf,
    /// Results folder.
    pub out: PathBuf,
    /// `--quick`.
    pub quick: bool,
    /// Benchmark path.
    pub path: BenchmarkPath,
    /// Threads.
    pub threads: usize,
    /// Cells, vessel-major.
    pub cells: Vec<Cell>,
    /// Rows: baselines first (fixed, then tuned), then one per arm.
    pub rows: Vec<Row>,
    /// Evaluations of each tuned law's search.
    pub search_evaluations: usize,
    /// Arms.
    pub arms: Vec<ArmPlan>,
    /// Training jobs.
    pub jobs: Vec<Job>,
    /// Start sets.
    pub sets: StartSets,
    /// Episode settings.
    pub episodes: Episodes,
    /// The verdict's rule.
    pub rule: VerdictRule,
    /// Score only: every run and tuning must already be in [`Plan::runs_from`].
    pub score_only: bool,
    /// Where the runs and tunings are (the results folder, unless re-scoring).
    pub runs_from: PathBuf,
    /// Figures drawn beside the verdict.
    pub figures: Vec<FigureKind>,
    /// Largest waypoint offset of the held-out paths, m (see [`held_out_paths`]).
    pub held_out_offset: f64,
}

/// Options of a study run that are not part of the study.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    /// The tiny run of the same code path.
    pub quick: bool,
    /// Score on the report set of this seed instead of the digest's.
    pub report_seed: Option<u64>,
    /// Results folder (default `results/<name>`).
    pub out: Option<PathBuf>,
}

/// Plans a study.
///
/// # Errors
/// An unreadable environment, agent or tuning file, or an invalid combination.
pub fn plan(r: &Resolved, opts: &PlanOptions) -> Result<Plan> {
    let mut s = r.study.clone();
    let stem = r
        .file
        .file_stem()
        .map_or_else(|| "study".into(), |n| n.to_string_lossy().into_owned());
    let name = if opts.quick {
        apply_quick(&mut s);
        format!("{stem}-quick")
    } else {
        stem
    };
    let out = opts
        .out
        .clone()
        .unwrap_or_else(|| crate::workspace::output(&PathBuf::from("results").join(&name)));
    let out_dir = out.clone();
    let sets = start_sets(&s, &r.digest, opts.report_seed)?;
    let cells = cells(&s, &out_dir)?;
    let rows = rows(&s)?;
    let arms = arms(&s);
    let jobs = jobs(&s, &cells, &out_dir)?;
    Ok(Plan {
        name,
        question: s.question.clone(),
        digest: r.digest.clone(),
        resolved: r.text.clone(),
        file: r.file.clone(),
        out: out.clone(),
        quick: opts.quick,
        path: s.path,
        threads: s.threads,
        cells,
        rows,
        search_evaluations: s.baselines.search_evaluations,
        arms,
        jobs,
        sets,
        episodes: Episodes {
            selection_time_limit: s.fitting.episode_steps as f64,
            report_time_limit: s.benchmark.time_limit,
            ssec: ssec(&s),
        },
        rule: s.verdict.clone(),
        score_only: false,
        runs_from: out_dir,
        figures: s.figures.clone(),
        held_out_offset: s.held_out.waypoint_offset,
    })
}

/// The `--quick` study: the same code path at a tiny size.
fn apply_quick(s: &mut Study) {
    let q = s.quick.clone();
    s.vessels = q.vessels;
    s.fitting.episode_steps = q.steps;
    s.benchmark.time_limit = q.steps as f64;
    s.starts.selection = q.starts;
    s.starts.report = q.starts;
    s.held_out.paths = s.held_out.paths.min(1);
    s.held_out.starts = q.starts;
    s.baselines.search_evaluations = q.search_evaluations;
    s.verdict.resamples = 200;
    for a in &mut s.arms {
        a.settings.seeds.truncate(q.seeds);
        match &mut a.settings.learner {
            Learner::Ars(ars) => {
                ars.generations = q.budget;
                ars.validate_every = 1;
                ars.episodes = 1;
            }
            Learner::Ddpg(d) => {
                d.episodes = q.budget;
                d.checkpoint_every = 1;
            }
        }
    }
}

/// The start sets: selection from [`SELECTION_SEED`], report from the digest (or the
/// given seed, which must not reach into the selection or validation seeds).
fn start_sets(s: &Study, digest: &str, report_seed: Option<u64>) -> Result<StartSets> {
    let from_digest = u64::from_str_radix(&digest[..16.min(digest.len())], 16).unwrap_or(0);
    let report_seed = match report_seed {
        None => REPORT_SEED_BASE + (from_digest & 0xFFFF_FFFF) * MAX_STARTS,
        Some(seed) => {
            let n = s.starts.report as u64;
            let clashes = |base: u64, len: u64| seed < base + len && base < seed.saturating_add(n);
            if clashes(SELECTION_SEED, MAX_STARTS)
                || clashes(HELD_OUT_SEED, (MAX_HELD_OUT + 1) * MAX_STARTS)
                || clashes(crate::evaluation::VALIDATION_SEED_BASE, 1_000)
            {
                return Err(Error::OutOfRange {
                    field: "--report-seed".into(),
                    value: seed.to_string(),
                    allowed: "a seed whose starts share no seed with the selection, held-out or validation episodes",
                });
            }
            seed
        }
    };
    Ok(StartSets {
        selection_seed: SELECTION_SEED,
        selection: s.starts.selection,
        report_seed,
        report: s.starts.report,
        held_out: s.held_out.starts,
    })
}

/// The SSEC of arms that use it.
fn ssec(s: &Study) -> SsecConfig {
    SsecConfig {
        k_i: s.benchmark.ssec_gain,
        limit: s.benchmark.ssec_limit,
        ..SsecConfig::default()
    }
}

/// The benchmark path of a vessel.
/// A study's benchmark for one vessel, as its report and thesis-start runs meet it.
#[derive(Debug, Clone)]
pub struct VesselBenchmark {
    /// The environment a classical controller is scored in (the study's fitting
    /// environment of the vessel; the current is the scenario's).
    pub env: EnvConfig,
    /// The benchmark path, with the study's tanker scale and circle of acceptance (m).
    pub path: PathConfig,
    /// Time limit of a run, s.
    pub time_limit: f64,
}

/// The benchmark of a resolved study for `vessel` (`helmsman evaluate --benchmark`
/// runs one episode on it, comparable with the study's thesis-start row).
///
/// # Errors
/// The study's fitting environment cannot be read, or the study has no cell of `vessel`.
pub fn benchmark(r: &Resolved, vessel: VesselKind) -> Result<VesselBenchmark> {
    let cell = cells(&r.study, Path::new(""))?
        .into_iter()
        .find(|c| c.vessel == vessel)
        .ok_or_else(|| Error::OutOfRange {
            field: "--vessel".into(),
            value: vessel.name().into(),
            allowed: "a vessel of the study's cells",
        })?;
    Ok(VesselBenchmark {
        env: cell.fitting,
        path: cell.path,
        time_limit: r.study.benchmark.time_limit,
    })
}

fn benchmark_path(s: &Study, vessel: VesselKind) -> PathConfig {
    let scale = if vessel == VesselKind::Tanker {
        s.benchmark.tanker_path_scale
    } else {
        1.0
    };
    match s.path {
        BenchmarkPath::Table3 => PathConfig::table3(scale),
        BenchmarkPath::Table2 => {
            let r = s.benchmark.acceptance_radius_lpp;
            PathConfig {
                acceptance_radius: (r > 0.0).then(|| r * vessel_model(vessel).length()),
                ..PathConfig::table2(scale)
            }
        }
    }
}

/// The held-out paths of a vessel's benchmark path: path `k` is the benchmark path (at
/// the vessel's scale, with its circle of acceptance) with each waypoint but the first
/// moved by offsets drawn uniformly from ±`held_out.waypoint_offset` m, north and east,
/// from the seed `HELD_OUT_SEED + k` (before the path scale, so that the tanker's
/// doubled curved path is the same shape doubled); a curved path keeps Table 3's knots.
#[must_use]
pub fn held_out_paths(s: &Study, benchmark: &PathConfig) -> Vec<PathConfig> {
    use rand::{Rng, SeedableRng};
    let (waypoints, knots): (&[[f64; 2]], _) = match s.path {
        BenchmarkPath::Table2 => (&helmsman_path::THESIS_TABLE2, None),
        BenchmarkPath::Table3 => (
            &helmsman_path::THESIS_TABLE3_WAYPOINTS,
            Some(helmsman_path::THESIS_TABLE3_KNOTS.to_vec()),
        ),
    };
    let d = s.held_out.waypoint_offset;
    (0..s.held_out.paths as u64)
        .map(|k| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(HELD_OUT_SEED + k);
            let moved = waypoints
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    if i == 0 {
                        *w
                    } else {
                        [
                            w[0] + rng.random_range(-d..=d),
                            w[1] + rng.random_range(-d..=d),
                        ]
                    }
                })
                .collect();
            PathConfig {
                builtin: None,
                waypoints: moved,
                knots: knots.clone(),
                ..benchmark.clone()
            }
        })
        .collect()
}

/// Title of a current: `0 m/s`, `0.9 m/s`.
fn current_label(speed: f64) -> String {
    if speed == 0.0 {
        "0 m/s".into()
    } else {
        format!("{speed} m/s")
    }
}

/// Every vessel × current cell.
fn cells(s: &Study, out: &Path) -> Result<Vec<Cell>> {
    let env_file = resolve(&s.fitting.env);
    let base_env = load_env(&env_file)?;
    let mut cells = Vec::new();
    for &vessel in &s.vessels {
        let path = benchmark_path(s, vessel);
        for c in &s.currents {
            let label = current_label(c.speed);
            let slug = format!(
                "{}-{}",
                vessel.name(),
                label.replace([' ', '/'], "").replace('.', "p")
            );
            let mut fitting = base_env.clone();
            fitting.vessel = vessel;
            fitting.max_steps = s.fitting.episode_steps;
            fitting.observation.normalize = true;
            if s.fitting.on_benchmark_path {
                fitting.path = path.clone();
            }
            fitting.current = if c.fit.max_speed > 0.0 {
                CurrentConfig {
                    mode: CurrentMode::Random,
                    speed_range: [c.fit.min_speed, c.fit.max_speed],
                    ..CurrentConfig::default()
                }
            } else {
                CurrentConfig::default()
            };
            fitting.validate().map_err(|source| Error::Env {
                path: env_file.clone(),
                source: Box::new(source),
            })?;
            cells.push(Cell {
                vessel,
                title: format!("{} {label}", crate::vessels::title(vessel)),
                base_file: out.join("tuning").join(format!("{slug}-base.toml")),
                slug,
                current: Current {
                    speed: c.speed,
                    direction: deg(c.direction_deg),
                },
                held_out: held_out_paths(s, &path),
                path: path.clone(),
                fitting,
            });
        }
    }
    Ok(cells)
}

/// The rows: fixed baselines, tuned laws, arms.
fn rows(s: &Study) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for f in &s.baselines.fixed {
        let mut cfg = los_config(&f.file)?;
        if let Some(d) = f.lookahead_lpp {
            for t in [&mut cfg.mariner, &mut cfg.tanker, &mut cfg.container] {
                t.lookahead_lpp = d;
            }
        }
        rows.push(Row {
            name: f.name.clone(),
            kind: RowKind::Fixed(Box::new(cfg)),
        });
    }
    for law in &s.baselines.tuned {
        let Some(kind) = parse_law(law) else {
            continue; // refused when the study was read
        };
        rows.push(Row {
            name: format!("{} (tuned)", crate::tuning::law_title(kind)),
            kind: RowKind::Tuned(kind),
        });
    }
    for (i, a) in s.arms.iter().enumerate() {
        rows.push(Row {
            name: a.name.clone(),
            kind: RowKind::Learned(i),
        });
    }
    Ok(rows)
}

/// The arms as planned.
fn arms(s: &Study) -> Vec<ArmPlan> {
    s.arms
        .iter()
        .map(|a| {
            let st = &a.settings;
            let (learner, per_run) = match &st.learner {
                Learner::Ars(ars) => (
                    "ars",
                    (ars.generations * 2 * ars.directions * ars.episodes) as u64,
                ),
                Learner::Ddpg(d) => ("ddpg", d.episodes as u64),
            };
            ArmPlan {
                name: a.name.clone(),
                learner,
                residual: st.residual,
                ssec: st.ssec,
                seeds: st.seeds.clone(),
                episodes_per_run: per_run,
            }
        })
        .collect()
}

/// The observation layout of an arm on a path.
fn layout(path: BenchmarkPath, o: Observation) -> ObservationLayout {
    match (path, o) {
        (BenchmarkPath::Table2, Observation::Minimal) => ObservationLayout::StraightMinimal,
        (BenchmarkPath::Table2, Observation::Extended) => ObservationLayout::StraightExtended,
        (BenchmarkPath::Table3, Observation::Minimal) => ObservationLayout::CurvedMinimal,
        (BenchmarkPath::Table3, Observation::Extended) => ObservationLayout::CurvedExtended,
    }
}

/// Every cell × arm × seed training run.
fn jobs(s: &Study, cells: &[Cell], out: &Path) -> Result<Vec<Job>> {
    let mut jobs = Vec::new();
    for (ai, a) in s.arms.iter().enumerate() {
        let st = &a.settings;
        let agent = match &st.learner {
            Learner::Ddpg(d) => load_agent(&resolve(&d.agent))?,
            Learner::Ars(_) => DdpgConfig::default(),
        };
        for (ci, cell) in cells.iter().enumerate() {
            let mut env = cell.fitting.clone();
            env.observation.layout = layout(s.path, st.observation);
            if let Some(k) = st.reward {
                env.reward.kind = k;
            }
            if let Some(c) = st.rudder_rate_weight {
                env.reward.rudder_rate_weight = c;
            }
            for &seed in &st.seeds {
                let name = format!("{}-{}-s{seed}", cell.slug, a.name);
                jobs.push(Job {
                    cell: ci,
                    arm: ai,
                    seed,
                    spec: spec(s, st, cell, &env, &agent, name, seed, out),
                });
            }
        }
    }
    Ok(jobs)
}

/// One run's spec.
#[allow(clippy::too_many_arguments)]
fn spec(
    s: &Study,
    st: &super::file::ArmSettings,
    cell: &Cell,
    env: &EnvConfig,
    agent: &DdpgConfig,
    name: String,
    seed: u64,
    out: &Path,
) -> TrainSpec {
    let residual = (st.residual == ResidualBase::Tuned).then(|| ResidualConfig {
        los: cell.base_file.clone(),
        authority: st.authority,
    });
    let (episodes, checkpoint_every, guide, ars) = match &st.learner {
        Learner::Ars(a) => {
            let mut a = a.clone();
            a.ssec = st.ssec.then(|| ssec(s));
            (a.generations as u64, a.validate_every as u64, None, Some(a))
        }
        Learner::Ddpg(d) => {
            let guide = d.guided.then(|| GuideConfig {
                vessels: vec![cell.vessel],
                probability: d.guide.probability,
                weight: d.guide.weight,
                decay_fraction: d.guide.decay_fraction,
                noise: d.guide.noise,
                ..GuideConfig::default()
            });
            (d.episodes as u64, d.checkpoint_every as u64, guide, None)
        }
    };
    TrainSpec {
        dir: RunDir::new(out.join("runs").join(&name)),
        name,
        env: env.clone(),
        agent: DdpgConfig {
            seed,
            threads: 1,
            ..agent.clone()
        },
        episodes,
        checkpoint_every,
        seed,
        guide,
        residual,
        init_from: None,
        ars,
    }
}

impl Plan {
    /// Re-scores the runs and tunings of the results folder `from` (which must be
    /// finished) instead of training into this plan's own folder.
    pub fn reuse_from(&mut self, from: &Path) {
        for c in &mut self.cells {
            c.base_file = from.join("tuning").join(format!("{}-base.toml", c.slug));
        }
        for j in &mut self.jobs {
            j.spec.dir = RunDir::new(from.join("runs").join(&j.spec.name));
            if let Some(r) = &mut j.spec.residual {
                r.los = self.cells[j.cell].base_file.clone();
            }
        }
        self.score_only = true;
        self.runs_from = from.to_path_buf();
    }

    /// The tuning a fixed row gives a cell's vessel.
    #[must_use]
    pub fn fixed_tuning(cfg: &LosConfig, cell: &Cell) -> LosVesselConfig {
        crate::baselines::vessel_tuning(cfg, cell.vessel)
    }

    /// The rows of baselines, with their indices.
    pub fn baseline_rows(&self) -> impl Iterator<Item = (usize, &Row)> {
        self.rows
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_baseline())
    }

    /// The jobs of one cell and arm, in seed order.
    pub fn runs_of(&self, cell: usize, arm: usize) -> impl Iterator<Item = &Job> {
        self.jobs
            .iter()
            .filter(move |j| j.cell == cell && j.arm == arm)
    }
}
