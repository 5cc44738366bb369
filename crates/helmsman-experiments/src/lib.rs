//! Library behind the `helmsman` command-line tool, cut by job. A study runs one way
//! through these modules:
//!
//! ```text
//! study file ─▶ study::plan ─▶ training (spec, run_store) ─▶ study::evaluate ─▶ study::report
//! ```
//!
//! - leaves: [`workspace`] (shipped paths, `resolve`), [`vessels`] (names, titles),
//!   [`error`], [`interrupt`] (the graceful stop on Ctrl-C and SIGTERM), [`lock`] (the
//!   operating system's locks that keep one writer per folder);
//! - [`config`]: the settings arms and `helmsman train` share (guide, residual base,
//!   random search, benchmark path); [`spec`]: one training run as every learner takes
//!   it, and the readers of its environment and agent files;
//! - [`run_store`]: a run folder's records and the reuse rules ([`run_store::RunDir`]);
//! - [`baselines`]: LOS as a [`helmsman_env::Policy`] and its tunings;
//! - [`evaluation`]: validation episodes, evaluation runs, the metrics grid, the
//!   multi-start statistics and verdicts (and the readers of older suite folders that
//!   `helmsman verdict` combines);
//! - [`tuning`]: the grids of `helmsman tune-los`, their tuned files, a vessel's scale;
//! - [`training`]: one run, and [`training::train_all`] for many;
//! - [`report`]: tables, provenance, trajectories, figures, result folders written whole;
//! - [`fidelity`]: the search for the protocol behind the thesis's LOS numbers;
//! - [`study`]: a study file, planned once and answered in one pass;
//! - on top: [`cmd`] (one module per subcommand), which nothing above depends on.
//!
//! ```
//! use helmsman_experiments::{study, vessels};
//! assert!(study::shipped_names().contains(&"straight-line".to_owned()));
//! assert_eq!(vessels::title(vessels::parse("container")?), "Container");
//! # Ok::<(), helmsman_experiments::Error>(())

pub mod baselines;
pub mod chain;
pub mod cmd;
pub mod config;
pub mod error;
pub mod evaluation;
pub mod fidelity;
pub mod interrupt;
pub mod lock;
pub mod plot;
pub mod report;
pub mod run_store;
pub mod spec;
pub mod study;
pub mod training;
pub mod tuning;
pub mod vessels;
pub mod workspace;

pub use error::{Error, Result};
