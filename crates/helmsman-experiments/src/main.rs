//! The `helmsman` command-line tool.

use std::ffi::OsString;
use std::process::ExitCode;

const USAGE: &str = "\
usage: helmsman <command> [args...]

commands:
  maneuver step|zigzag|turning-circle ...   standard vessel maneuvers to CSV + SVG
  nomoto ...                                first-order Nomoto identification from a rudder step
  experiment NAME [--quick] [--retrain] [--config FILE]  reproduce a thesis experiment
  train --env FILE --out DIR ...             one DDPG training run
  evaluate (--policy DIR | --los --vessel V) ...  one evaluation on a benchmark path
  tune-los [--config FILE] --out DIR ...     grid search of the LOS tuning on the training episodes

run `helmsman <command> --help` for the options of a command";

fn main() -> ExitCode {
    let mut args: Vec<OsString> = std::env::args_os().skip(1).collect();
    if args.is_empty() {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    let cmd = args.remove(0);
    let res = match cmd.to_str().unwrap_or("") {
        "maneuver" => helmsman_experiments::cmd::maneuver::run(args),
        "nomoto" => helmsman_experiments::cmd::nomoto::run(args),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        "experiment" => helmsman_experiments::experiment::run(args),
        "train" => helmsman_experiments::cmd::train::run(args),
        "evaluate" => helmsman_experiments::cmd::evaluate::run(args),
        "tune-los" => helmsman_experiments::cmd::tune_los::run(args),
        other => Err(anyhow::anyhow!("unknown command `{other}`\n\n{USAGE}")),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("helmsman: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
