//! Library behind the `helmsman` command-line tool, cut by job. The flow of an
//! experiment runs one way through these modules:
//!
//! ```text
//! config ─▶ plan ─▶ training (run_store, baselines, evaluation) ─▶ evaluation ─▶ report
//! ```
//!
//! - leaves: [`workspace`] (shipped paths, `resolve`), [`vessels`] (names, titles),
//!   [`error`], [`interrupt`] (the graceful stop on Ctrl-C and SIGTERM), [`lock`] (the
//!   operating system's locks that keep one writer per folder);
//! - [`config`]: the experiment TOML; [`plan`]: the experiment kinds and typed jobs;
//! - [`run_store`]: a run folder's records and the reuse rules ([`run_store::RunDir`]);
//! - [`baselines`]: LOS as a [`helmsman_env::Policy`] and its tunings;
//! - [`evaluation`]: validation episodes, benchmark runs, the metrics grid, the
//!   multi-start suite and its verdicts;
//! - [`tuning`]: the searches over the LOS, ILOS and ALOS tunings (on top of
//!   [`evaluation`]);
//! - [`training`]: one run, and [`training::train_all`] for every experiment;
//! - [`report`]: tables, provenance, trajectories, figures;
//! - [`fidelity`]: the search for the protocol behind the thesis's LOS numbers;
//! - [`study`]: a study file, planned once and answered in one pass;
//! - on top: [`experiment`] (the older driver of `straight-line` and `curved` with
//!   `--config`) and [`cmd`] (one module per subcommand), neither of which the modules
//!   above depend on.
//!
//! ```
//! use helmsman_experiments::{plan::ExperimentKind, vessels};
//! assert_eq!(ExperimentKind::ALL.len(), 2); // the older driver's; the rest are studies
//! assert_eq!(vessels::title(vessels::parse("container")?), "Container");
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

pub mod baselines;
pub mod chain;
pub mod cmd;
pub mod config;
pub mod error;
pub mod evaluation;
pub mod experiment;
pub mod fidelity;
pub mod interrupt;
pub mod lock;
pub mod plan;
pub mod plot;
pub mod report;
pub mod run_store;
pub mod study;
pub mod training;
pub mod tuning;
pub mod vessels;
pub mod workspace;

pub use error::{Error, Result};
