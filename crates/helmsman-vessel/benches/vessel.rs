//! One derivative evaluation, one RK4 step and a 1000-step RK4 rollout of each model,
//! from its cruise state with a 10° rudder command, still water and with a current.

#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use helmsman_vessel::{Container, Current, Integrator, Mariner, Stepper, Tanker, VesselModel};

fn models() -> Vec<Box<dyn VesselModel>> {
    vec![
        Box::new(Mariner::new()),
        Box::new(Tanker::new()),
        Box::new(Container::new()),
    ]
}

fn bench(c: &mut Criterion) {
    let current = Current::from_degrees(0.5, 45.0);
    let mut g = c.benchmark_group("vessel");
    for m in models() {
        let m = m.as_ref();
        let x0 = m.cruise_state();
        let mut ui = m.cruise_input();
        m.set_rudder_command(&mut ui, 10f64.to_radians());
        let mut dx = vec![0.0; m.state_dim()];
        g.bench_function(format!("derivatives/{}", m.name()), |b| {
            b.iter(|| {
                m.derivatives(black_box(&x0), black_box(&ui), &Current::NONE, &mut dx)
                    .unwrap();
                black_box(&dx);
            });
        });
        let mut st = Stepper::for_model(m, Integrator::Rk4, 0.1).unwrap();
        let mut x = x0.clone();
        g.bench_function(format!("rk4_step/{}", m.name()), |b| {
            b.iter(|| {
                x.copy_from_slice(&x0);
                st.step(m, black_box(&mut x), black_box(&ui), &Current::NONE)
                    .unwrap();
            });
        });
        g.bench_function(format!("rk4_step_current/{}", m.name()), |b| {
            b.iter(|| {
                x.copy_from_slice(&x0);
                st.step(m, black_box(&mut x), black_box(&ui), &current)
                    .unwrap();
            });
        });
        g.bench_function(format!("rk4_rollout_1000/{}", m.name()), |b| {
            b.iter(|| {
                x.copy_from_slice(&x0);
                for _ in 0..1000 {
                    st.step(m, &mut x, black_box(&ui), &Current::NONE).unwrap();
                }
                black_box(&x);
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
