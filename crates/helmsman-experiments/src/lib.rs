//! Library behind the `helmsman` command-line tool: subcommands, experiment drivers,
//! tables and plots. See the crate README.

pub mod cmd;
pub mod experiment;
pub mod los_vessel;
pub mod meta;
pub mod plot;
pub mod runner;
pub mod table;
