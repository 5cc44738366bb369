//! Tracker behaviour: waypoint switching, branch stability (thesis Fig. 16), end of path.

use helmsman_path::{
    Path, PathTracker, ProjectionOptions, ProjectionTracker, SplinePath, Tracker, WaypointPath,
    WaypointTracker, project_global,
};

#[test]
fn hand_derived_errors_on_cardinal_segments() {
    // Northbound segment: a point 5 m east is 5 m to starboard.
    let north = WaypointPath::new(vec![[0.0, 0.0], [100.0, 0.0]]).unwrap();
    let mut t = WaypointTracker::new(north, None).unwrap();
    let f = t.update([30.0, 5.0], [2.0, 1.0]).unwrap();
    assert_eq!(f.eps, [30.0, 5.0]);
    assert_eq!(f.eps_dot, [2.0, 1.0]);
    assert_eq!(f.gamma_p, 0.0);
    // Eastbound segment (γ_p = 90°): a point 30 m north is 30 m to port.
    let east = WaypointPath::new(vec![[0.0, 0.0], [0.0, 100.0]]).unwrap();
    let mut t = WaypointTracker::new(east, None).unwrap();
    let f = t.update([30.0, 5.0], [0.0, 3.0]).unwrap();
    assert!((f.eps[0] - 5.0).abs() < 1e-12 && (f.eps[1] + 30.0).abs() < 1e-12);
    assert!((f.eps_dot[0] - 3.0).abs() < 1e-12 && f.eps_dot[1].abs() < 1e-12);
    assert!((f.gamma_p - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn waypoint_switching_on_table2() {
    let path = WaypointPath::thesis_table2();
    let segs = path.segments().to_vec();
    let mut t = WaypointTracker::new(path.clone(), None).unwrap();
    // just before the end of segment 0, 50 m to starboard
    let s0 = segs[0];
    let at = |s: &helmsman_path::Segment, x: f64, y: f64| {
        let t = s.tangent();
        let n = [-t[1], t[0]];
        [
            s.start[0] + x * t[0] + y * n[0],
            s.start[1] + x * t[1] + y * n[1],
        ]
    };
    let f = t
        .update(at(&s0, s0.length - 1.0, 50.0), [0.0, 0.0])
        .unwrap();
    assert_eq!(f.segment, Some(0));
    assert!((f.eps[0] - (s0.length - 1.0)).abs() < 1e-6 && (f.eps[1] - 50.0).abs() < 1e-6);
    assert!((f.omega - (s0.length - 1.0)).abs() < 1e-6);
    // passing the segment's end switches to segment 1, errors now measured from waypoint 2
    let p = at(&s0, s0.length + 1.0, 50.0);
    let f = t.update(p, [0.0, 0.0]).unwrap();
    assert_eq!(f.segment, Some(1));
    assert_eq!(f.p_d, segs[1].start);
    assert_eq!(f.eps, segs[1].errors(p));
    assert_eq!(f.gamma_p, segs[1].gamma_p);
    assert!(!f.finished);
    // no switching back
    let f = t.update(at(&s0, 10.0, 0.0), [0.0, 0.0]).unwrap();
    assert_eq!(f.segment, Some(1));
    // jumping far past the end switches through all segments and finishes
    let last = segs[3];
    let f = t
        .update(at(&last, last.length + 5.0, -3.0), [0.0, 0.0])
        .unwrap();
    assert_eq!(f.segment, Some(3));
    assert!(f.finished);
    assert!((f.omega - path.length()).abs() < 1e-9);
    let moving_on = t
        .update(at(&last, last.length + 6.0, -3.0), last.tangent())
        .unwrap();
    assert_eq!(moving_on.omega_dot, 0.0);
    assert!((moving_on.eps_dot[0] - 1.0).abs() < 1e-12);
    // finished is sticky until reset
    assert!(t.update(at(&last, 10.0, 0.0), [0.0, 0.0]).unwrap().finished);
    t.reset();
    let f = t.update(at(&s0, 10.0, 0.0), [0.0, 0.0]).unwrap();
    assert_eq!(f.segment, Some(0));
    assert!(!f.finished);
}

#[test]
fn circle_of_acceptance_switches_early() {
    let path = WaypointPath::thesis_table2();
    let s0 = path.segments()[0];
    let t0 = s0.tangent();
    // 150 m before waypoint 2 on the track
    let p = [s0.end[0] - 150.0 * t0[0], s0.end[1] - 150.0 * t0[1]];
    let mut plain = WaypointTracker::new(path.clone(), None).unwrap();
    assert_eq!(plain.update(p, [0.0, 0.0]).unwrap().segment, Some(0));
    let mut circ = WaypointTracker::new(path.clone(), Some(200.0)).unwrap();
    assert_eq!(circ.update(p, [0.0, 0.0]).unwrap().segment, Some(1));
    let mut small = WaypointTracker::new(path, Some(100.0)).unwrap();
    assert_eq!(small.update(p, [0.0, 0.0]).unwrap().segment, Some(0));
}

/// Offset point p_d(ω) + d·n(ω), n the starboard normal.
fn offset<P: Path>(path: &P, w: f64, d: f64) -> [f64; 2] {
    let pt = path.eval(w);
    let s = pt.speed();
    [
        pt.position[0] - d * pt.d1[1] / s,
        pt.position[1] + d * pt.d1[0] / s,
    ]
}

#[test]
fn warm_tracker_never_jumps_branches_on_table3() {
    for scale in [1.0, 2.0] {
        let path = SplinePath::thesis_table3(scale).unwrap();
        let (lo, hi) = path.range();
        for d in [-400.0, -150.0, 0.0, 150.0, 400.0] {
            let mut t = ProjectionTracker::new(&path, ProjectionOptions::default()).unwrap();
            let mut prev: Option<f64> = None;
            let step = 2.0 * scale; // ≈ 10–25 m of path per step
            let mut w = lo;
            while w <= hi {
                let p = offset(&path, w, d);
                let f = t.update(p, [0.0, 0.0]).unwrap();
                // the tracked parameter follows the vessel's own parameter closely ...
                assert!(
                    (f.omega - w).abs() < 1e-6 * scale.max(1.0) * 1e3,
                    "scale {scale} d {d}: omega {} vs {w}",
                    f.omega
                );
                // ... monotonically and in small increments
                if let Some(pw) = prev {
                    assert!(f.omega >= pw - 1e-9 && f.omega - pw < 3.0 * step);
                }
                assert!((f.eps[1] - d).abs() < 1e-6, "y_e {} vs {d}", f.eps[1]);
                prev = Some(f.omega);
                w += step;
            }
        }
    }
}

/// Thesis Fig. 16: a hairpin. A vessel that starts on the outbound leg and drifts across
/// towards the return leg stays on the outbound leg's branch with the warm start, although
/// a cold projection prefers the nearer return leg.
#[test]
fn warm_start_keeps_local_branch_where_cold_start_jumps() {
    let path = SplinePath::new(
        vec![0.0, 1.0, 2.0, 3.0, 4.0],
        vec![
            [0.0, 0.0],
            [2000.0, 0.0],
            [2400.0, 250.0],
            [2000.0, 500.0],
            [0.0, 500.0],
        ],
    )
    .unwrap();
    let mut t = ProjectionTracker::new(&path, ProjectionOptions::default()).unwrap();
    let mut last: Option<f64> = None;
    for i in 0..=40 {
        let p = [1000.0, 10.0 * i as f64]; // drifting east across the hairpin
        let f = t.update(p, [0.0, 1.0]).unwrap();
        assert!(f.omega < 1.0, "left the outbound leg: omega {}", f.omega);
        if let Some(l) = last {
            assert!((f.omega - l).abs() < 0.05);
        }
        last = Some(f.omega);
        if i == 40 {
            // far to starboard of the northbound leg (which bulges a little: it is a spline)
            assert!(f.eps[1] > 350.0, "y_e {}", f.eps[1]);
            let cold = project_global(&path, p, &ProjectionOptions::default()).unwrap();
            assert!(
                cold.point.omega > 3.0,
                "cold projection should pick the return leg"
            );
            assert!(cold.distance_squared.sqrt() < 150.0);
        }
    }
}

#[test]
fn end_of_path_sets_finished_and_pins_omega() {
    let path = SplinePath::thesis_table3(1.0).unwrap();
    let mut t = PathTracker::projection(path.clone(), ProjectionOptions::default()).unwrap();
    let end = path.eval(5000.0);
    let s = end.speed();
    let tan = [end.d1[0] / s, end.d1[1] / s];
    // approach along the tangent, then pass the end
    let mut before = None;
    for k in -20..=20 {
        let x = 10.0 * k as f64;
        let p = [end.position[0] + x * tan[0], end.position[1] + x * tan[1]];
        before = Some(t.update(p, [tan[0] * 5.0, tan[1] * 5.0]).unwrap());
        let f = before.unwrap();
        if k < 0 {
            assert!(!f.finished && f.omega < 5000.0);
        } else if k > 0 {
            assert!(f.finished);
            assert_eq!(f.omega, 5000.0);
            assert!((f.eps[0] - x).abs() < 1e-6, "x_e {} vs {x}", f.eps[0]);
            assert_eq!(f.omega_dot, 0.0);
            assert!((f.eps_dot[0] - 5.0).abs() < 1e-9);
        }
    }
    assert!(before.unwrap().finished);
    t.reset();
    let f = t.update(path.position(10.0), [0.0, 0.0]).unwrap();
    assert!(!f.finished && (f.omega - 10.0).abs() < 1e-6);
}

#[test]
fn projection_tracker_on_waypoint_path_reports_segment() {
    let path = WaypointPath::thesis_table2();
    let s1 = path.segments()[1];
    let mid = [
        0.5 * (s1.start[0] + s1.end[0]),
        0.5 * (s1.start[1] + s1.end[1]),
    ];
    let mut t = PathTracker::projection(path, ProjectionOptions::default()).unwrap();
    let f = t.update(mid, [0.0, 0.0]).unwrap();
    assert_eq!(f.segment, Some(1));
    assert!((f.omega - (s1.omega_start + 0.5 * s1.length)).abs() < 1e-6);
    assert!(f.eps[1].abs() < 1e-6);
    assert_eq!(f.dgamma_domega, 0.0);
}

#[test]
fn boxed_dyn_path_works() {
    let paths: Vec<Box<dyn Path>> = vec![
        Box::new(WaypointPath::thesis_table2()),
        Box::new(SplinePath::thesis_table3(2.0).unwrap()),
    ];
    for p in paths {
        let (lo, hi) = p.range();
        assert!(lo < hi && p.length() > 0.0);
        let mut t = ProjectionTracker::new(p, ProjectionOptions::default()).unwrap();
        let f = t.update([-1000.0, -5000.0], [1.0, 0.0]).unwrap();
        assert!(f.omega >= lo && f.omega <= hi);
    }
}

/// With the exact f'' the Newton iteration converges quadratically: a few iterations from
/// a start one time step (≈ 5–50 m of path) away. (With eq. 2.51's typo, |p_d'|⁴-like
/// curvature, it would crawl.)
#[test]
fn newton_converges_in_few_iterations() {
    let path = SplinePath::thesis_table3(1.0).unwrap();
    let o = ProjectionOptions::default();
    let mut worst = 0;
    for i in 1..50 {
        let w = 100.0 * i as f64;
        for d in [-300.0, 0.0, 300.0] {
            let p = offset(&path, w, d);
            for kick in [-5.0, 1.0, 5.0] {
                let pr = helmsman_path::project_local(&path, p, w + kick, &o).unwrap();
                assert!(pr.converged);
                assert!(
                    (pr.point.omega - w).abs() < 1e-7,
                    "{} vs {w}",
                    pr.point.omega
                );
                worst = worst.max(pr.iterations);
            }
        }
    }
    assert!(worst <= 6, "worst case {worst} iterations");
}

#[test]
fn warm_start_places_both_trackers_mid_path() {
    let wp = WaypointPath::thesis_table2();
    let s2 = wp.segments()[2];
    let mid = [
        0.5 * (s2.start[0] + s2.end[0]),
        0.5 * (s2.start[1] + s2.end[1]),
    ];
    let mut t = PathTracker::waypoint(wp.clone(), None).unwrap();
    t.warm_start(s2.omega_start + 10.0).unwrap();
    let f = t.update(mid, [0.0, 0.0]).unwrap();
    assert_eq!(f.segment, Some(2));
    assert!((f.eps[0] - 0.5 * s2.length).abs() < 1e-6);
    assert!(t.warm_start(f64::NAN).is_err());
    assert_eq!(t.update(mid, [0.0, 0.0]).unwrap().segment, Some(2));

    // the hairpin of the Fig. 16 test: warm start on the return leg keeps it there
    let hairpin = SplinePath::new(
        vec![0.0, 1.0, 2.0, 3.0, 4.0],
        vec![
            [0.0, 0.0],
            [2000.0, 0.0],
            [2400.0, 250.0],
            [2000.0, 500.0],
            [0.0, 500.0],
        ],
    )
    .unwrap();
    let mut t = PathTracker::projection(hairpin, ProjectionOptions::default()).unwrap();
    t.warm_start(3.5).unwrap();
    let f = t.update([1000.0, 100.0], [0.0, 0.0]).unwrap();
    assert!(f.omega > 3.0, "omega {}", f.omega);
    t.reset();
    let f = t.update([1000.0, 100.0], [0.0, 0.0]).unwrap();
    assert!(
        f.omega < 1.0,
        "cold start picks the nearer outbound leg: omega {}",
        f.omega
    );
}

#[test]
fn projection_leaves_a_local_maximum_of_the_distance() {
    // Not-a-knot through three points is the parabola x = ω, y = (ω − 1000)²/1000, vertex
    // (1000, 0), radius of curvature 500 m there. For p on the axis 600 m above the vertex
    // f'(1000) = 0 exactly, but f''(1000) < 0: a maximum. Newton started there must leave it.
    let par = SplinePath::new(
        vec![0.0, 1000.0, 2000.0],
        vec![[0.0, 1000.0], [1000.0, 0.0], [2000.0, 1000.0]],
    )
    .unwrap();
    let p = [1000.0, 600.0];
    let pr = helmsman_path::project_local(&par, p, 1000.0, &ProjectionOptions::default()).unwrap();
    let d = pr.distance_squared.sqrt();
    assert!(d < 599.0, "stayed on the maximum: {d}");
    assert!(pr.converged && (pr.point.omega - 1000.0).abs() > 100.0);
}
