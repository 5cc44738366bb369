//! The thesis experiments, one short driver each: plan the jobs ([`crate::plan`]),
//! train them ([`crate::training::train_all`]), evaluate ([`crate::evaluation`]) and
//! report ([`crate::report`]), in that order.
//!
//! Only `straight-line` and `curved` are left here, as [`benchmark`], reached with
//! `experiment NAME --config FILE` for the run folders of earlier configs; every shipped
//! question, the figures of Figs. 24–27 included, is a study ([`crate::study`]).

pub mod benchmark;

use std::path::{Path, PathBuf};

use crate::config::ExperimentConfig;
use crate::plan::ExperimentKind;
use crate::report::Provenance;
use crate::workspace::resolve;

/// Command-line options common to all experiments.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Tiny end-to-end run.
    pub quick: bool,
    /// Train again even where finished trainings exist.
    pub retrain: bool,
    /// Another config file.
    pub config: Option<PathBuf>,
    /// Evaluate the finished runs on a second multi-start suite drawn from this seed
    /// instead of `evaluate.suite_seed` (straight-line and curved only), into
    /// `<output>-holdout-<seed>/` beside the output folder, and nothing else.
    pub holdout_suite: Option<u64>,
}

/// One experiment ready to run: its config (with `--quick` applied) and names.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Which experiment.
    pub kind: ExperimentKind,
    /// Name of this invocation (`straight-line`, `straight-line-quick`).
    pub name: String,
    /// The config.
    pub cfg: ExperimentConfig,
    /// The config file it came from (as given).
    pub config_path: PathBuf,
    /// The options.
    pub opts: Options,
}

impl Prepared {
    /// Reads the experiment's config (`opts.config`, else the shipped one) and applies
    /// `--quick`: the small budget, and `-quick` folders for the output and the transfer
    /// source.
    ///
    /// # Errors
    /// An unreadable or invalid config.
    pub fn new(kind: ExperimentKind, opts: Options) -> crate::Result<Self> {
        let config_path = opts.config.clone().unwrap_or_else(|| kind.config_file());
        let mut cfg = ExperimentConfig::from_file(&resolve(&config_path))?;
        let mut name = kind.name().to_owned();
        if opts.quick {
            cfg.make_quick();
            name.push_str("-quick");
            let quick = |p: PathBuf| PathBuf::from(format!("{}-quick", p.display()));
            cfg.output = cfg.output.take().map(quick);
            cfg.train.transfer_from = cfg.train.transfer_from.take().map(quick);
        }
        Ok(Self {
            kind,
            name,
            cfg,
            config_path,
            opts,
        })
    }

    /// The output folder: `output` of the config, else `results/<name>`.
    #[must_use]
    pub fn out_dir(&self) -> PathBuf {
        crate::workspace::output(
            &self
                .cfg
                .output
                .clone()
                .unwrap_or_else(|| PathBuf::from("results").join(&self.name)),
        )
    }

    /// The provenance stamp of its result files.
    #[must_use]
    pub fn provenance(&self) -> Provenance {
        Provenance::new(
            &self.name,
            &self.config_path,
            &self.cfg.seeds,
            self.opts.quick,
        )
    }
}

/// Runs a prepared experiment.
///
/// # Errors
/// Whatever step failed, with its causes.
pub fn run(exp: &Prepared) -> anyhow::Result<()> {
    match exp.kind {
        ExperimentKind::StraightLine | ExperimentKind::Curved => benchmark::run(exp),
    }
}

/// Creates a folder.
pub(crate) fn create_dir(p: &Path) -> crate::Result<()> {
    std::fs::create_dir_all(p).map_err(crate::error::write_err(p))
}
