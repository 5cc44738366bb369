//! Identification and closed-loop behaviour on the three MSS vessels (no current).

use crate::harness::{
    ClosedLoopOptions, Identification, autopilot, convergence, identify, simulate,
};
use helmsman_los::{
    GuidanceKind, HeadingAutopilot, HeadingSetpoint, IdentificationConfig, LosVesselConfig,
};
use helmsman_path::{PathTracker, WaypointPath};
use helmsman_vessel::{Container, Mariner, Tanker, VesselModel};
use std::sync::OnceLock;

/// Model, thesis K, thesis T, relative tolerance on K and T, bound on the settling time.
type Case = (Box<dyn VesselModel>, f64, f64, f64, f64);

/// Identified models of the three vessels (default settings), computed once per test run.
pub fn identified(name: &str) -> Identification {
    static CACHE: OnceLock<Vec<(String, Identification)>> = OnceLock::new();
    let all = CACHE.get_or_init(|| {
        vessels()
            .into_iter()
            .map(|(m, ..)| {
                let id = identify(m.as_ref(), &IdentificationConfig::default()).unwrap();
                (m.name().to_string(), id)
            })
            .collect()
    });
    all.iter().find(|(n, _)| n == name).unwrap().1.clone()
}

pub fn vessels() -> Vec<Case> {
    vec![
        (Box::new(Mariner::new()), 0.0846, 19.0006, 0.01, 400.0),
        (Box::new(Tanker::new()), -0.0676, 98.5742, 0.025, 800.0),
        (Box::new(Container::new()), 0.0826, 30.4942, 0.02, 400.0),
    ]
}

#[test]
fn identified_models_match_the_thesis() {
    for (m, k, t, tol, _) in vessels() {
        let id = identified(m.name());
        let f = id.fit;
        assert!(
            ((f.model.k - k) / k).abs() < tol && ((f.model.t - t) / t).abs() < tol,
            "{}: K = {}, T = {} vs thesis {k}, {t}",
            m.name(),
            f.model.k,
            f.model.t
        );
        // The first-order model explains the response to a few per cent.
        assert!(f.relative_residual < 0.05, "{}: {f:?}", m.name());
        assert_eq!(id.response.time.len(), 50_001);
    }
}

/// Starting 500 m to starboard of a northbound line, heading north, with the default
/// tuning, |y_e| drops below 10 m before the stated bound and stays there.
#[test]
fn converges_to_a_straight_line() {
    for (m, _, _, _, bound) in vessels() {
        let mut cfg = LosVesselConfig::for_vessel(m.name()).unwrap();
        // The default config identifies K, T itself; reuse the identical cached fit.
        assert_eq!(cfg.identification, IdentificationConfig::default());
        cfg.nomoto = Some(identified(m.name()).fit.model);
        let mut ap = autopilot(m.as_ref(), &cfg).unwrap();
        let mut x = m.cruise_state();
        let nu = m.velocity(&x);
        let mut pose = m.pose(&x);
        (pose.north, pose.east, pose.psi) = (0.0, 500.0, 0.0);
        m.set_pose_velocity(&mut x, pose, nu);
        let path = WaypointPath::new(vec![[-1000.0, 0.0], [100_000.0, 0.0]]).unwrap();
        let mut tracker = PathTracker::waypoint(path, None).unwrap();
        let opts = ClosedLoopOptions {
            duration: 2.0 * bound + 600.0,
            ..Default::default()
        };
        let run = simulate(m.as_ref(), &x, &mut tracker, &mut ap, &opts).unwrap();
        let c = convergence(&run, 10.0).unwrap();
        assert_eq!(c.initial, 500.0);
        let settled = c.settled.unwrap_or(f64::INFINITY);
        assert!(settled <= bound, "{}: {c:?}", m.name());
        assert!(
            c.max_after_settled < 10.0 && c.final_abs < 2.0,
            "{}: {c:?}",
            m.name()
        );
        // The rudder command never exceeds the vessel's limit, and reaches it (the
        // 500 m offset is a large-error manoeuvre).
        let lim = m.rudder_limit();
        assert!(run.iter().all(|s| s.rudder_command.abs() <= lim));
        assert!(run.iter().any(|s| s.rudder_command.abs() == lim));
    }
}

/// The autopilot designed on each identified Nomoto model gives eq. 3.5's critically
/// damped heading error on that model: ψ̃(t) = (ψ̃₀ + (r̃₀ + λψ̃₀) t) e^{−λt}.
#[test]
fn autopilot_on_identified_model_is_critically_damped() {
    for (m, ..) in vessels() {
        let cfg = LosVesselConfig::for_vessel(m.name()).unwrap();
        assert_eq!(cfg.identification, IdentificationConfig::default());
        let model = identified(m.name()).fit.model;
        let lambda = cfg.lambda;
        let ap = HeadingAutopilot::new(model, lambda, f64::INFINITY).unwrap();
        let sp = HeadingSetpoint {
            psi: 10f64.to_radians(),
            ..Default::default()
        };
        let (mut psi, mut r) = (0.0_f64, 0.0_f64);
        let e0 = psi - sp.psi;
        let dt = 0.01;
        let f = |psi: f64, r: f64| {
            (
                r,
                model.yaw_acceleration(r, ap.command(psi, r, &sp).unwrap()),
            )
        };
        for i in 1..=(10.0 / lambda / dt) as usize {
            let (a1, b1) = f(psi, r);
            let (a2, b2) = f(psi + 0.5 * dt * a1, r + 0.5 * dt * b1);
            let (a3, b3) = f(psi + 0.5 * dt * a2, r + 0.5 * dt * b2);
            let (a4, b4) = f(psi + dt * a3, r + dt * b3);
            psi += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            r += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            let t = i as f64 * dt;
            let exact = (e0 + lambda * e0 * t) * (-lambda * t).exp();
            assert!(
                (psi - sp.psi - exact).abs() < 1e-9,
                "{} at t = {t}: {} vs {exact}",
                m.name(),
                psi - sp.psi
            );
        }
    }
}

/// Without a fixed model, `from_config` identifies K and T with the config's settings.
#[test]
fn from_config_identifies_with_its_settings() {
    let ship = Mariner::new();
    let mut cfg = LosVesselConfig::mariner();
    cfg.identification.duration = 300.0;
    let ap = autopilot(&ship, &cfg).unwrap();
    let direct = identify(&ship, &cfg.identification).unwrap().fit.model;
    assert_eq!(ap.autopilot().nomoto(), direct);
    // A 300 s window gives a visibly different fit from the 5000 s default.
    assert!((direct.t - identified("mariner").fit.model.t).abs() > 1.0);
    assert_eq!(ap.autopilot().rudder_limit(), ship.rudder_limit());
    assert!((ap.guidance().lookahead() - 2.5 * ship.length()).abs() < 1e-9);
}

/// On the thesis's curved path (Table 3 spline, projection tracking), starting on the
/// path with its heading, the Mariner and the Container ship stay within 15 m of it
/// after the first 600 s under LOS, thanks to the r_d = γ̇_p feed-forward; so do ILOS
/// and ALOS within 20 m with the measured sideslip subtracted, within 60 m without.
#[test]
fn follows_the_curved_benchmark_path() {
    follow_table3(GuidanceKind::Los, false, 15.0);
    for kind in [GuidanceKind::Ilos, GuidanceKind::Alos] {
        // MSS's laws leave the sideslip of the turns to their state; subtracting the
        // measured β as LOS does leaves it only the rest.
        follow_table3(kind, false, 60.0);
        follow_table3(kind, true, 20.0);
    }
}

/// As above for one guidance law (ILOS and ALOS in the path-tangential frame of the
/// projection, with the same r_d = γ̇_p feed-forward).
fn follow_table3(kind: GuidanceKind, compensate_sideslip: bool, bound: f64) {
    use helmsman_path::{Path, ProjectionOptions, SplinePath};
    for m in [
        Box::new(Mariner::new()) as Box<dyn VesselModel>,
        Box::new(Container::new()),
    ] {
        let path = SplinePath::thesis_table3(1.0).unwrap();
        let start = path.eval(path.range().0);
        let mut cfg = LosVesselConfig::for_vessel(m.name()).unwrap();
        cfg.nomoto = Some(identified(m.name()).fit.model);
        cfg.guidance = kind;
        cfg.compensate_sideslip = compensate_sideslip;
        let mut ap = autopilot(m.as_ref(), &cfg).unwrap();
        let mut x = m.cruise_state();
        let nu = m.velocity(&x);
        let mut pose = m.pose(&x);
        (pose.north, pose.east, pose.psi) = (start.position[0], start.position[1], start.gamma_p());
        m.set_pose_velocity(&mut x, pose, nu);
        let mut tracker = PathTracker::projection(path, ProjectionOptions::default()).unwrap();
        let opts = ClosedLoopOptions {
            duration: 4000.0,
            ..Default::default()
        };
        let run = simulate(m.as_ref(), &x, &mut tracker, &mut ap, &opts).unwrap();
        let end = run.last().unwrap().t;
        assert!(
            end < 3500.0,
            "{}: did not reach the end ({end} s)",
            m.name()
        );
        let worst = run
            .iter()
            .filter(|s| s.t > 600.0)
            .map(|s| s.y_e.abs())
            .fold(0.0, f64::max);
        let mean = run.iter().map(|s| s.y_e.abs()).sum::<f64>() / run.len() as f64;
        eprintln!(
            "Table 3, {} {kind:?}, compensate_sideslip = {compensate_sideslip}: mean |y_e| {mean:.1} m, max after 600 s {worst:.1} m",
            m.name()
        );
        assert!(worst < bound, "{} {kind:?}: max |y_e| {worst} m", m.name());
    }
}
