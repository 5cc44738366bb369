//! Helmsman's side of the trainer comparison (`cargo xtask bench trainers`): one TD3
//! training of [`DdpgAgent`] in a [`PathFollowingEnv`] for a fixed number of environment
//! steps, one update per step, then a greedy evaluation. The Stable-Baselines3 and
//! CleanRL-style runners (`crates/helmsman-py/benches/`) take the same arguments and
//! follow the same schedule:
//!
//! - the first `--learning-starts` steps take uniform random actions in [−1, 1]; from then
//!   on the action is π(x) plus Gaussian noise of σ = `--exploration-noise`, clipped;
//! - every step after the first `--learning-starts` makes one TD3 update (both critics;
//!   the actor and the targets every `--policy-delay`-th update);
//! - training episode k of seed s starts from the environment's episode `s·10⁶ + k`, the
//!   evaluation episodes are `10¹² + k` for every seed and trainer;
//! - the rate is measured from the end of step `--learning-starts + --timing-warmup` to
//!   the end of training: `steps_per_s` per second of the process's CPU time (all its
//!   threads), `wall_steps_per_s` per second of wall time.
//!
//! It prints one line, `result trainer=helmsman net=<h1>-<h2> seed=<s> steps=<n>
//! timed_steps=<n> cpu_s=<x> wall_s=<x> steps_per_s=<x> wall_steps_per_s=<x>
//! return=<mean greedy return> eval_abs_action=<mean |a| of the greedy actions>`.
//!
//! ```text
//! cargo bench -p helmsman-ddpg --bench trainers -- --env configs/envs/straight-minimal.toml \
//!     --net 64-64 --seed 1 --steps 3000
//! ```

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use helmsman_ddpg::{DdpgAgent, DdpgConfig, Td3Config};
use helmsman_env::{Env, EnvConfig, PathFollowingEnv};
use helmsman_rl::{Agent, NoiseConfig, Transition};
use rand::{Rng, SeedableRng};

/// Base of the evaluation episodes' reset seeds.
const EVAL_SEED_BASE: u64 = 1_000_000_000_000;
/// Training episode k of seed s resets with `s * TRAIN_SEED_STRIDE + k`.
const TRAIN_SEED_STRIDE: u64 = 1_000_000;

/// The runner's arguments (the same set as the Python runners').
#[derive(Debug, Clone)]
struct Args {
    env: PathBuf,
    net: [usize; 2],
    seed: u64,
    steps: u64,
    learning_starts: u64,
    timing_warmup: u64,
    batch_size: usize,
    lr: f64,
    tau: f64,
    gamma: f64,
    exploration_noise: f64,
    policy_noise: f64,
    noise_clip: f64,
    policy_delay: u32,
    eval_episodes: u64,
}

impl Default for Args {
    fn default() -> Self {
        Self {
            env: PathBuf::from("configs/envs/straight-minimal.toml"),
            net: [400, 300],
            seed: 1,
            steps: 3000,
            learning_starts: 500,
            timing_warmup: 200,
            batch_size: 64,
            lr: 1e-3,
            tau: 0.005,
            gamma: 0.99,
            exploration_noise: 0.1,
            policy_noise: 0.2,
            noise_clip: 0.5,
            policy_delay: 2,
            eval_episodes: 3,
        }
    }
}

fn parse_net(s: &str) -> Result<[usize; 2], String> {
    let bad = || format!("--net {s:?}: expected two widths H1-H2 from 1 to 4096, e.g. 400-300");
    let (a, b) = s.split_once('-').ok_or_else(bad)?;
    let a: usize = a.parse().map_err(|_| bad())?;
    let b: usize = b.parse().map_err(|_| bad())?;
    if !(1..=4096).contains(&a) || !(1..=4096).contains(&b) {
        return Err(bad());
    }
    Ok([a, b])
}

fn parse<T: std::str::FromStr>(key: &str, v: &str) -> Result<T, String> {
    v.parse()
        .map_err(|_| format!("{key} {v:?} is not a valid value"))
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{key} = {v} is out of range [{lo}, {hi}]"))
    }
}

fn parse_args(argv: &[String]) -> Result<Args, String> {
    let mut a = Args::default();
    let mut it = argv.iter();
    while let Some(key) = it.next() {
        // `cargo bench` appends `--bench` to the arguments of a harness-less bench.
        if key == "--bench" {
            continue;
        }
        let v = it
            .next()
            .ok_or_else(|| format!("{key} needs a value"))?
            .as_str();
        match key.as_str() {
            "--env" => a.env = PathBuf::from(v),
            "--net" => a.net = parse_net(v)?,
            "--seed" => a.seed = parse(key, v)?,
            "--steps" => a.steps = parse(key, v)?,
            "--learning-starts" => a.learning_starts = parse(key, v)?,
            "--timing-warmup" => a.timing_warmup = parse(key, v)?,
            "--batch-size" => a.batch_size = parse(key, v)?,
            "--lr" => a.lr = in_range(key, parse(key, v)?, 1e-8, 1.0)?,
            "--tau" => a.tau = in_range(key, parse(key, v)?, 0.0, 1.0)?,
            "--gamma" => a.gamma = in_range(key, parse(key, v)?, 0.0, 1.0)?,
            "--exploration-noise" => {
                a.exploration_noise = in_range(key, parse(key, v)?, 0.0, 10.0)?
            }
            "--policy-noise" => a.policy_noise = in_range(key, parse(key, v)?, 0.0, 10.0)?,
            "--noise-clip" => a.noise_clip = in_range(key, parse(key, v)?, 0.0, 10.0)?,
            "--policy-delay" => a.policy_delay = parse(key, v)?,
            "--eval-episodes" => a.eval_episodes = parse(key, v)?,
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if a.seed > 999_999 {
        return Err(format!("--seed {} is out of range [0, 999999]", a.seed));
    }
    if !(1..=1_000_000).contains(&a.steps) {
        return Err(format!("--steps {} is out of range [1, 1000000]", a.steps));
    }
    if !(1..=65_536).contains(&a.batch_size) {
        return Err(format!(
            "--batch-size {} is out of range [1, 65536]",
            a.batch_size
        ));
    }
    if a.learning_starts < a.batch_size as u64 {
        return Err(format!(
            "--learning-starts {} is below --batch-size {}: the first update needs a full batch",
            a.learning_starts, a.batch_size
        ));
    }
    if a.learning_starts + a.timing_warmup >= a.steps {
        return Err(format!(
            "--learning-starts {} + --timing-warmup {} leave no timed steps of --steps {}",
            a.learning_starts, a.timing_warmup, a.steps
        ));
    }
    if !(1..=1000).contains(&a.policy_delay) {
        return Err(format!(
            "--policy-delay {} is out of range [1, 1000]",
            a.policy_delay
        ));
    }
    if !(1..=1000).contains(&a.eval_episodes) {
        return Err(format!(
            "--eval-episodes {} is out of range [1, 1000]",
            a.eval_episodes
        ));
    }
    Ok(a)
}

/// CPU time of this process so far, all threads (Linux: the sum of every task's
/// `schedstat` run time, in ns); `None` where `/proc` does not tell it.
fn process_cpu_time() -> Option<Duration> {
    let mut total = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let path = task.ok()?.path().join("schedstat");
        let text = std::fs::read_to_string(path).ok()?;
        total += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(Duration::from_nanos(total))
}

/// What one run measured.
struct Outcome {
    timed_steps: u64,
    cpu: Option<Duration>,
    wall: Duration,
    eval_return: f64,
    /// Mean |a| of the greedy actions of the evaluation (1: always hard over).
    eval_abs_action: f64,
}

fn run(a: &Args) -> Result<Outcome, String> {
    let env_config = EnvConfig::from_file(&a.env).map_err(|e| e.to_string())?;
    let mut env = PathFollowingEnv::new(env_config).map_err(|e| e.to_string())?;
    let config = DdpgConfig {
        actor_hidden: a.net,
        critic_hidden: a.net,
        actor_lr: a.lr,
        critic_lr: a.lr,
        gamma: a.gamma,
        tau: a.tau,
        batch_size: a.batch_size,
        replay_capacity: usize::try_from(a.steps).map_err(|e| e.to_string())?,
        min_replay: a.batch_size,
        noise: NoiseConfig::Gaussian {
            sigma: a.exploration_noise,
        },
        td3: Some(Td3Config {
            target_noise: a.policy_noise,
            target_noise_clip: a.noise_clip,
            policy_delay: a.policy_delay,
        }),
        seed: a.seed,
        threads: 1,
        ..DdpgConfig::default()
    };
    let obs_dim = env.observation_space().dim();
    let space = env.action_space().clone();
    let mut agent = DdpgAgent::new(config, obs_dim, &space).map_err(|e| e.to_string())?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let reset_err = |e: helmsman_env::EnvError| e.to_string();
    let mut episode = 0u64;
    let (mut obs, _) = env.reset(a.seed * TRAIN_SEED_STRIDE).map_err(reset_err)?;
    agent.begin_episode();
    let mut start: Option<(Option<Duration>, Instant)> = None;
    for t in 1..=a.steps {
        let action = if t <= a.learning_starts {
            space
                .low
                .iter()
                .zip(&space.high)
                .map(|(&lo, &hi)| rng.random_range(lo..hi))
                .collect()
        } else {
            agent.explore(&obs, None).map_err(|e| e.to_string())?.0
        };
        let out = env.step(&action).map_err(|e| e.to_string())?;
        agent
            .observe(Transition {
                obs: &obs,
                action: &action,
                reward: out.reward,
                next_obs: &out.observation,
                terminated: out.terminated,
                truncated: out.truncated,
                demonstration: false,
            })
            .map_err(|e| e.to_string())?;
        if t > a.learning_starts {
            agent.update().map_err(|e| e.to_string())?;
        }
        if t == a.learning_starts + a.timing_warmup {
            start = Some((process_cpu_time(), Instant::now()));
        }
        if out.terminated || out.truncated {
            episode += 1;
            obs = env
                .reset(a.seed * TRAIN_SEED_STRIDE + episode)
                .map_err(reset_err)?
                .0;
            agent.begin_episode();
        } else {
            obs = out.observation;
        }
    }
    let (cpu0, wall0) = start.ok_or("the timing never started")?;
    let wall = wall0.elapsed();
    let cpu = cpu0.zip(process_cpu_time()).map(|(c0, c1)| c1 - c0);
    let (mut total, mut abs_sum, mut eval_steps) = (0.0, 0.0, 0u64);
    for k in 0..a.eval_episodes {
        let (mut obs, _) = env.reset(EVAL_SEED_BASE + k).map_err(reset_err)?;
        loop {
            let action = agent.act(&obs).map_err(|e| e.to_string())?;
            let out = env.step(&action).map_err(|e| e.to_string())?;
            total += out.reward;
            abs_sum += action.iter().map(|v| v.abs()).sum::<f64>() / action.len() as f64;
            eval_steps += 1;
            if out.terminated || out.truncated {
                break;
            }
            obs = out.observation;
        }
    }
    Ok(Outcome {
        timed_steps: a.steps - a.learning_starts - a.timing_warmup,
        cpu,
        wall,
        eval_return: total / a.eval_episodes as f64,
        eval_abs_action: abs_sum / eval_steps as f64,
    })
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&argv) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("trainers bench: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(o) => {
            let wall_s = o.wall.as_secs_f64();
            let wall_rate = o.timed_steps as f64 / wall_s;
            // Without a CPU clock the wall rate stands in, and the line says so.
            let (cpu_s, rate) = match o.cpu {
                Some(c) => (c.as_secs_f64(), o.timed_steps as f64 / c.as_secs_f64()),
                None => (f64::NAN, wall_rate),
            };
            println!(
                "result trainer=helmsman net={}-{} seed={} steps={} timed_steps={} cpu_s={cpu_s:.3} wall_s={wall_s:.3} steps_per_s={rate:.1} wall_steps_per_s={wall_rate:.1} return={:.3} eval_abs_action={:.3}",
                args.net[0],
                args.net[1],
                args.seed,
                args.steps,
                o.timed_steps,
                o.eval_return,
                o.eval_abs_action
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("trainers bench: {e}");
            ExitCode::FAILURE
        }
    }
}
