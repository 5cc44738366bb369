//! `BatchEnv` against the same episodes run one environment at a time: every step's
//! observation, reward, flags, info (waypoint switches, termination reasons) and error.

use helmsman_env::{
    BatchEnv, CurrentConfig, CurrentMode, Env, EnvConfig, ObservationConfig, ObservationLayout,
    PathConfig, PathFollowingEnv, RewardConfig, SpawnConfig, TerminationConfig, VesselKind,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn config(kind: usize, curved: bool, max_steps: usize) -> EnvConfig {
    let vessel = [
        VesselKind::Mariner,
        VesselKind::Tanker,
        VesselKind::Container,
    ][kind];
    let (path, layout) = if curved {
        (PathConfig::table3(1.0), ObservationLayout::CurvedExtended)
    } else {
        // Short legs, so that episodes switch waypoints and reach the end of the path.
        let path = PathConfig {
            waypoints: vec![[0.0, 0.0], [120.0, 0.0], [240.0, 90.0], [330.0, 90.0]],
            ..PathConfig::default()
        };
        (path, ObservationLayout::StraightMinimal)
    };
    EnvConfig {
        vessel,
        path,
        max_steps,
        reward: RewardConfig {
            rudder_rate_weight: 20.0,
            ..RewardConfig::default()
        },
        observation: ObservationConfig {
            layout,
            ..ObservationConfig::default()
        },
        spawn: SpawnConfig {
            max_distance: 150.0,
            along_track: [0.0, 0.6],
            ..SpawnConfig::default()
        },
        current: CurrentConfig {
            mode: CurrentMode::Random,
            speed_range: [0.0, 1.5],
            ..CurrentConfig::default()
        },
        termination: TerminationConfig {
            max_cross_track: 200.0,
            ..TerminationConfig::default()
        },
        ..EnvConfig::default()
    }
}

/// Debug text: equal for equal bits (f64's shortest round-trip form, −0 kept).
fn text<T: std::fmt::Debug>(t: &T) -> String {
    format!("{t:?}")
}

/// N sub-environments of a batch, and N environments stepped alone with the same seeds,
/// actions (clipped ones included) and step masks, agree over 50 steps; ended episodes
/// are reset from new seeds, and now and then one is stepped after its end. Returns the
/// number of episode ends and of waypoint switches seen.
fn lockstep_against_alone(
    kind: usize,
    curved: bool,
    n: usize,
    max_steps: usize,
    seed: u64,
) -> Result<(usize, usize), TestCaseError> {
    let cfg = config(kind, curved, max_steps);
    let mut batch = BatchEnv::new(cfg.clone(), n).unwrap();
    let mut alone: Vec<PathFollowingEnv> = (0..n)
        .map(|_| PathFollowingEnv::new(cfg.clone()).unwrap())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut next_seed = seed;
    for (i, lone) in alone.iter_mut().enumerate() {
        next_seed = next_seed.wrapping_add(1);
        let a = batch.env_mut(i).reset(next_seed);
        let b = lone.reset(next_seed);
        prop_assert_eq!(text(&a), text(&b));
    }
    let (mut ends, mut switches) = (0, 0);
    for _ in 0..50 {
        let actions: Vec<f64> = (0..n).map(|_| rng.random_range(-1.3..1.3)).collect();
        let which: Vec<bool> = (0..n).map(|_| rng.random_bool(0.9)).collect();
        let before: Vec<usize> = alone
            .iter()
            .map(|e| e.last_info().map_or(0, |i| i.path.segment.unwrap_or(0)))
            .collect();
        let got = batch.step(&actions, Some(&which)).unwrap();
        for i in 0..n {
            if !which[i] {
                prop_assert!(got[i].is_none());
                continue;
            }
            let want = alone[i].step(&[actions[i]]);
            prop_assert_eq!(text(got[i].as_ref().unwrap()), text(&want), "env {}", i);
            if let Ok(s) = &want {
                if s.info.path.segment.unwrap_or(0) != before[i] {
                    switches += 1;
                }
                ends += usize::from(s.terminated || s.truncated);
                if (s.terminated || s.truncated) && rng.random_bool(0.8) {
                    next_seed = next_seed.wrapping_add(1);
                    let a = batch.env_mut(i).reset(next_seed);
                    let b = alone[i].reset(next_seed);
                    prop_assert_eq!(text(&a), text(&b));
                }
            }
        }
    }
    Ok((ends, switches))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn batch_steps_equal_lone_steps(
        kind in 0usize..3,
        curved in any::<bool>(),
        n in 1usize..7,
        max_steps in 8usize..30,
        seed in any::<u64>(),
    ) {
        let (ends, _) = lockstep_against_alone(kind, curved, n, max_steps, seed)?;
        // Episodes of at most 29 steps do end within 50.
        prop_assert!(ends > 0);
    }
}

/// Longer episodes on the short legs: the comparison covers waypoint switches, for
/// every model.
#[test]
fn batch_steps_equal_lone_steps_across_waypoint_switches() {
    for kind in 0..3 {
        let (_, switches) = lockstep_against_alone(kind, false, 6, 60, 11).unwrap();
        assert!(switches > 0, "model {kind}: no switch seen");
    }
}

#[test]
fn environments_that_cannot_share_a_batch_are_refused() {
    let a = PathFollowingEnv::new(config(0, false, 10)).unwrap();
    let b = PathFollowingEnv::new(config(1, false, 10)).unwrap();
    assert!(BatchEnv::from_envs(vec![a, b]).is_err());
    assert!(BatchEnv::from_envs(Vec::new()).is_err());
    assert!(BatchEnv::new(EnvConfig::default(), 0).is_err());
    let mut batch = BatchEnv::new(EnvConfig::default(), 2).unwrap();
    assert!(batch.step(&[0.0], None).is_err());
    assert!(batch.step(&[0.0, 0.0], Some(&[true])).is_err());
}
