//! Milliseconds per DDPG update: thesis networks (400/300), batch 64, 8 observations,
//! 1 action, CPU, 2 libtorch threads (`HELMSMAN_BENCH_THREADS` overrides). `update` includes sampling the minibatch from a
//! filled replay buffer; `update_on` is the network work alone on a fixed batch.
//! `td3-bc update_on` is the same fixed-batch update with the experiments' agent
//! (`configs/agents/td3-bc.toml`: twin critics, target smoothing, policy delay 2,
//! behaviour cloning under an active guide, pre-activation penalty).
//! Also prints the FLOP count of one update. Reference: `benches/ddpg_update_torch.py`.
//!
//! `population/P=<P> threads=<T>`: one [`Population::update`] of `P` members of the
//! experiments' agent (`configs/agents/td3-bc-demos.toml` under an always-on guide, each
//! member with its own seed and filled replay buffer) at `T` libtorch threads, for
//! P = 1, 4, 12, 24 and T = 1, 2; P = 1 is the single agent's `DdpgAgent::update`, the
//! path a training takes today. After criterion's report the bench prints one line per
//! population case, `population P=<P> threads=<T> agent_updates_per_s=<X>`, X being
//! P divided by the median time of one update over criterion's measurement samples, and
//! then the rates of two single agents, and of two 4-member populations, updating side
//! by side on one thread each (as the experiments run two jobs on two cores; the first is
//! the machine's throughput without populations).
//!
//! `act/…`: one greedy action of the experiments' agent at one libtorch thread, of a
//! single agent and of a member of a 4-member population (whose row of the stack is
//! padded so that its bits do not depend on its place).

#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::Criterion;
use helmsman_ddpg::net::forward_flops;
use helmsman_ddpg::{DdpgAgent, DdpgConfig, Population};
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

fn space() -> BoxSpace {
    BoxSpace {
        low: vec![-0.6],
        high: vec![0.6],
    }
}

/// 10 000 random transitions (a tenth of them demonstrations) from generator `seed`,
/// handed to `push`.
fn fill(seed: u64, mut push: impl FnMut(Transition<'_>)) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..10_000 {
        let o: Vec<f64> = (0..8).map(|_| rng.random_range(-1.0..1.0)).collect();
        let n: Vec<f64> = (0..8).map(|_| rng.random_range(-1.0..1.0)).collect();
        let u = [rng.random_range(-0.6..0.6)];
        push(Transition {
            obs: &o,
            action: &u,
            reward: rng.random_range(-1.0..0.0),
            next_obs: &n,
            terminated: false,
            truncated: false,
            demonstration: rng.random_range(0.0..1.0) < 0.1,
        });
    }
}

fn agent(base: DdpgConfig) -> DdpgAgent {
    let config = DdpgConfig {
        replay_capacity: 100_000,
        threads: threads(),
        ..base
    };
    let mut agent = DdpgAgent::new(config, 8, &space()).expect("agent");
    fill(1, |t| agent.observe(t).expect("observe"));
    agent
}

/// A guide whose probability stays 1, so that the cloning term is always computed.
fn always_guided() -> helmsman_rl::GuideConfig {
    helmsman_rl::GuideConfig {
        omega: 1.0,
        probability: helmsman_rl::Schedule::Constant { value: 1.0 },
        unit: helmsman_rl::ScheduleUnit::Episode,
        noise: false,
    }
}

fn agent_config(file: &str) -> DdpgConfig {
    let path = format!("{}/../../configs/agents/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("agent config");
    DdpgConfig {
        guide: Some(always_guided()),
        ..DdpgConfig::from_toml_str(&text).expect("agent config parses")
    }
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
    let mut t = agent(agent_config("td3-bc.toml"));
    g.bench_function("td3-bc update_on (fixed batch)", |b| {
        b.iter(|| t.update_on(&batch).expect("update"))
    });
    g.finish();
}

/// `(members, threads, seconds per update of each measurement sample)` of every
/// population case run.
static SAMPLES: Mutex<Vec<(usize, usize, Vec<f64>)>> = Mutex::new(Vec::new());

/// Times `iters` calls of `f` at `threads` libtorch threads and records the sample.
fn timed(p: usize, threads: usize, iters: u64, f: &mut dyn FnMut()) -> Duration {
    tch::set_num_threads(threads as i32);
    let start = Instant::now();
    for _ in 0..iters {
        f();
    }
    let d = start.elapsed();
    let mut all = SAMPLES.lock().expect("samples");
    match all.iter_mut().find(|(q, t, _)| *q == p && *t == threads) {
        Some((_, _, v)) => v.push(d.as_secs_f64() / iters as f64),
        None => all.push((p, threads, vec![d.as_secs_f64() / iters as f64])),
    }
    d
}

fn population(c: &mut Criterion) {
    let config = DdpgConfig {
        replay_capacity: 100_000,
        ..agent_config("td3-bc-demos.toml")
    };
    let mut g = c.benchmark_group("population");
    for p in [1usize, 4, 12, 24] {
        for threads in [1usize, 2] {
            let id = format!("P={p} threads={threads}");
            let config = DdpgConfig {
                threads,
                ..config.clone()
            };
            if p == 1 {
                let mut a = DdpgAgent::new(config, 8, &space()).expect("agent");
                fill(1, |t| a.observe(t).expect("observe"));
                g.bench_function(&id, |b| {
                    b.iter_custom(|n| {
                        timed(p, threads, n, &mut || {
                            a.update().expect("update");
                        })
                    })
                });
                continue;
            }
            let configs = (0..p as u64)
                .map(|s| DdpgConfig {
                    seed: s,
                    ..config.clone()
                })
                .collect();
            let mut pop = Population::new(configs, 8, &[space()]).expect("population");
            for i in 0..p {
                fill(i as u64 + 1, |t| pop.observe(i, t).expect("observe"));
            }
            g.bench_function(&id, |b| {
                b.iter_custom(|n| timed(p, threads, n, &mut || drop(pop.update().expect("update"))))
            });
        }
    }
    g.finish();
}

/// Time of one greedy action, single agent against population member.
fn act(c: &mut Criterion) {
    let config = DdpgConfig {
        threads: 1,
        ..agent_config("td3-bc-demos.toml")
    };
    let single = DdpgAgent::new(config.clone(), 8, &space()).expect("agent");
    let configs = (0..4)
        .map(|s| DdpgConfig {
            seed: s,
            ..config.clone()
        })
        .collect();
    let pop = Population::new(configs, 8, &[space()]).expect("population");
    let x = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8];
    let mut g = c.benchmark_group("act");
    g.bench_function("single agent", |b| b.iter(|| single.act(&x).expect("act")));
    g.bench_function("member 1 of 4", |b| b.iter(|| pop.act(1, &x).expect("act")));
    g.finish();
}

/// The rate lines, from the last `sample_size` samples of each case (its measurement;
/// the earlier ones are the warm-up's).
fn report(sample_size: usize) {
    let all = SAMPLES.lock().expect("samples");
    for (p, threads, v) in all.iter() {
        let mut m: Vec<f64> = v[v.len().saturating_sub(sample_size)..].to_vec();
        m.sort_by(f64::total_cmp);
        let median = m[m.len() / 2];
        println!(
            "population P={p} threads={threads} agent_updates_per_s={:.1}",
            *p as f64 / median
        );
    }
}

/// Something that makes one update of all its members.
trait Learner: Send {
    fn step(&mut self);
}

impl Learner for DdpgAgent {
    fn step(&mut self) {
        self.update().expect("update");
    }
}

impl Learner for Population {
    fn step(&mut self) {
        drop(self.update().expect("update"));
    }
}

/// A learner of `members` members (a single agent for 1) of the experiments' agent at
/// one libtorch thread, its replay buffers filled from seeds `seed..`.
fn learner(members: usize, seed: u64) -> Box<dyn Learner> {
    let config = DdpgConfig {
        replay_capacity: 100_000,
        threads: 1,
        ..agent_config("td3-bc-demos.toml")
    };
    let with_seed = |s: u64| DdpgConfig {
        seed: s,
        ..config.clone()
    };
    if members == 1 {
        let mut a = DdpgAgent::new(with_seed(seed), 8, &space()).expect("agent");
        fill(seed + 1, |t| a.observe(t).expect("observe"));
        return Box::new(a);
    }
    let configs = (0..members as u64).map(|i| with_seed(seed + i)).collect();
    let mut pop = Population::new(configs, 8, &[space()]).expect("population");
    for i in 0..members {
        fill(seed + i as u64 + 1, |t| pop.observe(i, t).expect("observe"));
    }
    Box::new(pop)
}

/// Agent-updates per second of two learners of `members` members each (one libtorch
/// thread each) updating at the same time on two threads, as the experiments run two
/// jobs on two cores; for one member, the machine's throughput without populations,
/// which `P=1 threads=1` alone overstates when the two compete for caches and memory.
/// The median over 7 samples of 40 updates each (after one of warm-up).
fn side_by_side(members: usize) -> f64 {
    tch::set_num_threads(1);
    let mut learners: Vec<Box<dyn Learner>> =
        (0..2u64).map(|k| learner(members, 100 * k)).collect();
    let mut rates: Vec<f64> = (0..8)
        .map(|_| {
            let start = Instant::now();
            std::thread::scope(|s| {
                for l in &mut learners {
                    s.spawn(move || {
                        for _ in 0..40 {
                            l.step();
                        }
                    });
                }
            });
            (2 * 40 * members) as f64 / start.elapsed().as_secs_f64()
        })
        .skip(1) // warm-up
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[rates.len() / 2]
}

/// GFLOP/s of libtorch's `bmm` on twelve `[64, 400] × [400, 300]` products (the stacked
/// second layer of a 12-member population) at `threads` threads, in `kind` (`Float`, the
/// learner's precision, or `BFloat16`, which this machine's AMX units multiply about 3.5×
/// faster): the matmul rate the population update is measured against. Median of 7
/// samples of 50 products.
fn bmm_rate(threads: i32, kind: tch::Kind) -> f64 {
    use tch::{Device, Tensor};
    tch::set_num_threads(threads);
    let a = Tensor::randn([12, 64, 400], (kind, Device::Cpu));
    let b = Tensor::randn([12, 400, 300], (kind, Device::Cpu));
    let flop = 2.0 * 12.0 * 64.0 * 400.0 * 300.0;
    median_rate(|| drop(a.bmm(&b)), flop / 1e9)
}

/// Milliseconds of one element-wise pass (`lerp_`, as in Adam's first moment and the soft
/// target update) over the parameters of `members` members of the bench's learner
/// (actor and twin critics) at `threads` threads: the unit of the update's
/// element-wise work, which stacking does not shrink. Median of 7 samples of 50 passes.
fn pass_ms(members: i64, threads: i32) -> f64 {
    use tch::{Device, Kind, Tensor};
    tch::set_num_threads(threads);
    let n = members * params_per_member();
    let x = Tensor::randn([n], (Kind::Float, Device::Cpu));
    let mut y = Tensor::randn([n], (Kind::Float, Device::Cpu));
    1e3 / median_rate(|| drop(y.lerp_(&x, 0.1)), 1.0)
}

/// Parameters of one member of the bench's learner: its actor and its two critics.
fn params_per_member() -> i64 {
    use helmsman_ddpg::net::{Layout, NetKind};
    let size = |kind| Layout::new(kind, 8, 1, [400, 300], 3e-3).numel() as i64;
    size(NetKind::Actor) + 2 * size(NetKind::Critic)
}

/// Median over 7 samples (after one of warm-up) of `work` per second of 50 calls of `f`.
fn median_rate(mut f: impl FnMut(), work: f64) -> f64 {
    let mut rates: Vec<f64> = (0..8)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..50 {
                f();
            }
            work * 50.0 / start.elapsed().as_secs_f64()
        })
        .skip(1)
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[rates.len() / 2]
}

const SAMPLE_SIZE: usize = 20;

fn main() {
    let mut c = Criterion::default()
        .sample_size(SAMPLE_SIZE)
        .configure_from_args();
    bench(&mut c);
    population(&mut c);
    act(&mut c);
    c.final_summary();
    let pairs: Vec<(usize, f64)> = [1, 4].into_iter().map(|p| (p, side_by_side(p))).collect();
    report(SAMPLE_SIZE);
    for (p, rate) in pairs {
        println!(
            "two learners of P={p} side by side, threads=1 each: agent_updates_per_s={rate:.1}"
        );
    }
    for t in [1, 2] {
        println!(
            "bmm 12x[64x400]x[400x300] threads={t}: gflops={:.1} (bf16: {:.1})",
            bmm_rate(t, tch::Kind::Float),
            bmm_rate(t, tch::Kind::BFloat16)
        );
        println!(
            "one element-wise pass over 12 members' parameters threads={t}: ms={:.3}",
            pass_ms(12, t)
        );
    }
}
