//! The `helmsman` command-line tool: one dispatch to the subcommands of
//! [`helmsman_experiments::cmd`]; errors are printed with their whole chain of causes.

use clap::Parser as _;
use helmsman_experiments::cmd::Cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    // A command line that does not parse: clap's message and status 2; `--help` and
    // `--version`: printed, status 0.
    let cli = Cli::parse();
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let text = helmsman_experiments::chain::describe(e.as_ref());
            let needs_ddpg = helmsman_experiments::training::needs_ddpg(&e);
            // `cargo xtask` runs the command again in the full build: not an error yet.
            if needs_ddpg
                && std::env::var_os(helmsman_experiments::training::RERUN_WITH_DDPG).is_some()
            {
                eprintln!("helmsman: {text}");
            } else {
                eprintln!("helmsman: error: {text}");
            }
            if helmsman_experiments::interrupt::requested() {
                ExitCode::from(helmsman_experiments::interrupt::EXIT_STATUS)
            } else if needs_ddpg {
                ExitCode::from(helmsman_experiments::training::NEEDS_DDPG_EXIT_STATUS)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
