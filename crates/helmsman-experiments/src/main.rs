//! The `helmsman` command-line tool: one dispatch to the subcommands of
//! [`helmsman_experiments::cmd`]; errors are printed with their whole chain of causes.

use helmsman_experiments::cmd::{self, Command};
use std::ffi::OsString;
use std::process::ExitCode;

const USAGE: &str = "\
usage: helmsman <command> [args...]

commands:
  maneuver step|zigzag|turning-circle ...   standard vessel maneuvers to CSV + SVG
  nomoto ...                                first-order Nomoto identification from a rudder step
  experiment NAME|--study FILE [--quick] [--retrain] [--report-seed S]  answer a study (configs/studies/)
  study jobs|run-job|report|submit STUDY ... a study as independent jobs, one run at a time or on Slurm
  train --env FILE --out DIR ...             one DDPG training run
  evaluate (--policy DIR | --los --vessel V) ...  one evaluation on a benchmark path
  tune-los [--config FILE] --out DIR ...     grid search of the LOS, ILOS and ALOS tunings on the training episodes
  verdict --run DIR [--run DIR ...] --out DIR  one suite verdict over several experiment runs
  fidelity [--out DIR] ...                   which protocol variant reproduces the thesis's LOS numbers

run `helmsman <command> --help` for the options of a command";

fn main() -> ExitCode {
    let mut args: Vec<OsString> = std::env::args_os().skip(1).collect();
    if args.is_empty() {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    let name = args.remove(0);
    let name = name.to_string_lossy();
    let res = match Command::from_name(&name) {
        Some(Command::Maneuver) => cmd::maneuver::run(args),
        Some(Command::Nomoto) => cmd::nomoto::run(args),
        Some(Command::Experiment) => cmd::experiment::run(args),
        Some(Command::Train) => cmd::train::run(args),
        Some(Command::Evaluate) => cmd::evaluate::run(args),
        Some(Command::TuneLos) => cmd::tune_los::run(args),
        Some(Command::Verdict) => cmd::verdict::run(args),
        Some(Command::Fidelity) => cmd::fidelity::run(args),
        Some(Command::Study) => cmd::study::run(args),
        Some(Command::Help) => {
            println!("{USAGE}");
            Ok(())
        }
        None => Err(anyhow::anyhow!("unknown command `{name}`\n\n{USAGE}")),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!(
                "helmsman: error: {}",
                helmsman_experiments::chain::describe(e.as_ref())
            );
            if helmsman_experiments::interrupt::requested() {
                ExitCode::from(helmsman_experiments::interrupt::EXIT_STATUS)
            } else if helmsman_experiments::training::needs_ddpg(&e) {
                ExitCode::from(helmsman_experiments::training::NEEDS_DDPG_EXIT_STATUS)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
