//! `helmsman train`: one DDPG training run in a path-following environment.
//!
//! ```text
//! helmsman train --env configs/envs/straight-minimal.toml [--vessel mariner|tanker|container]
//!     [--agent configs/agents/ddpg-thesis.toml] [--episodes 300] [--seed 1] [--guided]
//!     [--random-current MAX_M_S] [--checkpoint-every 10] [--device cpu|cuda]
//!     [--residual LOS_FILE [--authority 0.5]] --out DIR
//! ```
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
use std::ffi::OsString;
use std::path::PathBuf;

use super::bounds::{AUTHORITY, CHECKPOINT_EVERY, CURRENT_SPEED, EPISODES, bounded, bounded_count};
use crate::config::{GuideConfig, ResidualConfig};
use crate::plan::{TrainSpec, load_agent, load_env};
use crate::run_store::RunDir;
use crate::training::run_training;
use crate::vessels;
use crate::workspace::{DEFAULT_AGENT, resolve};

const USAGE: &str = "usage: helmsman train --env FILE --out DIR [--vessel NAME] [--agent FILE] \
[--episodes N] [--seed S] [--guided] [--random-current MAX_M_S] [--checkpoint-every N] [--device cpu|cuda] \
[--residual LOS_FILE [--authority K]]";

/// Runs `helmsman train`.
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let (mut env_file, mut out, mut vessel) = (None, None, None);
    let mut agent_file = PathBuf::from(DEFAULT_AGENT);
    let (mut episodes, mut seed, mut every) = (300u64, 1u64, 10u64);
    let (mut guided, mut random_current, mut device) = (false, None::<f64>, None::<String>);
    let (mut residual_los, mut authority) = (None::<PathBuf>, None::<f64>);
    while let Some(arg) = p.next()? {
        match arg {
            Long("env") => env_file = Some(PathBuf::from(p.value()?)),
            Long("out") => out = Some(PathBuf::from(p.value()?)),
            Long("vessel") => vessel = Some(vessels::parse(&p.value()?.string()?)?),
            Long("agent") => agent_file = PathBuf::from(p.value()?),
            Long("episodes") => episodes = bounded_count(&mut p, "--episodes", &EPISODES)?,
            Long("seed") => seed = super::count(&mut p, "--seed")?,
            Long("checkpoint-every") => {
                every = bounded_count(&mut p, "--checkpoint-every", &CHECKPOINT_EVERY)?;
            }
            Long("guided") => guided = true,
            Long("random-current") => {
                random_current = Some(bounded(&mut p, "--random-current", &CURRENT_SPEED)?);
            }
            Long("device") => device = Some(p.value()?.string()?),
            Long("residual") => residual_los = Some(PathBuf::from(p.value()?)),
            Long("authority") => authority = Some(bounded(&mut p, "--authority", &AUTHORITY)?),
            Short('h') | Long("help") => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(other.unexpected().into()),
        }
    }
    let (Some(env_file), Some(out)) = (env_file, out) else {
        bail!("--env and --out are required\n{USAGE}");
    };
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
    match device.as_deref() {
        None => {}
        Some("cpu") => agent.device = helmsman_ddpg::DeviceRequest::Cpu,
        Some("cuda") => agent.device = helmsman_ddpg::DeviceRequest::Cuda,
        Some(other) => bail!("unknown --device `{other}` (cpu or cuda)"),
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
