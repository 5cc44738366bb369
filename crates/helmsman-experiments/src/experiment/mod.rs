//! `helmsman experiment NAME [--quick] [--retrain] [--config FILE]`: the thesis
//! experiments. Each reads `configs/experiments/NAME.toml` (or `--config`), trains what
//! is not trained yet (finished trainings are reused, interrupted ones resume from their
//! last checkpoint), evaluates, and writes tables and figures under `results/NAME/`.

pub mod common;
pub mod compare;
pub mod config;
pub mod tables;

use anyhow::{Result, bail};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

pub use config::ExperimentConfig;

/// The experiments, in the order of the thesis.
pub const EXPERIMENTS: [(&str, &str); 5] = [
    (
        "straight-line",
        "Table 4, Figs. 28–33: LOS vs DRL on the straight-line path",
    ),
    (
        "curved",
        "Table 5, Figs. 34–40: transfer to the curved path",
    ),
    ("training", "Fig. 24: normal versus LOS-guided training"),
    (
        "rudder-penalty",
        "Figs. 25–26: rudder with and without the rudder-rate penalty",
    ),
    (
        "convergence",
        "Fig. 27: boundary vs Gaussian reward, SSEC, extended observation",
    ),
];

/// Command-line options common to all experiments.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Tiny end-to-end run.
    pub quick: bool,
    /// Train again even where finished trainings exist.
    pub retrain: bool,
    /// Another config file.
    pub config: Option<PathBuf>,
}

/// Resolves a workspace-relative path: as given if it exists from the current folder,
/// else relative to the workspace root (found from the current folder upwards, or from
/// where this crate was built).
#[must_use]
pub fn resolve(p: &Path) -> PathBuf {
    if p.is_absolute() || p.exists() {
        return p.to_path_buf();
    }
    let from_cwd = std::env::current_dir().ok().and_then(|cwd| {
        cwd.ancestors()
            .find(|a| a.join("configs").is_dir() && a.join("Cargo.toml").is_file())
            .map(|a| a.join(p))
    });
    from_cwd.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p))
}

const USAGE: &str = "usage: helmsman experiment NAME [--quick] [--retrain] [--config FILE]";

/// Entry point of `helmsman experiment`.
pub fn run(args: Vec<OsString>) -> Result<()> {
    let mut parser = lexopt::Parser::from_args(args);
    let mut name: Option<String> = None;
    let mut opts = Options::default();
    while let Some(arg) = parser.next()? {
        use lexopt::prelude::*;
        match arg {
            Long("quick") => opts.quick = true,
            Long("retrain") => opts.retrain = true,
            Long("config") => opts.config = Some(PathBuf::from(parser.value()?)),
            Short('h') | Long("help") => {
                println!("{USAGE}\n\nexperiments:");
                for (n, d) in EXPERIMENTS {
                    println!("  {n:<16} {d}");
                }
                return Ok(());
            }
            Value(v) if name.is_none() => name = Some(v.string()?),
            other => return Err(other.unexpected().into()),
        }
    }
    let Some(name) = name else {
        bail!(
            "{USAGE}\nexperiments: {}",
            EXPERIMENTS.map(|e| e.0).join(", ")
        );
    };
    if !EXPERIMENTS.iter().any(|e| e.0 == name) {
        bail!(
            "unknown experiment `{name}`; known: {}",
            EXPERIMENTS.map(|e| e.0).join(", ")
        );
    }
    let config_path = opts
        .config
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("configs/experiments/{name}.toml")));
    let mut cfg = ExperimentConfig::from_file(&resolve(&config_path))?;
    let mut name_out = name.clone();
    if opts.quick {
        cfg.make_quick();
        name_out.push_str("-quick");
        if cfg.output.is_some() {
            cfg.output = cfg
                .output
                .map(|o| PathBuf::from(format!("{}-quick", o.display())));
        }
        if let Some(t) = cfg.train.transfer_from.take() {
            cfg.train.transfer_from = Some(PathBuf::from(format!("{}-quick", t.display())));
        }
    }
    let started = std::time::Instant::now();
    match name.as_str() {
        "straight-line" | "curved" => tables::run(&name_out, &cfg, &opts, &config_path)?,
        "training" => compare::run(
            &name_out,
            compare::Kind::Training,
            &cfg,
            &opts,
            &config_path,
        )?,
        "rudder-penalty" => compare::run(
            &name_out,
            compare::Kind::RudderPenalty,
            &cfg,
            &opts,
            &config_path,
        )?,
        "convergence" => compare::run(
            &name_out,
            compare::Kind::Convergence,
            &cfg,
            &opts,
            &config_path,
        )?,
        other => bail!("unknown experiment `{other}`"),
    }
    eprintln!(
        "{name}: finished in {:.1} min",
        started.elapsed().as_secs_f64() / 60.0
    );
    Ok(())
}
