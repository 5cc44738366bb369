//! Paths and options read from TOML are validated like the constructors.

use helmsman_path::{Path, PathError, ProjectionOptions, SplinePath, WaypointPath};

#[test]
fn options_from_toml_use_documented_defaults() {
    let o: ProjectionOptions = toml::from_str("max_iterations = 10").unwrap();
    assert_eq!(o.max_iterations, 10);
    let d = ProjectionOptions::default();
    assert_eq!(
        (o.tolerance, o.coarse_samples, o.max_step_fraction),
        (1e-12, 512, 0.02)
    );
    assert_eq!(
        o,
        ProjectionOptions {
            max_iterations: 10,
            ..d
        }
    );
    assert!(toml::from_str::<ProjectionOptions>("max_iteration = 10").is_err());
}

#[test]
fn paths_from_toml_are_validated() {
    let p: WaypointPath =
        toml::from_str("waypoints = [[0.0, 0.0], [100.0, 0.0], [100.0, 50.0]]").unwrap();
    assert_eq!(p.length(), 150.0);
    let err = toml::from_str::<WaypointPath>("waypoints = [[0.0, 0.0], [0.0, 0.0]]").unwrap_err();
    assert!(
        err.to_string()
            .contains(&PathError::RepeatedWaypoint { index: 1 }.to_string()),
        "{err}"
    );
    let s: SplinePath =
        toml::from_str("knots = [0.0, 1.0, 2.0]\nwaypoints = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]")
            .unwrap();
    assert_eq!(s.range(), (0.0, 2.0));
    assert!(
        toml::from_str::<SplinePath>("knots = [0.0, 0.0]\nwaypoints = [[0.0, 0.0], [1.0, 1.0]]")
            .is_err()
    );
    // round trip
    let t3 = SplinePath::thesis_table3(2.0).unwrap();
    let back: SplinePath = toml::from_str(&toml::to_string(&t3).unwrap()).unwrap();
    assert_eq!(back, t3);
}
