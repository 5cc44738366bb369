//! Milliseconds per DDPG update: thesis networks (400/300), batch 64, 8 observations,
//! 1 action, CPU, 2 libtorch threads (`HELMSMAN_BENCH_THREADS` overrides). `update` includes sampling the minibatch from a
//! filled replay buffer; `update_on` is the network work alone on a fixed batch.
//! `td3-bc update_on` is the same fixed-batch update with the experiments' agent
//! (`configs/agents/td3-bc.toml`: twin critics, target smoothing, policy delay 2,
//! behaviour cloning under an active guide, pre-activation penalty).
//! Also prints the FLOP count of one update. Reference: `benches/ddpg_update_torch.py`.

#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::{Criterion, criterion_group, criterion_main};
use helmsman_ddpg::net::forward_flops;
use helmsman_ddpg::{DdpgAgent, DdpgConfig};
use helmsman_env::BoxSpace;
use helmsman_rl::{Agent, Transition};
use rand::{Rng, SeedableRng};

/// libtorch threads: 2, or `HELMSMAN_BENCH_THREADS`.
fn threads() -> usize {
    std::env::var("HELMSMAN_BENCH_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2)
}

fn agent(base: DdpgConfig) -> DdpgAgent {
    let config = DdpgConfig {
        replay_capacity: 100_000,
        threads: threads(),
        ..base
    };
    let mut agent = DdpgAgent::new(
        config,
        8,
        &BoxSpace {
            low: vec![-0.6],
            high: vec![0.6],
        },
    )
    .expect("agent");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for _ in 0..10_000 {
        let o: Vec<f64> = (0..8).map(|_| rng.random_range(-1.0..1.0)).collect();
        let n: Vec<f64> = (0..8).map(|_| rng.random_range(-1.0..1.0)).collect();
        let u = [rng.random_range(-0.6..0.6)];
        agent
            .observe(Transition {
                obs: &o,
                action: &u,
                reward: rng.random_range(-1.0..0.0),
                next_obs: &n,
                terminated: false,
                truncated: false,
                demonstration: false,
            })
            .expect("observe");
    }
    agent
}

fn bench(c: &mut Criterion) {
    let mut a = agent(DdpgConfig::default());
    let (al, cl) = a.layouts();
    let (fa, fc) = (forward_flops(al, 64), forward_flops(cl, 64));
    // target actor + target critic forward; critic forward + backward (weight and input
    // gradients, ≈ 2 forwards); actor forward, critic forward, critic input-gradient
    // backward (≈ 1 forward), actor backward (≈ 2 forwards).
    let total = 4 * fa + 6 * fc;
    eprintln!("forward FLOPs at batch 64: actor {fa}, critic {fc}; one update ≈ {total} FLOPs");
    let mut g = c.benchmark_group(format!("ddpg-{}-threads", threads()));
    g.bench_function("update", |b| b.iter(|| a.update().expect("update")));
    let batch = a.replay().clone().sample(64).expect("batch");
    g.bench_function("update_on (fixed batch)", |b| {
        b.iter(|| a.update_on(&batch).expect("update"))
    });
    let td3_bc = DdpgConfig::from_toml_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../configs/agents/td3-bc.toml"
        ))
        .expect("configs/agents/td3-bc.toml"),
    )
    .expect("td3-bc config");
    let mut t = agent(DdpgConfig {
        // a guide whose probability stays 1, so that the cloning term is always computed
        guide: Some(helmsman_rl::GuideConfig {
            omega: 1.0,
            probability: helmsman_rl::Schedule::Constant { value: 1.0 },
            unit: helmsman_rl::ScheduleUnit::Episode,
            noise: false,
        }),
        ..td3_bc
    });
    g.bench_function("td3-bc update_on (fixed batch)", |b| {
        b.iter(|| t.update_on(&batch).expect("update"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
