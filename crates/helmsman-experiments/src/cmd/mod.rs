//! Subcommands of the `helmsman` binary, one module each: its arguments (a
//! [`clap::Args`] struct beside its `run`) and its `run`. [`Cli`] is the whole command
//! line; [`Command`] names the subcommands for the binary's single dispatch
//! ([`Command::run`]). Each module also has `run_from`, which parses the arguments after
//! the subcommand's name as the binary does (the tests call the commands through it).

pub mod bounds;
pub mod completions;
pub mod evaluate;
pub mod experiment;
pub mod fidelity;
pub mod maneuver;
pub mod nomoto;
pub mod study;
pub mod train;
pub mod tune_los;
pub mod verdict;

use anyhow::bail;
use clap::Parser;
use std::ffi::OsString;

/// The conventions every subcommand follows, printed under the top-level help.
const CONVENTIONS: &str = "\
Conventions of every command:
  --out DIR   is always a folder: the command creates it when missing and writes files
              of fixed names into it (each command's --help names them); an existing
              file given as --out is refused, and so is an empty one. Files are written
              through a temporary file and a rename: a failed rerun keeps the previous
              ones.
  units       SI: lengths in metres (m), times in seconds (s), speeds in m/s, yaw rates
              and heading poles in rad/s. Angles are degrees (deg) only where an
              option's help says so (--rudder, --heading, --current-dir): they are
              converted to radians at the command line. A length whose name ends in
              `-lpp` (option) or `_lpp` (config key) is in ship lengths L_pp, every other
              length is in metres: e.g. `evaluate --acceptance-radius` is metres, while
              the experiment config key `evaluate.acceptance_radius_lpp` is ship lengths.
  errors      the cause chain is printed; exit status 1 on failure, 130 when stopped by
              Ctrl-C (or SIGTERM), 2 for a command line that does not parse.";

/// `helmsman`: vessel maneuvers, Nomoto identification, LOS tuning, DDPG training,
/// evaluation and the thesis's studies.
#[derive(Debug, Parser)]
#[command(
    name = "helmsman",
    version,
    about = "Vessel maneuvers, Nomoto identification, LOS tuning, DDPG training, evaluation \
             and the thesis's studies.",
    after_help = CONVENTIONS,
    subcommand_required = true,
    arg_required_else_help = true
)]
pub struct Cli {
    /// The subcommand and its arguments.
    #[command(subcommand)]
    pub command: Command,
}

/// A subcommand of the `helmsman` binary, with its parsed arguments.
#[derive(Debug, clap::Subcommand)]
#[non_exhaustive]
pub enum Command {
    /// Standard vessel maneuvers (rudder step, zig-zag, turning circle) to CSV + SVG.
    #[command(long_about = maneuver::LONG_ABOUT)]
    Maneuver(maneuver::ManeuverArgs),
    /// First-order Nomoto identification from a rudder step.
    #[command(long_about = nomoto::LONG_ABOUT)]
    Nomoto(nomoto::NomotoArgs),
    /// Answer a study (configs/studies/), its figures included.
    #[command(long_about = experiment::LONG_ABOUT)]
    Experiment(experiment::ExperimentArgs),
    /// A study as independent jobs, one run at a time or on Slurm.
    #[command(long_about = study::LONG_ABOUT)]
    Study(study::StudyArgs),
    /// One DDPG training run.
    #[command(long_about = train::LONG_ABOUT)]
    Train(train::TrainArgs),
    /// One evaluation of a trained policy or of LOS on a benchmark path.
    #[command(long_about = evaluate::LONG_ABOUT)]
    Evaluate(evaluate::EvaluateArgs),
    /// Grid search of the LOS, ILOS and ALOS tunings on a study's selection episodes.
    #[command(long_about = tune_los::LONG_ABOUT)]
    TuneLos(tune_los::TuneLosArgs),
    /// One suite verdict over result folders of earlier revisions.
    #[command(long_about = verdict::LONG_ABOUT)]
    Verdict(verdict::VerdictArgs),
    /// Which protocol variant reproduces the thesis's LOS numbers.
    #[command(long_about = fidelity::LONG_ABOUT)]
    Fidelity(fidelity::FidelityArgs),
    /// Print a shell completion script for helmsman (bash, zsh, fish, elvish, powershell).
    Completions(completions::CompletionsArgs),
}

impl Command {
    /// The subcommand's name on the command line.
    ///
    /// ```
    /// use clap::Parser as _;
    /// use helmsman_experiments::cmd::Cli;
    /// let cli = Cli::try_parse_from(["helmsman", "tune-los", "--out", "x"]).unwrap();
    /// assert_eq!(cli.command.name(), "tune-los");
    /// assert!(Cli::try_parse_from(["helmsman", "fly"]).is_err());
    /// ```
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Maneuver(_) => "maneuver",
            Self::Nomoto(_) => "nomoto",
            Self::Experiment(_) => "experiment",
            Self::Study(_) => "study",
            Self::Train(_) => "train",
            Self::Evaluate(_) => "evaluate",
            Self::TuneLos(_) => "tune-los",
            Self::Verdict(_) => "verdict",
            Self::Fidelity(_) => "fidelity",
            Self::Completions(_) => "completions",
        }
    }

    /// Runs the subcommand.
    ///
    /// # Errors
    /// The subcommand's failure, with its causes.
    pub fn run(self) -> anyhow::Result<()> {
        match self {
            Self::Maneuver(a) => maneuver::run(a),
            Self::Nomoto(a) => nomoto::run(a),
            Self::Experiment(a) => experiment::run(a),
            Self::Study(a) => study::run(a),
            Self::Train(a) => train::run(a),
            Self::Evaluate(a) => evaluate::run(a),
            Self::TuneLos(a) => tune_los::run(a),
            Self::Verdict(a) => verdict::run(a),
            Self::Fidelity(a) => fidelity::run(a),
            Self::Completions(a) => completions::run(&a),
        }
    }
}

/// Parses `args` (the arguments after the subcommand `name`) as the binary does.
/// `Ok(None)`: help (or the version) was asked for, and has been printed.
///
/// # Errors
/// The command line does not parse (clap's message, with the usage).
pub(crate) fn parse<I, T>(name: &str, args: I) -> anyhow::Result<Option<Command>>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let words = ["helmsman".into(), OsString::from(name)]
        .into_iter()
        .chain(args.into_iter().map(Into::into));
    match Cli::try_parse_from(words) {
        Ok(cli) => Ok(Some(cli.command)),
        Err(e) if !e.use_stderr() => {
            e.print()?;
            Ok(None)
        }
        Err(e) => bail!("{}", e.render().to_string().trim_end()),
    }
}

/// Defines `run_from` for a subcommand module: its arguments parsed from words (after
/// the subcommand's name) as the binary parses them, then its `run`.
macro_rules! run_from {
    ($name:literal, $variant:ident) => {
        /// Parses `args` (the words after the subcommand's name) as the binary does and
        /// runs the subcommand; `--help` prints the help and returns `Ok`.
        ///
        /// # Errors
        /// The words do not parse (clap's message), or the subcommand fails.
        pub fn run_from<I, T>(args: I) -> anyhow::Result<()>
        where
            I: IntoIterator<Item = T>,
            T: Into<std::ffi::OsString> + Clone,
        {
            match super::parse($name, args)? {
                Some(super::Command::$variant(a)) => run(a),
                Some(other) => {
                    anyhow::bail!("`{}` parsed as the subcommand `{}`", $name, other.name())
                }
                None => Ok(()),
            }
        }
    };
}
pub(crate) use run_from;

/// A finite number (`value` of an option; the option's name is added by clap).
pub(crate) fn number(value: &str) -> Result<f64, String> {
    let x: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{value}` is not a number"))?;
    if !x.is_finite() {
        return Err(format!("`{value}` is not finite"));
    }
    Ok(x)
}

/// A whole number ≥ 0 (`value` of an option; the option's name is added by clap).
pub(crate) fn count(value: &str) -> Result<u64, String> {
    value
        .trim()
        .parse()
        .map_err(|_| format!("`{value}` is not a whole number ≥ 0"))
}

/// A vessel of its name (`--vessel`).
pub(crate) fn vessel(value: &str) -> Result<helmsman_env::VesselKind, String> {
    crate::vessels::parse(value).map_err(|e| e.to_string())
}

/// Refuses an `--out` folder that is an existing file, before any work is done (the OS
/// error alone would say only "File exists").
pub(crate) fn output_folder(path: &std::path::Path) -> anyhow::Result<()> {
    if path.as_os_str().is_empty() {
        bail!("--out \"\": give a path to write to");
    }
    if path.exists() && !path.is_dir() {
        bail!(
            "--out {}: an existing file, not a folder; give a folder to write into",
            path.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every subcommand's help parses and states the defaults of its options.
    #[test]
    fn every_subcommand_has_help_with_its_defaults() {
        use clap::CommandFactory as _;
        let mut cli = Cli::command();
        cli.build();
        let top = cli.render_long_help().to_string();
        assert!(top.contains("--out DIR   is always a folder"), "{top}");
        for sub in cli.get_subcommands_mut() {
            let name = sub.get_name().to_owned();
            let help = sub.render_long_help().to_string();
            assert!(help.contains("Usage: helmsman "), "{name}: {help}");
            for arg in sub.get_arguments() {
                let long = arg.get_long().unwrap_or_default();
                assert!(
                    arg.get_long_help().or(arg.get_help()).is_some(),
                    "{name} --{long} has no help"
                );
            }
        }
    }

    /// As before clap: a repeated option's last value counts, a list option collects.
    #[test]
    fn a_repeated_option_takes_its_last_value_and_a_list_collects() {
        let args = [
            "--env",
            "e",
            "--out",
            "o",
            "--episodes",
            "1",
            "--episodes",
            "60",
        ];
        let Some(Command::Train(t)) = parse("train", args).expect("parses") else {
            panic!("train");
        };
        assert_eq!(t.episodes, 60);
        let args = ["--run", "a", "--run", "b", "--out", "o", "--out", "p"];
        let Some(Command::Verdict(v)) = parse("verdict", args).expect("parses") else {
            panic!("verdict");
        };
        assert_eq!(v.runs.len(), 2);
        assert_eq!(v.out, std::path::PathBuf::from("p"));
        assert_eq!(
            v.min_seeds, 3,
            "the documented verdicts' rule is the default"
        );
    }

    #[test]
    fn usage_errors_and_help_are_told_apart() {
        assert!(parse("nomoto", ["--help"]).expect("help").is_none());
        let e = parse("nomoto", ["--bogus"]).expect_err("unknown option");
        assert!(e.to_string().contains("--bogus"), "{e}");
        let e = parse("fly", Vec::<OsString>::new()).expect_err("unknown command");
        assert!(e.to_string().contains("fly"), "{e}");
    }
}
