//! The report of a benchmark experiment (`straight-line`, Table 4; `curved`, Table 5):
//! `table.md` and `table.csv` from the metrics grid, one figure per vessel and
//! condition, and the training curves.

use helmsman_env::VesselKind;
use helmsman_plot::{Figure, Panel};
use std::fmt::Write as _;
use std::path::Path;

use super::{Metric, Provenance, Table, figures, metric_table, runs_summary, write_text};
use crate::config::{BenchmarkPath, ExperimentConfig};
use crate::error::Result;
use crate::evaluation::MetricsGrid;
use crate::plan::Job;
use crate::vessels;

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

/// The metrics of Tables 4 and 5, in the order of `table.md` and `table.csv`.
pub const METRICS: [Metric; 5] = [
    Metric {
        key: "cumulative_gaussian_reward",
        title: "Cumulative Gaussian reward (σ = 10 m; higher is better)",
        decimals: 0,
        lower_is_better: false,
        value: |m| Some(m.cumulative_gaussian_reward),
    },
    Metric {
        key: "mean_abs_cross_track_m",
        title: "Mean |y_e| [m] (lower is better)",
        decimals: 1,
        lower_is_better: true,
        value: |m| Some(m.mean_abs_cross_track),
    },
    Metric {
        key: "settle_time_s",
        title: "Time until |y_e| stays within 10 m [s] (– : never)",
        decimals: 0,
        lower_is_better: true,
        value: |m| m.settle_time,
    },
    Metric {
        key: "rudder_travel_deg",
        title: "Rudder travel Σ|δ̇|·dt [deg] (lower is better)",
        decimals: 0,
        lower_is_better: true,
        value: |m| Some(m.rudder_travel.to_degrees()),
    },
    Metric {
        key: "rudder_saturated_percent",
        title: "Time with the rudder hard over (|δ| ≥ 98 % of its limit) [%] (lower is better)",
        decimals: 0,
        lower_is_better: true,
        value: |m| Some(100.0 * m.rudder_saturated_fraction),
    },
];

/// What the report of one benchmark experiment is made of.
pub struct BenchmarkReport<'a> {
    /// Experiment name (with `-quick`).
    pub name: &'a str,
    /// The experiment.
    pub cfg: &'a ExperimentConfig,
    /// Provenance stamp.
    pub prov: &'a Provenance,
    /// The training jobs.
    pub jobs: &'a [Job],
    /// Condition labels (columns within a vessel).
    pub conditions: Vec<String>,
    /// The metrics of every evaluation.
    pub grid: &'a MetricsGrid,
    /// Training wall time of this invocation, s.
    pub train_secs: f64,
}

impl BenchmarkReport<'_> {
    fn groups(&self) -> Vec<(String, usize)> {
        self.cfg
            .vessels
            .iter()
            .map(|&v| (vessels::title(v).to_owned(), self.conditions.len()))
            .collect()
    }

    fn columns(&self) -> Vec<String> {
        self.cfg
            .vessels
            .iter()
            .flat_map(|_| self.conditions.iter().cloned())
            .collect()
    }

    fn tables(&self) -> Vec<(&'static str, Table)> {
        let (groups, columns) = (self.groups(), self.columns());
        METRICS
            .iter()
            .map(|m| (m.key, metric_table(self.grid, m, &groups, &columns)))
            .collect()
    }

    /// The thesis's table for comparison, when the experiment has its layout.
    fn thesis_table(&self) -> Option<Table> {
        let full = self.cfg.vessels == vessels::ALL && self.conditions.len() == 2;
        let (title, values) = match self.cfg.evaluate.path {
            BenchmarkPath::Table2 => ("Table 4", &THESIS_TABLE4),
            BenchmarkPath::Table3 => ("Table 5", &THESIS_TABLE5),
        };
        full.then(|| Table {
            title: format!("The thesis's {title} (for comparison)"),
            groups: self.groups(),
            columns: self.columns(),
            rows: values
                .iter()
                .map(|(n, v)| ((*n).to_owned(), v.iter().map(|x| Some(*x)).collect()))
                .collect(),
            spread: Vec::new(),
            decimals: 0,
            mark_best: true,
            lower_is_better: false,
        })
    }

    /// `table.md`.
    fn markdown(&self, tables: &[(&str, Table)]) -> Result<String> {
        let path = match self.cfg.evaluate.path {
            BenchmarkPath::Table2 => "Table 2 (straight-line)",
            BenchmarkPath::Table3 => "Table 3 (curved)",
        };
        let mut md = format!(
            "# {}: path following on the {path} path\n\n{}\n",
            self.name,
            self.prov.markdown()
        );
        let _ = write!(
            md,
            "Training (as configured): {} per run, {} run(s), {:.0} s of training wall time in this invocation.\n\n",
            self.cfg.train.budget_text(),
            self.jobs.len(),
            self.train_secs
        );
        for (_, t) in tables {
            md.push_str(&t.markdown());
            md.push('\n');
        }
        let specs = self.jobs.iter().map(|j| &j.spec);
        if self.searched() {
            md.push_str(&crate::training::ars::runs_summary(specs)?);
        } else {
            md.push_str(&runs_summary(specs)?);
        }
        if let Some(t) = self.thesis_table() {
            md.push_str(&t.markdown());
            md.push('\n');
        }
        md.push_str(if self.searched() {
            "Figures: `plots/<vessel>-<current>.svg` (path, cross-track error, rudder); validation return per generation: `runs/<run>/ars-validation.csv`. Trajectories: `eval/`.\n"
        } else {
            "Figures: `plots/<vessel>-<current>.svg` (path, cross-track error, rudder); training curves: `plots/training.svg`. Trajectories: `eval/`.\n"
        });
        Ok(md)
    }

    /// `table.csv`: every metric's table under one header, keyed by a `metric` column;
    /// with several seeds, each metric's spread over them follows as `<metric>_sd`.
    fn csv(&self, tables: &[(&str, Table)]) -> String {
        let mut csv = self.prov.csv_comment();
        let mut all: Vec<(String, Table)> = Vec::new();
        for (metric, t) in tables {
            all.push(((*metric).to_owned(), t.clone()));
            if t.has_spread() {
                all.push((format!("{metric}_sd"), t.spread_table()));
            }
        }
        for (k, (metric, t)) in all.iter().enumerate() {
            for (i, line) in t.csv().lines().enumerate() {
                match (i, k) {
                    (0, 0) => csv.push_str("metric,"),
                    (0, _) => continue,
                    _ => {
                        csv.push_str(metric);
                        csv.push(',');
                    }
                }
                csv.push_str(line);
                csv.push('\n');
            }
        }
        csv
    }

    /// Writes `table.md`, `table.csv` and (but for random-search runs)
    /// `plots/training.svg` into `out`.
    ///
    /// # Errors
    /// A file that cannot be written, or a run without a training log.
    pub fn write(&self, out: &Path) -> Result<()> {
        let tables = self.tables();
        write_text(&out.join("table.md"), &self.markdown(&tables)?)?;
        write_text(&out.join("table.csv"), &self.csv(&tables))?;
        if self.searched() {
            // Random-search runs log validation returns per generation, not episodes.
            return Ok(());
        }
        training_figure(self.name, self.jobs, self.cfg, out)
    }

    /// Whether the runs were trained by random search (`learner = "ars"`).
    fn searched(&self) -> bool {
        self.cfg.train.learner == crate::config::Learner::Ars
    }
}

/// The label of a benchmark training curve.
fn curve_label(cfg: &ExperimentConfig, variant: &str, job: &Job, seeds: usize) -> String {
    let transfer = if job.scratch {
        " (scratch)"
    } else if cfg.train.transfer_from.is_some() {
        " (transfer)"
    } else {
        ""
    };
    let current = job.current.map_or("", |c| c.name());
    let of = if seeds > 1 {
        format!(", mean ± sd of {seeds}")
    } else {
        String::new()
    };
    format!("{variant} {current}{transfer}{of}")
}

/// One vessel's panel of training curves: one curve per variant, current and
/// transfer/scratch, mean ± sd over seeds.
fn vessel_training_panel(
    vessel: VesselKind,
    jobs: &[Job],
    cfg: &ExperimentConfig,
) -> Result<Panel> {
    let mut panel = Panel::new(
        &format!("{} — training return per episode", vessels::title(vessel)),
        "episode [-]",
        "return [-]",
    );
    let mut color = 0;
    for (vi, v) in cfg.train.variants.iter().enumerate() {
        for &c in &cfg.train.currents {
            for scratch in [false, true] {
                let group: Vec<&Job> = jobs
                    .iter()
                    .filter(|j| {
                        j.vessel == vessel
                            && j.setup == vi
                            && j.current == Some(c)
                            && j.scratch == scratch
                    })
                    .collect();
                let Some(first) = group.first() else {
                    continue;
                };
                let curves = group
                    .iter()
                    .map(|j| j.spec.dir.returns())
                    .collect::<Result<Vec<_>>>()?;
                let label = curve_label(cfg, &v.name, first, curves.len());
                panel = figures::with_curve(panel, &label, &curves, color, curves.len() > 1);
                color += 1;
            }
        }
    }
    Ok(panel)
}

/// Training curves: return per episode, one panel per vessel, mean ± sd over seeds.
fn training_figure(name: &str, jobs: &[Job], cfg: &ExperimentConfig, out: &Path) -> Result<()> {
    let panels = cfg
        .vessels
        .iter()
        .map(|&v| vessel_training_panel(v, jobs, cfg))
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(out.join("plots")).map_err(crate::error::write_err(out))?;
    let fig = Figure::new(panels).caption(&format!(
        "{name}: training return per episode (moving average of 10 episodes)"
    ));
    figures::write_svg(&fig, &out.join("plots").join("training.svg"))
}
