//! The classical baselines: the LOS autopilot adapted to the environment's [`Policy`]
//! trait, and its tunings (`configs/los.toml` and files in its layout). The searches over
//! those tunings are [`crate::tuning`]'s.
//!
//! ```no_run
//! use helmsman_experiments::baselines::{LosPolicy, los_autopilot};
//! let policy = LosPolicy::new(los_autopilot(helmsman_env::VesselKind::Mariner)?);
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

pub mod identification;
pub mod residual;

use helmsman_env::{Policy, StepInfo, VesselKind, vessel_model};
use helmsman_frames::wrap_to_pi;
use helmsman_los::{LosAutopilot, LosConfig, LosInput, LosVesselConfig, PathErrors};
use std::path::Path;

use crate::error::{Error, Result};
use crate::workspace::{LOS_CONFIG, resolve};

/// The LOS autopilot acting through the environment's side information: it reads the
/// true path-frame errors (never the SSEC-shifted observation) and returns the rudder
/// command normalised by the vessel's rudder limit.
///
/// Built with [`LosPolicy::new`] it is the memoryless law of the thesis (no state, no
/// rate limit). [`LosPolicy::for_env`] advances the cascade once per control interval
/// where it has states (ILOS integral, ALOS crab estimate, autopilot integrator), as
/// [`LosAutopilot::step`] does, and clears them at every episode start.
#[derive(Debug, Clone)]
pub struct LosPolicy {
    los: LosAutopilot,
    /// Control interval when the cascade is stepped, s.
    dt: Option<f64>,
}

impl LosPolicy {
    /// Wraps an autopilot, used without state ([`LosAutopilot::rudder`]).
    #[must_use]
    pub fn new(los: LosAutopilot) -> Self {
        Self { los, dt: None }
    }

    /// Wraps an autopilot for an environment of control interval `dt` (s): stepped every
    /// interval when it has states (ILOS, ALOS, an integrating autopilot or a heading
    /// reference), else as
    /// [`LosPolicy::new`], so plain LOS keeps the thesis's memoryless law.
    #[must_use]
    pub fn for_env(los: LosAutopilot, dt: f64) -> Self {
        let stateful = !los.is_memoryless();
        Self {
            los,
            dt: stateful.then_some(dt),
        }
    }

    /// The wrapped autopilot, with its current states.
    #[must_use]
    pub fn autopilot(&self) -> &LosAutopilot {
        &self.los
    }
}

impl Policy<StepInfo> for LosPolicy {
    fn act(&mut self, _observation: &[f64], info: &StepInfo) -> Vec<f64> {
        let input = LosInput {
            psi: info.pose.psi,
            r: info.velocity.r,
            beta: wrap_to_pi(info.course - info.pose.psi),
            path: PathErrors::from(&info.path),
        };
        let rudder = match self.dt {
            Some(dt) => self.los.step(&input, dt).map(|o| o.rudder),
            None => self.los.rudder(&input),
        };
        // A failure (non-finite state) yields NaN, which the environment rejects loudly.
        vec![rudder.unwrap_or(f64::NAN) / info.rudder_limit]
    }

    fn reset(&mut self) {
        self.los.reset();
    }
}

/// Every vessel's LOS tuning in the file `file` (layout of `configs/los.toml`).
///
/// # Errors
/// [`Error::Los`] for an unreadable or invalid file.
pub fn los_config(file: &Path) -> Result<LosConfig> {
    LosConfig::load(&resolve(file)).map_err(|source| Error::Los {
        vessel: "fleet",
        file: file.to_path_buf(),
        source: Box::new(source),
    })
}

/// The LOS tuning of a vessel in the file `file`.
///
/// # Errors
/// [`Error::Los`] for an unreadable or invalid file.
pub fn los_tuning(file: &Path, kind: VesselKind) -> Result<LosVesselConfig> {
    Ok(vessel_tuning(&los_config(file)?, kind))
}

/// A vessel's table of a LOS config.
#[must_use]
pub fn vessel_tuning(cfg: &LosConfig, kind: VesselKind) -> LosVesselConfig {
    match kind {
        VesselKind::Mariner => cfg.mariner,
        VesselKind::Tanker => cfg.tanker,
        VesselKind::Container => cfg.container,
    }
}

/// The LOS autopilot of a vessel with the tuning `tuning` (its Nomoto model identified
/// on the vessel when the tuning does not give one); `file` names the tuning's source in
/// errors.
///
/// # Errors
/// [`Error::Baseline`] when the autopilot cannot be built.
pub fn autopilot(kind: VesselKind, tuning: &LosVesselConfig, file: &Path) -> Result<LosAutopilot> {
    identification::los_autopilot(vessel_model(kind).as_ref(), tuning).map_err(|source| {
        Error::Baseline {
            vessel: kind.name(),
            file: file.to_path_buf(),
            source: Box::new(source),
        }
    })
}

/// The LOS autopilot of a vessel, tuned by `configs/los.toml`.
///
/// # Errors
/// [`Error::Los`].
pub fn los_autopilot(kind: VesselKind) -> Result<LosAutopilot> {
    los_autopilot_from(Path::new(LOS_CONFIG), kind)
}

/// The LOS autopilot of a vessel, tuned by the file `file` (layout of `configs/los.toml`).
///
/// # Errors
/// [`Error::Los`].
pub fn los_autopilot_from(file: &Path, kind: VesselKind) -> Result<LosAutopilot> {
    autopilot(kind, &los_tuning(file, kind)?, file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use helmsman_env::{Env, EnvConfig, PathFollowingEnv};

    #[test]
    fn los_policy_steers_towards_the_path() {
        let mut env = PathFollowingEnv::new(EnvConfig::default()).expect("env");
        let (obs, info) = env
            .reset_with(
                0,
                &helmsman_env::EpisodeOptions {
                    start: Some(helmsman_vessel::Pose {
                        north: 0.0,
                        east: 200.0,
                        psi: 0.0,
                    }),
                    ..Default::default()
                },
            )
            .expect("reset");
        // 200 m to starboard of a northbound line, heading along it: within two
        // minutes the LOS autopilot must have reduced the cross-track error.
        let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
        assert!(obs.len() == 6 && (info.path.eps[1] - 200.0).abs() < 1e-9);
        let mut info = info;
        for _ in 0..120 {
            let a = los.act(&[], &info);
            assert!(a.len() == 1 && a[0].abs() <= 1.0);
            info = env.step(&a).expect("step").info;
        }
        assert!(info.path.eps[1] < 150.0, "y_e = {}", info.path.eps[1]);
    }

    #[test]
    fn ilos_policy_integrates_once_per_step_and_restarts_clean() {
        // 200 m to starboard: ILOS's integral y_int must move from 0 while the vessel
        // runs, and `reset` (every evaluation's start) must clear it. Plain LOS stays
        // memoryless under `for_env`.
        let mut tuning = los_tuning(Path::new(LOS_CONFIG), VesselKind::Mariner).expect("tuning");
        let plain = autopilot(VesselKind::Mariner, &tuning, Path::new("test")).expect("los");
        assert!(LosPolicy::for_env(plain, 1.0).dt.is_none());
        tuning.guidance = helmsman_los::GuidanceKind::Ilos;
        let ap = autopilot(VesselKind::Mariner, &tuning, Path::new("test")).expect("ilos");
        let mut pol = LosPolicy::for_env(ap, 1.0);
        let mut env = PathFollowingEnv::new(EnvConfig::default()).expect("env");
        let start = helmsman_vessel::Pose {
            north: 0.0,
            east: 200.0,
            psi: 0.0,
        };
        let opts = helmsman_env::EpisodeOptions {
            start: Some(start),
            ..Default::default()
        };
        let (_, mut info) = env.reset_with(0, &opts).expect("reset");
        for _ in 0..30 {
            let a = pol.act(&[], &info);
            info = env.step(&a).expect("step").info;
        }
        let y_int = pol.autopilot().guidance().state().integral;
        assert!(y_int.abs() > 1.0, "y_int = {y_int}");
        pol.reset();
        assert_eq!(pol.autopilot().guidance().state().integral, 0.0);
    }
}
