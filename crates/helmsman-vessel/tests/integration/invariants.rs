//! Property tests: Galilean invariance of the current, invariance of the kinematics
//! under a rotation of the NED frame, actuator limits.

use helmsman_vessel::{
    BodyVelocity, Container, Current, Integrator, Mariner, Stepper, Tanker, VesselModel,
};
use proptest::prelude::*;

fn model(k: usize) -> Box<dyn VesselModel> {
    match k {
        0 => Box::new(Mariner::new()),
        1 => Box::new(Tanker::new()),
        _ => Box::new(Container::new()),
    }
}

fn idx(m: &dyn VesselModel, name: &str) -> Option<usize> {
    m.state_names().iter().position(|n| *n == name)
}

/// The state with its velocity replaced by the velocity relative to the water, as the
/// crate documents it (v_c / cos φ for the rolling container ship).
fn relative(m: &dyn VesselModel, x: &[f64], c: &Current) -> Vec<f64> {
    let pose = m.pose(x);
    let nu = m.velocity(x);
    let cphi = idx(m, "phi").map_or(1.0, |i| x[i].cos());
    let (s, co) = (c.direction - pose.psi).sin_cos();
    let mut xr = x.to_vec();
    m.set_pose_velocity(
        &mut xr,
        pose,
        BodyVelocity {
            u: nu.u - c.speed * co,
            v: nu.v - c.speed * s / cphi,
            r: nu.r,
        },
    );
    xr
}

/// A state near cruise: some sway, yaw, heading, rudder (and roll).
fn perturbed(m: &dyn VesselModel, v: f64, r: f64, psi: f64, delta: f64) -> Vec<f64> {
    let mut x = m.cruise_state();
    let pose = m.pose(&x);
    let nu = m.velocity(&x);
    m.set_pose_velocity(
        &mut x,
        helmsman_vessel::Pose { psi, ..pose },
        BodyVelocity { v, r, ..nu },
    );
    x[idx(m, "delta").unwrap()] = delta;
    if let Some(i) = idx(m, "phi") {
        x[i] = 0.5 * delta;
    }
    x
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Motion relative to the water equals the still-water motion; the ground track is
    /// the still-water track shifted by V_c t.
    #[test]
    fn current_is_galilean(
        k in 0usize..3,
        speed in 0.05f64..1.5,
        dir in -3.2f64..3.2,
        v in -0.3f64..0.3,
        r in -0.005f64..0.005,
        psi in -3.2f64..3.2,
        delta in -0.1f64..0.1,
        cmd in -0.2f64..0.2,
    ) {
        let m = model(k);
        let m = m.as_ref();
        let c = Current::new(speed, dir);
        let x0 = perturbed(m, v, r, psi, delta);
        let mut ui = m.cruise_input();
        m.set_rudder_command(&mut ui, cmd);
        let mut xg = x0.clone();
        let mut xw = relative(m, &x0, &c);
        let dt = 0.1;
        let steps = 400;
        let mut st = Stepper::for_model(m, Integrator::Rk4, dt).unwrap();
        for _ in 0..steps {
            st.step(m, &mut xg, &ui, &c).unwrap();
            st.step(m, &mut xw, &ui, &Current::NONE).unwrap();
        }
        let t = dt * f64::from(steps);
        let rel = relative(m, &xg, &c);
        let [vn, ve] = c.ned();
        let (pi, pw) = (m.pose(&xg), m.pose(&xw));
        prop_assert!((pi.north - vn * t - pw.north).abs() < 1e-5, "north {} vs {}", pi.north - vn * t, pw.north);
        prop_assert!((pi.east - ve * t - pw.east).abs() < 1e-5, "east {} vs {}", pi.east - ve * t, pw.east);
        for i in 0..m.state_dim() {
            let name = m.state_names()[i];
            if name == "x" || name == "y" { continue; }
            let tol = 1e-7 * (1.0 + xw[i].abs());
            prop_assert!((rel[i] - xw[i]).abs() < tol, "{} {}: {} vs {}", m.name(), name, rel[i], xw[i]);
        }
    }

    /// Rotating the NED frame (heading, position and current direction by θ) leaves the
    /// body-frame derivatives unchanged and rotates the position rates.
    #[test]
    fn kinematics_invariant_under_rotation(
        k in 0usize..3,
        theta in -3.2f64..3.2,
        speed in 0.0f64..1.5,
        dir in -3.2f64..3.2,
        v in -0.3f64..0.3,
        r in -0.005f64..0.005,
        psi in -3.2f64..3.2,
        delta in -0.1f64..0.1,
        north in -500.0f64..500.0,
        east in -500.0f64..500.0,
    ) {
        let m = model(k);
        let m = m.as_ref();
        let mut x = perturbed(m, v, r, psi, delta);
        let (ix, iy, ipsi) = (idx(m, "x").unwrap(), idx(m, "y").unwrap(), idx(m, "psi").unwrap());
        x[ix] = north;
        x[iy] = east;
        let ui = m.cruise_input();
        let c = Current::new(speed, dir);
        let (s, co) = theta.sin_cos();
        let mut xr = x.clone();
        xr[ix] = co * north - s * east;
        xr[iy] = s * north + co * east;
        xr[ipsi] = psi + theta;
        let cr = Current::new(speed, dir + theta);
        let mut d = vec![0.0; m.state_dim()];
        let mut dr = vec![0.0; m.state_dim()];
        m.derivatives(&x, &ui, &c, &mut d).unwrap();
        m.derivatives(&xr, &ui, &cr, &mut dr).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (a.abs() + b.abs()) + 1e-13;
        for i in 0..m.state_dim() {
            if i == ix || i == iy { continue; }
            prop_assert!(close(d[i], dr[i]), "{} {}: {} vs {}", m.name(), m.state_names()[i], d[i], dr[i]);
        }
        prop_assert!(close(co * d[ix] - s * d[iy], dr[ix]));
        prop_assert!(close(s * d[ix] + co * d[iy], dr[iy]));
    }

    /// Random command sequences never drive the rudder beyond its angle or rate limit,
    /// nor the shaft beyond its saturation.
    #[test]
    fn actuator_limits_hold(
        k in 0usize..3,
        euler in any::<bool>(),
        dt in prop::sample::select(vec![0.05, 0.1, 0.25, 0.5, 1.0]),
        cmds in prop::collection::vec((-2.0f64..2.0, 0.0f64..1.0, 1usize..60), 1..12),
    ) {
        let m = model(k);
        let m = m.as_ref();
        let integrator = if euler { Integrator::Euler } else { Integrator::Rk4 };
        let mut st = Stepper::for_model(m, integrator, dt).unwrap();
        let mut x = m.cruise_state();
        let mut ui = m.cruise_input();
        let id = idx(m, "delta").unwrap();
        let lim = m.rudder_limit();
        let rate = m.rudder_rate_limit();
        let n_max = m.input_bounds().get(1).map(|b| b.1);
        let iphi = idx(m, "phi");
        'run: for (rud, shaft, hold) in cmds {
            m.set_rudder_command(&mut ui, rud * lim);
            if let Some(nm) = n_max {
                // Shaft commands from 25 % to 150 % of the saturation.
                ui[1] = nm * (0.25 + 1.25 * shaft);
            }
            for _ in 0..hold {
                let before = x[id];
                let state = x.clone();
                if let Err(e) = st.step(m, &mut x, &ui, &Current::NONE) {
                    // Only a capsize may end a run (the container ship at full shaft
                    // speed can roll over in the model, see
                    // `container_capsize_is_reported_not_written`): it is reported as
                    // a divergence after the roll has passed 90°, with the state kept.
                    let rolled_over = iphi.is_some_and(|i| x[i].abs() > std::f64::consts::FRAC_PI_2);
                    prop_assert!(rolled_over, "{} failed without capsizing: {e}", m.name());
                    prop_assert!(matches!(e, helmsman_vessel::VesselError::NonFinite { .. }), "{e}");
                    prop_assert_eq!(&x, &state);
                    break 'run;
                }
                prop_assert!(x[id].abs() <= lim * (1.0 + 1e-12), "{} delta {}", m.name(), x[id]);
                prop_assert!((x[id] - before).abs() <= rate * dt * (1.0 + 1e-9), "{} rate", m.name());
                if let (Some(n), Some(nm)) = (m.shaft_speed(&x), n_max) {
                    prop_assert!(n.abs() <= nm * (1.0 + 1e-12), "{} n {}", m.name(), n);
                }
            }
        }
    }
}

/// The container ship at full shaft speed (160 rpm, twice its service speed), turned
/// with 4.7° then 10° of rudder and then steadied, rolls over in the model: the roll
/// angle passes 90° and the state diverges about 135 s in, at every step size (so it is
/// the model, not the integrator). The stepper reports the divergence as an error and
/// leaves the last finite state in place; it never writes a NaN.
#[test]
fn container_capsize_is_reported_not_written() {
    let m = Container::new();
    for (integrator, dt) in [
        (Integrator::Rk4, 0.01),
        (Integrator::Rk4, 0.1),
        (Integrator::Euler, 0.05),
    ] {
        let mut st = Stepper::for_model(&m, integrator, dt).unwrap();
        let mut x = m.cruise_state();
        let mut ui = m.cruise_input();
        ui[1] = Container::MAX_RPM;
        let mut t = 0.0;
        let mut failed = None;
        'run: for (rudder_deg, seconds) in [(0.0, 57.0), (4.7, 23.0), (10.0, 27.0), (0.0, 100.0)] {
            m.set_rudder_command(&mut ui, f64::to_radians(rudder_deg));
            for _ in 0..(seconds / dt).round() as usize {
                let before = x.clone();
                match st.step(&m, &mut x, &ui, &Current::NONE) {
                    Ok(()) => t += dt,
                    Err(e) => {
                        assert!(
                            matches!(e, helmsman_vessel::VesselError::NonFinite { .. }),
                            "{e}"
                        );
                        assert_eq!(x, before, "a failed step must leave the state as it was");
                        failed = Some(t);
                        break 'run;
                    }
                }
                assert!(x.iter().all(|v| v.is_finite()));
            }
        }
        let t = failed.unwrap_or_else(|| panic!("{integrator} dt {dt}: no capsize"));
        assert!(
            (125.0..140.0).contains(&t),
            "{integrator} dt {dt}: failed at {t} s"
        );
        assert!(
            x[7].abs() > std::f64::consts::FRAC_PI_2,
            "roll before the failure: {}",
            x[7]
        );
    }
}
