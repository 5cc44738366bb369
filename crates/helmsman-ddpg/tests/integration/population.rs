//! A population's members against single agents, against each other, and across a
//! checkpoint.

use helmsman_ddpg::{DdpgAgent, DdpgConfig, DdpgError, LoadOptions, Population, Td3Config};
use helmsman_env::BoxSpace;
use helmsman_rl::{Batch, GuideConfig, Schedule, ScheduleUnit, Transition, UpdateStats};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const OBS: usize = 3;

fn space() -> BoxSpace {
    BoxSpace {
        low: vec![-0.6],
        high: vec![0.6],
    }
}

fn small(seed: u64) -> DdpgConfig {
    DdpgConfig {
        actor_hidden: [16, 12],
        critic_hidden: [14, 10],
        replay_capacity: 200,
        batch_size: 8,
        min_replay: 8,
        gamma: 0.9,
        actor_lr: 1e-3,
        critic_lr: 3e-3,
        tau: 0.05,
        seed,
        ..DdpgConfig::default()
    }
}

/// TD3 with behaviour cloning of demonstrations under an always-on guide, the
/// pre-activation penalty and critic weight decay: every term of the update.
fn td3_bc(seed: u64, demos_only: bool) -> DdpgConfig {
    DdpgConfig {
        td3: Some(Td3Config::default()),
        guide: Some(GuideConfig {
            omega: 1.0,
            probability: Schedule::Constant { value: 1.0 },
            unit: ScheduleUnit::Episode,
            noise: false,
        }),
        bc_weight: 2.5,
        bc_floor: 0.1,
        bc_demonstrations_only: demos_only,
        actor_preactivation_l2: 0.01,
        critic_weight_decay: 1e-3,
        ..small(seed)
    }
}

/// A random minibatch of `n` rows (normalised actions), some terminated, some
/// demonstrations.
fn batch(rng: &mut ChaCha8Rng, n: usize) -> Batch {
    let mut u = |k: usize, lo: f32, hi: f32| -> Vec<f32> {
        (0..k).map(|_| rng.random_range(lo..hi)).collect()
    };
    let obs = u(n * OBS, -1.0, 1.0);
    let actions = u(n, -1.0, 1.0);
    let rewards = u(n, -1.0, 0.0);
    let next_obs = u(n * OBS, -1.0, 1.0);
    let flags = u(2 * n, 0.0, 1.0);
    Batch {
        size: n,
        obs_dim: OBS,
        action_dim: 1,
        obs,
        actions,
        rewards,
        next_obs,
        terminated: flags[..n].iter().map(|&f| f32::from(f < 0.2)).collect(),
        truncated: vec![0.0; n],
        demonstration: flags[n..].iter().map(|&f| f32::from(f < 0.5)).collect(),
        slots: Vec::new(),
    }
}

/// `|a − b| ≤ tol · max|b|` elementwise (relative to the tensor's scale).
fn assert_close(what: &str, a: &[f32], b: &[f32], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b
        .iter()
        .fold(0.0f64, |m, &x| m.max(f64::from(x).abs()))
        .max(1e-30);
    let worst = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (f64::from(x) - f64::from(y)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= tol * scale,
        "{what}: max difference {worst} against scale {scale}"
    );
}

fn assert_stats_close(what: &str, a: &UpdateStats, b: &UpdateStats) {
    for (k, x, y) in [
        ("critic loss", a.critic_loss, b.critic_loss),
        ("actor loss", a.actor_loss, b.actor_loss),
        ("mean Q", a.mean_q, b.mean_q),
    ] {
        assert!(
            (x - y).abs() <= 1e-5 * y.abs().max(1e-3),
            "{what} {k}: {x} vs {y}"
        );
    }
}

/// Members 0..P of a population and single agents with the same configurations, on the
/// same minibatches, over 20 updates: losses and every parameter vector to 1e-5.
fn follows_single_agents(configs: Vec<DdpgConfig>) {
    let mut pop = Population::new(configs.clone(), OBS, &[space()]).unwrap();
    let mut agents: Vec<DdpgAgent> = configs
        .into_iter()
        .map(|c| DdpgAgent::new(c, OBS, &space()).unwrap())
        .collect();
    for (i, a) in agents.iter().enumerate() {
        assert_eq!(
            pop.parameters(i).unwrap(),
            a.parameters(),
            "initialisation of {i}"
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for k in 0..20 {
        let batches: Vec<Batch> = (0..agents.len()).map(|_| batch(&mut rng, 8)).collect();
        let stats = pop.update_on(&batches).unwrap();
        for (i, a) in agents.iter_mut().enumerate() {
            let want = a.update_on(&batches[i]).unwrap();
            assert_stats_close(&format!("update {k} member {i}"), &stats[i], &want);
        }
    }
    for (i, a) in agents.iter().enumerate() {
        let got = pop.parameters(i).unwrap();
        let names = ["actor", "critic", "actor target", "critic target"];
        for ((n, g), w) in names.iter().zip(&got).zip(a.parameters().iter()) {
            assert_close(&format!("member {i} {n}"), g, w, 1e-5);
        }
        match (pop.twin_parameters(i).unwrap(), a.twin_parameters()) {
            (Some(g), Some(w)) => {
                assert_close(&format!("member {i} critic 2"), &g[0], &w[0], 1e-5);
                assert_close(&format!("member {i} critic 2 target"), &g[1], &w[1], 1e-5);
            }
            (None, None) => {}
            _ => panic!("member {i}: twin critics present in one only"),
        }
    }
}

#[test]
fn ddpg_members_follow_single_agents() {
    // member 1 differs in every per-member scalar of the update
    let odd = DdpgConfig {
        actor_lr: 2e-3,
        critic_lr: 1e-3,
        tau: 0.1,
        gamma: 0.8,
        critic_weight_decay: 0.01,
        ..small(7)
    };
    follows_single_agents(vec![small(1), odd, small(3)]);
}

#[test]
fn td3_bc_members_follow_single_agents() {
    let odd = DdpgConfig {
        bc_weight: 0.5,
        tau: 0.02,
        td3: Some(Td3Config {
            target_noise: 0.0,
            ..Td3Config::default()
        }),
        ..td3_bc(8, false)
    };
    follows_single_agents(vec![td3_bc(1, false), odd]);
}

#[test]
fn td3_bc_demonstrations_only_members_follow_single_agents() {
    let no_guide = DdpgConfig {
        guide: None,
        ..td3_bc(5, true)
    };
    follows_single_agents(vec![td3_bc(2, true), no_guide, td3_bc(3, true)]);
}

#[test]
fn q_filtered_members_follow_single_agents() {
    let q = |seed| DdpgConfig {
        bc_q_filter: true,
        ..td3_bc(seed, false)
    };
    follows_single_agents(vec![q(4), q(6)]);
}

fn run(
    pop: &mut Population,
    batches: &mut dyn FnMut(usize) -> Vec<Batch>,
    n: usize,
) -> Vec<Vec<UpdateStats>> {
    (0..n)
        .map(|k| pop.update_on(&batches(k)).unwrap())
        .collect()
}

#[test]
fn members_with_one_seed_and_data_stay_bitwise_identical() {
    let configs = vec![td3_bc(5, true), td3_bc(5, true), td3_bc(9, true)];
    let mut pop = Population::new(configs, OBS, &[space()]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let stats = run(
        &mut pop,
        &mut |_| {
            let shared = batch(&mut rng, 8);
            vec![shared.clone(), shared, batch(&mut rng, 8)]
        },
        20,
    );
    assert_eq!(pop.parameters(0).unwrap(), pop.parameters(1).unwrap());
    assert_eq!(
        pop.twin_parameters(0).unwrap(),
        pop.twin_parameters(1).unwrap()
    );
    assert_ne!(pop.parameters(0).unwrap(), pop.parameters(2).unwrap());
    for s in &stats {
        assert_eq!(s[0], s[1]);
    }
}

#[test]
fn another_members_data_leaves_a_member_bitwise_unchanged() {
    let configs = || vec![td3_bc(1, true), td3_bc(2, true), td3_bc(3, true)];
    let (mut a, mut b) = (
        Population::new(configs(), OBS, &[space()]).unwrap(),
        Population::new(configs(), OBS, &[space()]).unwrap(),
    );
    let (mut ra, mut rb) = (ChaCha8Rng::seed_from_u64(11), ChaCha8Rng::seed_from_u64(11));
    let mut other = ChaCha8Rng::seed_from_u64(99);
    let sa = run(
        &mut a,
        &mut |_| (0..3).map(|_| batch(&mut ra, 8)).collect(),
        20,
    );
    // the same batches for members 0 and 2, other data for member 1
    let sb = run(
        &mut b,
        &mut |_| {
            let mut v: Vec<Batch> = (0..3).map(|_| batch(&mut rb, 8)).collect();
            v[1] = batch(&mut other, 8);
            v
        },
        20,
    );
    for i in [0, 2] {
        assert_eq!(
            a.parameters(i).unwrap(),
            b.parameters(i).unwrap(),
            "member {i}"
        );
        assert_eq!(a.twin_parameters(i).unwrap(), b.twin_parameters(i).unwrap());
        for (x, y) in sa.iter().zip(&sb) {
            assert_eq!(x[i], y[i]);
        }
    }
    assert_ne!(a.parameters(1).unwrap(), b.parameters(1).unwrap());
}

/// A member (seed 1, the same batches) at any position of populations of two, three and
/// four members. The experiments rely on this: after a kill between two members'
/// checkpoints the members resume at different episodes in smaller populations, and
/// must still end where an uninterrupted population ends. (A population of one computes
/// other bits — libtorch's batched products take another path for a batch of one — so
/// the experiments train a lone run beside a twin of itself.)
#[test]
fn a_member_computes_the_same_bits_at_any_place_of_any_population_of_two_or_more() {
    // The member with seed 1 and the same batches at position `at` of `size`, with
    // networks of the thesis's sizes (alignment of a member's slice matters there).
    let member_after = |size: usize, at: usize| {
        let configs = (0..size)
            .map(|k| DdpgConfig {
                actor_hidden: [400, 300],
                critic_hidden: [400, 300],
                ..td3_bc(if k == at { 1 } else { 10 + k as u64 }, false)
            })
            .collect();
        let mut pop = Population::new(configs, OBS, &[space()]).unwrap();
        let (mut own, mut others) = (
            ChaCha8Rng::seed_from_u64(21),
            ChaCha8Rng::seed_from_u64(size as u64),
        );
        let stats = run(
            &mut pop,
            &mut |_| {
                (0..size)
                    .map(|k| batch(if k == at { &mut own } else { &mut others }, 8))
                    .collect()
            },
            20,
        );
        let mine: Vec<UpdateStats> = stats.iter().map(|s| s[at]).collect();
        let acts: Vec<Vec<f64>> = (0..50)
            .map(|k| {
                let x = [0.1 * k as f64 - 2.0, 0.7, -0.3];
                pop.act(at, &x).unwrap()
            })
            .collect();
        (
            pop.parameters(at).unwrap(),
            pop.twin_parameters(at).unwrap(),
            mine,
            acts,
        )
    };
    let first_of_two = member_after(2, 0);
    for (size, at) in [(2, 1), (3, 2), (4, 1)] {
        let got = member_after(size, at);
        assert!(
            got.2 == first_of_two.2,
            "member {at} of {size}: update statistics differ"
        );
        assert!(
            got.0 == first_of_two.0,
            "member {at} of {size}: parameters differ"
        );
        assert!(
            got.1 == first_of_two.1,
            "member {at} of {size}: twin critics differ"
        );
        assert!(
            got.3 == first_of_two.3,
            "member {at} of {size}: actions differ"
        );
    }
}

/// A population whose members have each stored `steps` random transitions.
fn filled(configs: Vec<DdpgConfig>, steps: usize) -> Population {
    let mut pop = Population::new(configs, OBS, &[space()]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for i in 0..pop.len() {
        for _ in 0..steps {
            let x: Vec<f64> = (0..OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
            let x2: Vec<f64> = (0..OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
            let (a, _) = pop.explore(i, &x, Some(&[0.1])).unwrap();
            pop.observe(
                i,
                Transition {
                    obs: &x,
                    action: &a,
                    reward: -x[0] * x[0],
                    next_obs: &x2,
                    terminated: rng.random_range(0.0..1.0) < 0.1,
                    truncated: false,
                    demonstration: rng.random_range(0.0..1.0) < 0.5,
                },
            )
            .unwrap();
        }
    }
    pop
}

#[test]
fn resumed_population_continues_bitwise() {
    let configs = vec![td3_bc(1, true), td3_bc(2, true), small(3)];
    // `small` has no TD3: it cannot share the stacked twin critics
    let err = Population::new(configs.clone(), OBS, &[space()]).unwrap_err();
    assert!(
        matches!(err, DdpgError::PopulationMismatch { member: 2, field, .. } if field.starts_with("td3")),
        "{err}"
    );
    let configs = vec![
        td3_bc(1, true),
        td3_bc(2, true),
        DdpgConfig {
            bc_weight: 1.0,
            ..td3_bc(3, true)
        },
    ];
    let dir = std::env::temp_dir().join(format!("helmsman-pop-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut straight = filled(configs, 40);
    for _ in 0..5 {
        straight.update().unwrap();
    }
    straight.save_checkpoint(&dir, true, None).unwrap();
    // saved twice: the second generation replaces the first
    straight.save_checkpoint(&dir, true, None).unwrap();
    let gens = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("gen-")
        })
        .count();
    assert_eq!(gens, 1);
    let (mut resumed, trainers) =
        Population::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert_eq!(trainers, vec![None; 3]);
    for _ in 0..7 {
        let a = straight.update().unwrap();
        let b = resumed.update().unwrap();
        assert_eq!(a, b);
    }
    for i in 0..3 {
        assert_eq!(
            straight.parameters(i).unwrap(),
            resumed.parameters(i).unwrap()
        );
        assert_eq!(
            straight.twin_parameters(i).unwrap(),
            resumed.twin_parameters(i).unwrap()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exported_member_acts_as_the_member_and_loads_as_an_agent() {
    let mut pop = filled(vec![td3_bc(1, true), td3_bc(2, true)], 30);
    for _ in 0..4 {
        pop.update().unwrap();
    }
    let dir = std::env::temp_dir().join(format!("helmsman-pop-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    pop.member_agent(1)
        .unwrap()
        .save_checkpoint(&dir, true, None)
        .unwrap();
    let (loaded, _) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.updates(), 4);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..20 {
        let x: Vec<f64> = (0..OBS).map(|_| rng.random_range(-2.0..2.0)).collect();
        assert_eq!(loaded.act(&x).unwrap(), pop.act(1, &x).unwrap());
    }
    assert_eq!(loaded.parameters(), pop.parameters(1).unwrap());
    assert_ne!(
        pop.act(0, &[0.3, 0.2, 0.1]).unwrap(),
        pop.act(1, &[0.3, 0.2, 0.1]).unwrap()
    );
    // the exported agent, trained on, makes the member's next update
    let mut agent = pop.member_agent(0).unwrap();
    let want = pop.update().unwrap()[0];
    let got = helmsman_rl::Agent::update(&mut agent).unwrap();
    assert_stats_close("next update", &got, &want);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_are_named() {
    let wide = DdpgConfig {
        actor_hidden: [20, 12],
        ..small(2)
    };
    let err = Population::new(vec![small(1), wide], OBS, &[space()]).unwrap_err();
    assert!(
        matches!(
            &err,
            DdpgError::PopulationMismatch {
                member: 1,
                field: "actor_hidden",
                ..
            }
        ),
        "{err}"
    );
    assert!(matches!(
        Population::new(Vec::new(), OBS, &[space()]),
        Err(DdpgError::PopulationSize { got: 0, .. })
    ));
    let mut pop = Population::new(vec![small(1), small(2)], OBS, &[space()]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert!(matches!(
        pop.update_on(&[batch(&mut rng, 8)]),
        Err(DdpgError::PopulationSize {
            what: "batches",
            got: 1,
            expected: 2
        })
    ));
    let mut narrow = batch(&mut rng, 8);
    narrow.obs_dim = 2;
    assert!(matches!(
        pop.update_on(&[batch(&mut rng, 8), narrow]),
        Err(DdpgError::BatchShape {
            member: 1,
            rows: 8,
            got_obs_dim: 2,
            ..
        })
    ));
    assert!(matches!(
        pop.update(),
        Err(DdpgError::Member { member: 0, .. })
    ));
    let err = pop.act(1, &[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(err, DdpgError::Member { member: 1, .. }), "{err}");
    assert!(pop.act(2, &[0.0; OBS]).is_err());
}

/// x' = x + 0.5·u on three observation components; reward −x₀².
struct Integrator {
    x: f64,
    space_x: BoxSpace,
    space_u: BoxSpace,
}
impl helmsman_env::Env for Integrator {
    type Info = ();
    fn observation_space(&self) -> &BoxSpace {
        &self.space_x
    }
    fn action_space(&self) -> &BoxSpace {
        &self.space_u
    }
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, ()), helmsman_env::EnvError> {
        self.x = (seed % 7) as f64 / 7.0 - 0.5;
        Ok((vec![self.x, 0.0, 1.0], ()))
    }
    fn step(&mut self, u: &[f64]) -> Result<helmsman_env::Step<()>, helmsman_env::EnvError> {
        self.x += 0.5 * u[0];
        Ok(helmsman_env::Step {
            observation: vec![self.x, u[0], 1.0],
            reward: -self.x * self.x,
            terminated: self.x.abs() > 3.0,
            truncated: false,
            info: (),
        })
    }
}

fn integrator() -> Integrator {
    Integrator {
        x: 0.0,
        space_x: BoxSpace {
            low: vec![-5.0; OBS],
            high: vec![5.0; OBS],
        },
        space_u: space(),
    }
}

/// Saves the population at every checkpoint into `dir`.
struct Save(std::path::PathBuf);
impl helmsman_rl::PopulationHooks<Population> for Save {
    fn on_checkpoint(
        &mut self,
        p: &Population,
        s: &[helmsman_rl::TrainerState],
    ) -> Result<(), String> {
        p.save_checkpoint(&self.0, true, Some(s))
            .map_err(|e| e.to_string())
    }
}

fn train_runs(
    pop: &mut Population,
    envs: &mut [Integrator],
    states: &[helmsman_rl::TrainerState],
    hooks: &mut Save,
) -> Vec<Vec<helmsman_rl::EpisodeMetrics>> {
    let mut runs: Vec<_> = envs
        .iter_mut()
        .zip(states)
        .enumerate()
        .map(|(i, (env, s))| helmsman_rl::MemberRun {
            env,
            guide: None,
            config: helmsman_rl::TrainerConfig {
                episodes: 4,
                max_steps_per_episode: 10 + 5 * i as u64,
                warmup_steps: 12,
                updates_per_step: 1,
                seed: i as u64,
                checkpoint_every: 2,
            },
            state: *s,
        })
        .collect();
    helmsman_rl::train_population(&mut runs, pop, hooks).unwrap()
}

#[test]
fn population_training_resumes_from_its_checkpoint_bitwise() {
    let base = std::env::temp_dir().join(format!("helmsman-pop-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let configs = vec![td3_bc(1, false), td3_bc(2, false)];
    let mut pop = Population::new(configs, OBS, &[space()]).unwrap();
    let mut envs = [integrator(), integrator()];
    let straight = train_runs(
        &mut pop,
        &mut envs,
        &[Default::default(); 2],
        &mut Save(base.join("a")),
    );
    assert!(straight[1][3].updates > 0);
    // the checkpoint after episode 2 is gone (overwritten by episode 4's): make it again
    let mut first =
        Population::new(vec![td3_bc(1, false), td3_bc(2, false)], OBS, &[space()]).unwrap();
    let mut envs = [integrator(), integrator()];
    let mut runs_half = |pop: &mut Population| {
        let mut runs: Vec<_> = envs
            .iter_mut()
            .enumerate()
            .map(|(i, env)| helmsman_rl::MemberRun {
                env,
                guide: None,
                config: helmsman_rl::TrainerConfig {
                    episodes: 2,
                    max_steps_per_episode: 10 + 5 * i as u64,
                    warmup_steps: 12,
                    updates_per_step: 1,
                    seed: i as u64,
                    checkpoint_every: 2,
                },
                state: Default::default(),
            })
            .collect();
        helmsman_rl::train_population(&mut runs, pop, &mut Save(base.join("b"))).unwrap()
    };
    let half = runs_half(&mut first);
    drop(first); // "killed" after the checkpoint
    let (mut resumed, states) =
        Population::load_checkpoint(&base.join("b"), &LoadOptions::default()).unwrap();
    let states: Vec<_> = states.into_iter().map(Option::unwrap).collect();
    assert_eq!(states[0].episode, 2);
    let mut envs = [integrator(), integrator()];
    let rest = train_runs(&mut resumed, &mut envs, &states, &mut Save(base.join("c")));
    for i in 0..2 {
        let rows = |m: &[helmsman_rl::EpisodeMetrics]| -> Vec<String> {
            m.iter()
                .map(helmsman_rl::EpisodeMetrics::to_csv_row)
                .collect()
        };
        assert_eq!(rows(&half[i]), rows(&straight[i][..2]));
        assert_eq!(rows(&rest[i]), rows(&straight[i][2..]));
        assert_eq!(resumed.parameters(i).unwrap(), pop.parameters(i).unwrap());
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn an_edited_or_lost_population_sidecar_is_refused() {
    use helmsman_ddpg::checkpoint::Presence;
    use helmsman_ddpg::population::POPULATION_SIDECAR_FILE;
    let dir = std::env::temp_dir().join(format!("helmsman-pop-sidecar-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(Population::presence(&dir).unwrap(), Presence::Absent);
    let pop = filled(vec![small(1), small(2)], 20);
    pop.save_checkpoint(&dir, true, None).unwrap();
    assert_eq!(Population::presence(&dir).unwrap(), Presence::Saved);
    let side = dir.join(POPULATION_SIDECAR_FILE);
    let text = std::fs::read_to_string(&side).unwrap();
    // One member fewer would silently drop member 1.
    std::fs::write(&side, text.replace("members = 2", "members = 1")).unwrap();
    let err = Population::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&err, DdpgError::CheckpointCorrupt { file, .. } if *file == side),
        "{err}"
    );
    assert!(err.to_string().contains("digest mismatch"), "{err}");
    std::fs::write(&side, &text).unwrap();
    Population::load_checkpoint(&dir, &LoadOptions::default()).expect("restored");
    std::fs::remove_file(&side).unwrap();
    let err = Population::presence(&dir).unwrap_err();
    assert!(
        matches!(&err, DdpgError::MissingSidecar { sidecar, .. } if *sidecar == side),
        "{err}"
    );
    // A save does not silently start over at generation 0 beside the old one.
    assert!(pop.save_checkpoint(&dir, true, None).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
