//! The lanes' derivatives against the scalar models' `derivatives`, component by
//! component, bit for bit with std's trigonometry. (A state after a step hides most
//! rounding differences of ẋ, the increments being far smaller than the state; this
//! compares ẋ itself. SIMD trigonometry is checked on states, in the integration
//! tests: components of ẋ that cancel have no useful relative bound.)

use proptest::prelude::*;

use super::current::{LaneCurrent, LaneModel, derivatives};
use super::lanes::{Exact, LANES, Simd, Trig, V, lanes};
use crate::{Container, Current, Mariner, Tanker, VesselModel};

/// One lane's draw: a state near cruise (offsets), an input and a current.
type Draw = ([f64; 10], [f64; 3], (f64, f64));

fn draw() -> impl Strategy<Value = Draw> {
    (
        prop::array::uniform10(-1.0f64..1.0),
        (-0.9f64..0.9, -200.0f64..200.0, 18.5f64..60.0),
        (prop_oneof![Just(0.0), 0.0f64..2.0], -7.0f64..7.0),
    )
        .prop_map(|(x, ui, c)| (x, [ui.0, ui.1, ui.2], c))
}

/// The raw state and input of a draw: u ± 2 m/s, v ± 1 m/s, r ± 0.02 rad/s, ψ ± 12 rad,
/// δ ± 0.4 rad, p ± 0.02 rad/s, φ ± 0.3 rad, n 10–170 rpm, positions ± 10 km.
fn raw<M: VesselModel>(m: &M, d: &Draw) -> (Vec<f64>, Vec<f64>, Current) {
    let (o, u, c) = d;
    let mut x = m.cruise_state();
    let l = m.state_layout();
    x[l.u] += 2.0 * o[0];
    x[l.v] = o[1];
    x[l.r] = 0.02 * o[2];
    x[l.psi] = 12.0 * o[3];
    x[l.delta] = 0.4 * o[4];
    x[l.north] = 1e4 * o[8];
    x[l.east] = 1e4 * o[9];
    if let Some(r) = l.roll {
        x[r.p] = 0.02 * o[5];
        x[r.phi] = 0.3 * o[6];
    }
    if let Some(s) = l.shaft {
        x[s] = 90.0 + 80.0 * o[7];
    }
    let mut ui = m.cruise_input();
    let il = m.input_layout();
    ui[il.rudder] = u[0];
    if let Some(s) = il.shaft {
        ui[s] = u[1];
    }
    if let Some(h) = il.depth {
        ui[h] = u[2];
    }
    (x, ui, Current::new(c.0, c.1))
}

/// The largest relative difference between the lanes' ẋ and the scalar ẋ (0 when
/// bitwise equal; lanes the batch flags or the scalar model rejects are skipped, and
/// they must agree).
fn worst<T: Trig, M: LaneModel<D, I>, const D: usize, const I: usize>(
    m: &M,
    draws: &[Draw; LANES],
    bitwise: bool,
) -> Result<f64, TestCaseError> {
    let raws = draws.each_ref().map(|d| raw(m, d));
    let x: [V; D] = std::array::from_fn(|k| V::new(raws.each_ref().map(|r| r.0[k])));
    let ui: [V; I] = std::array::from_fn(|k| V::new(raws.each_ref().map(|r| r.1[k])));
    let cur = LaneCurrent::new(&raws.each_ref().map(|r| r.2));
    let mut out = [V::ZERO; D];
    let bad = lanes(derivatives::<T, M, D, I>(m, &x, &ui, &cur, &mut out));
    let mut worst = 0.0f64;
    for (l, (xs, us, c)) in raws.iter().enumerate() {
        let mut dx = vec![0.0; D];
        let ok = m.derivatives(xs, us, c, &mut dx).is_ok();
        prop_assert!(
            ok || bad[l],
            "lane {}: the scalar model fails, the lanes do not",
            l
        );
        if !ok || bad[l] {
            continue;
        }
        for k in 0..D {
            let (a, b) = (dx[k], out[k].to_array()[l]);
            if bitwise {
                prop_assert_eq!(a.to_bits(), b.to_bits(), "lane {} component {}", l, k);
            }
            worst = worst.max((a - b).abs() / a.abs().max(1e-300));
        }
    }
    Ok(worst)
}

fn bitwise<M: LaneModel<D, I>, const D: usize, const I: usize>(
    m: &M,
    draws: &[Draw; LANES],
) -> Result<(), TestCaseError> {
    let w = worst::<Exact, M, D, I>(m, draws, true)?;
    prop_assert_eq!(w, 0.0);
    // The SIMD lanes run too (no lane flagged that the exact lanes take).
    worst::<Simd, M, D, I>(m, draws, false)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn lane_derivatives_equal_the_scalar_models(
        draws in prop::array::uniform4(draw()),
    ) {
        bitwise(&Mariner::new(), &draws)?;
        bitwise(&Tanker::new(), &draws)?;
        bitwise(&Container::new(), &draws)?;
    }
}
