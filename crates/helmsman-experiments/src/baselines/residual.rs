//! Residual learning on a baseline: the base LOS autopilot of a residual run
//! (`[train.residual]`), attached to the environments its agent trains, validates and
//! is evaluated in ([`helmsman_env::residual`]).
//!
//! ```
//! use helmsman_env::{EnvConfig, PathFollowingEnv};
//! use helmsman_experiments::baselines::residual::with_residual;
//! use helmsman_experiments::config::ResidualConfig;
//! let cfg = ResidualConfig::default(); // the tuned LOS, authority 0.5
//! let env = PathFollowingEnv::new(EnvConfig::default())?;
//! let env = with_residual(env, Some(&cfg))?; // actions are now corrections
//! assert_eq!(env.residual_base().map(|b| b.authority()), Some(0.5));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use helmsman_env::{PathFollowingEnv, Policy, ResidualBase, StepInfo, VesselKind};
use helmsman_los::LosVesselConfig;
use std::path::Path;

use super::{LosPolicy, autopilot, los_tuning};
use crate::config::ResidualConfig;
use crate::error::{Error, Result};
use crate::run_store::{RESIDUAL_FILE, RunDir};

/// A policy, or the zero correction of a residual run (its base alone): the guide of a
/// guided residual run, and what a residual run hands on when none of its checkpoints
/// beat the base ([`crate::run_store::Selection::Base`]).
#[derive(Debug, Clone)]
pub enum OrZero<P> {
    /// The policy acts.
    Policy(P),
    /// The action is zero (one component: the rudder correction).
    ZeroCorrection,
}

impl<P: Policy<StepInfo>> Policy<StepInfo> for OrZero<P> {
    fn act(&mut self, observation: &[f64], info: &StepInfo) -> Vec<f64> {
        match self {
            Self::Policy(p) => p.act(observation, info),
            Self::ZeroCorrection => vec![0.0],
        }
    }

    fn reset(&mut self) {
        if let Self::Policy(p) = self {
            p.reset();
        }
    }
}

/// The base controller of `cfg` for a vessel `kind` in an environment of control
/// interval `dt` (s): the LOS autopilot of the tuning file, stepped every interval when
/// it has states (ILOS, ALOS, integral action), with the authority of `cfg`.
///
/// # Errors
/// [`Error::Los`] for an unreadable tuning file, [`Error::Baseline`] for an autopilot
/// that cannot be built, [`Error::Env`] for an authority out of range.
pub fn residual_base(cfg: &ResidualConfig, kind: VesselKind, dt: f64) -> Result<ResidualBase> {
    let tuning = los_tuning(&cfg.los, kind)?;
    base_of(&tuning, cfg.authority, kind, dt, &cfg.los)
}

/// The base of a tuning `tuning` (read from `file`, named in errors) and an authority.
fn base_of(
    tuning: &LosVesselConfig,
    authority: f64,
    kind: VesselKind,
    dt: f64,
    file: &Path,
) -> Result<ResidualBase> {
    base_on(
        LosPolicy::for_env(autopilot(kind, tuning, file)?, dt),
        authority,
        file,
    )
}

/// The base acting by an autopilot already built (from the tuning `file`, named in
/// errors), with the authority `authority`.
///
/// # Errors
/// [`Error::Env`] for an authority out of range.
pub fn base_on(policy: LosPolicy, authority: f64, file: &Path) -> Result<ResidualBase> {
    ResidualBase::new(Box::new(policy), authority).map_err(|source| Error::Env {
        path: file.to_path_buf(),
        source: Box::new(source.into()),
    })
}

/// `env` with the base a finished run recorded (`residual.toml`) attached; unchanged
/// for an end-to-end run.
///
/// # Errors
/// An unreadable record, or an autopilot that cannot be built from it.
pub fn with_recorded_residual(env: PathFollowingEnv, run: &RunDir) -> Result<PathFollowingEnv> {
    let Some(rec) = run.recorded_residual()? else {
        return Ok(env);
    };
    let (kind, dt) = (env.config().vessel, env.config().dt);
    let file = run.path().join(RESIDUAL_FILE);
    Ok(env.with_residual_base(base_of(&rec.base, rec.authority, kind, dt, &file)?))
}

/// `env` with the base of `residual` attached (unchanged when `None`).
///
/// # Errors
/// As [`residual_base`].
pub fn with_residual(
    env: PathFollowingEnv,
    residual: Option<&ResidualConfig>,
) -> Result<PathFollowingEnv> {
    let Some(cfg) = residual else {
        return Ok(env);
    };
    let base = residual_base(cfg, env.config().vessel, env.config().dt)?;
    Ok(env.with_residual_base(base))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_store::ResidualRecord;
    use helmsman_env::{Env, EnvConfig};
    use std::path::PathBuf;

    /// With a zero correction the residual environment steers as the base autopilot
    /// does on its own; with the base's own action as the correction at authority 1 it
    /// commands twice the base (where unsaturated).
    #[test]
    fn the_residual_environment_applies_the_tuned_base_autopilot() {
        let cfg = ResidualConfig {
            authority: 1.0,
            ..ResidualConfig::default()
        };
        let plain = || PathFollowingEnv::new(EnvConfig::default()).expect("env");
        let mut env = with_residual(plain(), Some(&cfg)).expect("residual env");
        let mut alone = plain();
        let mut base = LosPolicy::for_env(
            autopilot(
                VesselKind::Mariner,
                &los_tuning(&cfg.los, VesselKind::Mariner).unwrap(),
                &cfg.los,
            )
            .unwrap(),
            1.0,
        );
        let (_, info) = env.reset(5).expect("reset");
        let (obs_alone, info_alone) = alone.reset(5).expect("reset");
        assert_eq!(info.pose, info_alone.pose);
        let u = base.act(&obs_alone, &info_alone)[0];
        let s = env.step(&[0.0]).expect("step");
        let want = u.clamp(-1.0, 1.0) * s.info.rudder_limit;
        assert_eq!(s.info.rudder_command, want);
        let s2 = env.step(&[0.0]).expect("step");
        let u2 = base.act(&s.observation, &s.info)[0];
        assert_eq!(
            s2.info.rudder_command,
            u2.clamp(-1.0, 1.0) * s2.info.rudder_limit
        );
        assert!(
            u != 0.0,
            "the spawn is off the path, so the base commands a rudder"
        );
        // At authority 1, a correction equal to the base's action doubles it.
        let mut env = with_residual(plain(), Some(&cfg)).expect("residual env");
        let (obs, info) = env.reset(5).expect("reset");
        base.reset();
        let u = base.act(&obs, &info)[0];
        let s = env.step(&[u]).expect("step");
        let want = (2.0 * u).clamp(-1.0, 1.0) * s.info.rudder_limit;
        assert!((s.info.rudder_command - want).abs() < 1e-15);
    }

    #[test]
    fn an_evaluated_run_acts_on_the_base_it_recorded() {
        let dir =
            std::env::temp_dir().join(format!("helmsman-residual-rec-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let run = RunDir::new(&dir);
        run.create().expect("run folder");
        let plain = || PathFollowingEnv::new(EnvConfig::default()).expect("env");
        // An end-to-end run: no base.
        let env = with_recorded_residual(plain(), &run).expect("no record");
        assert!(env.residual_base().is_none());
        let cfg = ResidualConfig {
            authority: 0.25,
            ..ResidualConfig::default()
        };
        let rec = ResidualRecord {
            authority: cfg.authority,
            base: los_tuning(&cfg.los, VesselKind::Mariner).expect("tuning"),
        };
        run.write_residual(&cfg.los, VesselKind::Mariner, &rec)
            .expect("write");
        let mut env = with_recorded_residual(plain(), &run).expect("recorded base");
        assert_eq!(env.residual_base().map(ResidualBase::authority), Some(0.25));
        // It steers as the residual environment of the config does.
        let mut want = with_residual(plain(), Some(&cfg)).expect("configured base");
        env.reset(9).expect("reset");
        want.reset(9).expect("reset");
        for a in [0.0, 0.7, -0.3] {
            let (s, w) = (
                env.step(&[a]).expect("step"),
                want.step(&[a]).expect("step"),
            );
            assert_eq!(s.info.rudder_command, w.info.rudder_command);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_unreadable_base_file_is_an_error_naming_it() {
        let cfg = ResidualConfig {
            los: PathBuf::from("configs/no-such-los.toml"),
            ..ResidualConfig::default()
        };
        let env = PathFollowingEnv::new(EnvConfig::default()).expect("env");
        let e = with_residual(env, Some(&cfg)).unwrap_err();
        assert!(
            crate::chain::describe(&e).contains("no-such-los.toml"),
            "{e}"
        );
    }
}
