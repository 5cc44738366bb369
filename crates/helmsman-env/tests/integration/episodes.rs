//! Episode mechanics: rewards, determinism, bad input, termination, SSEC, configs.

use crate::common::{Failure, ToyVessel};
use helmsman_env::{
    CurrentMode, Env, EnvConfig, EnvError, EpisodeOptions, EvalScenario, PathFollowingEnv, Policy,
    RewardConfig, SsecConfig, StepInfo, TerminationReason, VesselKind, evaluate,
};
use helmsman_vessel::{BodyVelocity, Pose};
use std::f64::consts::PI;

/// Saturated LOS-style heading law on the *observed* cross-track error plus a constant
/// bias (straight-minimal layout: obs = [y_e, ẏ_e, ψ̃, r, u, v]).
struct BiasedLos {
    bias: f64,
}

impl Policy<StepInfo> for BiasedLos {
    fn act(&mut self, obs: &[f64], _info: &StepInfo) -> Vec<f64> {
        let psi_r = (-(obs[0] + self.bias) / 300.0).atan();
        vec![-2.0 * (obs[2] - psi_r) - 40.0 * obs[3]]
    }
}

fn mariner() -> EnvConfig {
    EnvConfig::default()
}

#[test]
fn reward_terms_match_formulas_at_hand_picked_states() {
    let cfg = EnvConfig {
        reward: RewardConfig {
            rudder_rate_weight: 20.0,
            ..RewardConfig::default()
        },
        ..mariner()
    };
    let mut env = PathFollowingEnv::new(cfg).unwrap();
    // Default path: the line from (0, 0) due north. 10 m east = y_e = +10 (one σ).
    for (east, psi, want) in [
        (10.0, 0.0, (-0.5f64).exp()),
        (-20.0, 0.3, (-2.0f64).exp()),
        (0.0, 0.0, 1.0),
        (0.0, PI, 0.0),
        (5.0, -1.6, 0.0),
    ] {
        let start = Pose {
            north: 1000.0,
            east,
            psi,
        };
        let (_, info) = env
            .reset_with(
                0,
                &EpisodeOptions {
                    start: Some(start),
                    ..EpisodeOptions::default()
                },
            )
            .unwrap();
        assert!((info.path.eps[1] - east).abs() < 1e-12);
        assert!(
            (info.reward_path - want).abs() < 1e-12,
            "{east} {psi}: {}",
            info.reward_path
        );
    }
    // After a full-rudder step the reward is the path term plus −20·δ̇² with δ̇ the mean
    // rudder rate over the step, in rad/s: the Mariner's servo moves 5°/s.
    let step = env.step(&[1.0]).unwrap();
    let i = &step.info;
    let rate = 5f64.to_radians();
    assert!(
        (i.rudder_rate.abs() - rate).abs() < 1e-9,
        "{}",
        i.rudder_rate
    );
    assert!((i.reward_penalty + 20.0 * rate * rate).abs() < 1e-9);
    assert!((step.reward - (i.reward_path + i.reward_penalty)).abs() < 1e-15);
    let want = (-(i.path.eps[1] * i.path.eps[1]) / 200.0).exp();
    let want = if i.heading_error.abs() < PI / 2.0 {
        want
    } else {
        0.0
    };
    assert!((i.reward_path - want).abs() < 1e-12);
}

fn rollout(env: &mut PathFollowingEnv, seed: u64, steps: usize) -> Vec<(Vec<f64>, f64, Vec<f64>)> {
    let (mut obs, _) = env.reset(seed).unwrap();
    let mut out = Vec::new();
    let mut pol = BiasedLos { bias: 0.0 };
    let info0 = env.last_info().unwrap().clone();
    for _ in 0..steps {
        let a = pol.act(&obs, &info0);
        let s = env.step(&a).unwrap();
        out.push((s.observation.clone(), s.reward, s.info.state.clone()));
        obs = s.observation;
        if s.terminated || s.truncated {
            break;
        }
    }
    out
}

#[test]
fn same_seed_is_bitwise_identical_and_seeds_differ() {
    let mut cfg = mariner();
    cfg.current.mode = CurrentMode::Random;
    let mut a = PathFollowingEnv::new(cfg.clone()).unwrap();
    let mut b = PathFollowingEnv::new(cfg).unwrap();
    let ra = rollout(&mut a, 42, 200);
    // Another episode in between must not leak state into the next one.
    let _ = rollout(&mut b, 7, 50);
    let rb = rollout(&mut b, 42, 200);
    assert_eq!(ra.len(), rb.len());
    for (x, y) in ra.iter().zip(&rb) {
        for (p, q) in x.0.iter().zip(&y.0) {
            assert_eq!(p.to_bits(), q.to_bits());
        }
        assert_eq!(x.1.to_bits(), y.1.to_bits());
        for (p, q) in x.2.iter().zip(&y.2) {
            assert_eq!(p.to_bits(), q.to_bits());
        }
    }
    let rc = rollout(&mut b, 43, 200);
    assert_ne!(ra[0].2, rc[0].2);
    let (_, i42) = a.reset(42).unwrap();
    let (_, i43) = a.reset(43).unwrap();
    assert_ne!(i42.current, i43.current);
    assert_ne!(i42.pose, i43.pose);
}

#[test]
fn spawns_lie_within_the_configured_distance_and_current_ranges() {
    let mut cfg = mariner();
    cfg.current.mode = CurrentMode::Random;
    cfg.current.speed_range = [0.2, 0.9];
    let mut env = PathFollowingEnv::new(cfg).unwrap();
    let mut east = Vec::new();
    for seed in 0..200 {
        let (obs, info) = env.reset(seed).unwrap();
        // Default path runs due north from the origin: y_e is the east coordinate.
        assert!(info.pose.east.abs() <= 1000.0);
        assert!((obs[0] - info.pose.east).abs() < 1e-9);
        assert!((0.0..=6000.0).contains(&info.pose.north));
        assert!((0.2..=0.9).contains(&info.current.speed));
        assert!(info.current.direction.abs() <= PI);
        assert!(info.heading_error.abs() <= PI);
        east.push(info.pose.east);
    }
    // Uniform over [−1000, 1000]: both halves are used.
    assert!(east.iter().filter(|e| **e > 500.0).count() > 20);
    assert!(east.iter().filter(|e| **e < -500.0).count() > 20);
}

#[test]
fn episodes_truncate_after_max_steps() {
    let mut env = PathFollowingEnv::new(EnvConfig {
        max_steps: 30,
        ..mariner()
    })
    .unwrap();
    env.reset(1).unwrap();
    for k in 1..=30 {
        let s = env.step(&[0.0]).unwrap();
        assert_eq!(s.info.step, k);
        assert!(!s.terminated);
        assert_eq!(s.truncated, k == 30);
        if k == 30 {
            assert_eq!(s.info.termination, Some(TerminationReason::TimeLimit));
        }
    }
    assert!(matches!(env.step(&[0.0]), Err(EnvError::NotRunning)));
}

#[test]
fn bad_actions_are_errors_or_clipped_and_counted() {
    let mut env = PathFollowingEnv::new(mariner()).unwrap();
    assert!(matches!(env.step(&[0.0]), Err(EnvError::NotRunning)));
    env.reset(3).unwrap();
    assert!(matches!(
        env.step(&[f64::NAN]),
        Err(EnvError::NonFiniteAction { index: 0, .. })
    ));
    assert!(matches!(
        env.step(&[f64::INFINITY]),
        Err(EnvError::NonFiniteAction { .. })
    ));
    assert!(matches!(
        env.step(&[0.0, 1.0]),
        Err(EnvError::ActionDimension {
            got: 2,
            expected: 1
        })
    ));
    // Errors do not advance the episode.
    let s = env.step(&[2.5]).unwrap();
    assert_eq!(s.info.step, 1);
    assert!(s.info.action_clipped);
    assert_eq!(s.info.clipped_actions, 1);
    assert!((s.info.rudder_command.abs() - 40f64.to_radians()).abs() < 1e-12);
    let s = env.step(&[-1.0]).unwrap();
    assert!(!s.info.action_clipped);
    assert_eq!(s.info.clipped_actions, 1);
    let s = env.step(&[-7.0]).unwrap();
    assert_eq!(s.info.clipped_actions, 2);
    // Reset clears the count.
    let (_, info) = env.reset(3).unwrap();
    assert_eq!(info.clipped_actions, 0);
}

#[test]
fn action_is_the_model_command_and_rudder_sign_gives_its_turning_sense() {
    for (vessel, sign) in [
        (VesselKind::Mariner, 1.0),
        (VesselKind::Tanker, -1.0),
        (VesselKind::Container, 1.0),
    ] {
        let mut env = PathFollowingEnv::new(EnvConfig {
            vessel,
            ..EnvConfig::default()
        })
        .unwrap();
        assert_eq!(env.rudder_sign(), sign, "{vessel:?}");
        let opts = EpisodeOptions {
            start: Some(Pose::default()),
            ..EpisodeOptions::default()
        };
        let mut yaw = [0.0; 2];
        for (k, a) in [0.5, -0.5].into_iter().enumerate() {
            let (_, info) = env.reset_with(0, &opts).unwrap();
            // A starboard-positive rudder angle maps to an action that turns to starboard.
            let starboard = info.action_for_starboard_rudder(a * info.rudder_limit);
            assert_eq!(starboard, sign * a);
            let mut last = None;
            for _ in 0..60 {
                last = Some(env.step(&[a]).unwrap().info);
            }
            let last = last.unwrap();
            assert_eq!(last.rudder_command, a * env.vessel().rudder_limit());
            assert_eq!(last.rudder_sign, sign);
            yaw[k] = last.velocity.r;
        }
        // Positive command: starboard (r > 0) for sign +1, port for sign −1.
        assert!(
            sign * yaw[0] > 0.0 && sign * yaw[1] < 0.0,
            "{vessel:?}: {yaw:?}"
        );
        assert!((env.rudder_command(1.0) - env.vessel().rudder_limit()).abs() < 1e-15);
        assert!((env.action_for_rudder(env.rudder_command(0.3)) - 0.3).abs() < 1e-12);
    }
}

fn toy_env(failure: Failure, fail_north: f64, cfg: EnvConfig) -> PathFollowingEnv {
    PathFollowingEnv::with_model(cfg, Box::new(ToyVessel::new(failure, fail_north))).unwrap()
}

fn run_until_end(
    env: &mut PathFollowingEnv,
    opts: &EpisodeOptions,
) -> (usize, helmsman_env::Step<StepInfo>) {
    env.reset_with(0, opts).unwrap();
    let mut k = 0;
    loop {
        k += 1;
        let s = env.step(&[0.0]).unwrap();
        assert!(s.observation.iter().all(|v| v.is_finite()));
        assert!(s.reward.is_finite());
        if s.terminated || s.truncated {
            return (k, s);
        }
    }
}

#[test]
fn diverging_vessels_end_the_episode_cleanly() {
    let on_path = EpisodeOptions {
        start: Some(Pose::default()),
        ..EpisodeOptions::default()
    };
    // Vessel-model error after ~100 m.
    let mut env = toy_env(Failure::Singular, 100.0, mariner());
    let (k, s) = run_until_end(&mut env, &on_path);
    assert!(s.terminated && !s.truncated);
    assert!((20..=22).contains(&k), "{k}");
    assert!(matches!(
        s.info.termination,
        Some(TerminationReason::VesselModel(_))
    ));
    assert!(s.info.state.iter().all(|v| v.is_finite()));
    assert!(!env.is_running());
    // A model that writes NaN.
    let mut env = toy_env(Failure::NaN, 100.0, mariner());
    let (_, s) = run_until_end(&mut env, &on_path);
    assert!(s.terminated);
    assert!(matches!(
        s.info.termination,
        Some(TerminationReason::NonFiniteState { .. }) | Some(TerminationReason::VesselModel(_))
    ));
    assert!(s.info.state.iter().all(|v| v.is_finite()));
    // Far beyond the spawn radius: heading east away from the line.
    let mut cfg = mariner();
    cfg.termination.max_cross_track = 50.0;
    cfg.spawn.max_distance = 40.0; // spawns stay below the termination distance
    let mut env = toy_env(Failure::None, f64::INFINITY, cfg);
    let east = EpisodeOptions {
        start: Some(Pose {
            north: 100.0,
            east: 0.0,
            psi: PI / 2.0,
        }),
        ..EpisodeOptions::default()
    };
    let (k, s) = run_until_end(&mut env, &east);
    assert_eq!(k, 11); // 5 m/s: 55 m > 50 m after 11 s
    assert!(matches!(
        s.info.termination,
        Some(TerminationReason::OffPath { y_e }) if y_e > 50.0
    ));
    // Speed collapse.
    let mut env = toy_env(Failure::None, f64::INFINITY, mariner());
    let slow = EpisodeOptions {
        velocity: Some(BodyVelocity {
            u: 0.3,
            v: 0.0,
            r: 0.0,
        }),
        ..on_path
    };
    let (k, s) = run_until_end(&mut env, &slow);
    assert_eq!(k, 1);
    assert!(matches!(
        s.info.termination,
        Some(TerminationReason::SpeedCollapse { .. })
    ));
    // End of the path: a 200 m line.
    let mut cfg = mariner();
    cfg.path.waypoints = vec![[0.0, 0.0], [200.0, 0.0]];
    let mut env = toy_env(Failure::None, f64::INFINITY, cfg);
    let (k, s) = run_until_end(&mut env, &on_path);
    assert_eq!(k, 40);
    assert_eq!(s.info.termination, Some(TerminationReason::EndOfPath));
    assert!(s.terminated);
}

#[test]
fn ssec_removes_a_constant_bias_and_its_absence_keeps_it() {
    let mut env = PathFollowingEnv::new(mariner()).unwrap();
    let base = EvalScenario {
        time_limit: 2500.0,
        ..EvalScenario::default()
    };
    let plain = evaluate(&mut env, &mut BiasedLos { bias: 20.0 }, &base).unwrap();
    let with = evaluate(
        &mut env,
        &mut BiasedLos { bias: 20.0 },
        &EvalScenario {
            ssec: Some(SsecConfig::default()),
            ..base
        },
    )
    .unwrap();
    // Without compensation the vessel settles about 15 m off the path (the bias minus the
    // Mariner's own asymmetry), never within the 10 m band.
    let tail = |r: &helmsman_env::EvalResult| {
        r.trajectory[r.trajectory.len() - 500..]
            .iter()
            .map(|s| s.y_e.abs())
            .fold(0.0f64, f64::max)
    };
    assert!(plain.metrics.final_abs_cross_track > 10.0);
    assert!(tail(&plain) > 10.0);
    assert!(plain.metrics.settle_time.is_none());
    let spread = plain.trajectory[plain.trajectory.len() - 500..]
        .iter()
        .map(|s| s.y_e)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    assert!(spread.1 - spread.0 < 0.5, "steady offset, not oscillation");
    // With compensation: converges to the path, ê settles at the offset.
    assert!(tail(&with) < 0.1, "{}", tail(&with));
    assert!(with.metrics.settle_time.is_some_and(|t| t < 1000.0));
    let e = with.trajectory.last().unwrap().ssec;
    assert!(
        (e + plain.metrics.final_abs_cross_track).abs() < 0.5,
        "ê = {e}"
    );
    assert!(
        with.metrics.cumulative_gaussian_reward > 2.0 * plain.metrics.cumulative_gaussian_reward
    );
    // The observation carried y_e + ê.
    assert_eq!(with.metrics.steps, 2500);
}

/// Runs `policy` from `seed` for at most `steps` steps; the last info and observation.
fn run_biased(
    env: &mut PathFollowingEnv,
    plain: bool,
    seed: u64,
    steps: usize,
) -> (StepInfo, Vec<f64>) {
    let mut policy = BiasedLos { bias: 20.0 };
    let (mut obs, mut info) = if plain {
        env.reset_with(seed, &EpisodeOptions::default())
    } else {
        env.reset(seed)
    }
    .unwrap();
    for _ in 0..steps {
        let s = env.step(&policy.act(&obs, &info)).unwrap();
        obs = s.observation;
        info = s.info;
        if s.terminated || s.truncated {
            break;
        }
    }
    (info, obs)
}

#[test]
fn a_reset_ssec_runs_every_generic_episode_with_the_integrator_and_reset_with_as_told() {
    let cfg = EnvConfig {
        max_steps: 3000,
        ..mariner()
    };
    let ssec = SsecConfig::default();
    let mut env = PathFollowingEnv::new(cfg).unwrap();
    assert!(env.reset_ssec().is_none());
    let (plain, plain_obs) = run_biased(&mut env, false, 3, 2500);
    let mut env = env.with_reset_ssec(ssec).unwrap();
    assert_eq!(env.reset_ssec(), Some(&ssec));
    let (with, with_obs) = run_biased(&mut env, false, 3, 2500);
    let (told, told_obs) = run_biased(&mut env, true, 3, 2500);
    // Without it the bias keeps the vessel about 15 m off; Env::reset's episodes integrate
    // it away, and the observation carries y_e + ê (straight-minimal: index 0).
    let y = |i: &StepInfo| i.path.eps[1];
    assert!(y(&plain).abs() > 10.0, "{}", y(&plain));
    assert_eq!(plain.ssec_estimate, 0.0);
    assert_eq!(plain_obs[0], y(&plain));
    assert!(y(&with).abs() < 0.5, "{}", y(&with));
    // ê settles where the plain episode's offset was, so that y_e + ê reads as it did.
    assert!(
        (with.ssec_estimate - y(&plain)).abs() < 0.5,
        "ê = {}, plain y_e = {}",
        with.ssec_estimate,
        y(&plain)
    );
    assert!((with_obs[0] - (y(&with) + with.ssec_estimate)).abs() < 1e-9);
    // reset_with takes its options as given: no SSEC, the plain episode bit for bit.
    assert_eq!(told.ssec_estimate, 0.0);
    assert_eq!(y(&told), y(&plain));
    assert_eq!(told_obs, plain_obs);
    // Bad parameters are refused by name.
    let bad = SsecConfig { k_i: -1.0, ..ssec };
    let e = PathFollowingEnv::new(mariner())
        .unwrap()
        .with_reset_ssec(bad)
        .unwrap_err();
    assert!(e.to_string().contains("ssec.k_i"), "{e}");
}

#[test]
fn evaluation_metrics_are_consistent_with_the_trajectory() {
    let mut cfg = EnvConfig {
        path: helmsman_env::PathConfig::table2(1.0),
        ..mariner()
    };
    cfg.current.mode = CurrentMode::Random;
    let mut env = PathFollowingEnv::new(cfg).unwrap();
    let r = evaluate(
        &mut env,
        &mut BiasedLos { bias: 0.0 },
        &EvalScenario::with_current(0.9, PI / 4.0),
    )
    .unwrap();
    let m = &r.metrics;
    // The scenario's current, not the configuration's, drove the episode.
    let info = env.last_info().unwrap();
    assert_eq!(info.current.speed, 0.9);
    assert_eq!(info.current.direction, PI / 4.0);
    assert_eq!(r.trajectory.len(), m.steps + 1);
    assert_eq!(r.trajectory[0].t, 0.0);
    // Table 2 start: origin, 355 m from the first segment.
    assert!((r.trajectory[0].y_e.abs() - 355.29).abs() < 0.01);
    let rows = &r.trajectory[1..];
    let g: f64 = rows.iter().map(|s| s.gaussian).sum();
    assert!((g - m.cumulative_gaussian_reward).abs() < 1e-9);
    let mean = rows.iter().map(|s| s.y_e.abs()).sum::<f64>() / rows.len() as f64;
    assert!((mean - m.mean_abs_cross_track).abs() < 1e-9);
    let travel: f64 = r
        .trajectory
        .windows(2)
        .map(|w| (w[1].delta - w[0].delta).abs())
        .sum();
    assert!((travel - m.rudder_travel).abs() < 1e-12);
    let dd: f64 = rows.iter().map(|s| s.delta_dot.abs()).sum();
    assert!((dd - m.rudder_travel).abs() < 1e-9);
    let limit = env.last_info().unwrap().rudder_limit;
    let hard_over = rows
        .iter()
        .filter(|s| s.delta.abs() >= 0.98 * limit)
        .count();
    assert!((m.rudder_saturated_fraction - hard_over as f64 / rows.len() as f64).abs() < 1e-12);
    // LOS puts the rudder hard over in the turns onto the path, not all the time.
    assert!(m.rudder_saturated_fraction > 0.0 && m.rudder_saturated_fraction < 0.5);
    assert!(m.reached_end, "{:?}", r.termination);
    assert_eq!(r.termination, TerminationReason::EndOfPath);
    if let Some(t) = m.settle_time {
        assert!(
            rows.iter()
                .filter(|s| s.t >= t)
                .all(|s| s.y_e.abs() <= 10.0)
        );
        assert!(rows.iter().any(|s| s.t == t - 1.0 && s.y_e.abs() > 10.0) || t == 0.0);
    }
    assert!(m.cumulative_gaussian_reward > 100.0);
}

#[test]
fn shipped_configs_parse_and_build() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/envs");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let cfg = EnvConfig::from_file(&p).unwrap();
            let name = p.file_stem().unwrap().to_str().unwrap().to_owned();
            let mut env = PathFollowingEnv::new(cfg.clone()).unwrap();
            let (obs, _) = env.reset(0).unwrap();
            let want = match name.as_str() {
                "straight-minimal"
                | "straight-corners-minimal"
                | "straight-corners-tanker-minimal"
                | "straight-table2-tanker-minimal"
                | "straight-table2-container-minimal" => 6,
                "straight-extended"
                | "straight-corners-extended"
                | "straight-table2-container-extended" => 8,
                "curved-minimal" => 7,
                "curved-extended" => 9,
                other => panic!("{other}: a shipped env config this test does not know"),
            };
            assert_eq!(obs.len(), want, "{name}");
            assert_eq!(env.observation_space().dim(), want);
            assert_eq!(cfg.reward.rudder_rate_weight, 20.0, "{name}");
            n += 1;
        }
    }
    assert!(n >= 4);
}

#[test]
fn scenario_toml_round_trips() {
    let s = EvalScenario::from_toml_str(
        "time_limit = 3000.0\ncurrent = { speed = 0.9, direction = 0.7853981633974483 }\n[ssec]\nk_i = 0.02",
    )
    .unwrap();
    assert_eq!(s.time_limit, 3000.0);
    assert_eq!(s.current.speed, 0.9);
    assert_eq!(s.ssec.unwrap().k_i, 0.02);
    assert_eq!(s.ssec.unwrap().limit, SsecConfig::default().limit);
    assert!(EvalScenario::from_toml_str("time_limit = -1.0").is_err());
    let e = EvalScenario::from_toml_str("time_limit = 1e9")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scenario.time_limit") && e.contains("1 000 000 s"),
        "{e}"
    );
    assert!(EvalScenario::from_toml_str("bogus = 1").is_err());
}

#[test]
fn spawns_on_multi_segment_paths_track_the_spawn_segment() {
    let mut cfg = EnvConfig {
        path: helmsman_env::PathConfig::table2(1.0),
        ..mariner()
    };
    cfg.spawn.along_track = [0.0, 1.0];
    let mut env = PathFollowingEnv::new(cfg).unwrap();
    let path = helmsman_path::WaypointPath::thesis_table2();
    let mut seen = [false; 4];
    for seed in 0..100 {
        let (_, info) = env.reset(seed).unwrap();
        let k = info.path.segment.unwrap();
        seen[k] = true;
        let seg = path.segment(k).unwrap();
        // The offset is along the spawn segment's normal, so |y_e| ≤ 1000 m there and the
        // spawn point projects inside that segment.
        assert!(
            info.path.eps[1].abs() <= 1000.0 + 1e-9,
            "{seed}: {}",
            info.path.eps[1]
        );
        assert!((-1e-6..=seg.length + 1e-6).contains(&info.path.eps[0]));
    }
    assert!(seen.iter().all(|s| *s), "{seen:?}");
}

#[test]
fn benchmark_paths_and_thread_safety() {
    use helmsman_env::{PathConfig, PathShape};
    fn assert_send<T: Send>() {}
    assert_send::<PathFollowingEnv>();
    assert_eq!(
        PathConfig::benchmark(PathShape::Straight, VesselKind::Tanker),
        PathConfig::table2(1.0)
    );
    assert_eq!(
        PathConfig::benchmark(PathShape::Curved, VesselKind::Tanker),
        PathConfig::table3(2.0)
    );
    let env = PathFollowingEnv::new(EnvConfig {
        vessel: VesselKind::Tanker,
        path: PathConfig::benchmark(PathShape::Curved, VesselKind::Tanker),
        ..mariner()
    })
    .unwrap();
    // Scaled about the origin: the last Table 3 waypoint (0, −12000) becomes (0, −24000).
    assert_eq!(env.geometry().end(), [0.0, -24000.0]);
    assert_eq!(env.geometry().waypoints()[0], [0.0, 1200.0]);
}

/// Classic RK4 written out here, independently of `helmsman_vessel::Stepper`.
fn rk4_by_hand(
    m: &dyn helmsman_vessel::VesselModel,
    x: &mut [f64],
    ui: &[f64],
    c: &helmsman_vessel::Current,
    h: f64,
) {
    let n = x.len();
    let d = |s: &[f64]| {
        let mut k = vec![0.0; n];
        m.derivatives(s, ui, c, &mut k).unwrap();
        k
    };
    let k1 = d(x);
    let s: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k1[i]).collect();
    let k2 = d(&s);
    let s: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k2[i]).collect();
    let k3 = d(&s);
    let s: Vec<f64> = (0..n).map(|i| x[i] + h * k3[i]).collect();
    let k4 = d(&s);
    for i in 0..n {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[test]
fn each_step_is_classic_rk4_on_the_model_bit_for_bit() {
    // dt / integration_step substeps of RK4 with the command held, in a current.
    for vessel in [
        VesselKind::Mariner,
        VesselKind::Tanker,
        VesselKind::Container,
    ] {
        let mut cfg = EnvConfig {
            vessel,
            ..mariner()
        };
        cfg.current.mode = CurrentMode::Fixed;
        cfg.current.speed = 0.7;
        cfg.current.direction = 2.0;
        let mut env = PathFollowingEnv::new(cfg.clone()).unwrap();
        let (_, info) = env.reset(3).unwrap();
        let mut x = info.state.clone();
        let h = cfg.dt / cfg.substeps() as f64;
        for k in 0..30 {
            let a = 0.8 * (f64::from(k) * 0.3).sin();
            let s = env.step(&[a]).unwrap();
            let m = env.vessel();
            let mut ui = m.cruise_input();
            m.set_rudder_command(&mut ui, env.rudder_command(a));
            for _ in 0..cfg.substeps() {
                rk4_by_hand(m, &mut x, &ui, &s.info.current, h);
            }
            assert_eq!(s.info.state, x, "{vessel:?} step {k}");
        }
    }
}

/// `rudder_actuator = "unlimited"` gives the tanker the thesis's rudder: one 1 s step of
/// full command from amidships reaches δ_max (1 − R¹⁰) ≈ δ_max (1 − e^{−1}) = 6.32°, R
/// the RK4 factor 1 − h + h²/2 − h³/6 + h⁴/24 of δ̇ = δ_c − δ over a 0.1 s substep;
/// MSS's servo ramps at 2.33 °/s to 2.33°.
#[test]
fn the_rudder_actuator_option_reaches_the_model() {
    let text = "vessel = \"tanker\"\nrudder_actuator = \"unlimited\"\n";
    let free = EnvConfig::from_toml_str(text).unwrap();
    assert_eq!(
        free.rudder_actuator,
        helmsman_vessel::RudderActuator::Unlimited
    );
    let mss = EnvConfig {
        vessel: VesselKind::Tanker,
        ..EnvConfig::default()
    };
    assert_eq!(mss.rudder_actuator, helmsman_vessel::RudderActuator::Mss);
    let lim = 10f64.to_radians();
    for (cfg, want) in [
        (mss, 2.33f64.to_radians()),
        (free, {
            let h = 0.1f64;
            let r = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
            lim * (1.0 - r.powi(10))
        }),
    ] {
        let mut env = PathFollowingEnv::new(cfg).unwrap();
        let (_, info) = env.reset(0).unwrap();
        assert_eq!(info.rudder_angle, 0.0);
        let a = info.action_for_rudder(lim);
        let d = env.step(&[a]).unwrap().info.rudder_angle;
        assert!((d - want).abs() < 1e-12, "{d} vs {want}");
    }
    assert!(EnvConfig::from_toml_str("rudder_actuator = \"fast\"\n").is_err());
}

/// `reset_with`'s options meet the bounds of the configuration keys of the same
/// quantities, through the same checks: a current of 0 to 10 m/s (`current.speed`), a
/// budget of 1 to 1 000 000 steps (`max_steps`), a start below
/// `termination.max_cross_track` off the path (as `spawn.max_distance`).
#[test]
fn reset_options_meet_the_bounds_of_the_config() {
    use helmsman_vessel::Current;
    let mut env = PathFollowingEnv::new(EnvConfig::default()).unwrap();
    let refused = |env: &mut PathFollowingEnv, opts: EpisodeOptions| {
        env.reset_with(0, &opts)
            .expect_err("out of bounds")
            .to_string()
    };
    let fast = |speed| EpisodeOptions {
        current: Some(Current {
            speed,
            direction: 0.0,
        }),
        ..EpisodeOptions::default()
    };
    let e = refused(&mut env, fast(1e6));
    assert!(
        e.contains("options.current.speed") && e.contains("0 to 10 m/s"),
        "{e}"
    );
    let config_e = EnvConfig::from_toml_str("[current]\nmode = \"fixed\"\nspeed = 1e6")
        .expect_err("current.speed")
        .to_string();
    assert!(config_e.contains("0 to 10 m/s"), "{config_e}");
    env.reset_with(0, &fast(10.0)).expect("10 m/s is inside");
    let long = |n| EpisodeOptions {
        max_steps: Some(n),
        ..EpisodeOptions::default()
    };
    let e = refused(&mut env, long(10_000_000));
    assert!(
        e.contains("options.max_steps") && e.contains("1 to 1 000 000"),
        "{e}"
    );
    env.reset_with(0, &long(1_000_000))
        .expect("a million steps");
    let at = |east| EpisodeOptions {
        start: Some(Pose {
            north: 100.0,
            east,
            psi: 0.0,
        }),
        ..EpisodeOptions::default()
    };
    let limit = EnvConfig::default().termination.max_cross_track;
    for east in [1e300, limit, -limit] {
        let e = refused(&mut env, at(east));
        assert!(
            e.contains("options.start") && e.contains("max_cross_track"),
            "{east}: {e}"
        );
    }
    env.reset_with(0, &at(0.5 * limit))
        .expect("inside the bound");
}
