//! The cascade: guidance law, then heading autopilot (path errors in, rudder out).

use crate::autopilot::{AutopilotState, HeadingAutopilot};
use crate::config::LosVesselConfig;
use crate::error::{LosError, positive};
use crate::guidance::{
    AlosGuidance, Guidance, GuidanceKind, GuidanceState, IlosGuidance, LosGuidance, LosSetpoint,
    PathErrors,
};
use crate::nomoto::NomotoModel;
use crate::reference::{HeadingReference, ReferenceState};

/// Inputs of the LOS autopilot: the vessel's heading, yaw rate and sideslip, and the
/// path-frame errors at its projection on the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosInput {
    /// Heading ψ, radians.
    pub psi: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Sideslip β = atan2(v, u) of the ground-relative velocity, radians (used by plain
    /// LOS only).
    pub beta: f64,
    /// Path-frame quantities (y_e, ẏ_e, γ_p, γ̇_p).
    pub path: PathErrors,
}

/// The rudder command with the intermediate guidance quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosOutput {
    /// Rudder command δ_c, radians, within the vessel's limits.
    pub rudder: f64,
    /// The guidance setpoint (χ_d, ψ_d, r_d) it was computed from.
    pub setpoint: LosSetpoint,
}

/// What the cascade needs to know of a vessel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselParams {
    /// Length between perpendiculars L_pp, m (> 0).
    pub length: f64,
    /// Rudder angle limit δ_max, rad (> 0).
    pub rudder_limit: f64,
    /// Rudder rate limit δ̇_max, rad/s (> 0; infinite for none).
    pub rudder_rate_limit: f64,
}

/// The state of a cascade, as [`LosAutopilot::state`] reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CascadeState {
    /// The guidance law's state (ILOS integral, ALOS crab estimate).
    pub guidance: GuidanceState,
    /// The autopilot's state (heading integral, last command).
    pub autopilot: AutopilotState,
    /// The heading reference's (ψ_r, r_r), `None` before the first step or without one.
    pub reference: ReferenceState,
}

/// A guidance law ([`Guidance`]: LOS, ILOS or ALOS) cascaded with the heading
/// autopilot: path errors in, rudder out.
///
/// [`LosAutopilot::command`] is a pure function of its input and the current state:
/// with plain LOS and the PD autopilot it is the thesis's memoryless law. Call
/// [`LosAutopilot::step`] once per control interval instead to advance the states (ILOS
/// integral, ALOS estimate, autopilot integrator) and to respect the rudder's rate
/// limit; [`LosAutopilot::reset`] clears them between episodes. For plain LOS with the
/// PD autopilot and no rate limit, `step` returns exactly what `command` returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LosAutopilot {
    guidance: Guidance,
    reference: Option<HeadingReference>,
    autopilot: HeadingAutopilot,
    state: AutopilotState,
    reference_state: ReferenceState,
}

impl LosAutopilot {
    /// Combines a guidance law and a heading autopilot.
    #[must_use]
    pub fn new(guidance: impl Into<Guidance>, autopilot: HeadingAutopilot) -> Self {
        Self {
            guidance: guidance.into(),
            reference: None,
            autopilot,
            state: AutopilotState::default(),
            reference_state: None,
        }
    }

    /// Puts a heading reference between the guidance and the autopilot.
    #[must_use]
    pub fn with_reference(mut self, reference: HeadingReference) -> Self {
        self.reference = Some(reference);
        self
    }

    /// The heading reference, if any.
    #[must_use]
    pub fn reference(&self) -> Option<&HeadingReference> {
        self.reference.as_ref()
    }

    /// Builds the cascade of a per-vessel configuration for a vessel with Nomoto model
    /// `nomoto` (use `config.nomoto` when it is set, else identify one with
    /// `config.identification`): Δ = `lookahead_lpp`·L_pp, the law of
    /// `config.guidance`, the vessel's rudder angle and rate limits.
    pub fn from_config(
        config: &LosVesselConfig,
        nomoto: NomotoModel,
        vessel: &VesselParams,
    ) -> Result<Self, LosError> {
        config.validate()?;
        positive("vessel length", vessel.length, "finite and > 0 m")?;
        let lambda = config.effective_lambda(nomoto, vessel.rudder_limit);
        let autopilot = HeadingAutopilot::new(nomoto, lambda, vessel.rudder_limit)?
            .with_rate_limit(vessel.rudder_rate_limit)?
            .with_integral(config.integral);
        let d = config.lookahead_lpp * vessel.length;
        let ff = config.feedforward;
        let guidance = match config.guidance {
            GuidanceKind::Los => Guidance::from(LosGuidance::new(d, ff)?),
            GuidanceKind::Ilos => IlosGuidance::new(d, config.kappa, ff)?
                .with_sideslip(config.compensate_sideslip)
                .into(),
            GuidanceKind::Alos => {
                AlosGuidance::new(d, config.adaptation_gain, config.crab_limit, ff)?
                    .with_sideslip(config.compensate_sideslip)
                    .into()
            }
        };
        let mut out = Self::new(guidance, autopilot);
        if config.reference {
            out = out.with_reference(HeadingReference::for_actuator(
                nomoto,
                vessel.rudder_limit,
                lambda,
                config.reference_rate_share,
                config.reference_accel_share,
            )?);
        }
        Ok(out)
    }

    /// The guidance law.
    #[must_use]
    pub fn guidance(&self) -> &Guidance {
        &self.guidance
    }

    /// The heading autopilot.
    #[must_use]
    pub fn autopilot(&self) -> &HeadingAutopilot {
        &self.autopilot
    }

    /// Rudder command and setpoint for the current input, from (not advancing) the
    /// current states; clamped to the angle limit only. With a heading reference the
    /// reference's current output is used, its acceleration taken over a 1 s interval.
    pub fn command(&self, input: &LosInput) -> Result<LosOutput, LosError> {
        let setpoint = self.guidance.setpoint(&input.path, input.beta)?;
        let mut st = self.reference_state;
        let heading = self.heading(&mut st, &setpoint, input, 1.0)?;
        let u = self.autopilot.command_with_integral_unsaturated(
            input.psi,
            input.r,
            &heading,
            self.state.integral,
        )?;
        let lim = self.autopilot.rudder_limit();
        Ok(LosOutput {
            rudder: u.clamp(-lim, lim),
            setpoint,
        })
    }

    /// Rudder command for a control interval of `dt` seconds (> 0) starting now:
    /// advances the guidance state and the autopilot's integrator, and keeps the
    /// command within what the rudder reaches in `dt` from the previous one.
    pub fn step(&mut self, input: &LosInput, dt: f64) -> Result<LosOutput, LosError> {
        positive("control interval", dt, "> 0 s")?;
        // Check everything before any state moves.
        self.command(input)?;
        let setpoint = self.guidance.step(&input.path, input.beta, dt)?;
        let mut st = self.reference_state;
        let heading = self.heading(&mut st, &setpoint, input, dt)?;
        self.reference_state = st;
        let rudder = self
            .autopilot
            .step(&mut self.state, input.psi, input.r, &heading, dt)?;
        Ok(LosOutput { rudder, setpoint })
    }

    /// The autopilot's setpoint: the guidance's, or the reference's for it (advancing
    /// `st` by `dt`).
    fn heading(
        &self,
        st: &mut ReferenceState,
        setpoint: &LosSetpoint,
        input: &LosInput,
        dt: f64,
    ) -> Result<crate::HeadingSetpoint, LosError> {
        match &self.reference {
            None => Ok(setpoint.heading()),
            Some(r) => r.step(st, setpoint.psi_d, setpoint.r_d, input.psi, input.r, dt),
        }
    }

    /// Clears every state (start of an episode); the rate limit's reference becomes a
    /// centred rudder.
    pub fn reset(&mut self) {
        self.reset_at(0.0);
    }

    /// Clears every state, taking `rudder` (rad) as the previous command.
    pub fn reset_at(&mut self, rudder: f64) {
        self.guidance.reset();
        self.reference_state = None;
        self.state = AutopilotState {
            integral: 0.0,
            last_command: rudder,
        };
    }

    /// Integrator state of the heading autopilot z = ∫ψ̃ dt, rad·s (0 without integral
    /// action).
    #[must_use]
    pub fn integral_state(&self) -> f64 {
        self.state.integral
    }

    /// Whether the cascade keeps no state that [`LosAutopilot::step`] would advance
    /// (plain LOS, PD, no heading reference): then [`LosAutopilot::command`] alone is the
    /// whole law, apart from the rate limit that `step` also respects.
    #[must_use]
    pub fn is_memoryless(&self) -> bool {
        self.guidance.kind() == GuidanceKind::Los
            && !self.autopilot.has_integral()
            && self.reference.is_none()
    }

    /// Every state of the cascade.
    #[must_use]
    pub fn state(&self) -> CascadeState {
        CascadeState {
            guidance: self.guidance.state(),
            autopilot: self.state,
            reference: self.reference_state,
        }
    }

    /// Rudder command δ_c only, radians ([`LosAutopilot::command`]).
    pub fn rudder(&self, input: &LosInput) -> Result<f64, LosError> {
        Ok(self.command(input)?.rudder)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::YawRateFeedforward;

    fn input(psi: f64, y_e: f64) -> LosInput {
        LosInput {
            psi,
            path: PathErrors {
                y_e,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn pd_los_step_matches_command() {
        let m = NomotoModel::new(0.08, 20.0).unwrap();
        let g = LosGuidance::thesis(100.0).unwrap();
        let mut pd = LosAutopilot::new(g, HeadingAutopilot::new(m, 0.1, 0.6).unwrap());
        let a = pd.command(&input(0.01, 5.0)).unwrap();
        let b = pd.step(&input(0.01, 5.0), 0.5).unwrap();
        assert_eq!(a, b);
        assert_eq!(
            pd.state(),
            CascadeState {
                autopilot: AutopilotState {
                    integral: 0.0,
                    last_command: a.rudder
                },
                ..Default::default()
            }
        );
    }

    #[test]
    fn pid_integrates_and_resets() {
        let m = NomotoModel::new(0.08, 20.0).unwrap();
        let g = LosGuidance::thesis(100.0).unwrap();
        let ap = HeadingAutopilot::new(m, 0.1, 0.6)
            .unwrap()
            .with_integral(true);
        let mut pid = LosAutopilot::new(g, ap);
        pid.step(&input(0.01, 0.0), 0.5).unwrap();
        assert!((pid.integral_state() - 0.005).abs() < 1e-15);
        // The next command includes −(T/K) K_i z, K_i = λ³/10.
        let with_z = pid.command(&input(0.01, 0.0)).unwrap().rudder;
        let expect = 20.0 / 0.08 * (-0.01 * 0.01 - 1e-4 * 0.005);
        assert!((with_z - expect).abs() < 1e-12, "{with_z} vs {expect}");
        // Saturated in the direction the integrator would push: frozen.
        pid.step(&input(0.5, 0.0), 0.5).unwrap();
        assert!((pid.integral_state() - 0.005).abs() < 1e-15);
        pid.reset();
        assert_eq!(pid.state(), CascadeState::default());
        assert!(pid.step(&input(0.0, 0.0), 0.0).is_err());
        assert!(pid.step(&input(f64::NAN, 0.0), 0.1).is_err());
    }

    /// A failed step leaves every state where it was.
    #[test]
    fn failed_step_changes_nothing() {
        let m = NomotoModel::new(0.08, 20.0).unwrap();
        let g = IlosGuidance::new(100.0, 0.5, YawRateFeedforward::PathRate).unwrap();
        let mut ap = LosAutopilot::new(g, HeadingAutopilot::new(m, 0.1, 0.6).unwrap());
        ap.step(&input(0.0, 20.0), 1.0).unwrap();
        let before = ap.state();
        assert!(before.guidance.integral > 0.0);
        assert!(ap.step(&input(f64::INFINITY, 20.0), 1.0).is_err());
        assert_eq!(ap.state(), before);
    }

    #[test]
    fn from_config_builds_the_named_law() {
        let m = NomotoModel::new(-0.07, 100.0).unwrap();
        let v = VesselParams {
            length: 300.0,
            rudder_limit: 0.17,
            rudder_rate_limit: 0.04,
        };
        let mut c = LosVesselConfig::tanker();
        for (kind, want) in [
            (GuidanceKind::Los, GuidanceKind::Los),
            (GuidanceKind::Ilos, GuidanceKind::Ilos),
            (GuidanceKind::Alos, GuidanceKind::Alos),
        ] {
            c.guidance = kind;
            let ap = LosAutopilot::from_config(&c, m, &v).unwrap();
            assert_eq!(ap.guidance().kind(), want);
            assert!((ap.guidance().lookahead() - 6.0 * 300.0).abs() < 1e-9);
            assert_eq!(ap.autopilot().rate_limit(), 0.04);
        }
        let bad = VesselParams { length: 0.0, ..v };
        assert!(LosAutopilot::from_config(&c, m, &bad).is_err());
    }
}
