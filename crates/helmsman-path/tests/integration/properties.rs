//! Invariants of paths, projection and path-frame quantities over random paths and positions.

use helmsman_path::{
    Path, ProjectionOptions, ProjectionTracker, SplinePath, Tracker, WaypointPath, project_global,
    project_local,
};
use proptest::prelude::*;

/// Random spline: 3–7 waypoints with steps of 200–1500 m turning by up to ±80°, knots
/// spaced like the chord lengths (factor 0.7–1.4, in random units of 0.1–10 m per ω),
/// as for a sensibly parameterised path such as Table 3.
fn spline_strategy() -> impl Strategy<Value = SplinePath> {
    (3usize..8)
        .prop_flat_map(|n| {
            (
                prop::collection::vec((200.0f64..1500.0, -1.4f64..1.4, 0.7f64..1.4), n - 1),
                0.1f64..10.0,
                -1000.0f64..1000.0,
            )
        })
        .prop_map(|(steps, unit, k0)| {
            let mut pts = vec![[0.0, 0.0]];
            let mut knots = vec![k0];
            let mut heading: f64 = 0.0;
            for (len, turn, stretch) in steps {
                heading += turn;
                let last = pts[pts.len() - 1];
                pts.push([last[0] + len * heading.cos(), last[1] + len * heading.sin()]);
                let lk = knots[knots.len() - 1];
                knots.push(lk + len * stretch / unit);
            }
            SplinePath::new(knots, pts).unwrap()
        })
}

fn dense_min_distance<P: Path>(path: &P, p: [f64; 2], lo: f64, hi: f64, n: usize) -> (f64, f64) {
    // returns (min distance over samples, bound on the sampling error)
    let mut best = f64::INFINITY;
    let mut max_speed: f64 = 0.0;
    for i in 0..=n {
        let w = lo + (hi - lo) * i as f64 / n as f64;
        let pt = path.eval(w);
        best = best.min((p[0] - pt.position[0]).hypot(p[1] - pt.position[1]));
        max_speed = max_speed.max(pt.speed());
    }
    (best, max_speed * (hi - lo) / n as f64)
}

/// Random waypoint path: 2–6 waypoints, legs of 50–2000 m, any turn up to ±170°.
fn waypoint_strategy() -> impl Strategy<Value = WaypointPath> {
    prop::collection::vec((50.0f64..2000.0, -2.97f64..2.97), 1..6).prop_map(|legs| {
        let mut pts = vec![[0.0, 0.0]];
        let mut heading: f64 = 0.3;
        for (len, turn) in legs {
            heading += turn;
            let last = pts[pts.len() - 1];
            pts.push([last[0] + len * heading.cos(), last[1] + len * heading.sin()]);
        }
        WaypointPath::new(pts).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Cold projection onto a waypoint path (corners included) is the closest point.
    #[test]
    fn waypoint_projection_is_closest(path in waypoint_strategy(), x in -3000.0f64..3000.0, y in -3000.0f64..3000.0) {
        let p = [x, y];
        let pr = project_global(&path, p, &ProjectionOptions::default()).unwrap();
        let dist = pr.distance_squared.sqrt();
        // exact closest distance: minimum over segments of the point–segment distance
        let exact = path.segments().iter().map(|s| {
            let t = s.tangent();
            let a = ((p[0] - s.start[0]) * t[0] + (p[1] - s.start[1]) * t[1]).clamp(0.0, s.length);
            (p[0] - s.start[0] - a * t[0]).hypot(p[1] - s.start[1] - a * t[1])
        }).fold(f64::INFINITY, f64::min);
        prop_assert!((dist - exact).abs() < 1e-6, "projection {dist} vs exact {exact}");
    }

    /// Cold projection: orthogonality at the result and agreement with a dense global search.
    #[test]
    fn global_projection_is_closest_and_orthogonal(
        path in spline_strategy(),
        u in 0.0f64..1.0,
        off in -800.0f64..800.0,
        along in -300.0f64..300.0,
    ) {
        let (lo, hi) = path.range();
        let w0 = lo + u * (hi - lo);
        let pt = path.eval(w0);
        let n = [-pt.d1[1] / pt.speed(), pt.d1[0] / pt.speed()];
        let t = [pt.d1[0] / pt.speed(), pt.d1[1] / pt.speed()];
        let p = [pt.position[0] + off * n[0] + along * t[0], pt.position[1] + off * n[1] + along * t[1]];
        let pr = project_global(&path, p, &ProjectionOptions::default()).unwrap();
        let q = pr.point;
        let r = [p[0] - q.position[0], p[1] - q.position[1]];
        let dist = r[0].hypot(r[1]);
        let interior = q.omega > lo && q.omega < hi;
        if interior {
            let dot = r[0] * q.d1[0] + r[1] * q.d1[1];
            prop_assert!(dot.abs() <= 1e-6 * (1.0 + dist * q.speed()), "dot {dot}");
        }
        let (dense, err) = dense_min_distance(&path, p, lo, hi, 20_000);
        prop_assert!(dist <= dense + 1e-6, "projection {dist} > dense {dense}");
        prop_assert!(dist >= dense - err - 1e-6, "projection {dist} << dense {dense}");
        // |y_e| is that distance at an interior point
        let mut tr = ProjectionTracker::new(&path, ProjectionOptions::default()).unwrap();
        let f = tr.update(p, [0.0, 0.0]).unwrap();
        if interior {
            prop_assert!((f.eps[1].abs() - dist).abs() < 1e-6);
            prop_assert!(f.eps[0].abs() < 1e-6);
        }
    }

    /// Warm-started projection from a nearby ω finds the local-branch minimum.
    #[test]
    fn local_projection_finds_local_branch_minimum(
        path in spline_strategy(),
        u in 0.05f64..0.95,
        off_frac in -0.4f64..0.4,
        kick in -5.0f64..5.0,
    ) {
        let (lo, hi) = path.range();
        let w0 = lo + u * (hi - lo);
        let pt = path.eval(w0);
        let k = pt.dgamma_domega().abs() / pt.speed(); // curvature, 1/m
        let radius = if k > 1e-9 { 1.0 / k } else { 1e6 };
        let off = off_frac * radius.min(1000.0);
        let n = [-pt.d1[1] / pt.speed(), pt.d1[0] / pt.speed()];
        let p = [pt.position[0] + off * n[0], pt.position[1] + off * n[1]];
        // The local branch: the basin of f(ω) = |p − p_d(ω)|² around the local minimum at
        // w0, bounded by the nearest local maxima of f found by dense sampling.
        let step = (hi - lo) / 20_000.0;
        let f = |w: f64| {
            let q = path.position(w);
            (p[0] - q[0]).hypot(p[1] - q[1])
        };
        let (mut a, mut b) = (w0, w0);
        while a - step >= lo && f(a - step) >= f(a) {
            a -= step;
        }
        while b + step <= hi && f(b + step) >= f(b) {
            b += step;
        }
        let start = w0 + kick;
        prop_assume!(start > a && start < b);
        let pr = project_local(&path, p, start, &ProjectionOptions::default()).unwrap();
        let q = pr.point;
        let r = [p[0] - q.position[0], p[1] - q.position[1]];
        let dist = r[0].hypot(r[1]);
        prop_assert!(q.omega >= a && q.omega <= b, "left the branch [{a}, {b}]: {}", q.omega);
        let (dense, err) = dense_min_distance(&path, p, a, b, 4000);
        prop_assert!(dist <= dense + 1e-6, "local {dist} > dense {dense}");
        prop_assert!(dist >= dense - err - 1e-6);
        let dot = r[0] * q.d1[0] + r[1] * q.d1[1];
        prop_assert!(dot.abs() <= 1e-6 * (1.0 + dist * q.speed()));
        prop_assert!(pr.converged);
    }

    /// p_d', p_d'' and dγ_p/dω agree with central finite differences.
    #[test]
    fn derivatives_match_finite_differences(path in spline_strategy(), seg in 0usize..6, u in 0.01f64..0.99) {
        // inside one knot interval (p_d''' jumps at knots, so differences must not straddle one)
        let (lo, hi) = path.range();
        let k = path.knots();
        let i = seg % (k.len() - 1);
        let w = k[i] + u * (k[i + 1] - k[i]);
        let h = 1e-3 * (k[i + 1] - k[i]) * u.min(1.0 - u);
        let (a, b, c) = (path.eval(w - h), path.eval(w), path.eval(w + h));
        for i in 0..2 {
            let fd1 = (c.position[i] - a.position[i]) / (2.0 * h);
            let fd2 = (c.d1[i] - a.d1[i]) / (2.0 * h);
            prop_assert!((fd1 - b.d1[i]).abs() <= 1e-5 * (1.0 + b.d1[i].abs()), "d1 {fd1} vs {}", b.d1[i]);
            prop_assert!((fd2 - b.d2[i]).abs() <= 1e-4 * (1e-3 + b.d2[i].abs()) + 1e-6 * b.d1[i].abs() / (hi - lo), "d2 {fd2} vs {}", b.d2[i]);
        }
        let dg = helmsman_frames::angle_diff(c.gamma_p(), a.gamma_p()) / (2.0 * h);
        prop_assert!((dg - b.dgamma_domega()).abs() <= 1e-4 * (1e-6 + b.dgamma_domega().abs()) + 1e-9, "dgamma {dg} vs {}", b.dgamma_domega());
    }

    /// ω̇, γ̇_p and ε̇ of the projection tracker agree with finite differences in time of
    /// ω, γ_p and ε for a vessel moving in a straight line near the path.
    #[test]
    fn rates_match_finite_differences_in_time(
        path in spline_strategy(),
        u in 0.1f64..0.9,
        off_frac in -0.3f64..0.3,
        vx in -8.0f64..8.0,
        vy in -8.0f64..8.0,
    ) {
        let (lo, hi) = path.range();
        let w0 = lo + u * (hi - lo);
        let pt = path.eval(w0);
        let k = pt.dgamma_domega().abs() / pt.speed();
        let radius = if k > 1e-9 { 1.0 / k } else { 1e6 };
        let off = off_frac * radius.min(1000.0);
        let n = [-pt.d1[1] / pt.speed(), pt.d1[0] / pt.speed()];
        let p0 = [pt.position[0] + off * n[0], pt.position[1] + off * n[1]];
        let v = [vx, vy];
        let dt = 1e-2;
        let at = |t: f64| [p0[0] + v[0] * t, p0[1] + v[1] * t];
        let mut tr = ProjectionTracker::new(&path, ProjectionOptions::default()).unwrap();
        tr.set_omega(Some(w0));
        let fm = tr.update(at(-dt), v).unwrap();
        let f0 = tr.update(at(0.0), v).unwrap();
        let fp = tr.update(at(dt), v).unwrap();
        let w_dot = (fp.omega - fm.omega) / (2.0 * dt);
        prop_assert!((w_dot - f0.omega_dot).abs() <= 1e-4 * (1.0 + f0.omega_dot.abs()), "omega_dot {w_dot} vs {}", f0.omega_dot);
        let g_dot = helmsman_frames::angle_diff(fp.gamma_p, fm.gamma_p) / (2.0 * dt);
        prop_assert!((g_dot - f0.gamma_p_dot).abs() <= 1e-4 * (1e-4 + f0.gamma_p_dot.abs()), "gamma_p_dot {g_dot} vs {}", f0.gamma_p_dot);
        for i in 0..2 {
            let e_dot = (fp.eps[i] - fm.eps[i]) / (2.0 * dt);
            prop_assert!((e_dot - f0.eps_dot[i]).abs() <= 1e-4 * (1.0 + f0.eps_dot[i].abs()), "eps_dot[{i}] {e_dot} vs {}", f0.eps_dot[i]);
        }
        // the projection's frame does not slide: ẋ_e ≈ 0
        prop_assert!(f0.eps_dot[0].abs() < 1e-6 * (1.0 + vx.abs() + vy.abs()));
        // speed-based rates (eqs. 2.52, 2.55)
        prop_assert!((f0.omega_dot_for_speed(3.0) * f0.path_speed - 3.0).abs() < 1e-12);
        prop_assert!((f0.gamma_p_dot_for_speed(3.0) - f0.dgamma_domega * 3.0 / f0.path_speed).abs() < 1e-15);
    }

    /// Waypoint paths: ε on a segment equals the closed form, y_e > 0 to starboard.
    #[test]
    fn straight_segment_closed_form(
        ax in -1e4f64..1e4, ay in -1e4f64..1e4,
        len in 10.0f64..5000.0, gamma in -std::f64::consts::PI..std::f64::consts::PI,
        s in 0.0f64..1.0, d in -500.0f64..500.0,
    ) {
        let b = [ax + len * gamma.cos(), ay + len * gamma.sin()];
        let path = WaypointPath::new(vec![[ax, ay], b]).unwrap();
        // p = a + s·len·t + d·n, with n = t rotated +90° (clockwise seen from above: starboard)
        let t = [gamma.cos(), gamma.sin()];
        let n = [-gamma.sin(), gamma.cos()];
        let p = [ax + s * len * t[0] + d * n[0], ay + s * len * t[1] + d * n[1]];
        let mut wt = helmsman_path::WaypointTracker::new(path.clone(), None).unwrap();
        let f = wt.update(p, [0.0, 0.0]).unwrap();
        prop_assert!((f.eps[0] - s * len).abs() < 1e-7, "x_e {} vs {}", f.eps[0], s * len);
        prop_assert!((f.eps[1] - d).abs() < 1e-7, "y_e {} vs {d}", f.eps[1]);
        let mut pt = ProjectionTracker::new(path, ProjectionOptions::default()).unwrap();
        let g = pt.update(p, [0.0, 0.0]).unwrap();
        prop_assert!(g.eps[0].abs() < 1e-6);
        prop_assert!((g.eps[1] - d).abs() < 1e-6);
        prop_assert!((g.omega - s * len).abs() < 1e-6);
    }
}
