//! Cost of one LOS autopilot command and of a Nomoto fit.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use helmsman_los::nomoto::fit_step_response;
use helmsman_los::{
    HeadingAutopilot, LosAutopilot, LosGuidance, LosInput, NomotoModel, PathErrors,
};

fn bench(c: &mut Criterion) {
    let m = NomotoModel::new(0.0848, 19.04).unwrap();
    let ap = LosAutopilot::new(
        LosGuidance::new(402.0, Default::default()).unwrap(),
        HeadingAutopilot::new(m, 0.2, 0.698).unwrap(),
    );
    let input = LosInput {
        psi: 0.1,
        r: 0.002,
        beta: 0.01,
        path: PathErrors {
            y_e: 120.0,
            y_e_dot: -3.0,
            gamma_p: 3.0,
            gamma_p_dot: 0.001,
        },
    };
    c.bench_function("los_command", |b| {
        b.iter(|| ap.command(black_box(&input)).unwrap())
    });

    let time: Vec<f64> = (0..=50_000).map(|i| f64::from(i) * 0.1).collect();
    let r: Vec<f64> = time
        .iter()
        .map(|&t| m.step_response(0.0, 0.0873, t))
        .collect();
    c.bench_function("nomoto_fit_50k_samples", |b| {
        b.iter(|| fit_step_response(black_box(&time), black_box(&r), 0.0873).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
