//! Reports: Markdown/CSV tables, provenance stamps, trajectory files and SVG figures,
//! written from the results of [`crate::evaluation`] and the records of
//! [`crate::run_store`]. Nothing here trains or evaluates.

pub mod benchmark;
pub mod combined;
pub mod figures;
pub mod folder;
pub mod provenance;
pub mod suite;
pub mod table;

pub use folder::FolderWriter;
pub use provenance::Provenance;
pub use table::Table;

use helmsman_env::{EvalMetrics, EvalResult};
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, write_err};
use crate::evaluation::MetricsGrid;
use crate::plan::TrainSpec;

/// Writes a text file atomically (temporary file, fsync, rename), creating its folder:
/// a kill or Ctrl-C leaves the old table or the new one, never a cut one.
///
/// # Errors
/// [`crate::Error::Write`] naming the file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(write_err(dir))?;
    }
    helmsman_ddpg::checkpoint::write_atomic(path, text.as_bytes()).map_err(|e| match e {
        helmsman_ddpg::DdpgError::Io { source, .. } => write_err(path)(source),
        other => crate::Error::Agent {
            what: "could not write",
            path: path.to_path_buf(),
            source: other,
        },
    })
}

/// Writes an evaluation trajectory as CSV (SI units, radians) under `provenance`'s
/// comment lines.
///
/// # Errors
/// [`crate::Error::Write`].
pub fn write_trajectory(path: &Path, res: &EvalResult, provenance: &str) -> Result<()> {
    let mut s = String::from(provenance);
    s.push_str("t,x,y,psi,u,v,r,speed,chi,x_e,y_e,gamma_p,delta,delta_c,n,ssec,reward,gaussian\n");
    for p in &res.trajectory {
        let row = [
            p.t, p.x, p.y, p.psi, p.u, p.v, p.r, p.speed, p.chi, p.x_e, p.y_e, p.gamma_p, p.delta,
            p.delta_c, p.n, p.ssec, p.reward, p.gaussian,
        ];
        let cells: Vec<String> = row.iter().map(ToString::to_string).collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    write_text(path, &s)
}

/// A metric of the result tables: its CSV key, caption, rounding and direction.
#[derive(Clone, Copy)]
pub struct Metric {
    /// Key in `table.csv`'s `metric` column.
    pub key: &'static str,
    /// Caption above the Markdown table.
    pub title: &'static str,
    /// Decimal places in Markdown.
    pub decimals: usize,
    /// Whether smaller values are better.
    pub lower_is_better: bool,
    /// The value of one run (`None`: not reached).
    pub value: fn(&EvalMetrics) -> Option<f64>,
}

/// The table of one metric over a grid: a row per controller, a column per grid column.
#[must_use]
pub fn metric_table(
    grid: &MetricsGrid,
    metric: &Metric,
    groups: &[(String, usize)],
    columns: &[String],
) -> Table {
    Table {
        title: metric.title.to_owned(),
        groups: groups.to_vec(),
        columns: columns.to_vec(),
        rows: grid
            .rows
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), grid.row_means(i, &metric.value)))
            .collect(),
        spread: (0..grid.rows.len())
            .map(|i| grid.row_spreads(i, &metric.value))
            .collect(),
        decimals: metric.decimals,
        mark_best: true,
        lower_is_better: metric.lower_is_better,
    }
}

/// The runs table's "agent used" and "validation return" cells of a finished run.
fn agent_used(run: &crate::run_store::RunDir) -> Result<(String, String)> {
    use crate::run_store::Selection;
    Ok(match run.selection()? {
        Selection::Base { base_score, best } => (
            best.map_or("base alone".to_owned(), |b| {
                format!(
                    "base alone (best checkpoint: episode {}, {})",
                    b.episode,
                    table::fixed(b.score, 0)
                )
            }),
            table::fixed(base_score, 0),
        ),
        _ => match run.best_score()? {
            Some(b) => (
                format!("best/ (episode {})", b.episode),
                table::fixed(b.score, 0),
            ),
            None => ("final/".to_owned(), "–".to_owned()),
        },
    })
}

/// A Markdown list of the training runs: episodes trained and the agent selected.
///
/// # Errors
/// A run without a training log.
pub fn runs_summary<'a>(specs: impl IntoIterator<Item = &'a TrainSpec>) -> Result<String> {
    let mut md = String::from(
        "**Training runs** (episodes trained; agent used: best greedy validation return at a checkpoint, or for a residual run none of whose checkpoints scored above its base, the base alone; LOS: the guide's tuning (a residual run's base), or `configs/los.toml` for an unguided run, on the same validation episodes)\n\n| run | episodes | guided | agent used | validation return | LOS |\n|---|---:|---|---|---:|---:|\n",
    );
    for s in specs {
        let episodes = s.dir.returns()?.len();
        let (agent, score) = agent_used(&s.dir)?;
        let los = s
            .dir
            .validation_los_score()
            .map_or("–".to_owned(), |x| table::fixed(x, 0));
        let _ = writeln!(
            md,
            "| {} | {episodes} | {} | {agent} | {score} | {los} |",
            s.name,
            if s.guide.is_some() { "yes" } else { "no" }
        );
    }
    md.push('\n');
    Ok(md)
}
