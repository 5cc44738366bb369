//! Scoring a generation in lockstep batches against scoring it one episode at a time.

use helmsman_ars::{Ars, ArsConfig, rollout};
use helmsman_env::{
    BatchEnv, CurrentConfig, CurrentMode, Env, EnvConfig, PathFollowingEnv, SpawnConfig, VesselKind,
};

fn env_config(vessel: VesselKind) -> EnvConfig {
    EnvConfig {
        vessel,
        max_steps: 40,
        // Near the path, where the reward is not ~0.
        spawn: SpawnConfig {
            max_distance: 30.0,
            ..SpawnConfig::default()
        },
        current: CurrentConfig {
            mode: CurrentMode::Random,
            ..CurrentConfig::default()
        },
        ..EnvConfig::default()
    }
}

fn generation(obs: usize, directions: usize, episodes: usize) -> helmsman_ars::Generation {
    let search = ArsConfig {
        directions,
        top: 1,
        episodes,
        noise: 0.05,
        ..ArsConfig::default()
    };
    Ars::new(search, obs, 1).unwrap().ask()
}

/// Returns bit for bit equal, for one batch with fewer slots than episodes, and two
/// batches that split the directions (as two threads do).
#[test]
fn lockstep_scores_equal_sequential_scores() {
    for vessel in [VesselKind::Mariner, VesselKind::Container] {
        let cfg = env_config(vessel);
        let mut alone = vec![PathFollowingEnv::new(cfg.clone()).unwrap()];
        let obs = alone[0].observation_space().dim();
        let g = generation(obs, 3, 2);
        let want = rollout::score_generation(&mut alone, &g, obs, 1).unwrap();
        for sizes in [vec![5], vec![2, 3], vec![12]] {
            let mut batches: Vec<BatchEnv> = sizes
                .iter()
                .map(|&n| BatchEnv::new(cfg.clone(), n).unwrap())
                .collect();
            let got = rollout::score_generation_lockstep(&mut batches, &g, obs, 1).unwrap();
            let bits = |v: &[(f64, f64)]| -> Vec<(u64, u64)> {
                v.iter().map(|(a, b)| (a.to_bits(), b.to_bits())).collect()
            };
            assert_eq!(bits(&got), bits(&want), "{vessel:?} {sizes:?}");
        }
        // The returns differ between candidates (the test compares something).
        assert!(want.iter().any(|r| r.0 != want[0].0));
    }
}

/// A policy of the wrong observation width acts NaN; the error is the sequential one.
#[test]
fn lockstep_reports_the_sequential_error() {
    let cfg = env_config(VesselKind::Mariner);
    let mut alone = vec![PathFollowingEnv::new(cfg.clone()).unwrap()];
    let obs = alone[0].observation_space().dim();
    let g = generation(obs + 1, 2, 2);
    let want = rollout::score_generation(&mut alone, &g, obs + 1, 1).unwrap_err();
    let mut batches = vec![BatchEnv::new(cfg, 3).unwrap()];
    let got = rollout::score_generation_lockstep(&mut batches, &g, obs + 1, 1).unwrap_err();
    assert_eq!(format!("{got:?}"), format!("{want:?}"));
}
