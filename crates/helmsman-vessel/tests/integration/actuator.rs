//! The rudder actuator option: MSS's rate-limited servo (default) against the thesis's
//! appendix rudder δ̇ = δ_c − δ without a rate limit.

use helmsman_vessel::{
    Container, Current, Integrator, Mariner, RudderActuator, Stepper, Tanker, VesselModel,
};

fn pairs() -> Vec<(Box<dyn VesselModel>, Box<dyn VesselModel>)> {
    let u = RudderActuator::Unlimited;
    vec![
        (
            Box::new(Mariner::new()),
            Box::new(Mariner::new().with_actuator(u)),
        ),
        (
            Box::new(Tanker::new()),
            Box::new(Tanker::new().with_actuator(u)),
        ),
        (
            Box::new(Container::new()),
            Box::new(Container::new().with_actuator(u)),
        ),
    ]
}

fn deriv(m: &dyn VesselModel, x: &[f64], ui: &[f64]) -> Vec<f64> {
    let mut dx = vec![0.0; m.state_dim()];
    m.derivatives(x, ui, &Current::NONE, &mut dx).unwrap();
    dx
}

#[test]
fn mss_is_the_default() {
    assert_eq!(RudderActuator::default(), RudderActuator::Mss);
    assert_eq!(Tanker::new().actuator(), RudderActuator::Mss);
    assert_eq!(
        Tanker::new().with_actuator(RudderActuator::Mss),
        Tanker::new()
    );
    assert_eq!(
        Mariner::new().with_actuator(RudderActuator::Mss),
        Mariner::new()
    );
    assert_eq!(
        Container::new().with_actuator(RudderActuator::Mss),
        Container::new()
    );
}

/// Without a rate limit δ̇ = δ_c − δ for any command inside the angle limit, the
/// command clamped beyond it; only δ̇ differs from MSS, every other derivative is the
/// same (the hull sees δ, not δ̇).
#[test]
fn unlimited_rudder_is_the_unit_lag_of_the_clamped_command() {
    for (mss, free) in pairs() {
        let name = mss.name();
        let (lim, rate) = (mss.rudder_limit(), mss.rudder_rate_limit());
        assert_eq!(free.rudder_rate_limit(), f64::INFINITY);
        assert_eq!(free.rudder_limit(), lim);
        let i = mss.state_layout().delta;
        // The Mariner's MSS model negates its command: δ follows −ui.
        let sign = if name == "mariner" { -1.0 } else { 1.0 };
        for (cmd, delta) in [(0.9 * lim, 0.0), (-0.5 * lim, 0.4 * lim), (3.0 * lim, 0.0)] {
            let mut x = mss.cruise_state();
            let mut ui = mss.cruise_input();
            x[i] = delta;
            mss.set_rudder_command(&mut ui, cmd);
            let target = sign * cmd.clamp(-lim, lim);
            let (a, b) = (deriv(mss.as_ref(), &x, &ui), deriv(free.as_ref(), &x, &ui));
            assert_eq!(b[i], target - delta, "{name} {cmd}");
            assert_eq!(free.rudder_rate(&x, &ui), b[i], "{name}");
            let want_mss = (target - delta).clamp(-rate, rate);
            assert!(
                (a[i] - want_mss).abs() < 1e-15,
                "{name}: {} vs {want_mss}",
                a[i]
            );
            for k in (0..a.len()).filter(|&k| k != i) {
                assert_eq!(a[k], b[k], "{name} component {k}");
            }
        }
    }
}

/// A 5° step from amidships: the tanker's unlimited rudder follows
/// δ(t) = 5° (1 − e^{−t}); MSS's ramps at 2.33 °/s while δ_c − δ exceeds that rate, so
/// δ(1 s) = 2.33° (against 5° (1 − e^{−1}) = 3.16° without the limit).
#[test]
fn tanker_rudder_step_follows_the_closed_forms() {
    let step = 5f64.to_radians();
    for (actuator, at_1s) in [
        (RudderActuator::Mss, 2.33f64.to_radians()),
        (RudderActuator::Unlimited, step * (1.0 - (-1.0f64).exp())),
    ] {
        let m = Tanker::new().with_actuator(actuator);
        let mut x = m.cruise_state();
        let mut ui = m.cruise_input();
        m.set_rudder_command(&mut ui, step);
        let mut st = Stepper::for_model(&m, Integrator::Rk4, 0.01).unwrap();
        for _ in 0..100 {
            st.step(&m, &mut x, &ui, &Current::NONE).unwrap();
        }
        let d = m.rudder_angle(&x);
        assert!((d - at_1s).abs() < 1e-9, "{actuator:?}: {d} vs {at_1s}");
    }
}
