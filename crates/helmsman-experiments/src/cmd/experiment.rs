//! `helmsman experiment NAME [--quick] [--retrain] [--config FILE]`: the thesis
//! experiments. Each reads `configs/experiments/NAME.toml` (or `--config`), trains what
//! is not trained yet (finished trainings are reused, interrupted ones resume from their
//! last checkpoint), evaluates, and writes tables and figures under `results/NAME/`.
//! Ctrl-C (or SIGTERM) lets every running training finish its episode and write its
//! checkpoint, starts no other, and exits with status 130; a second one exits at once.
//! `--holdout-suite SEED` evaluates finished runs on a second suite of fresh starts.

use anyhow::{Result, bail};
use std::ffi::OsString;
use std::path::PathBuf;

use crate::experiment::{Options, Prepared};
use crate::plan::ExperimentKind;

const USAGE: &str =
    "usage: helmsman experiment NAME [--quick] [--retrain] [--config FILE] [--holdout-suite SEED]

  --holdout-suite SEED  evaluate the finished runs of straight-line or curved on a second
                        multi-start suite, its starts drawn from SEED instead of the
                        config's suite_seed, into <output>-holdout-SEED/ beside the
                        output folder (suite.csv, verdicts.csv, suite-runs.csv and
                        a copy of table.csv); trains nothing";

fn known() -> String {
    ExperimentKind::ALL.map(ExperimentKind::name).join(", ")
}

/// Entry point of `helmsman experiment`.
///
/// # Errors
/// Bad arguments, or the experiment's failure with its causes.
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut parser = lexopt::Parser::from_args(args);
    let mut name: Option<String> = None;
    let mut opts = Options::default();
    while let Some(arg) = parser.next()? {
        match arg {
            Long("quick") => opts.quick = true,
            Long("retrain") => opts.retrain = true,
            Long("config") => opts.config = Some(PathBuf::from(parser.value()?)),
            Long("holdout-suite") => {
                let v = parser.value()?;
                match v.to_str().and_then(|t| t.parse::<u64>().ok()) {
                    Some(seed) => opts.holdout_suite = Some(seed),
                    None => bail!("--holdout-suite takes a seed (a whole number), got {v:?}"),
                }
            }
            Short('h') | Long("help") => {
                println!("{USAGE}\n\nexperiments:");
                for k in ExperimentKind::ALL {
                    println!("  {:<16} {}", k.name(), k.description());
                }
                return Ok(());
            }
            Value(v) if name.is_none() => name = Some(v.string()?),
            other => return Err(other.unexpected().into()),
        }
    }
    let Some(name) = name else {
        bail!("{USAGE}\nexperiments: {}", known());
    };
    let Some(kind) = ExperimentKind::from_name(&name) else {
        bail!("unknown experiment `{name}`; known: {}", known());
    };
    let exp = Prepared::new(kind, opts)?;
    crate::interrupt::install()?;
    let started = std::time::Instant::now();
    crate::experiment::run(&exp)?;
    eprintln!(
        "{name}: finished in {:.1} min",
        started.elapsed().as_secs_f64() / 60.0
    );
    Ok(())
}
