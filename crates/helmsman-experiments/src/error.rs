//! The error type of the library part of the crate. The binary turns it into an
//! `anyhow::Error` at its edge and prints the whole chain of causes.

use std::path::PathBuf;

/// Why a run store operation, a config or an experiment step failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read.
    #[error("could not read {}", path.display())]
    Read {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file or folder could not be written or created.
    #[error("could not write {}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A TOML file did not parse.
    #[error("invalid TOML in {}", path.display())]
    Toml {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// A record of a run folder that disagrees with the others or holds an impossible
    /// value.
    #[error("{}: {reason}", path.display())]
    Record {
        /// The record file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A results file (`suite-runs.csv`, `table.csv`) that does not parse, or one that
    /// disagrees with another run's where runs are combined.
    #[error("{}{}: {reason}", path.display(), line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Results {
        /// The file.
        path: PathBuf,
        /// The line (1-based), where one is at fault.
        line: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// A value could not be written as TOML.
    #[error("could not write the {what} as TOML")]
    TomlWrite {
        /// What was being written.
        what: &'static str,
        /// The serialiser's error.
        #[source]
        source: toml::ser::Error,
    },
    /// An environment config could not be read, built or written.
    #[error("environment config {}", path.display())]
    Env {
        /// The config file (or run folder) concerned.
        path: PathBuf,
        /// The environment's error.
        #[source]
        source: Box<helmsman_env::EnvError>,
    },
    /// The learner refused a file or a configuration.
    #[error("{what} {}", path.display())]
    Agent {
        /// What was being done (`cannot load the trained policy in`, ...).
        what: &'static str,
        /// The checkpoint or run folder.
        path: PathBuf,
        /// The learner's error.
        #[source]
        source: helmsman_ddpg::DdpgError,
    },
    /// A DDPG network would have to be trained or loaded, and this build has no libtorch
    /// (built without the `ddpg` cargo feature).
    #[error(
        "{what} needs DDPG on libtorch, and this helmsman was built without it (the `ddpg` \
         cargo feature is off); build it with default features (`cargo xtask` provisions \
         libtorch and does)"
    )]
    NeedsDdpg {
        /// What needs it (`training run …`, `loading the policy of …`).
        what: String,
    },
    /// A LOS tuning could not be read or an autopilot not be built.
    #[error("LOS tuning of the {vessel} in {}", file.display())]
    Los {
        /// Vessel name.
        vessel: &'static str,
        /// The tuning file.
        file: PathBuf,
        /// The LOS crate's error.
        #[source]
        source: Box<helmsman_los::LosError>,
    },
    /// The LOS cascade of a vessel could not be built (identification or tuning).
    #[error("LOS autopilot of the {vessel} from {}", file.display())]
    Baseline {
        /// Vessel name.
        vessel: &'static str,
        /// The tuning file.
        file: PathBuf,
        /// Why the cascade could not be built.
        #[source]
        source: Box<IdentifyError>,
    },
    /// A tuned LOS file that would not read back as the tuning it was written for.
    #[error(
        "the {guidance} tuning written for the {vessel} reads back as another tuning \
         (its base tuning sets a key that tuned files do not write)"
    )]
    TunedFile {
        /// The law (`LOS`, `ILOS`, `ALOS`).
        guidance: &'static str,
        /// Vessel name.
        vessel: &'static str,
    },
    /// A figure could not be drawn.
    #[error("figure {}", path.display())]
    Plot {
        /// The SVG file.
        path: PathBuf,
        /// The plotting error.
        #[source]
        source: helmsman_plot::PlotError,
    },
    /// Another process holds the lock of a run folder or of a result folder.
    #[error(
        "{} is being written by another process{}; wait for it to finish, or choose another output folder",
        run.display(),
        pid.map_or_else(String::new, |p| format!(" (PID {p})"))
    )]
    Locked {
        /// The run folder or result folder.
        run: PathBuf,
        /// The holder's process id, when it could be read.
        pid: Option<u32>,
    },
    /// The signal handler of the graceful stop could not be installed.
    #[error("cannot install the Ctrl-C / SIGTERM handler: {reason}")]
    Signal {
        /// The handler crate's error, as text (it is not `Clone`).
        reason: String,
    },
    /// A stage stopped by Ctrl-C (or SIGTERM) before all its work ran.
    #[error("stopped before {what} finished (Ctrl-C or SIGTERM)")]
    Interrupted {
        /// The stage.
        what: &'static str,
    },
    /// A vessel name that is none of the three models.
    #[error("unknown vessel `{name}` (expected mariner, tanker or container)")]
    UnknownVessel {
        /// The name given.
        name: String,
    },
    /// A run folder that is not a finished training run.
    #[error("{} is not a finished training run", run.display())]
    NotFinished {
        /// The run folder.
        run: PathBuf,
    },
    /// An agent folder without a saved agent.
    #[error("{} holds no saved agent", dir.display())]
    NoAgent {
        /// The folder.
        dir: PathBuf,
    },
    /// Runs that may not be reused, continued or resumed (see [`crate::run_store`]).
    #[error(
        "these runs were trained with another agent configuration, environment, LOS \
         guide or transfer source than the experiment now asks for, or lack the record \
         of one (runs from before the records were kept):\n{}\npass --retrain to train every run again, delete just these run folders, or choose another output folder",
        refusals.iter().map(|r| format!("  {} ({})", r.run.display(), r.reason)).collect::<Vec<_>>().join("\n")
    )]
    Refused {
        /// Each refused run with its reason.
        refusals: Vec<Refusal>,
    },
    /// A result folder to be replaced as a whole holds an entry that is not part of the
    /// result (see [`crate::report::folder`]); nothing was written.
    #[error(
        "{} holds `{entry}`, which is not part of this result: a result folder is \
         replaced as a whole (so that a kill leaves the old result or the new one, never \
         a mix), and nothing but the result may be in it; choose another output folder, \
         or move `{entry}` away",
        dir.display()
    )]
    NotAResultFolder {
        /// The result folder.
        dir: PathBuf,
        /// The first entry (top-level name) that is not the writer's.
        entry: String,
    },
    /// A study's report folder does not hold a whole report (its manifest is missing,
    /// or a file differs from the one it names).
    #[error("{}: {reason}; run the study again to write its report", dir.display())]
    Report {
        /// The study's results folder.
        dir: PathBuf,
        /// What is missing or differs.
        reason: String,
    },
    /// A value of a study file or shared setting outside its allowed range.
    #[error("{field}: {value} is outside the allowed range ({allowed})")]
    OutOfRange {
        /// The config key, e.g. `arms[0].learner.checkpoint_every`.
        field: String,
        /// The value given, as written.
        value: String,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The source run of a transfer has not finished.
    #[error(
        "transfer source {} has no finished training; run its experiment first \
         (e.g. `cargo xtask experiment straight-line`, with the same --quick setting)",
        run.display()
    )]
    TransferSource {
        /// The source run folder.
        run: PathBuf,
        /// Why it cannot be used.
        #[source]
        source: Box<Error>,
    },
    /// A study file with a value out of range.
    #[error("invalid study {}", path.display())]
    InvalidConfig {
        /// The config file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: Box<Error>,
    },
    /// A step of an augmented random search failed.
    #[error("random search of {}", run.display())]
    Search {
        /// The run folder.
        run: PathBuf,
        /// The search's error.
        #[source]
        source: Box<helmsman_ars::ArsError>,
    },
    /// A validation or evaluation episode failed.
    #[error("{what} episode failed")]
    Episode {
        /// `validation` or `evaluation`.
        what: &'static str,
        /// The environment's error.
        #[source]
        source: Box<helmsman_env::EnvError>,
    },
    /// The report of a study asked for while some of its tunings or runs are missing.
    #[error(
        "{study}: cannot report, {} of its tunings and runs are missing (run their jobs first): {}",
        missing.len(),
        missing.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    MissingRuns {
        /// The study.
        study: String,
        /// The tuning records and run folders that are not finished.
        missing: Vec<PathBuf>,
    },
    /// A job index beyond a study's job list.
    #[error("{study}: no job {index}; its jobs are 0..{count} (`helmsman study jobs` lists them)")]
    NoSuchJob {
        /// The study.
        study: String,
        /// The index asked for.
        index: usize,
        /// How many jobs the study has.
        count: usize,
    },
    /// `sbatch` refused a script, or could not be run.
    #[error("could not submit {}: {reason}", script.display())]
    Submit {
        /// The script.
        script: PathBuf,
        /// `sbatch`'s message.
        reason: String,
    },
    /// A job started before the job whose output it reads finished.
    #[error("{study}: job {index} ({name}) needs {}, written by job {after}, which has not finished", input.display())]
    JobInput {
        /// The study.
        study: String,
        /// The job.
        index: usize,
        /// Its name.
        name: String,
        /// The missing input.
        input: PathBuf,
        /// The job that writes it.
        after: usize,
    },
}

/// A run that may not be reused, and why (see [`crate::run_store`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// The run folder.
    pub run: PathBuf,
    /// What differs, or which record is missing.
    pub reason: String,
}

/// Results of the library part of the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A closure turning an I/O error on `path` into [`Error::Read`].
pub(crate) fn read_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Read {
        path: path.to_path_buf(),
        source,
    }
}

/// A closure turning an I/O error on `path` into [`Error::Write`].
pub(crate) fn write_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Why the Nomoto identification of a vessel (`crate::baselines::identification`) or the
/// LOS cascade built on it failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The identification settings or the fit were rejected.
    #[error("identification settings or fit")]
    Los(#[from] helmsman_los::LosError),
    /// The rudder-step simulation failed.
    #[error("the rudder-step simulation failed")]
    Simulation(#[from] helmsman_vessel::VesselError),
}
