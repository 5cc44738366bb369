//! Bad input gives a `PathError`, never a panic or a NaN.

use helmsman_path::{
    PathError, PathTracker, ProjectionOptions, ProjectionTracker, SplinePath, Tracker,
    WaypointPath, WaypointTracker, project_global, project_local,
};

#[test]
fn construction_errors() {
    use PathError::*;
    assert_eq!(
        WaypointPath::new(vec![[0.0, 0.0]]).unwrap_err(),
        TooFewWaypoints { got: 1 }
    );
    assert_eq!(
        WaypointPath::new(vec![]).unwrap_err(),
        TooFewWaypoints { got: 0 }
    );
    assert_eq!(
        WaypointPath::new(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]]).unwrap_err(),
        RepeatedWaypoint { index: 2 }
    );
    assert_eq!(
        WaypointPath::new(vec![[0.0, 0.0], [f64::NAN, 1.0]]).unwrap_err(),
        NonFiniteData {
            what: "waypoint",
            index: 1
        }
    );
    assert_eq!(
        WaypointPath::new(vec![[f64::INFINITY, 0.0], [0.0, 1.0]]).unwrap_err(),
        NonFiniteData {
            what: "waypoint",
            index: 0
        }
    );
    // overflow of a segment length
    assert!(matches!(
        WaypointPath::new(vec![[-1e308, 0.0], [1e308, 0.0]]).unwrap_err(),
        Numerical { .. }
    ));
    let pts = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]];
    assert_eq!(
        SplinePath::new(vec![0.0, 1.0], pts.clone()).unwrap_err(),
        LengthMismatch {
            knots: 2,
            waypoints: 3
        }
    );
    assert_eq!(
        SplinePath::new(vec![0.0, 1.0, 1.0], pts.clone()).unwrap_err(),
        NonIncreasingKnots {
            index: 2,
            value: 1.0,
            prev_value: 1.0
        }
    );
    assert_eq!(
        SplinePath::new(vec![0.0, 2.0, 1.0], pts.clone()).unwrap_err(),
        NonIncreasingKnots {
            index: 2,
            value: 1.0,
            prev_value: 2.0
        }
    );
    assert_eq!(
        SplinePath::new(vec![0.0, f64::NAN, 2.0], pts.clone()).unwrap_err(),
        NonFiniteData {
            what: "knot",
            index: 1
        }
    );
    assert_eq!(
        SplinePath::new(
            vec![0.0, 1.0, 2.0],
            vec![[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]
        )
        .unwrap_err(),
        RepeatedWaypoint { index: 1 }
    );
    assert_eq!(
        SplinePath::new(vec![0.0], vec![[0.0, 0.0]]).unwrap_err(),
        TooFewWaypoints { got: 1 }
    );
    for s in [0.0, -2.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            SplinePath::thesis_table3(s).unwrap_err(),
            InvalidOption { name: "scale", .. }
        ));
        assert!(matches!(
            WaypointPath::thesis_table2().scaled(s).unwrap_err(),
            InvalidOption { .. }
        ));
    }
    for r in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            WaypointTracker::new(WaypointPath::thesis_table2(), Some(r)).unwrap_err(),
            InvalidOption {
                name: "acceptance_radius",
                ..
            }
        ));
    }
    let bad = [
        ProjectionOptions {
            max_iterations: 0,
            ..Default::default()
        },
        ProjectionOptions {
            coarse_samples: 1,
            ..Default::default()
        },
        ProjectionOptions {
            tolerance: 0.0,
            ..Default::default()
        },
        ProjectionOptions {
            tolerance: f64::NAN,
            ..Default::default()
        },
        ProjectionOptions {
            max_step_fraction: 0.0,
            ..Default::default()
        },
        ProjectionOptions {
            max_step_fraction: 1.5,
            ..Default::default()
        },
    ];
    for o in bad {
        assert!(matches!(
            ProjectionTracker::new(WaypointPath::thesis_table2(), o).unwrap_err(),
            InvalidOption { .. }
        ));
    }
    // messages name the problem
    assert_eq!(
        RepeatedWaypoint { index: 2 }.to_string(),
        "waypoint 2 repeats waypoint 1"
    );
}

#[test]
fn tracker_rejects_non_finite_input_and_keeps_state() {
    let mut trackers = vec![
        PathTracker::waypoint(WaypointPath::thesis_table2(), None).unwrap(),
        PathTracker::projection(
            SplinePath::thesis_table3(1.0).unwrap(),
            ProjectionOptions::default(),
        )
        .unwrap(),
    ];
    for t in &mut trackers {
        let good = t.update([-3880.0, -4680.0], [1.0, 0.0]).unwrap();
        for (p, v) in [
            ([f64::NAN, 0.0], [0.0, 0.0]),
            ([0.0, f64::INFINITY], [0.0, 0.0]),
            ([0.0, 0.0], [f64::NAN, 0.0]),
        ] {
            assert!(matches!(
                t.update(p, v).unwrap_err(),
                PathError::NonFiniteInput { .. }
            ));
        }
        assert_eq!(t.update([-3880.0, -4680.0], [1.0, 0.0]).unwrap(), good);
    }
    let path = SplinePath::thesis_table3(1.0).unwrap();
    let o = ProjectionOptions::default();
    assert!(project_global(&path, [f64::NAN, 0.0], &o).is_err());
    assert!(project_local(&path, [0.0, 0.0], f64::NAN, &o).is_err());
    // absurd magnitudes overflow to an error, not a NaN
    assert!(matches!(
        project_global(&path, [1e300, 1e300], &o).unwrap_err(),
        PathError::Numerical { .. }
    ));
}

#[test]
fn degenerate_tangent_is_an_error() {
    // Not-a-knot through three points is one parabola: x = (ω − 1)², y = 5e-13·ω(ω − 1).
    // The waypoints are distinct, but at ω = 1 the tangent is ~5e-13 m per unit ω, and the
    // closest point to (−1, 0) is exactly there.
    let path = SplinePath::new(
        vec![0.0, 1.0, 2.0],
        vec![[1.0, 0.0], [0.0, 0.0], [1.0, 1e-12]],
    )
    .unwrap();
    let mut t = ProjectionTracker::new(path, ProjectionOptions::default()).unwrap();
    let r = t.update([-1.0, 0.0], [0.0, 0.0]);
    assert!(
        matches!(r, Err(PathError::DegenerateTangent { .. })),
        "{r:?}"
    );
}
