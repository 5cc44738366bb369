//! Model-level behaviour: cruise states, turning directions, guards and errors.

use helmsman_vessel::{
    Container, Current, Integrator, Mariner, Stepper, Tanker, VesselError, VesselModel,
};

fn models() -> Vec<Box<dyn VesselModel>> {
    vec![
        Box::new(Mariner::new()),
        Box::new(Tanker::new()),
        Box::new(Container::new()),
    ]
}

fn deriv(m: &dyn VesselModel, x: &[f64], ui: &[f64]) -> Result<Vec<f64>, VesselError> {
    let mut dx = vec![0.0; m.state_dim()];
    m.derivatives(x, ui, &Current::NONE, &mut dx).map(|()| dx)
}

#[test]
fn cruise_states_are_surge_equilibria() {
    for m in models() {
        let x = m.cruise_state();
        let ui = m.cruise_input();
        assert_eq!(x.len(), m.state_dim());
        assert_eq!(ui.len(), m.input_dim());
        let dx = deriv(m.as_ref(), &x, &ui).unwrap();
        eprintln!(
            "{}: U = {:.15} m/s, n = {:?}, dx = {dx:?}",
            m.name(),
            m.speed(&x),
            m.shaft_speed(&x)
        );
        if m.name() != "mariner" {
            // u̇ vanishes to rounding, the shaft is steady.
            assert!(dx[0].abs() < 1e-14, "{}: u_dot = {}", m.name(), dx[0]);
            assert_eq!(*dx.last().unwrap(), 0.0);
        }
    }
}

#[test]
fn cruise_speeds_are_the_known_figures() {
    // Regression values, found by the bisection on u_dot = 0 (80 rpm; tanker in 200 m).
    // They agree with the sources' design speeds: 8.23 m/s quoted in tanker.m for the
    // tanker; the container ship's 80 rpm gives about 8.4 m/s.
    let m = Mariner::new();
    assert_eq!(m.speed(&m.cruise_state()), 7.7175);
    let t = Tanker::new();
    assert!(
        (t.cruise_speed() / 8.180004036779643 - 1.0).abs() < 1e-9,
        "{}",
        t.cruise_speed()
    );
    assert_eq!(t.cruise_state()[7], 80.0);
    assert_eq!(t.cruise_input(), vec![0.0, 80.0, 200.0]);
    let c = Container::new();
    assert!(
        (c.cruise_speed() / 8.376672395255794 - 1.0).abs() < 1e-9,
        "{}",
        c.cruise_speed()
    );
    assert_eq!(c.cruise_input(), vec![0.0, 80.0]);
}

#[test]
fn zero_current_is_bit_identical_to_mss() {
    let ship = Container::new();
    let x = [7.0, 0.3, 0.004, 10.0, -20.0, 0.7, 0.001, 0.05, 0.1, 75.0];
    let ui = [0.05, 90.0];
    let (mss, _) = ship.mss(&x, &ui).unwrap();
    for c in [Current::NONE, Current::new(0.0, 1.3)] {
        let mut dx = [0.0; 10];
        ship.derivatives(&x, &ui, &c, &mut dx).unwrap();
        assert_eq!(dx, mss);
    }
}

#[test]
fn turn_directions_follow_mss_sign_conventions() {
    use helmsman_vessel::maneuver::turn_direction;
    assert_eq!(turn_direction(&Mariner::new()).unwrap(), 1.0);
    assert_eq!(turn_direction(&Tanker::new()).unwrap(), -1.0);
    assert_eq!(turn_direction(&Container::new()).unwrap(), 1.0);
}

#[test]
fn mariner_rudder_settles_at_minus_the_command() {
    // MSS negates the Mariner's input: delta_c = -ui.
    let ship = Mariner::new();
    let mut x = ship.cruise_state();
    let ui = [0.1];
    let mut st = Stepper::for_model(&ship, Integrator::Rk4, 0.1).unwrap();
    for _ in 0..400 {
        st.step(&ship, &mut x, &ui, &Current::NONE).unwrap();
    }
    assert!((ship.rudder_angle(&x) + 0.1).abs() < 1e-9);
    assert!(ship.velocity(&x).r > 0.0);
    // Beyond the 40° limit the command is clamped.
    let far = [1.0];
    let mut x = ship.cruise_state();
    for _ in 0..400 {
        st.step(&ship, &mut x, &far, &Current::NONE).unwrap();
    }
    assert!((ship.rudder_angle(&x) + 40f64.to_radians()).abs() < 1e-9);
}

#[test]
fn rudder_rate_accessor_is_the_servo_derivative() {
    for m in models() {
        let mut x = m.cruise_state();
        let mut ui = m.cruise_input();
        for (cmd, delta) in [(0.3, 0.0), (0.01, 0.0), (-0.5, 0.05), (0.0, -0.001)] {
            m.set_rudder_command(&mut ui, cmd);
            let i = m.state_names().iter().position(|n| *n == "delta").unwrap();
            x[i] = delta;
            let dx = deriv(m.as_ref(), &x, &ui).unwrap();
            assert_eq!(dx[i], m.rudder_rate(&x, &ui), "{}", m.name());
            assert!(dx[i].abs() <= m.rudder_rate_limit());
        }
    }
    // Hand values: the Mariner's command 0.01 rad from δ = 0 gives δ̇ = −0.01 (unit lag);
    // 0.3 rad saturates the rate at −5°/s.
    let m = Mariner::new();
    assert_eq!(m.rudder_rate(&[0.0; 7], &[0.01]), -0.01);
    assert_eq!(m.rudder_rate(&[0.0; 7], &[0.3]), -5f64.to_radians());
}

#[test]
fn velocity_and_set_pose_velocity_roundtrip() {
    use helmsman_vessel::{BodyVelocity, Pose};
    for m in models() {
        let mut x = m.cruise_state();
        let pose = Pose {
            north: 12.0,
            east: -3.0,
            psi: 0.4,
        };
        let nu = BodyVelocity {
            u: 6.5,
            v: -0.2,
            r: 0.003,
        };
        m.set_pose_velocity(&mut x, pose, nu);
        assert_eq!(m.pose(&x), pose);
        let back = m.velocity(&x);
        assert!((back.u - nu.u).abs() < 1e-12 && back.v == nu.v && back.r == nu.r);
        assert!((m.speed(&x) - 6.5f64.hypot(0.2)).abs() < 1e-12);
        assert!((m.course(&x) - (0.4 + (-0.2f64).atan2(6.5))).abs() < 1e-12);
    }
    // The Mariner's surge state is a perturbation about U0.
    let m = Mariner::new();
    assert_eq!(m.velocity(&m.cruise_state()).u, Mariner::NOMINAL_SPEED);
}

fn assert_singular(r: Result<Vec<f64>, VesselError>, q: &str) {
    match r {
        Err(VesselError::Singular { quantity, .. }) => assert_eq!(quantity, q),
        other => panic!("expected Singular({q}), got {other:?}"),
    }
}

#[test]
fn out_of_domain_states_are_errors_not_nans() {
    let m = Mariner::new();
    let mut x = m.cruise_state();
    x[0] = -Mariner::NOMINAL_SPEED; // U = 0
    assert_singular(deriv(&m, &x, &[0.0]), "U");

    let t = Tanker::new();
    let mut x = t.cruise_state();
    x[0] = 0.0;
    assert_singular(deriv(&t, &x, &t.cruise_input()), "u");
    let x = t.cruise_state();
    assert_singular(deriv(&t, &x, &[0.0, 80.0, 18.4]), "h");
    assert!(deriv(&t, &x, &[0.0, 80.0, 18.5]).is_ok());
    let mut x = t.cruise_state();
    x[7] = -1.0; // reversing shaft at forward speed: c would be imaginary
    assert_singular(deriv(&t, &x, &t.cruise_input()), "c^2");

    let c = Container::new();
    let mut x = c.cruise_state();
    x[9] = 0.0;
    assert_singular(deriv(&c, &x, &c.cruise_input()), "n");
    let mut x = c.cruise_state();
    x[0] = 0.0;
    assert_singular(deriv(&c, &x, &c.cruise_input()), "U");
    x[1] = 1.0; // pure sway: the advance ratio is zero
    assert_singular(deriv(&c, &x, &c.cruise_input()), "J");
    // With a current the hull may sit still relative to the ground: only the speed
    // through the water matters.
    let mut x = c.cruise_state();
    x[0] = 0.0;
    let mut dx = vec![0.0; 10];
    c.derivatives(
        &x,
        &c.cruise_input(),
        &Current::new(1.0, std::f64::consts::PI),
        &mut dx,
    )
    .unwrap();
    assert!(dx.iter().all(|d| d.is_finite()));
}

#[test]
fn bad_inputs_are_clear_errors_and_leave_buffers_untouched() {
    for m in models() {
        let n = m.state_dim();
        let x = m.cruise_state();
        let ui = m.cruise_input();
        let mut dx = vec![7.0; n];
        let mut bad = x.clone();
        bad[2] = f64::NAN;
        assert!(matches!(
            m.derivatives(&bad, &ui, &Current::NONE, &mut dx),
            Err(VesselError::NonFinite {
                what: "state",
                index: 2,
                ..
            })
        ));
        let mut badu = ui.clone();
        badu[0] = f64::INFINITY;
        assert!(matches!(
            m.derivatives(&x, &badu, &Current::NONE, &mut dx),
            Err(VesselError::NonFinite {
                what: "input",
                index: 0,
                ..
            })
        ));
        assert!(matches!(
            m.derivatives(&x[..n - 1], &ui, &Current::NONE, &mut dx),
            Err(VesselError::Dimension { what: "state", .. })
        ));
        assert!(matches!(
            m.derivatives(&x, &ui, &Current::NONE, &mut dx[..n - 1]),
            Err(VesselError::Dimension { .. })
        ));
        assert!(matches!(
            m.derivatives(&x, &ui, &Current::new(f64::NAN, 0.0), &mut dx),
            Err(VesselError::NonFinite {
                what: "current",
                ..
            })
        ));
        assert!(matches!(
            m.derivatives(&x, &ui, &Current::new(-1.0, 0.0), &mut dx),
            Err(VesselError::OutOfRange {
                name: "current speed",
                ..
            })
        ));
        assert!(
            dx.iter().all(|d| *d == 7.0),
            "{}: buffer written on error",
            m.name()
        );

        // The stepper reports the same errors and leaves the state unchanged.
        let mut st = Stepper::for_model(m.as_ref(), Integrator::Rk4, 0.1).unwrap();
        let mut y = bad.clone();
        assert!(st.step(m.as_ref(), &mut y, &ui, &Current::NONE).is_err());
        assert!(y[2].is_nan() && y[0] == bad[0]);
        let mut short = x[..n - 1].to_vec();
        assert!(matches!(
            st.step(m.as_ref(), &mut short, &ui, &Current::NONE),
            Err(VesselError::Dimension { .. })
        ));
    }
    assert!(Stepper::new(Integrator::Euler, 0.0, 7).is_err());
    assert!(Stepper::new(Integrator::Euler, f64::NAN, 7).is_err());
    assert!(Mariner::with_nominal_speed(0.0).is_err());
    assert!(Tanker::with_cruise(0.0, 200.0).is_err());
    assert!(Tanker::with_cruise(80.0, 10.0).is_err());
    assert!(Container::with_cruise(200.0).is_err());
    assert_eq!("RK4".parse::<Integrator>().unwrap(), Integrator::Rk4);
    assert_eq!(
        "midpoint".parse::<Integrator>(),
        Err(VesselError::UnknownIntegrator {
            name: "midpoint".into()
        })
    );
    // Messages name the parameter, the value and the allowed range.
    let e = Tanker::with_cruise(80.0, 10.0).unwrap_err().to_string();
    assert!(
        e.contains("tanker water depth") && e.contains("10") && e.contains(">= 18.5 m"),
        "{e}"
    );
    let e = Stepper::new(Integrator::Rk4, -1.0, 7)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "time step dt = -1 is outside its allowed range: finite and > 0 s"
    );
}

#[test]
fn a_step_that_leaves_the_domain_is_rejected_and_the_state_kept() {
    // The tanker almost stopped: an Euler step of 100 s would carry u below zero.
    let t = Tanker::new();
    let mut x = t.cruise_state();
    x[0] = 0.05;
    let ui = [0.0, -80.0, 200.0];
    let mut st = Stepper::for_model(&t, Integrator::Rk4, 200.0).unwrap();
    let before = x.clone();
    let r = st.step(&t, &mut x, &ui, &Current::NONE);
    assert!(r.is_err(), "{r:?}");
    assert_eq!(x, before);
}

#[test]
fn shallow_water_slows_the_tanker() {
    // MSS's shallow-water terms add resistance: the cruise speed drops with depth.
    let deep = Tanker::with_cruise(80.0, 200.0).unwrap().cruise_speed();
    let shallow = Tanker::with_cruise(80.0, 25.0).unwrap().cruise_speed();
    assert!(shallow < deep, "{shallow} vs {deep}");
}

#[test]
fn layouts_name_the_mss_components() {
    // Every index of a layout points at the MSS state name of its quantity.
    for m in models() {
        let l = m.state_layout();
        let names = m.state_names();
        assert_eq!(l.dim, names.len(), "{}", m.name());
        let named = [
            (l.u, "u"),
            (l.v, "v"),
            (l.r, "r"),
            (l.north, "x"),
            (l.east, "y"),
            (l.psi, "psi"),
            (l.delta, "delta"),
        ];
        for (i, name) in named {
            assert_eq!(names[i], name, "{}", m.name());
        }
        assert_eq!(
            l.shaft.map(|i| names[i]),
            names.contains(&"n").then_some("n")
        );
        assert_eq!(
            l.roll.map(|r| (names[r.p], names[r.phi])),
            names.contains(&"phi").then_some(("p", "phi"))
        );
        let il = m.input_layout();
        let inames = m.input_names();
        assert_eq!(il.dim, inames.len());
        assert_eq!(inames[il.rudder], "delta_c");
        assert_eq!(
            il.shaft.map(|i| inames[i]),
            inames.contains(&"n_c").then_some("n_c")
        );
        assert_eq!(
            il.depth.map(|i| inames[i]),
            inames.contains(&"h").then_some("h")
        );
    }
}

#[test]
fn provided_accessors_read_the_layout() {
    // Hand-placed values: each accessor returns the component its layout names.
    let c = Container::new();
    let x: Vec<f64> = (0..10).map(|i| f64::from(i) + 0.5).collect();
    let pose = c.pose(&x);
    assert_eq!((pose.north, pose.east, pose.psi), (3.5, 4.5, 5.5));
    assert_eq!(c.rudder_angle(&x), 8.5);
    assert_eq!(c.shaft_speed(&x), Some(9.5));
    let m = Mariner::new();
    let xm = [0.25, 1.0, 0.01, 0.0, 0.0, 0.0, 0.0];
    assert_eq!(m.velocity(&xm).u, Mariner::NOMINAL_SPEED + 0.25);
    assert_eq!(m.shaft_speed(&xm), None);
    let mut ui = Tanker::new().cruise_input();
    Tanker::new().set_rudder_command(&mut ui, 0.1);
    assert_eq!(ui, vec![0.1, 80.0, 200.0]);
}
