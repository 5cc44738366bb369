//! DDPG on a scalar linear-quadratic problem against the analytic optimum.
//!
//! System `x' = a·x + b·u`, reward `−(q·x² + r·u²)`, discount γ, `u ∈ [−1, 1]`. The
//! discounted LQR optimum is `u = −K·x` with `P` the fixed point of the scalar Riccati
//! equation `P = q + γa²P − (γabP)²/(r + γb²P)` and `K = γabP/(r + γb²P)`; with
//! `|x₀| ≤ 1` the optimal action never saturates. Episodes are cut by a time limit
//! (truncated, so bootstrapping approximates the infinite horizon).

use helmsman_ddpg::{DdpgAgent, DdpgConfig};
use helmsman_env::{BoxSpace, Env, EnvError, Step};
use helmsman_rl::{NoHooks, NoiseConfig, TrainerConfig, TrainerState, train};

#[derive(Clone, Copy, Debug)]
struct Plant {
    a: f64,
    b: f64,
    q: f64,
    r: f64,
    gamma: f64,
}

struct Lqr {
    p: Plant,
    x0_scale: f64,
    x: f64,
    xs: BoxSpace,
    us: BoxSpace,
}

impl Env for Lqr {
    type Info = ();
    fn observation_space(&self) -> &BoxSpace {
        &self.xs
    }
    fn action_space(&self) -> &BoxSpace {
        &self.us
    }
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, ()), EnvError> {
        // x0 uniform in [−1, 1] from the seed
        self.x = self.x0_scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0);
        Ok((vec![self.x], ()))
    }
    fn step(&mut self, u: &[f64]) -> Result<Step<()>, EnvError> {
        let u = u[0].clamp(self.us.low[0], self.us.high[0]);
        let reward = -(self.p.q * self.x * self.x + self.p.r * u * u);
        self.x = self.p.a * self.x + self.p.b * u;
        Ok(Step {
            observation: vec![self.x],
            reward,
            terminated: false,
            truncated: false,
            info: (),
        })
    }
}

/// `(P, K)` of the discounted scalar Riccati equation.
fn riccati(p: Plant) -> (f64, f64) {
    let Plant {
        a,
        b,
        q,
        r,
        gamma: g,
    } = p;
    let mut s = q;
    for _ in 0..10_000 {
        s = q + g * a * a * s - (g * a * b * s).powi(2) / (r + g * b * b * s);
    }
    (s, g * a * b * s / (r + g * b * b * s))
}

/// Discounted cost of `policy` from `x0` over `steps` steps.
fn cost(p: Plant, ub: f64, mut policy: impl FnMut(f64) -> f64, x0: f64, steps: u32) -> f64 {
    let (mut x, mut c, mut d) = (x0, 0.0, 1.0);
    for _ in 0..steps {
        let u = policy(x).clamp(-ub, ub);
        c += d * (p.q * x * x + p.r * u * u);
        x = p.a * x + p.b * u;
        d *= p.gamma;
    }
    c
}

struct Outcome {
    learned: f64,
    optimal: f64,
    zero: f64,
    gain: f64,
    k: f64,
}

fn run(
    plant: Plant,
    config: DdpgConfig,
    episodes: u64,
    updates_per_step: u32,
    x0_scale: f64,
    ub: f64,
    steps: u64,
) -> Outcome {
    let (_, k) = riccati(plant);
    let mut env = Lqr {
        p: plant,
        x0_scale,
        x: 0.0,
        xs: BoxSpace {
            low: vec![-3.0 * x0_scale],
            high: vec![3.0 * x0_scale],
        },
        us: BoxSpace {
            low: vec![-ub],
            high: vec![ub],
        },
    };
    let mut agent = DdpgAgent::new(config, 1, env.action_space()).unwrap();
    let trainer = TrainerConfig {
        episodes,
        max_steps_per_episode: steps,
        warmup_steps: 256,
        updates_per_step,
        seed: 3,
        checkpoint_every: 0,
    };
    train(
        &mut env,
        &mut agent,
        None,
        &trainer,
        &mut TrainerState::default(),
        &mut NoHooks,
    )
    .unwrap();
    let x0s = [-1.0, -0.6, -0.2, 0.2, 0.6, 1.0].map(|v| v * x0_scale);
    let total = |pol: &mut dyn FnMut(f64) -> f64| -> f64 {
        x0s.iter()
            .map(|&x0| cost(plant, ub, &mut *pol, x0, 30))
            .sum()
    };
    let optimal = total(&mut |x| -k * x);
    let zero = total(&mut |_| 0.0);
    let learned = total(&mut |x| agent.act(&[x]).unwrap()[0]);
    let gain = -(agent.act(&[0.3 * x0_scale]).unwrap()[0]
        - agent.act(&[-0.3 * x0_scale]).unwrap()[0])
        / (0.6 * x0_scale);
    Outcome {
        learned,
        optimal,
        zero,
        gain,
        k,
    }
}

/// The plant of the test: open-loop stable, so that early bad policies stay bounded.
const PLANT: Plant = Plant {
    a: 0.9,
    b: 1.0,
    q: 1.0,
    r: 0.5,
    gamma: 0.8,
};

/// Smaller networks and faster learning than the thesis, same code path.
fn test_config(seed: u64) -> DdpgConfig {
    DdpgConfig {
        actor_hidden: [64, 64],
        critic_hidden: [64, 64],
        actor_lr: 1e-3,
        critic_lr: 1e-3,
        gamma: PLANT.gamma,
        tau: 0.005,
        batch_size: 64,
        replay_capacity: 20_000,
        min_replay: 256,
        noise: NoiseConfig::Gaussian { sigma: 0.2 },
        seed,
        ..DdpgConfig::default()
    }
}

#[test]
#[ignore = "hyper-parameter sweep; run by hand"]
fn sweep() {
    let ev = |k: &str, d: f64| {
        std::env::var(format!("LQR_{k}"))
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    for (gamma, alr, clr, tau, ups, h, sigma, batch) in [
        (0.8, 1e-3, 1e-3, 0.005, 4, 64, 0.1, 64),
        (0.8, 1e-3, 1e-3, 0.005, 4, 64, 0.2, 64),
    ] {
        let plant = Plant {
            a: 0.9,
            b: 1.0,
            q: 1.0,
            r: 0.5,
            gamma,
        };
        for seed in 1..=4 {
            let c = DdpgConfig {
                actor_lr: alr,
                critic_lr: clr,
                tau,
                actor_hidden: [h; 2],
                critic_hidden: [h; 2],
                noise: NoiseConfig::Gaussian { sigma },
                gamma: plant.gamma,
                batch_size: batch,
                ..test_config(seed)
            };
            let t = std::time::Instant::now();
            let o = run(
                plant,
                c,
                ev("EPISODES", 300.0) as u64,
                ups,
                ev("X0", 2.0),
                ev("UB", 2.0),
                ev("STEPS", 10.0) as u64,
            );
            eprintln!(
                "gamma {gamma} batch {batch} alr {alr} clr {clr} tau {tau} ups {ups} h {h} sigma {sigma} seed {seed}: learned/optimal {:.3} (zero {:.3}) gain {:.3}/{:.3} [{:.1}s]",
                o.learned / o.optimal,
                o.zero / o.optimal,
                o.gain,
                o.k,
                t.elapsed().as_secs_f64()
            );
        }
    }
}

/// 150 episodes of 25 steps, 4 updates per step (about 15 000 updates). With this
/// configuration seeds 1–4 reach 1.01–1.13 × the optimal cost (`sweep` reproduces it);
/// doing nothing costs 2.23 × the optimum.
#[test]
fn learns_near_optimal_lqr_policy() {
    let (p, k) = riccati(PLANT);
    // The analytic solution itself: the infinite-horizon cost of u = −Kx is P·x0².
    assert!((cost(PLANT, 1.0, |x| -k * x, 1.0, 400) - p).abs() < 1e-9);
    assert!(
        k < 1.0,
        "the optimal action must not saturate for |x0| <= 1"
    );
    let o = run(PLANT, test_config(2), 150, 4, 1.0, 1.0, 25);
    eprintln!(
        "LQR: P = {p:.4}, K = {k:.4}; cost optimal {:.4}, learned {:.4} ({:.3} x), zero action {:.4}; learned gain {:.4}",
        o.optimal,
        o.learned,
        o.learned / o.optimal,
        o.zero,
        o.gain
    );
    assert!(
        o.zero > 2.0 * o.optimal,
        "the test problem must separate good from idle policies"
    );
    assert!(
        o.learned <= 1.15 * o.optimal,
        "learned cost {} not within 15 % of the optimum {}",
        o.learned,
        o.optimal
    );
    assert!(
        (o.gain - k).abs() < 0.4 * k,
        "learned gain {} vs optimal {k}",
        o.gain
    );
}
