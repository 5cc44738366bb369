//! `helmsman train`: one DDPG training run in a path-following environment.
//!
//! Its options: `helmsman train --help` ([`TrainArgs`]).
//!
//! With `--residual`, the agent learns a correction to the LOS autopilot of that tuning
//! file (layout of `configs/los.toml`; `guidance` LOS, ILOS or ALOS): the applied rudder
//! command is `clip(u_LOS + authority · a, −1, 1)` in units of the rudder limit,
//! `authority` in (0, 2] (default 0.5), and a `--guided` run's guide is the base alone
//! (the zero correction). The run records its base in `DIR/residual.toml`;
//! `helmsman evaluate --policy DIR` attaches it again.
//!
//! Writes `DIR/training.csv` (one row per episode), `DIR/checkpoint/` (resumable; an
//! interrupted run continues from it when started again with the same arguments),
//! `DIR/final/` (the trained agent, loadable by `helmsman evaluate --policy DIR`) and
//! `DIR/env.toml`. The run store's rules apply (`docs/architecture.md`): a folder whose
//! records disagree with the arguments (another vessel, environment, agent or guide) is
//! refused before anything in it is rewritten, and a folder another process is training
//! into is refused at once. Ctrl-C (or SIGTERM) finishes the current episode, writes
//! the checkpoint and exits with status 130; the same command then resumes, bitwise as
//! if never stopped; a second Ctrl-C exits at once.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

use super::bounds::{AUTHORITY, CHECKPOINT_EVERY, CURRENT_SPEED, EPISODES};
use crate::config::{GuideConfig, ResidualConfig};
use crate::run_store::RunDir;
use crate::spec::{TrainSpec, load_agent, load_env};
use crate::training::run_training;
use crate::workspace::{DEFAULT_AGENT, resolve};
use helmsman_env::VesselKind;

/// The device a training runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Device {
    /// The CPU.
    Cpu,
    /// A CUDA GPU (refused when libtorch has none).
    Cuda,
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
One DDPG training run in a path-following environment.

With --residual, the agent learns a correction to the LOS autopilot of that tuning file
(layout of configs/los.toml; guidance LOS, ILOS or ALOS): the applied rudder command is
clip(u_LOS + authority * a, -1, 1) in units of the rudder limit, authority in (0, 2]
(default 0.5), and a --guided run's guide is the base alone (the zero correction). The
run records its base in OUT/residual.toml; `helmsman evaluate --policy OUT` attaches it
again.

Writes OUT/training.csv (one row per episode), OUT/checkpoint/ (resumable; an
interrupted run continues from it when started again with the same arguments),
OUT/final/ (the trained agent, loadable by `helmsman evaluate --policy OUT`) and
OUT/env.toml. The run store's rules apply (docs/architecture.md): a folder whose records
disagree with the arguments (another vessel, environment, agent or guide) is refused
before anything in it is rewritten, and a folder another process is training into is
refused at once. Ctrl-C (or SIGTERM) finishes the current episode, writes the checkpoint
and exits with status 130; the same command then resumes, bitwise as if never stopped;
a second Ctrl-C exits at once.";

/// The arguments of `helmsman train`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct TrainArgs {
    /// The environment config (e.g. configs/envs/straight-minimal.toml).
    #[arg(long = "env", value_name = "FILE")]
    pub env_file: PathBuf,
    /// The run folder: training.csv, env.toml, checkpoint/, final/ (and residual.toml
    /// with --residual) are written into it; a rerun resumes it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The vessel, replacing the environment's: mariner | tanker | container.
    #[arg(long, value_name = "NAME", value_parser = super::vessel)]
    pub vessel: Option<VesselKind>,
    /// The agent config.
    #[arg(long = "agent", value_name = "FILE", default_value = DEFAULT_AGENT)]
    pub agent_file: PathBuf,
    /// Episodes to train (≥ 1).
    #[arg(long, value_name = "N", default_value_t = 300,
          value_parser = EPISODES.count_parser("--episodes"))]
    pub episodes: u64,
    /// The agent's seed (a whole number).
    #[arg(long, value_name = "S", default_value_t = 1, value_parser = super::count)]
    pub seed: u64,
    /// Episodes between checkpoints (≥ 1).
    #[arg(long, value_name = "N", default_value_t = 10,
          value_parser = CHECKPOINT_EVERY.count_parser("--checkpoint-every"))]
    pub checkpoint_every: u64,
    /// Guide the exploration by the LOS autopilot (with --residual: by the base alone).
    #[arg(long)]
    pub guided: bool,
    /// A random current in every episode, its speed drawn from 0 to MAX_M_S, m/s (0 to
    /// 10), replacing the environment's current.
    #[arg(long, value_name = "MAX_M_S",
          value_parser = CURRENT_SPEED.parser("--random-current"))]
    pub random_current: Option<f64>,
    /// The device, replacing the agent config's [default: the agent config's].
    #[arg(long, value_enum, value_name = "DEVICE")]
    pub device: Option<Device>,
    /// Learn a residual correction to the LOS autopilot of this tuning file (layout of
    /// configs/los.toml).
    #[arg(long = "residual", value_name = "LOS_FILE")]
    pub residual_los: Option<PathBuf>,
    /// With --residual: the correction's authority, in rudder limits, > 0 and ≤ 2
    /// [default: 0.5].
    #[arg(long, value_name = "K", requires = "residual_los",
          value_parser = AUTHORITY.parser("--authority"))]
    pub authority: Option<f64>,
}

/// Runs `helmsman train`.
///
/// # Errors
/// A refused config, output folder or device, or the training's failure.
pub fn run(a: TrainArgs) -> Result<()> {
    let TrainArgs {
        env_file,
        out,
        vessel,
        agent_file,
        episodes,
        seed,
        checkpoint_every: every,
        guided,
        random_current,
        device,
        residual_los,
        authority,
    } = a;
    super::output_folder(&out)?;
    let residual = residual_config(residual_los, authority)?;
    let mut env = load_env(&resolve(&env_file))?;
    if let Some(v) = vessel {
        env.vessel = v;
    }
    if let Some(max) = random_current {
        env.current = helmsman_env::CurrentConfig {
            mode: helmsman_env::CurrentMode::Random,
            speed_range: [0.0, max],
            ..helmsman_env::CurrentConfig::default()
        };
    }
    env.validate()
        .with_context(|| format!("environment {} with the options given", env_file.display()))?;
    if let Some(r) = &residual {
        // Read before the run folder is created, so that a bad file leaves nothing behind.
        crate::baselines::los_tuning(&r.los, env.vessel)?;
    }
    let mut agent = load_agent(&resolve(&agent_file))?;
    agent.seed = seed;
    match device {
        None => {}
        Some(Device::Cpu) => agent.device = helmsman_ddpg::DeviceRequest::Cpu,
        Some(Device::Cuda) => agent.device = helmsman_ddpg::DeviceRequest::Cuda,
    }
    crate::training::require_ddpg("helmsman train")?;
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let spec = TrainSpec {
        name: format!("{}-s{seed}", env.vessel.name()),
        dir: RunDir::new(&out),
        env,
        agent,
        episodes,
        checkpoint_every: every,
        seed,
        guide: guided.then(GuideConfig::default),
        residual,
        init_from: None,
        ars: None,
    };
    let bar = ProgressBar::new(episodes);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} episodes {elapsed_precise} eta {eta_precise} {msg}",
        )
        .context("progress bar template")?
        .progress_chars("=> "),
    );
    bar.set_prefix(spec.name.clone());
    crate::interrupt::install()?;
    run_training(&spec, &bar)?;
    bar.finish_with_message("done");
    eprintln!("trained agent in {}", out.join("final").display());
    Ok(())
}

/// The residual set-up of `--residual FILE` and `--authority K` (`None`: end to end).
fn residual_config(los: Option<PathBuf>, authority: Option<f64>) -> Result<Option<ResidualConfig>> {
    let Some(los) = los else {
        if authority.is_some() {
            bail!("--authority needs --residual LOS_FILE (the base it corrects)");
        }
        return Ok(None);
    };
    let authority = authority.unwrap_or(ResidualConfig::default().authority);
    Ok(Some(ResidualConfig {
        los: resolve(&los),
        authority,
    }))
}

super::run_from!("train", Train);

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults that `--help` states in words are the ones `run` applies.
    #[test]
    fn the_help_states_the_defaults_run_applies() {
        use clap::CommandFactory as _;
        let mut cli = super::super::Cli::command();
        cli.build();
        let help = cli
            .find_subcommand_mut("train")
            .expect("train")
            .render_long_help()
            .to_string();
        let authority = ResidualConfig::default().authority;
        assert!(help.contains(&format!("[default: {authority}]")), "{help}");
        assert!(
            help.contains(&format!("[default: {DEFAULT_AGENT}]")),
            "{help}"
        );
        let r = residual_config(Some(PathBuf::from("los.toml")), None).expect("residual");
        assert_eq!(r.map(|r| r.authority), Some(authority));
    }
}
