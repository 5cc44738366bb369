//! Environment steps of 1 s (ten RK4 substeps, path tracking, observation, reward) with
//! a current, per vessel: N sub-environments of a [`BatchEnv`] in lockstep (N = 1, 4,
//! 16, 64, 1024) against one [`PathFollowingEnv`] stepped alone, for each model, on
//! the straight training line under a heading-hold law; episodes that end are reset.
//!
//! Criterion reports one call (a step of all N sub-environments) per iteration. After
//! its report the bench times both paths again itself (median of 7 runs of at least
//! 0.2 s each, one after the other in this process) and prints one line per model and
//! N: `rollouts model=<m> n=<N> batched_ns_per_vessel_step=<x> scalar_ns_per_step=<y>`
//! (`cargo xtask bench rollouts`).

#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput};
use helmsman_env::{
    BatchEnv, CurrentConfig, CurrentMode, Env, EnvConfig, PathFollowingEnv, VesselKind,
};

const SIZES: [usize; 5] = [1, 4, 16, 64, 1024];
const KINDS: [VesselKind; 3] = [
    VesselKind::Mariner,
    VesselKind::Tanker,
    VesselKind::Container,
];

fn config(vessel: VesselKind) -> EnvConfig {
    EnvConfig {
        vessel,
        current: CurrentConfig {
            mode: CurrentMode::Random,
            speed_range: [0.2, 1.0],
            ..CurrentConfig::default()
        },
        ..EnvConfig::default()
    }
}

/// The heading-hold law towards the path direction (straight-minimal observation:
/// obs[2] = ψ̃, obs[3] = r), in the model's rudder convention.
fn law(sign: f64, obs: &[f64]) -> f64 {
    (sign * (-2.0 * obs[2] - 40.0 * obs[3])).clamp(-1.0, 1.0)
}

/// One environment stepped alone.
struct Scalar {
    env: PathFollowingEnv,
    obs: Vec<f64>,
    seed: u64,
}

impl Scalar {
    fn new(kind: VesselKind) -> Self {
        let mut env = PathFollowingEnv::new(config(kind)).expect("env");
        let obs = env.reset(0).expect("reset").0;
        Self { env, obs, seed: 0 }
    }

    fn step(&mut self) {
        let a = law(self.env.rudder_sign(), &self.obs);
        let s = self.env.step(black_box(&[a])).expect("step");
        if s.terminated || s.truncated {
            self.seed += 1;
            self.obs = self.env.reset(self.seed).expect("reset").0;
        } else {
            self.obs = s.observation;
        }
    }
}

/// N sub-environments in lockstep.
struct Batched {
    envs: BatchEnv,
    obs: Vec<Vec<f64>>,
    actions: Vec<f64>,
    seed: u64,
}

impl Batched {
    fn new(kind: VesselKind, n: usize) -> Self {
        let mut envs = BatchEnv::new(config(kind), n).expect("batch");
        let obs = (0..n)
            .map(|i| envs.env_mut(i).reset(i as u64).expect("reset").0)
            .collect();
        Self {
            envs,
            obs,
            actions: vec![0.0; n],
            seed: n as u64,
        }
    }

    fn step(&mut self) {
        let sign = self.envs.envs()[0].rudder_sign();
        for (a, o) in self.actions.iter_mut().zip(&self.obs) {
            *a = law(sign, o);
        }
        let steps = self
            .envs
            .step(black_box(&self.actions), None)
            .expect("actions");
        for (i, s) in steps.into_iter().enumerate() {
            let s = s.expect("stepped").expect("step");
            if s.terminated || s.truncated {
                self.seed += 1;
                self.obs[i] = self.envs.env_mut(i).reset(self.seed).expect("reset").0;
            } else {
                self.obs[i] = s.observation;
            }
        }
    }
}

fn bench(c: &mut Criterion) {
    for kind in KINDS {
        let mut g = c.benchmark_group(format!("rollouts/{}", kind.name()));
        g.throughput(Throughput::Elements(1));
        let mut one = Scalar::new(kind);
        g.bench_function("scalar", |b| b.iter(|| one.step()));
        for n in SIZES {
            let mut batch = Batched::new(kind, n);
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new("batched", n), &n, |b, _| {
                b.iter(|| batch.step());
            });
        }
        g.finish();
    }
}

/// Median seconds per call of `f` over 7 runs of at least 0.2 s each.
fn median_secs(mut f: impl FnMut()) -> f64 {
    let mut calls = 1u32;
    loop {
        let t = Instant::now();
        for _ in 0..calls {
            f();
        }
        if t.elapsed() >= Duration::from_millis(50) {
            break;
        }
        calls *= 2;
    }
    let calls = calls * 4;
    let mut runs: Vec<f64> = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..calls {
                f();
            }
            t.elapsed().as_secs_f64() / f64::from(calls)
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[3]
}

fn report() {
    for kind in KINDS {
        let mut one = Scalar::new(kind);
        let scalar = median_secs(|| one.step()) * 1e9;
        for n in SIZES {
            let mut batch = Batched::new(kind, n);
            let batched = median_secs(|| batch.step()) * 1e9 / n as f64;
            println!(
                "rollouts model={} n={n} batched_ns_per_vessel_step={batched:.0} \
                 scalar_ns_per_step={scalar:.0}",
                kind.name()
            );
        }
    }
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
    report();
}
