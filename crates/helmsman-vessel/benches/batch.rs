//! One vessel-step of 1 s (ten RK4 substeps of 0.1 s, a 0.5 m/s current towards 45°, a
//! 10° rudder command) per vessel: the batched step at N = 1, 4, 16, 64, 1024 vessels
//! (std's trigonometry per lane, `exact`, and SIMD trigonometry, `fast`) against the
//! scalar stepper. Criterion reports the time of one 1 s step of all N vessels; divide
//! by N for the time per vessel-step.

#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use helmsman_vessel::{
    BatchModel, Container, Current, Integrator, LaneMath, Mariner, Stepper, Tanker, VesselBatch,
    VesselModel,
};

const SUBSTEPS: usize = 10;
const H: f64 = 0.1;

fn models() -> Vec<(BatchModel, Box<dyn VesselModel>)> {
    vec![
        (Mariner::new().into(), Box::new(Mariner::new())),
        (Tanker::new().into(), Box::new(Tanker::new())),
        (Container::new().into(), Box::new(Container::new())),
    ]
}

fn bench(c: &mut Criterion) {
    let current = Current::from_degrees(0.5, 45.0);
    for (bm, m) in models() {
        let m = m.as_ref();
        let mut g = c.benchmark_group(format!("vessel_step_1s/{}", m.name()));
        let x0 = m.cruise_state();
        let mut ui = m.cruise_input();
        m.set_rudder_command(&mut ui, 10f64.to_radians());
        let mut st = Stepper::for_model(m, Integrator::Rk4, H).unwrap();
        let mut x = x0.clone();
        g.throughput(Throughput::Elements(1));
        g.bench_function("scalar", |b| {
            b.iter(|| {
                x.copy_from_slice(&x0);
                for _ in 0..SUBSTEPS {
                    st.step(m, black_box(&mut x), &ui, &current).unwrap();
                }
            });
        });
        for math in [LaneMath::Exact, LaneMath::Fast] {
            for n in [1usize, 4, 16, 64, 1024] {
                let mut batch = VesselBatch::new(bm.clone(), Integrator::Rk4, H, n)
                    .unwrap()
                    .with_math(math);
                for i in 0..n {
                    batch.set_input(i, &ui).unwrap();
                    batch.set_current(i, current).unwrap();
                }
                let mut active = vec![true; n];
                let mut errors = vec![None; n];
                let name = format!("{math:?}").to_lowercase();
                g.throughput(Throughput::Elements(n as u64));
                g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                    b.iter(|| {
                        for i in 0..n {
                            batch.set_state(i, &x0).unwrap();
                        }
                        for _ in 0..SUBSTEPS {
                            batch.step(&mut active, &mut errors).unwrap();
                        }
                        black_box(&batch);
                    });
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
