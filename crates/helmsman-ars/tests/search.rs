//! The search's update against hand-derived values, its refusals, its invariants and an
//! exact resume.

use helmsman_ars::{Ars, ArsConfig, ArsError, ArsState, LinearPolicy, rollout};
use helmsman_env::{Env, EnvConfig, PathFollowingEnv};
use proptest::prelude::*;

fn config(directions: usize, top: usize) -> ArsConfig {
    ArsConfig {
        directions,
        top,
        episodes: 2,
        noise: 0.05,
        step_size: 0.1,
        seed: 9,
    }
}

#[test]
fn the_update_steps_along_the_best_direction_by_hand() {
    // Two directions, one kept. max(3, 1) = 3 beats max(0, 2) = 2, so direction 0 is
    // kept; σ_R = std{3, 1} = 1; θ = 0 + 0.1/(1·1)·(3 − 1)·δ₀ = 0.2·δ₀.
    let mut ars = Ars::new(config(2, 1), 2, 1).unwrap();
    let g = ars.ask();
    let u = ars.tell(&g, &[(3.0, 1.0), (0.0, 2.0)]).unwrap();
    for (p, d) in ars.policy().params().iter().zip(&g.directions[0]) {
        assert!((p - 0.2 * d).abs() < 1e-15, "{p} against {}", 0.2 * d);
    }
    assert_eq!(u.generation, 0);
    assert_eq!(u.return_spread, 1.0);
    assert_eq!(u.mean_return, 1.5);
    assert_eq!(u.best_return, 3.0);
    assert_eq!(ars.generation(), 1);
}

#[test]
fn candidates_are_the_centre_plus_and_minus_noise_times_the_direction() {
    let mut ars = Ars::new(config(3, 2), 4, 1).unwrap();
    let g = ars.ask();
    assert_eq!(g.directions.len(), 3);
    assert_eq!(g.episode_seeds.len(), 2);
    for k in 0..3 {
        let (plus, minus) = (g.candidate(k, 1.0), g.candidate(k, -1.0));
        for i in 0..5 {
            assert_eq!(plus[i], 0.05 * g.directions[k][i]);
            assert_eq!(minus[i], -0.05 * g.directions[k][i]);
        }
    }
}

#[test]
fn returns_that_do_not_tell_the_directions_apart_take_no_step() {
    let mut ars = Ars::new(config(4, 4), 3, 1).unwrap();
    let g = ars.ask();
    let u = ars.tell(&g, &[(5.0, 5.0); 4]).unwrap();
    assert_eq!(u.return_spread, 0.0);
    assert_eq!(u.step_norm, 0.0);
    assert!(ars.policy().params().iter().all(|&p| p == 0.0));
    assert_eq!(ars.generation(), 1);
}

#[test]
fn unusable_returns_are_refused_and_leave_the_search_unchanged() {
    let mut ars = Ars::new(config(2, 1), 2, 1).unwrap();
    let g = ars.ask();
    let before = ars.state();
    for bad in [
        vec![(1.0, f64::NAN), (0.0, 0.0)],
        vec![(f64::INFINITY, 0.0), (0.0, 0.0)],
        vec![(1.0, 0.0)],
    ] {
        let e = ars.tell(&g, &bad).unwrap_err();
        assert!(matches!(e, ArsError::Returns { generation: 0, .. }), "{e}");
        assert_eq!(ars.state(), before);
    }
    ars.tell(&g, &[(1.0, 0.0), (0.0, 0.0)]).unwrap();
    // The same generation told twice: stale.
    let e = ars.tell(&g, &[(1.0, 0.0), (0.0, 0.0)]).unwrap_err();
    assert!(
        matches!(
            e,
            ArsError::Generation {
                expected: 1,
                got: 0
            }
        ),
        "{e}"
    );
}

#[test]
fn settings_out_of_range_are_refused_by_name() {
    let cases: [(&str, ArsConfig); 7] = [
        (
            "directions",
            ArsConfig {
                directions: 0,
                ..config(1, 1)
            },
        ),
        (
            "directions",
            ArsConfig {
                directions: 5000,
                top: 1,
                ..config(1, 1)
            },
        ),
        (
            "top",
            ArsConfig {
                top: 0,
                ..config(4, 1)
            },
        ),
        (
            "top",
            ArsConfig {
                top: 5,
                ..config(4, 1)
            },
        ),
        (
            "episodes",
            ArsConfig {
                episodes: 0,
                ..config(4, 1)
            },
        ),
        (
            "noise",
            ArsConfig {
                noise: f64::NAN,
                ..config(4, 1)
            },
        ),
        (
            "step_size",
            ArsConfig {
                step_size: -0.1,
                ..config(4, 1)
            },
        ),
    ];
    for (field, cfg) in cases {
        match Ars::new(cfg, 2, 1) {
            Err(ArsError::Config { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let toml_err = toml::from_str::<ArsConfig>("directionz = 3").unwrap_err();
    assert!(toml_err.to_string().contains("directionz"), "{toml_err}");
}

/// Runs `n` generations of a return that is a fixed function of the parameters.
fn run(ars: &mut Ars, n: usize) {
    let score = |p: &[f64]| -p.iter().map(|x| (x - 0.3).powi(2)).sum::<f64>();
    for _ in 0..n {
        let g = ars.ask();
        let r: Vec<(f64, f64)> = (0..g.directions.len())
            .map(|k| (score(&g.candidate(k, 1.0)), score(&g.candidate(k, -1.0))))
            .collect();
        ars.tell(&g, &r).unwrap();
    }
}

#[test]
fn a_resumed_search_continues_bitwise_like_an_uninterrupted_one() {
    let mut whole = Ars::new(config(6, 3), 3, 1).unwrap();
    run(&mut whole, 20);
    let mut first = Ars::new(config(6, 3), 3, 1).unwrap();
    run(&mut first, 7);
    // Through a TOML file, as a run folder keeps it.
    let saved = toml::to_string(&first.state()).unwrap();
    let state: ArsState = toml::from_str(&saved).unwrap();
    let mut resumed = Ars::resume(config(6, 3), 3, 1, &state).unwrap();
    run(&mut resumed, 13);
    assert_eq!(resumed.state(), whole.state());
    let bits = |a: &Ars| {
        a.policy()
            .params()
            .iter()
            .map(|p| p.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&resumed), bits(&whole));
}

#[test]
fn a_state_of_other_widths_is_refused() {
    let mut ars = Ars::new(config(2, 1), 3, 1).unwrap();
    run(&mut ars, 1);
    let e = Ars::resume(config(2, 1), 5, 1, &ars.state()).unwrap_err();
    assert!(matches!(e, ArsError::State { .. }), "{e}");
}

fn short_env() -> PathFollowingEnv {
    PathFollowingEnv::new(EnvConfig {
        max_steps: 30,
        ..EnvConfig::default()
    })
    .unwrap()
}

#[test]
fn scoring_a_generation_does_not_depend_on_the_number_of_threads() {
    let mut ars = Ars::new(config(5, 2), 6, 1).unwrap();
    run(&mut ars, 2); // a non-zero centre
    let g = ars.ask();
    let mut one = vec![short_env()];
    let mut three = vec![short_env(), short_env(), short_env()];
    let a = rollout::score_generation(&mut one, &g, 6, 1).unwrap();
    let b = rollout::score_generation(&mut three, &g, 6, 1).unwrap();
    assert_eq!(a.len(), 5);
    let bits = |v: &[(f64, f64)]| {
        v.iter()
            .map(|(x, y)| (x.to_bits(), y.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    // Each pair is the mean return of the two candidates on the generation's episodes.
    let mut env = short_env();
    let mut p = LinearPolicy::new(6, 1, g.candidate(3, -1.0)).unwrap();
    let direct = rollout::mean_return(&mut env, &mut p, &g.episode_seeds).unwrap();
    assert_eq!(direct.to_bits(), a[3].1.to_bits());
}

#[test]
fn a_policy_of_the_wrong_width_fails_the_episode_instead_of_acting() {
    let mut env = short_env();
    assert_eq!(env.observation_space().dim(), 6);
    let mut p = LinearPolicy::zeros(4, 1);
    let e = rollout::episode_return(&mut env, &mut p, 3).unwrap_err();
    assert!(matches!(e, ArsError::Episode { seed: 3, .. }), "{e}");
    assert!(std::error::Error::source(&e).is_some());
}

proptest! {
    /// For a return linear in the parameters, r(θ) = c·θ, every step is an ascent step:
    /// c·Δθ = α/(b·σ_R)·Σ 2ν(c·δ)² ≥ 0 over the kept directions.
    #[test]
    fn on_a_linear_return_every_step_ascends(
        c in prop::collection::vec(-3.0f64..3.0, 4),
        seed in 0u64..1000,
        top in 1usize..6,
    ) {
        let cfg = ArsConfig { seed, top, ..config(6, 1) };
        let mut ars = Ars::new(cfg, 3, 1).unwrap();
        let r = |p: &[f64]| p.iter().zip(&c).map(|(x, c)| x * c).sum::<f64>();
        for _ in 0..5 {
            let before = r(ars.policy().params());
            let g = ars.ask();
            let ret: Vec<(f64, f64)> = (0..6)
                .map(|k| (r(&g.candidate(k, 1.0)), r(&g.candidate(k, -1.0))))
                .collect();
            ars.tell(&g, &ret).unwrap();
            prop_assert!(r(ars.policy().params()) >= before - 1e-12);
        }
    }

    /// The policy's action is tanh of the affine map, inside (−1, 1).
    #[test]
    fn the_policy_is_tanh_of_an_affine_map(
        w in prop::collection::vec(-5.0f64..5.0, 3),
        x in prop::collection::vec(-5.0f64..5.0, 2),
    ) {
        let p = LinearPolicy::new(2, 1, w.clone()).unwrap();
        let a = p.action(&x)[0];
        prop_assert_eq!(a, (w[0] * x[0] + w[1] * x[1] + w[2]).tanh());
        prop_assert!((-1.0..=1.0).contains(&a));
    }
}
