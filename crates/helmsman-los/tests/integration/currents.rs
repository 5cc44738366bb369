//! A constant 0.9 m/s current across a straight line: ILOS and ALOS drive the
//! cross-track error below 1 m on all three vessels; LOS without sideslip compensation
//! keeps the offset Δ·tan β_c its steady state implies, and the thesis's LOS (measured
//! sideslip β subtracted) what its PD autopilot's trim leaves.

use crate::harness::{ClosedLoopOptions, ClosedLoopSample, autopilot, simulate};
use crate::vessels::{identified, vessels};
use helmsman_los::{GuidanceKind, LosVesselConfig};
use helmsman_path::{PathTracker, WaypointPath};
use helmsman_vessel::{Current, VesselModel};

/// Runs `model` from the line, heading along it, in a 0.9 m/s current flowing east
/// across the northbound line, 1 s control interval (the environment's), 10 RK4 substeps.
fn run(
    model: &dyn VesselModel,
    cfg: &LosVesselConfig,
    sideslip: bool,
    duration: f64,
) -> Vec<ClosedLoopSample> {
    let mut cfg = *cfg;
    cfg.nomoto = Some(identified(model.name()).fit.model);
    let mut ap = autopilot(model, &cfg).unwrap();
    let mut x = model.cruise_state();
    let nu = model.velocity(&x);
    let mut pose = model.pose(&x);
    (pose.north, pose.east, pose.psi) = (0.0, 0.0, 0.0);
    model.set_pose_velocity(&mut x, pose, nu);
    let path = WaypointPath::new(vec![[-1000.0, 0.0], [200_000.0, 0.0]]).unwrap();
    let mut tracker = PathTracker::waypoint(path, None).unwrap();
    let opts = ClosedLoopOptions {
        dt: 1.0,
        substeps: 10,
        duration,
        current: Current::from_degrees(0.9, 90.0),
        measured_sideslip: sideslip,
        memoryless_command: false,
    };
    simulate(model, &x, &mut tracker, &mut ap, &opts).unwrap()
}

/// Largest |y_e| over the last `tail` seconds.
fn tail_max(run: &[ClosedLoopSample], tail: f64) -> f64 {
    let end = run.last().unwrap().t;
    run.iter()
        .filter(|s| s.t >= end - tail)
        .map(|s| s.y_e.abs())
        .fold(0.0, f64::max)
}

#[test]
fn ilos_and_alos_remove_the_current_offset() {
    for (m, ..) in vessels() {
        let base = LosVesselConfig::for_vessel(m.name()).unwrap();
        let duration = if m.name() == "tanker" { 8000.0 } else { 4000.0 };
        // Gains that damp the linearised cross-track loop critically at cruise speed
        // (docs/guidance.md): κ = U/4, γ = U/(4Δ²).
        let u = m.speed(&m.cruise_state());
        let lookahead = base.lookahead_lpp * m.length();
        for kind in [GuidanceKind::Ilos, GuidanceKind::Alos] {
            let cfg = LosVesselConfig {
                guidance: kind,
                kappa: u / 4.0,
                adaptation_gain: u / (4.0 * lookahead * lookahead),
                ..base
            };
            let r = run(m.as_ref(), &cfg, true, duration);
            let worst = tail_max(&r, 1000.0);
            eprintln!(
                "{} {kind:?}: max |y_e| over the last 1000 s {worst:.3} m",
                m.name()
            );
            assert!(worst < 1.0, "{} {kind:?}: {worst} m", m.name());
        }
    }
}

#[test]
fn plain_los_keeps_an_offset() {
    for (m, ..) in vessels() {
        let cfg = LosVesselConfig::for_vessel(m.name()).unwrap();
        let duration = if m.name() == "tanker" { 8000.0 } else { 4000.0 };
        let lookahead = cfg.lookahead_lpp * m.length();
        // Without sideslip compensation: steady ψ = −atan(y_e/Δ) and course χ = ψ + β_c
        // along the line, so y_e = Δ tan β_c with the crab angle β_c = χ − ψ measured at
        // the end of the run.
        let r = run(m.as_ref(), &cfg, false, duration);
        let last = r.last().unwrap();
        let crab = -last.psi; // χ = 0 on the northbound line in steady state
        let expect = lookahead * crab.tan();
        eprintln!(
            "{} LOS without β: steady y_e {:.1} m (Δ tan β_c = {expect:.1} m, β_c = {:.2}°)",
            m.name(),
            last.y_e,
            crab.to_degrees()
        );
        assert!(last.y_e.abs() > 20.0, "{}: {}", m.name(), last.y_e);
        assert!(
            (last.y_e - expect).abs() < 0.05 * expect.abs() + 1.0,
            "{}: {} vs {expect}",
            m.name(),
            last.y_e
        );
        // The thesis's LOS subtracts the measured β: what is left is the PD's trim error.
        let r = run(m.as_ref(), &cfg, true, duration);
        eprintln!(
            "{} LOS with measured β: steady |y_e| {:.2} m",
            m.name(),
            r.last().unwrap().y_e.abs()
        );
    }
}
