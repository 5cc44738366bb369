//! The DDPG update's arithmetic against independent f64 reference computations.

use helmsman_ddpg::net::{Layout, soft_update};
use helmsman_ddpg::{DdpgAgent, DdpgConfig, DdpgError, DeviceRequest, Td3Config};
use helmsman_env::BoxSpace;
use helmsman_rl::{Agent, Batch, GuideConfig, NoiseConfig, Schedule, ScheduleUnit, Transition};
use tch::Tensor;

fn small(seed: u64) -> DdpgConfig {
    DdpgConfig {
        actor_hidden: [8, 6],
        critic_hidden: [7, 5],
        replay_capacity: 100,
        batch_size: 4,
        min_replay: 4,
        gamma: 0.7,
        seed,
        ..DdpgConfig::default()
    }
}

fn block<'a>(l: &Layout, p: &'a [f32], name: &str) -> (&'a [f32], Vec<usize>) {
    let b = l.block(name).unwrap();
    (
        &p[b.offset..b.offset + b.numel()],
        b.shape.iter().map(|&s| s as usize).collect(),
    )
}

/// y = W·x + b in f64.
fn affine(l: &Layout, p: &[f32], w: &str, b: Option<&str>, x: &[f64]) -> Vec<f64> {
    let (wv, s) = block(l, p, w);
    (0..s[0])
        .map(|i| {
            let bias = b.map_or(0.0, |b| f64::from(block(l, p, b).0[i]));
            bias + (0..s[1])
                .map(|j| f64::from(wv[i * s[1] + j]) * x[j])
                .sum::<f64>()
        })
        .collect()
}
fn relu(v: Vec<f64>) -> Vec<f64> {
    v.into_iter().map(|x| x.max(0.0)).collect()
}
fn actor_ref(l: &Layout, p: &[f32], x: &[f64]) -> Vec<f64> {
    let h1 = relu(affine(l, p, "w1", Some("b1"), x));
    let h2 = relu(affine(l, p, "w2", Some("b2"), &h1));
    affine(l, p, "w3", Some("b3"), &h2)
        .into_iter()
        .map(f64::tanh)
        .collect()
}
fn critic_ref(l: &Layout, p: &[f32], x: &[f64], u: &[f64]) -> f64 {
    let h1 = relu(affine(l, p, "w1", Some("b1"), x));
    let a = affine(l, p, "w2", Some("b2"), &h1);
    let b = affine(l, p, "w2u", None, u);
    let h2 = relu(a.iter().zip(&b).map(|(a, b)| a + b).collect());
    affine(l, p, "w3", Some("b3"), &h2)[0]
}

#[test]
fn soft_update_is_convex_combination() {
    let mut target = Tensor::from_slice(&[1.0f32, -2.0, 4.0]);
    let online = Tensor::from_slice(&[3.0f32, 2.0, -4.0]);
    soft_update(&mut target, &online, 0.25).expect("soft update");
    let got = Vec::<f32>::try_from(&target).unwrap();
    let want = [
        0.75 * 1.0 + 0.25 * 3.0,
        0.75 * -2.0 + 0.25 * 2.0,
        0.75 * 4.0 + 0.25 * -4.0,
    ];
    for (g, w) in got.iter().zip(want) {
        assert!((f64::from(*g) - w).abs() < 1e-6, "{got:?} vs {want:?}");
    }
}

#[test]
fn networks_match_reference_and_action_scaling() {
    let space = BoxSpace {
        low: vec![-0.6, 10.0],
        high: vec![0.6, 30.0],
    };
    let agent = DdpgAgent::new(
        DdpgConfig {
            final_layer_init: 0.5,
            ..small(2)
        },
        3,
        &space,
    )
    .unwrap();
    let (al, cl) = agent.layouts();
    let [actor, critic, actor_t, critic_t] = agent.parameters();
    assert_eq!(actor, actor_t, "targets start equal to the online networks");
    assert_eq!(critic, critic_t);
    let x = [0.3, -1.2, 2.0];
    let a = actor_ref(al, &actor, &x);
    let u = agent.act(&x).unwrap();
    assert!((u[0] - 0.6 * a[0]).abs() < 1e-5, "{u:?} {a:?}");
    assert!((u[1] - (20.0 + 10.0 * a[1])).abs() < 1e-4, "{u:?} {a:?}");
    // Q takes the normalised action; the action enters at the second layer.
    let q = agent.q_value(&x, &[0.3, 25.0]).unwrap();
    assert!((q - critic_ref(cl, &critic, &x, &[0.5, 0.5])).abs() < 1e-5);
    // Lillicrap initialisation bounds.
    let (w1, _) = block(al, &actor, "w1");
    assert!(w1.iter().all(|w| w.abs() <= 1.0 / 3f32.sqrt()));
    let (w2u, _) = block(cl, &critic, "w2u");
    assert!(w2u.iter().all(|w| w.abs() <= 1.0 / 9f32.sqrt()));
    assert!(
        w1.iter().any(|w| w.abs() > 0.3),
        "init does not use its range"
    );
    let fresh = DdpgAgent::new(small(2), 3, &space).unwrap();
    let [p, ..] = fresh.parameters();
    let (w3, _) = block(al, &p, "w3");
    assert!(w3.iter().all(|w| w.abs() <= 3e-3));
}

#[test]
fn terminated_does_not_bootstrap_truncated_does() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let agent = DdpgAgent::new(
        DdpgConfig {
            final_layer_init: 0.5,
            ..small(4)
        },
        2,
        &space,
    )
    .unwrap();
    let (al, cl) = agent.layouts();
    let [_, _, at, ct] = agent.parameters();
    let next = [0.4f32, -0.9];
    let batch = Batch {
        size: 3,
        obs_dim: 2,
        action_dim: 1,
        obs: vec![0.0; 6],
        actions: vec![0.0; 3],
        rewards: vec![1.5, 1.5, 1.5],
        next_obs: next.repeat(3),
        terminated: vec![1.0, 0.0, 0.0],
        truncated: vec![0.0, 1.0, 0.0],
        demonstration: vec![0.0; 3],
        slots: vec![],
    };
    let y = agent.td_targets(&batch).unwrap();
    let x2 = [0.4, -0.9];
    let q2 = critic_ref(cl, &ct, &x2, &actor_ref(al, &at, &x2));
    assert!(q2.abs() > 1e-3, "test needs a non-zero bootstrap value");
    assert_eq!(y[0], 1.5, "terminated: y = r");
    assert!(
        (f64::from(y[1]) - (1.5 + 0.7 * q2)).abs() < 1e-5,
        "truncated bootstraps: {} vs {}",
        y[1],
        1.5 + 0.7 * q2
    );
    assert_eq!(y[1], y[2]);
}

#[test]
fn update_moves_critic_towards_targets_and_targets_by_tau() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let mut agent = DdpgAgent::new(
        DdpgConfig {
            critic_lr: 1e-2,
            tau: 0.1,
            noise: NoiseConfig::None,
            ..small(5)
        },
        1,
        &space,
    )
    .unwrap();
    for i in 0..4 {
        let x = f64::from(i) * 0.3;
        agent
            .observe(Transition {
                obs: &[x],
                action: &[0.2],
                reward: 1.0,
                next_obs: &[x],
                terminated: true,
                truncated: false,
                demonstration: false,
            })
            .unwrap();
    }
    let [a0, c0, at0, ct0] = agent.parameters();
    let first = agent.update().unwrap();
    let [a1, c1, at1, ct1] = agent.parameters();
    // targets moved exactly τ of the way to the updated online networks
    for (t1, (t0, o1)) in ct1.iter().zip(ct0.iter().zip(&c1)) {
        assert!((t1 - (0.9 * t0 + 0.1 * o1)).abs() < 1e-6);
    }
    for (t1, (t0, o1)) in at1.iter().zip(at0.iter().zip(&a1)) {
        assert!((t1 - (0.9 * t0 + 0.1 * o1)).abs() < 1e-6);
    }
    assert_ne!(a0, a1);
    assert_ne!(c0, c1);
    // all terminal with reward 1: the critic regresses Q → 1
    let mut last = first;
    for _ in 0..300 {
        last = agent.update().unwrap();
    }
    assert!(
        last.critic_loss < 1e-3 * first.critic_loss.max(1e-3),
        "{first:?} → {last:?}"
    );
    assert!((agent.q_value(&[0.3], &[0.2]).unwrap() - 1.0).abs() < 0.05);
    assert_eq!(agent.updates(), 301);
}

#[test]
fn bad_inputs_give_errors() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let mut agent = DdpgAgent::new(small(0), 2, &space).unwrap();
    assert!(agent.act(&[0.0]).is_err());
    assert!(agent.act(&[f64::NAN, 0.0]).is_err());
    assert!(matches!(
        agent.update(),
        Err(helmsman_ddpg::DdpgError::NotReady { have: 0, need: 4 })
    ));
    assert!(agent.explore(&[0.0, 0.0], Some(&[0.0, 1.0])).is_err());
    assert!(
        DdpgAgent::new(
            small(0),
            2,
            &BoxSpace {
                low: vec![1.0],
                high: vec![1.0]
            }
        )
        .is_err()
    );
    assert!(
        DdpgAgent::new(
            DdpgConfig {
                tau: 0.0,
                ..small(0)
            },
            2,
            &space
        )
        .is_err()
    );
    // as an evaluation policy: the greedy action, NaN (rejected by environments) on bad input
    use helmsman_env::Policy;
    let mut p = agent.as_policy();
    assert_eq!(
        Policy::<()>::act(&mut p, &[0.1, 0.2], &()),
        agent.act(&[0.1, 0.2]).unwrap()
    );
    assert!(
        Policy::<()>::act(&mut p, &[0.1], &())
            .iter()
            .all(|v| v.is_nan())
    );
    let mut owned = DdpgAgent::new(small(0), 2, &space).unwrap().into_policy();
    assert_eq!(Policy::<()>::act(&mut owned, &[0.1, 0.2], &()).len(), 1);
    let err = DdpgConfig::from_toml_str("gama = 0.9")
        .unwrap_err()
        .to_string();
    assert!(err.contains("gama"), "{err}");
    assert!(matches!(
        DdpgConfig::from_toml_str("gamma = 2.0"),
        Err(DdpgError::OutOfRange {
            field: "gamma",
            allowed: "[0, 1]",
            ..
        })
    ));
}

#[test]
fn sizes_are_bounded_and_arrays_of_another_length_refused_before_any_allocation() {
    for (text, field) in [
        ("replay_capacity = 1000000000000", "replay_capacity"),
        ("actor_hidden = [1000000000, 32]", "actor_hidden"),
        ("critic_hidden = [32, 0]", "critic_hidden"),
        ("batch_size = 1000000", "batch_size"),
        ("replay_capacity = 1000\nmin_replay = 2000", "min_replay"),
    ] {
        let err = DdpgConfig::from_toml_str(text).unwrap_err();
        assert!(
            matches!(&err, DdpgError::OutOfRange { field: f, .. } if *f == field),
            "{text}: {err}"
        );
    }
    let err = DdpgConfig::from_toml_str("replay_capacity = 1e12")
        .unwrap_err()
        .to_string();
    assert!(err.contains("replay_capacity"), "{err}");
    for text in ["actor_hidden = [32, 32, 32]", "critic_hidden = [32]"] {
        let err = DdpgConfig::from_toml_str(text).unwrap_err().to_string();
        assert!(err.contains("invalid length"), "{text}: {err}");
    }
    let ok = DdpgConfig::from_toml_str("actor_hidden = [32, 16]").unwrap();
    assert_eq!(ok.actor_hidden, [32, 16]);
    // A checked configuration is what DdpgAgent::new builds from: the same bound holds.
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let huge = DdpgConfig {
        replay_capacity: 1 << 40,
        ..small(0)
    };
    assert!(matches!(
        DdpgAgent::new(huge, 2, &space),
        Err(DdpgError::OutOfRange {
            field: "replay_capacity",
            ..
        })
    ));
}

#[test]
fn cuda_request_falls_back_with_a_note_when_unavailable() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let agent = DdpgAgent::new(
        DdpgConfig {
            device: DeviceRequest::Cuda,
            ..small(0)
        },
        2,
        &space,
    )
    .unwrap();
    if tch::Cuda::is_available() {
        assert!(agent.device().is_cuda());
        assert!(agent.device_note().is_none());
    } else {
        assert_eq!(agent.device(), tch::Device::Cpu);
        assert!(agent.device_note().unwrap().contains("CUDA"));
    }
}

#[test]
fn thesis_config_file_parses_to_the_defaults() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/agents/ddpg-thesis.toml"
    ))
    .unwrap();
    assert_eq!(
        DdpgConfig::from_toml_str(&text).unwrap(),
        DdpgConfig::default()
    );
}

/// The states of the cloning and saturation tests: one input on a grid of 8 points.
fn grid() -> impl Iterator<Item = f64> {
    (0..8).map(|i| f64::from(i) * 0.25 - 1.0)
}

/// A 1-input agent whose replay holds one terminal transition per [`grid`] state, all
/// with `action` and `reward`, after `updates` updates.
fn trained_on_grid(
    config: DdpgConfig,
    space: &BoxSpace,
    action: f64,
    reward: f64,
    updates: usize,
) -> DdpgAgent {
    let mut agent = DdpgAgent::new(config, 1, space).unwrap();
    agent.begin_episode();
    for x in grid() {
        agent
            .observe(Transition {
                obs: &[x],
                action: &[action],
                reward,
                next_obs: &[x],
                terminated: true,
                truncated: false,
                demonstration: false,
            })
            .unwrap();
    }
    for _ in 0..updates {
        agent.update().unwrap();
    }
    agent
}

fn td3(noise: f64, clip: f64, delay: u32) -> Option<Td3Config> {
    Some(Td3Config {
        target_noise: noise,
        target_noise_clip: clip,
        policy_delay: delay,
    })
}

#[test]
fn td3_target_is_the_smaller_twin_target_value() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let make = |seed, td3_on: bool| {
        DdpgAgent::new(
            DdpgConfig {
                final_layer_init: 0.5,
                td3: if td3_on { td3(0.0, 0.5, 2) } else { None },
                ..small(seed)
            },
            2,
            &space,
        )
        .unwrap()
    };
    // a 5 × 5 grid of next states over [−3, 3]²
    let rows: Vec<[f64; 2]> = (0..25)
        .map(|k| [f64::from(k % 5) * 1.5 - 3.0, f64::from(k / 5) * 1.5 - 3.0])
        .collect();
    let n = rows.len();
    let batch = Batch {
        size: n,
        obs_dim: 2,
        action_dim: 1,
        obs: vec![0.0; 2 * n],
        actions: vec![0.0; n],
        rewards: vec![0.25; n],
        next_obs: rows.iter().flatten().map(|&v| v as f32).collect(),
        terminated: vec![0.0; n],
        truncated: vec![0.0; n],
        demonstration: vec![0.0; n],
        slots: vec![],
    };
    // reference (Q1', Q2') per row from the agent's parameters
    let reference = |agent: &DdpgAgent| -> Vec<(f64, f64)> {
        let (al, cl) = agent.layouts();
        let [_, _, at, ct] = agent.parameters();
        let [_, c2t] = agent.twin_parameters().unwrap();
        rows.iter()
            .map(|x2| {
                let u2 = actor_ref(al, &at, x2);
                (critic_ref(cl, &ct, x2, &u2), critic_ref(cl, &c2t, x2, &u2))
            })
            .collect()
    };
    // the first seed whose twins cross on the grid, so that both branches of the min act
    let seed = (0..50)
        .find(|&s| {
            let q = reference(&make(s, true));
            q.iter().any(|(a, b)| a < b) && q.iter().any(|(a, b)| b < a)
        })
        .expect("some seed has crossing twin critics");
    let agent = make(seed, true);
    let plain = make(seed, false);
    // plain DDPG with the same seed initialises actor and first critic identically
    assert_eq!(agent.parameters(), plain.parameters());
    assert!(plain.twin_parameters().is_none());
    let [c2, c2t] = agent.twin_parameters().unwrap();
    assert_eq!(c2, c2t, "the second target starts at the second critic");
    let [_, c1, ..] = agent.parameters();
    assert_ne!(c1, c2, "the twins are initialised independently");
    let y = agent.td_targets(&batch).unwrap();
    for ((q1, q2), yi) in reference(&agent).into_iter().zip(&y) {
        let want = 0.25 + 0.7 * q1.min(q2);
        assert!((f64::from(*yi) - want).abs() < 1e-5, "{yi} vs {want}");
    }
    // the plain agent bootstraps from its only critic, which is larger in some rows
    let yp = plain.td_targets(&batch).unwrap();
    assert!(y.iter().zip(&yp).all(|(a, b)| a <= b));
    assert!(y.iter().zip(&yp).any(|(a, b)| a < b), "{y:?} vs {yp:?}");
}

#[test]
fn td3_target_noise_is_clipped_per_row_and_not_drawn_by_a_preview() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let make = |t| {
        DdpgAgent::new(
            DdpgConfig {
                final_layer_init: 0.5,
                td3: t,
                ..small(7)
            },
            2,
            &space,
        )
        .unwrap()
    };
    let batch = Batch {
        size: 6,
        obs_dim: 2,
        action_dim: 1,
        obs: vec![0.0; 12],
        actions: vec![0.0; 6],
        rewards: vec![0.0; 6],
        next_obs: [0.3f32, -0.2].repeat(6),
        terminated: vec![0.0; 6],
        truncated: vec![0.0; 6],
        demonstration: vec![0.0; 6],
        slots: vec![],
    };
    let noisy = make(td3(0.3, 0.4, 1));
    let y = noisy.td_targets(&batch).unwrap();
    assert_eq!(
        y,
        noisy.td_targets(&batch).unwrap(),
        "preview is repeatable"
    );
    assert!(
        y.windows(2).any(|w| w[0] != w[1]),
        "identical rows get different noise: {y:?}"
    );
    // a zero clip removes the noise: every row equals the noiseless target
    let clean = make(td3(0.3, 0.0, 1)).td_targets(&batch).unwrap();
    let none = make(td3(0.0, 0.5, 1)).td_targets(&batch).unwrap();
    assert_eq!(clean, none);
    assert!(clean.windows(2).all(|w| w[0] == w[1]));
    // bounded: with |ε| ≤ 0.4 the targets stay within the range the critic takes over
    // actions within ±0.4 of the noiseless one
    let (al, cl) = noisy.layouts();
    let [_, _, at, ct] = noisy.parameters();
    let [_, c2t] = noisy.twin_parameters().unwrap();
    let x2 = [0.3f32 as f64, -0.2f32 as f64];
    let u0 = actor_ref(al, &at, &x2)[0];
    let vals: Vec<f64> = (0..=80)
        .map(|k| {
            let u = (u0 - 0.4 + 0.01 * f64::from(k)).clamp(-1.0, 1.0);
            0.7 * critic_ref(cl, &ct, &x2, &[u]).min(critic_ref(cl, &c2t, &x2, &[u]))
        })
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
    for v in &y {
        let v = f64::from(*v);
        assert!(v >= lo - 1e-4 && v <= hi + 1e-4, "{v} outside [{lo}, {hi}]");
    }
}

#[test]
fn td3_delays_actor_and_target_updates() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let mut agent = DdpgAgent::new(
        DdpgConfig {
            critic_lr: 1e-2,
            actor_lr: 1e-2,
            tau: 0.1,
            noise: NoiseConfig::None,
            td3: td3(0.2, 0.5, 2),
            ..small(5)
        },
        1,
        &space,
    )
    .unwrap();
    for i in 0..4 {
        let x = f64::from(i) * 0.3;
        agent
            .observe(Transition {
                obs: &[x],
                action: &[0.2],
                reward: 1.0,
                next_obs: &[x],
                terminated: false,
                truncated: false,
                demonstration: false,
            })
            .unwrap();
    }
    let snap = |a: &DdpgAgent| {
        let [p, c, pt, ct] = a.parameters();
        let [c2, c2t] = a.twin_parameters().unwrap();
        (p, c, pt, ct, c2, c2t)
    };
    let s0 = snap(&agent);
    let u1 = agent.update().unwrap();
    let s1 = snap(&agent);
    // update 0: everything moves
    assert_ne!(s1.0, s0.0, "actor");
    assert_ne!(s1.1, s0.1, "critic 1");
    assert_ne!(s1.4, s0.4, "critic 2");
    assert_ne!(s1.2, s0.2, "actor target");
    assert_ne!(s1.3, s0.3, "critic target");
    assert_ne!(s1.5, s0.5, "critic 2 target");
    let u2 = agent.update().unwrap();
    let s2 = snap(&agent);
    // update 1: only the critics move; the actor loss reported is the latest one
    assert_eq!(s2.0, s1.0, "actor waits");
    assert_eq!((&s2.2, &s2.3, &s2.5), (&s1.2, &s1.3, &s1.5), "targets wait");
    assert_ne!(s2.1, s1.1);
    assert_ne!(s2.4, s1.4);
    assert_eq!(u2.actor_loss, u1.actor_loss);
    agent.update().unwrap();
    let s3 = snap(&agent);
    assert_ne!(s3.0, s2.0, "update 2 moves the actor again");
    assert_ne!(s3.2, s2.2);
    assert_eq!(agent.updates(), 3);
}

#[test]
fn preactivation_penalty_pulls_the_actor_out_of_saturation() {
    let space = BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let config = |l2: f64| DdpgConfig {
        final_layer_init: 3.0,
        actor_lr: 1e-2,
        critic_lr: 1e-9,
        noise: NoiseConfig::None,
        actor_preactivation_l2: l2,
        ..small(3)
    };
    let mean_abs = |a: &DdpgAgent| grid().map(|x| a.act(&[x]).unwrap()[0].abs()).sum::<f64>() / 8.0;
    let run = |l2: f64| {
        (
            mean_abs(&trained_on_grid(config(l2), &space, 0.0, 0.0, 0)),
            mean_abs(&trained_on_grid(config(l2), &space, 0.0, 0.0, 200)),
        )
    };
    let (b0, a0) = run(0.0);
    let (b1, a1) = run(1.0);
    assert_eq!(b0, b1, "same initial actor");
    assert!(b0 > 0.5, "the test starts saturated-ish: {b0}");
    assert!(a1 < 0.5 * b1, "the penalty shrinks |π|: {b1} → {a1}");
    assert!(a1 < a0, "more than without it: {a0} vs {a1}");
}

#[test]
fn td3_config_values_are_validated() {
    for (t, key) in [
        (td3(-0.1, 0.5, 2), "target_noise"),
        (td3(0.2, f64::NAN, 2), "target_noise_clip"),
        (td3(0.2, 0.5, 0), "policy_delay"),
    ] {
        let e = DdpgConfig {
            td3: t,
            ..DdpgConfig::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
    let e = DdpgConfig {
        actor_preactivation_l2: -1.0,
        ..DdpgConfig::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.to_string().contains("actor_preactivation_l2"), "{e}");
    let parsed = DdpgConfig::from_toml_str("[td3]\npolicy_delay = 3\n").unwrap();
    assert_eq!(
        parsed.td3,
        Some(Td3Config {
            policy_delay: 3,
            ..Td3Config::default()
        })
    );
}

#[test]
fn behaviour_cloning_imitates_stored_actions_while_the_guide_is_on() {
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    let guide = |p: f64| {
        Some(GuideConfig {
            omega: 1.0,
            probability: Schedule::Constant { value: p },
            unit: ScheduleUnit::Episode,
            noise: false,
        })
    };
    let config = |bc: f64, floor: f64, g: Option<GuideConfig>| DdpgConfig {
        final_layer_init: 0.5,
        actor_lr: 1e-2,
        critic_lr: 1e-6,
        noise: NoiseConfig::None,
        bc_weight: bc,
        bc_floor: floor,
        guide: g,
        ..small(8)
    };
    // the "guide" always applied 1.2 (0.6 normalised)
    let run = |bc: f64, floor: f64, g: Option<GuideConfig>, updates: usize| {
        trained_on_grid(config(bc, floor, g), &space, 1.2, 0.1, updates)
    };
    let worst = |a: &DdpgAgent| {
        grid()
            .map(|x| (a.act(&[x]).unwrap()[0] - 1.2).abs())
            .fold(0.0, f64::max)
    };
    let cloned = run(10.0, 0.0, guide(1.0), 400);
    let free = run(0.0, 0.0, guide(1.0), 400);
    assert!(worst(&cloned) < 0.1, "imitates: {}", worst(&cloned));
    assert!(
        worst(&free) > 0.3,
        "without the term it does not: {}",
        worst(&free)
    );
    // p = 0 (guide handed over, or no guide at all): the term is off exactly
    for g in [guide(0.0), None] {
        assert_eq!(
            run(10.0, 0.0, g.clone(), 400).parameters(),
            run(0.0, 0.0, g, 400).parameters()
        );
    }
    // a floor keeps the term on after the hand-over (p = 0)
    let floored = worst(&run(10.0, 1.0, guide(0.0), 400));
    assert!(floored < 0.1, "{floored}");
    // without a guide there is nothing to clone: the floor does not switch the term on
    assert_eq!(
        run(10.0, 1.0, None, 20).parameters(),
        run(10.0, 0.0, None, 20).parameters()
    );
    for (cfg, key) in [
        (
            DdpgConfig {
                bc_weight: f64::NAN,
                ..DdpgConfig::default()
            },
            "bc_weight",
        ),
        (
            DdpgConfig {
                bc_floor: 1.5,
                ..DdpgConfig::default()
            },
            "bc_floor",
        ),
    ] {
        let e = cfg.validate().unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
}

/// Mean greedy action over `grid()` of a guided cloning agent (β = 10) trained 800
/// updates on a one-step task whose replay holds, for every state, the rows
/// `(action, reward, demonstration)`; `tweak` sets the cloning options under test.
fn cloned_action(tweak: impl Fn(DdpgConfig) -> DdpgConfig, rows: &[(f64, f64, bool)]) -> f64 {
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    let config = tweak(DdpgConfig {
        final_layer_init: 0.5,
        actor_lr: 1e-2,
        critic_lr: 1e-2,
        noise: NoiseConfig::None,
        bc_weight: 10.0,
        guide: Some(GuideConfig {
            omega: 1.0,
            probability: Schedule::Constant { value: 1.0 },
            unit: ScheduleUnit::Episode,
            noise: false,
        }),
        batch_size: 16,
        ..small(0)
    });
    let mut agent = DdpgAgent::new(config, 1, &space).unwrap();
    agent.begin_episode();
    for x in grid() {
        for &(a, r, demonstration) in rows {
            agent
                .observe(Transition {
                    obs: &[x],
                    action: &[a],
                    reward: r,
                    next_obs: &[x],
                    terminated: true,
                    truncated: false,
                    demonstration,
                })
                .unwrap();
        }
    }
    for _ in 0..800 {
        agent.update().unwrap();
    }
    grid().map(|x| agent.act(&[x]).unwrap()[0]).sum::<f64>() / 8.0
}

#[test]
fn the_q_filter_clones_only_stored_actions_the_critic_prefers() {
    // For every state a good stored action (+1.2, reward +1) and a bad one (−1.2,
    // reward −1): Q(x, a) grows with a.
    let run = |filter: bool| {
        cloned_action(
            |c| DdpgConfig {
                bc_q_filter: filter,
                seed: 5,
                ..c
            },
            &[(1.2, 1.0, false), (-1.2, -1.0, false)],
        )
    };
    let plain = run(false);
    let filtered = run(true);
    // Cloning both rows pulls the actor towards their mean, 0, against the critic's pull
    // upwards. The filter drops the bad rows at once and the good ones as soon as the
    // actor's action is valued above them, so nothing holds the actor below +1.2: the
    // critic, linear in a here, takes it on towards the bound.
    assert!(
        plain < 0.8,
        "unfiltered cloning stays near the mean: {plain}"
    );
    assert!(
        filtered > 1.2,
        "filtered cloning does not hold the actor back: {filtered}"
    );
    let parsed = DdpgConfig::from_toml_str("bc_q_filter = true\n").unwrap();
    assert!(parsed.bc_q_filter);
    assert!(!DdpgConfig::default().bc_q_filter);
    let trial = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/agents/td3-bc-qfilter.toml"
    ))
    .unwrap();
    let trial = DdpgConfig::from_toml_str(&trial).unwrap();
    assert!(trial.bc_q_filter && trial.bc_floor == 1.0 && trial.td3.is_some());
}

#[test]
fn cloning_demonstrations_only_follows_the_guide_not_the_agents_own_actions() {
    // For every state the replay holds the guide's action (+1.2, a demonstration) and the
    // agent's own (−1.2), both rewarded alike, so the critic is flat in the action and
    // cloning alone decides where the actor goes.
    let run = |demos_only: bool| {
        cloned_action(
            |c| DdpgConfig {
                bc_demonstrations_only: demos_only,
                seed: 6,
                ..c
            },
            &[(1.2, 1.0, true), (-1.2, 1.0, false)],
        )
    };
    let all_rows = run(false);
    let demos = run(true);
    assert!(
        all_rows.abs() < 0.4,
        "cloning every row goes to the mean of both actions: {all_rows}"
    );
    assert!(
        (demos - 1.2).abs() < 0.25,
        "cloning demonstrations goes to the guide's action: {demos}"
    );
    let parsed = DdpgConfig::from_toml_str("bc_demonstrations_only = true\n").unwrap();
    assert!(parsed.bc_demonstrations_only);
    assert!(!DdpgConfig::default().bc_demonstrations_only);
}
