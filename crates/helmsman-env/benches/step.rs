//! One environment step (RK4 substeps of the vessel model, path tracking, observation and
//! reward) per vessel, on the straight training line and on the Table 3 spline.

#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use helmsman_env::{
    Env, EnvConfig, ObservationConfig, ObservationLayout, PathConfig, PathFollowingEnv,
    RewardConfig, VesselKind,
};
use std::hint::black_box;

fn bench_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("env_step");
    for vessel in [
        VesselKind::Mariner,
        VesselKind::Tanker,
        VesselKind::Container,
    ] {
        for (shape, path, layout) in [
            (
                "straight",
                PathConfig::default(),
                ObservationLayout::StraightExtended,
            ),
            (
                "curved",
                PathConfig::table3(if vessel == VesselKind::Tanker {
                    2.0
                } else {
                    1.0
                }),
                ObservationLayout::CurvedExtended,
            ),
        ] {
            let cfg = EnvConfig {
                vessel,
                path,
                max_steps: 1000,
                reward: RewardConfig {
                    rudder_rate_weight: 20.0,
                    ..RewardConfig::default()
                },
                observation: ObservationConfig {
                    layout,
                    ..ObservationConfig::default()
                },
                ..EnvConfig::default()
            };
            let mut env = PathFollowingEnv::new(cfg).unwrap();
            let sign = env.rudder_sign();
            let mut seed = 0;
            let (mut obs, _) = env.reset(seed).unwrap();
            g.bench_function(format!("{}/{shape}", vessel.name()), |b| {
                b.iter(|| {
                    // Heading-hold law towards the path direction (obs[4] = ψ̃, obs[5] = r − γ̇_p),
                    // in the model's rudder convention.
                    let a = (sign * (-2.0 * obs[4] - 40.0 * obs[5])).clamp(-1.0, 1.0);
                    let s = env.step(black_box(&[a])).unwrap();
                    if s.terminated || s.truncated {
                        seed += 1;
                        obs = env.reset(seed).unwrap().0;
                    } else {
                        obs = s.observation;
                    }
                    black_box(s.reward)
                });
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_steps);
criterion_main!(benches);
