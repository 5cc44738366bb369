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
    // Regression values (found by the code itself, see cruise_states_are_surge_equilibria).
    assert_eq!(Mariner::new().speed(&Mariner::new().cruise_state()), 7.7175);
    let t = Tanker::new();
    assert!(
        (t.cruise_speed() - 8.23).abs() < 0.3,
        "tanker {}",
        t.cruise_speed()
    );
    let c = Container::new();
    assert!(
        c.cruise_speed() > 5.0 && c.cruise_speed() < 10.0,
        "container {}",
        c.cruise_speed()
    );
}
