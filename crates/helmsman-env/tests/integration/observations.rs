//! Every observation component against an independent computation from (η, ν, path).

use helmsman_env::{
    EnvConfig, EpisodeOptions, ObservationConfig, ObservationLayout, PathConfig, PathFollowingEnv,
    VesselKind, vessel_model,
};
use helmsman_path::{Path, SplinePath};
use helmsman_vessel::{BodyVelocity, Current, Pose};
use proptest::prelude::*;
use std::f64::consts::PI;

const KINDS: [VesselKind; 3] = [
    VesselKind::Mariner,
    VesselKind::Tanker,
    VesselKind::Container,
];

fn ang(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

fn close(what: &str, got: f64, want: f64, tol: f64) -> Result<(), TestCaseError> {
    let err = (got - want).abs();
    prop_assert!(
        err <= tol * (1.0 + want.abs()),
        "{what}: got {got}, want {want} (err {err})"
    );
    Ok(())
}

fn close_angle(what: &str, got: f64, want: f64, tol: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        got > -PI - 1e-12 && got <= PI + 1e-12,
        "{what} = {got} not wrapped"
    );
    close(what, ang(got - want), 0.0, tol)
}

/// Ground velocity, ground acceleration (from the model's raw ν̇ = ẋ[0..3]) of a state.
struct Truth {
    p_dot: [f64; 2],
    chi: f64,
    chi_dot: f64,
}

fn truth(kind: VesselKind, pose: Pose, nu: BodyVelocity) -> Truth {
    let m = vessel_model(kind);
    let mut x = m.cruise_state();
    m.set_pose_velocity(&mut x, pose, nu);
    let mut dx = vec![0.0; x.len()];
    m.derivatives(&x, &m.cruise_input(), &Current::NONE, &mut dx)
        .unwrap();
    let (u_dot, v_dot) = (dx[0], dx[1]);
    let (s, c) = pose.psi.sin_cos();
    let xd = nu.u * c - nu.v * s;
    let yd = nu.u * s + nu.v * c;
    // d/dt (R(ψ) [u, v]) = R(ψ) [u̇ − v r, v̇ + u r]
    let (a, b) = (u_dot - nu.v * nu.r, v_dot + nu.u * nu.r);
    let xdd = a * c - b * s;
    let ydd = a * s + b * c;
    Truth {
        p_dot: [xd, yd],
        chi: yd.atan2(xd),
        chi_dot: (xd * ydd - yd * xdd) / (xd * xd + yd * yd),
    }
}

fn env_for(kind: VesselKind, path: PathConfig, layout: ObservationLayout) -> PathFollowingEnv {
    let cfg = EnvConfig {
        vessel: kind,
        path,
        observation: ObservationConfig {
            layout,
            ..ObservationConfig::default()
        },
        ..EnvConfig::default()
    };
    PathFollowingEnv::with_model(cfg, vessel_model(kind)).unwrap()
}

/// (vessel index, heading ψ, absolute body velocity ν).
fn state() -> impl Strategy<Value = (usize, f64, BodyVelocity)> {
    (
        0usize..3,
        -PI..PI,
        (2.0f64..9.0, -0.8f64..0.8, -0.02f64..0.02),
    )
        .prop_map(|(k, psi, (u, v, r))| (k, psi, BodyVelocity { u, v, r }))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn straight_layouts_match_independent_formulas(
        (k, psi, nu) in state(),
        gamma in -PI..PI,
        s in 500.0f64..20_000.0,
        d in -900.0f64..900.0,
        origin in (-5000.0f64..5000.0, -5000.0f64..5000.0),
    ) {
        let kind = KINDS[k];
        let (sg, cg) = gamma.sin_cos();
        let p0 = [origin.0, origin.1];
        let path = PathConfig {
            waypoints: vec![p0, [p0[0] + 30_000.0 * cg, p0[1] + 30_000.0 * sg]],
            ..PathConfig::default()
        };
        let pose = Pose {
            north: p0[0] + s * cg - d * sg,
            east: p0[1] + s * sg + d * cg,
            psi,
        };
        let t = truth(kind, pose, nu);
        let y_e = -(pose.north - p0[0]) * sg + (pose.east - p0[1]) * cg;
        let y_e_dot = -t.p_dot[0] * sg + t.p_dot[1] * cg;
        let options = EpisodeOptions { start: Some(pose), velocity: Some(nu), ..EpisodeOptions::default() };

        let mut env = env_for(kind, path.clone(), ObservationLayout::StraightMinimal);
        let (o, _) = env.reset_with(0, &options).unwrap();
        prop_assert_eq!(o.len(), 6);
        close("y_e", o[0], y_e, 1e-9)?;
        prop_assert!((o[0] - d).abs() < 1e-6);
        close("y_e_dot", o[1], y_e_dot, 1e-9)?;
        close_angle("psi_tilde", o[2], psi - gamma, 1e-9)?;
        close("r", o[3], nu.r, 1e-12)?;
        close("u", o[4], nu.u, 1e-12)?;
        close("v", o[5], nu.v, 1e-12)?;

        let mut env = env_for(kind, path, ObservationLayout::StraightExtended);
        let (o, _) = env.reset_with(0, &options).unwrap();
        prop_assert_eq!(o.len(), 8);
        close("y_e", o[0], y_e, 1e-9)?;
        close("y_e_dot", o[1], y_e_dot, 1e-9)?;
        close_angle("chi_tilde", o[2], t.chi - gamma, 1e-9)?;
        close("chi_dot", o[3], t.chi_dot, 1e-7)?;
        close_angle("psi_tilde", o[4], psi - gamma, 1e-9)?;
        close("r", o[5], nu.r, 1e-12)?;
        close("u", o[6], nu.u, 1e-12)?;
        close("v", o[7], nu.v, 1e-12)?;
    }

    #[test]
    fn curved_layouts_match_brute_force_geometry(
        (k, psi, nu) in state(),
        w0 in 300.0f64..4700.0,
        d in -200.0f64..200.0,
    ) {
        let kind = KINDS[k];
        let spline = SplinePath::thesis_table3(1.0).unwrap();
        let pt = spline.eval(w0);
        let g0 = pt.gamma_p();
        let pose = Pose {
            north: pt.position[0] - d * g0.sin(),
            east: pt.position[1] + d * g0.cos(),
            psi,
        };
        let t = truth(kind, pose, nu);
        let p = [pose.north, pose.east];
        let (y_e, gamma) = brute(&spline, p);
        // Rates by central differences of the brute-force geometry along ṗ.
        let h = 0.01;
        let (yp, gp) = brute(&spline, [p[0] + h * t.p_dot[0], p[1] + h * t.p_dot[1]]);
        let (ym, gm) = brute(&spline, [p[0] - h * t.p_dot[0], p[1] - h * t.p_dot[1]]);
        let y_e_dot = (yp - ym) / (2.0 * h);
        let gamma_dot = ang(gp - gm) / (2.0 * h);
        let options = EpisodeOptions { start: Some(pose), velocity: Some(nu), ..EpisodeOptions::default() };
        let path = PathConfig::table3(1.0);

        let mut env = env_for(kind, path.clone(), ObservationLayout::CurvedMinimal);
        let (o, _) = env.reset_with(0, &options).unwrap();
        prop_assert_eq!(o.len(), 7);
        close("y_e", o[0], y_e, 1e-7)?;
        close("y_e_dot", o[1], y_e_dot, 1e-5)?;
        close_angle("psi_tilde", o[2], psi - gamma, 1e-7)?;
        close("r - gamma_dot", o[3], nu.r - gamma_dot, 1e-5)?;
        close("u", o[4], nu.u, 1e-12)?;
        close("v", o[5], nu.v, 1e-12)?;
        close("r", o[6], nu.r, 1e-12)?;

        let mut env = env_for(kind, path, ObservationLayout::CurvedExtended);
        let (o, _) = env.reset_with(0, &options).unwrap();
        prop_assert_eq!(o.len(), 9);
        close("y_e", o[0], y_e, 1e-7)?;
        close("y_e_dot", o[1], y_e_dot, 1e-5)?;
        close_angle("chi_tilde", o[2], t.chi - gamma, 1e-7)?;
        close("chi_dot - gamma_dot", o[3], t.chi_dot - gamma_dot, 1e-5)?;
        close_angle("psi_tilde", o[4], psi - gamma, 1e-7)?;
        close("r - gamma_dot", o[5], nu.r - gamma_dot, 1e-5)?;
        close("u", o[6], nu.u, 1e-12)?;
        close("v", o[7], nu.v, 1e-12)?;
        close("r", o[8], nu.r, 1e-12)?;
    }
}

/// Closest point by dense sampling and golden-section refinement; returns (y_e, γ_p).
fn brute(path: &SplinePath, p: [f64; 2]) -> (f64, f64) {
    let (lo, hi) = path.range();
    let f = |w: f64| {
        let q = path.position(w);
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    };
    let n = 20_000;
    let step = (hi - lo) / n as f64;
    let best = (0..=n)
        .map(|i| lo + step * i as f64)
        .min_by(|a, b| f(*a).total_cmp(&f(*b)))
        .unwrap();
    let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let c = b - g * (b - a);
        let e = a + g * (b - a);
        if f(c) < f(e) {
            b = e;
        } else {
            a = c;
        }
    }
    let w = 0.5 * (a + b);
    let pt = path.eval(w);
    let gamma = pt.d1[1].atan2(pt.d1[0]);
    let dx = [p[0] - pt.position[0], p[1] - pt.position[1]];
    (-dx[0] * gamma.sin() + dx[1] * gamma.cos(), gamma)
}
