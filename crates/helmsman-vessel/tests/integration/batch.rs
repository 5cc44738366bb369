//! The batched step against the scalar stepper: the same bits (and the same errors) for
//! random states, inputs, currents and active flags, with both integrators.

use helmsman_vessel::{
    BatchModel, Container, Current, Integrator, LaneMath, Mariner, Stepper, Tanker, VesselBatch,
    VesselError, VesselModel,
};
use proptest::prelude::*;

fn model(k: usize) -> BatchModel {
    match k {
        0 => Mariner::new().into(),
        1 => Tanker::new().into(),
        _ => Container::new().into(),
    }
}

fn scalar(m: &BatchModel) -> Box<dyn VesselModel> {
    match m {
        BatchModel::Mariner(m) => Box::new(m.clone()),
        BatchModel::Tanker(m) => Box::new(m.clone()),
        BatchModel::Container(m) => Box::new(m.clone()),
        _ => unreachable!("the three models"),
    }
}

/// One vessel's draw: state perturbation, commands and current.
#[derive(Debug, Clone)]
struct Vessel {
    /// u offset, v, r, psi, delta, p, phi, shaft rpm, north, east.
    x: [f64; 10],
    /// rudder command, shaft command, depth.
    ui: [f64; 3],
    current: Current,
    active: bool,
}

fn vessel() -> impl Strategy<Value = Vessel> {
    (
        (
            -2.0f64..2.0,
            -1.0f64..1.0,
            -0.02f64..0.02,
            -12.0f64..12.0,
            -0.4f64..0.4,
            -0.02f64..0.02,
            -0.3f64..0.3,
            10.0f64..170.0,
            -1e4f64..1e4,
            -1e4f64..1e4,
        ),
        (-0.9f64..0.9, -200.0f64..200.0, 18.5f64..60.0),
        (prop_oneof![Just(0.0), 0.0f64..2.0], -7.0f64..7.0),
        prop::bool::weighted(0.85),
    )
        .prop_map(|(x, ui, (speed, direction), active)| Vessel {
            x: [x.0, x.1, x.2, x.3, x.4, x.5, x.6, x.7, x.8, x.9],
            ui: [ui.0, ui.1, ui.2],
            current: Current::new(speed, direction),
            active,
        })
}

/// The raw state and input of a draw for model `m`.
fn raw(m: &dyn VesselModel, d: &Vessel) -> (Vec<f64>, Vec<f64>) {
    let mut x = m.cruise_state();
    let l = m.state_layout();
    x[l.u] += d.x[0];
    x[l.v] = d.x[1];
    x[l.r] = d.x[2];
    x[l.psi] = d.x[3];
    x[l.delta] = d.x[4];
    x[l.north] = d.x[8];
    x[l.east] = d.x[9];
    if let Some(r) = l.roll {
        x[r.p] = d.x[5];
        x[r.phi] = d.x[6];
    }
    if let Some(s) = l.shaft {
        x[s] = d.x[7];
    }
    let mut ui = m.cruise_input();
    let il = m.input_layout();
    ui[il.rudder] = d.ui[0];
    if let Some(s) = il.shaft {
        ui[s] = d.ui[1];
    }
    if let Some(h) = il.depth {
        ui[h] = d.ui[2];
    }
    (x, ui)
}

/// Steps the batch and each vessel alone `steps` times; returns the largest relative
/// difference of a state component (0 when bitwise equal) and asserts equal outcomes.
fn compare(
    k: usize,
    integrator: Integrator,
    dt: f64,
    math: LaneMath,
    draws: &[Vessel],
    steps: usize,
) -> Result<f64, TestCaseError> {
    let bm = model(k);
    let m = scalar(&bm);
    let m = m.as_ref();
    let n = draws.len();
    let mut batch = VesselBatch::new(bm.clone(), integrator, dt, n)
        .unwrap()
        .with_math(math);
    let mut alone = Vec::new();
    for (i, d) in draws.iter().enumerate() {
        let (x, ui) = raw(m, d);
        batch.set_state(i, &x).unwrap();
        batch.set_input(i, &ui).unwrap();
        batch.set_current(i, d.current).unwrap();
        alone.push((x, ui, d.active, None::<VesselError>));
    }
    let mut active: Vec<bool> = draws.iter().map(|d| d.active).collect();
    let mut errors = vec![None; n];
    let mut stepper = Stepper::new(integrator, dt, m.state_dim()).unwrap();
    for _ in 0..steps {
        batch.step(&mut active, &mut errors).unwrap();
        for (i, (x, ui, on, err)) in alone.iter_mut().enumerate() {
            if *on && let Err(e) = stepper.step(m, x, ui, &draws[i].current) {
                *on = false;
                *err = Some(e);
            }
        }
    }
    let mut worst = 0.0f64;
    let mut y = vec![0.0; m.state_dim()];
    for (i, (x, _, on, err)) in alone.iter().enumerate() {
        batch.state(i, &mut y).unwrap();
        prop_assert_eq!(active[i], *on, "vessel {}", i);
        prop_assert_eq!(&errors[i], err, "vessel {}", i);
        for (a, b) in x.iter().zip(&y) {
            if math == LaneMath::Exact {
                prop_assert_eq!(a.to_bits(), b.to_bits(), "vessel {}: {:?} vs {:?}", i, x, y);
            }
            worst = worst.max((a - b).abs() / a.abs().max(1e-300));
        }
    }
    Ok(worst)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// With std's transcendental functions every vessel's steps and errors are the
    /// scalar stepper's, bit for bit, for 1 to 9 vessels (full and partial chunks).
    #[test]
    fn batch_equals_the_scalar_stepper_bitwise(
        k in 0usize..3,
        euler in any::<bool>(),
        dt in 0.05f64..0.5,
        draws in prop::collection::vec(vessel(), 1..10),
    ) {
        let integrator = if euler { Integrator::Euler } else { Integrator::Rk4 };
        compare(k, integrator, dt, LaneMath::Exact, &draws, 4)?;
    }

    /// With SIMD transcendental functions one step stays within 1e-12 relative of the
    /// scalar step, with the same outcomes.
    #[test]
    fn fast_lanes_stay_within_1e_12_of_the_scalar_step(
        k in 0usize..3,
        dt in 0.05f64..0.5,
        draws in prop::collection::vec(vessel(), 1..10),
    ) {
        let worst = compare(k, Integrator::Rk4, dt, LaneMath::Fast, &draws, 1)?;
        prop_assert!(worst <= 1e-12, "relative difference {worst:e}");
    }
}

/// Vessels outside their model's domain fail in the batch with the scalar stepper's
/// error and keep their state, beside vessels that step normally.
#[test]
fn failing_vessels_get_the_scalar_error_and_keep_their_state() {
    let cases: [(BatchModel, usize, f64); 3] = [
        // The Mariner at U = 0 (u = −U0), the tanker backing (u < 0), the container
        // ship with its shaft stopped (n = 0).
        (Mariner::new().into(), 0, -Mariner::NOMINAL_SPEED),
        (Tanker::new().into(), 0, -1.0),
        (Container::new().into(), 9, 0.0),
    ];
    for (bm, index, value) in cases {
        let m = scalar(&bm);
        let mut batch = VesselBatch::new(bm, Integrator::Rk4, 0.1, 5).unwrap();
        let mut bad = m.cruise_state();
        bad[index] = value;
        batch.set_state(3, &bad).unwrap();
        let mut active = [true; 5];
        let mut errors = vec![None; 5];
        batch.step(&mut active, &mut errors).unwrap();
        let mut st = Stepper::for_model(m.as_ref(), Integrator::Rk4, 0.1).unwrap();
        let mut x = bad.clone();
        let want = st.step(m.as_ref(), &mut x, &m.cruise_input(), &Current::NONE);
        assert!(want.is_err(), "{}", m.name());
        assert_eq!(errors[3].clone(), want.err(), "{}", m.name());
        assert_eq!(active, [true, true, true, false, true]);
        let mut y = vec![0.0; m.state_dim()];
        batch.state(3, &mut y).unwrap();
        assert_eq!(y, bad);
        batch.state(4, &mut y).unwrap();
        assert_ne!(y, m.cruise_state(), "{}: the others moved", m.name());
        assert!(
            errors
                .iter()
                .enumerate()
                .all(|(i, e)| i == 3 || e.is_none())
        );
    }
}

#[test]
fn bad_indices_and_lengths_are_errors() {
    let mut b = VesselBatch::new(Mariner::new(), Integrator::Euler, 0.1, 3).unwrap();
    assert!(matches!(
        b.set_state(3, &[0.0; 7]),
        Err(VesselError::Dimension { .. })
    ));
    assert!(matches!(
        b.set_state(0, &[0.0; 6]),
        Err(VesselError::Dimension { .. })
    ));
    assert!(matches!(
        b.set_input(0, &[0.0; 2]),
        Err(VesselError::Dimension { .. })
    ));
    assert!(matches!(
        b.set_current(0, Current::new(-1.0, 0.0)),
        Err(VesselError::OutOfRange { .. })
    ));
    let mut errors = vec![None; 3];
    assert!(matches!(
        b.step(&mut [true; 2], &mut errors),
        Err(VesselError::Dimension { .. })
    ));
    assert!(matches!(
        VesselBatch::new(Mariner::new(), Integrator::Rk4, 0.0, 3),
        Err(VesselError::OutOfRange { .. })
    ));
}
