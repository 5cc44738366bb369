//! Provenance stamped on every result file: config, seed, git revision, time.

use std::path::Path;
use std::process::Command;

/// Where a result came from.
#[derive(Debug, Clone)]
pub struct Provenance {
    /// Experiment name.
    pub experiment: String,
    /// Path of the experiment config that produced the result.
    pub config: String,
    /// Seeds used.
    pub seeds: Vec<u64>,
    /// `git describe --always --dirty` of the workspace, or `unknown`.
    pub git_revision: String,
    /// Whether this was a `--quick` run.
    pub quick: bool,
}

impl Provenance {
    /// Collects provenance for an experiment run.
    #[must_use]
    pub fn new(experiment: &str, config: &Path, seeds: &[u64], quick: bool) -> Self {
        Self {
            experiment: experiment.to_owned(),
            config: config.display().to_string(),
            seeds: seeds.to_vec(),
            git_revision: git_revision(),
            quick,
        }
    }

    /// A Markdown block to put under a table.
    #[must_use]
    pub fn markdown(&self) -> String {
        format!(
            "_Experiment `{}`{}; config `{}`; seeds {:?}; git revision `{}`._\n",
            self.experiment,
            if self.quick { " (--quick)" } else { "" },
            self.config,
            self.seeds,
            self.git_revision
        )
    }

    /// `# key: value` comment lines for the top of a CSV file.
    #[must_use]
    pub fn csv_comment(&self) -> String {
        format!(
            "# experiment: {}{}\n# config: {}\n# seeds: {:?}\n# git revision: {}\n",
            self.experiment,
            if self.quick { " (quick)" } else { "" },
            self.config,
            self.seeds,
            self.git_revision
        )
    }
}

/// The workspace's git revision, `unknown` outside a checkout.
#[must_use]
pub fn git_revision() -> String {
    Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=12"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}
