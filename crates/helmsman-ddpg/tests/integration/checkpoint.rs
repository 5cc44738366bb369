//! Exact resume, corrupt and mismatched checkpoints, and transfer learning.

use std::path::PathBuf;

use helmsman_ddpg::{
    ActorPolicy, DdpgAgent, DdpgConfig, DdpgError, LoadOptions, Td3Config, TransferMapping,
};
use helmsman_env::{BoxSpace, Env, EnvError, Step};
use helmsman_rl::{
    EpisodeMetrics, GuideConfig, NoHooks, Schedule, ScheduleUnit, TrainHooks, TrainerConfig,
    TrainerState, train,
};

/// Two-dimensional damped oscillator driven by one input; ends (terminated) if it leaves
/// the box, the trainer truncates at 15 steps.
struct Osc {
    s: [f64; 2],
    xs: BoxSpace,
    us: BoxSpace,
}
impl Osc {
    fn new() -> Self {
        Self {
            s: [0.0; 2],
            xs: BoxSpace {
                low: vec![-5.0; 2],
                high: vec![5.0; 2],
            },
            us: BoxSpace {
                low: vec![-2.0],
                high: vec![2.0],
            },
        }
    }
}
impl Env for Osc {
    type Info = ();
    fn observation_space(&self) -> &BoxSpace {
        &self.xs
    }
    fn action_space(&self) -> &BoxSpace {
        &self.us
    }
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, ()), EnvError> {
        let f = |k: u32| ((seed >> k) & 0xffff) as f64 / 65535.0 * 2.0 - 1.0;
        self.s = [f(0), f(16)];
        Ok((self.s.to_vec(), ()))
    }
    fn step(&mut self, u: &[f64]) -> Result<Step<()>, EnvError> {
        let [x, v] = self.s;
        self.s = [x + 0.1 * v, v + 0.1 * (-x - 0.2 * v + u[0])];
        let reward = -(self.s[0].powi(2) + 0.1 * u[0] * u[0]);
        let terminated = self.s[0].abs() > 1.5;
        Ok(Step {
            observation: self.s.to_vec(),
            reward,
            terminated,
            truncated: false,
            info: (),
        })
    }
}

fn config() -> DdpgConfig {
    DdpgConfig {
        actor_hidden: [16, 12],
        critic_hidden: [16, 12],
        actor_lr: 1e-3,
        critic_lr: 1e-3,
        critic_weight_decay: 1e-3,
        tau: 0.05,
        batch_size: 16,
        replay_capacity: 150,
        min_replay: 32,
        guide: Some(GuideConfig {
            omega: 0.5,
            probability: Schedule::Exponential {
                start: 0.8,
                end: 0.1,
                half_life: 2.0,
            },
            unit: ScheduleUnit::Episode,
            noise: true,
        }),
        seed: 11,
        ..DdpgConfig::default()
    }
}

fn trainer(episodes: u64) -> TrainerConfig {
    TrainerConfig {
        episodes,
        max_steps_per_episode: 15,
        warmup_steps: 20,
        updates_per_step: 2,
        seed: 5,
        checkpoint_every: 0,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("helmsman-ddpg-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A PD-like guide the trainer blends in.
fn guide() -> helmsman_rl::FnPolicy<impl FnMut(&[f64], &()) -> Vec<f64>> {
    helmsman_rl::FnPolicy(|o: &[f64], _: &()| vec![(-2.0 * o[0] - o[1]).clamp(-2.0, 2.0)])
}

struct SaveAt {
    dir: PathBuf,
}
impl TrainHooks<DdpgAgent> for SaveAt {
    fn on_checkpoint(&mut self, agent: &DdpgAgent, state: &TrainerState) -> Result<(), String> {
        agent
            .save_checkpoint(&self.dir, true, Some(state))
            .map_err(|e| e.to_string())
    }
}

#[test]
fn save_load_continue_equals_uninterrupted_training_bitwise() {
    resume_case(config(), "resume", true);
}

#[test]
fn td3_save_load_continue_equals_uninterrupted_training_bitwise() {
    resume_case(
        DdpgConfig {
            td3: Some(Td3Config::default()),
            actor_preactivation_l2: 0.1,
            ..config()
        },
        "resume-td3",
        false,
    );
}

/// Trains 12 episodes at once and 5 + 7 with a save and load in between; both must agree
/// bitwise. `both_endings`: also require that the run saw terminated and truncated
/// episodes (the plain case covers both; TD3's run happens not to terminate).
fn resume_case(cfg: DdpgConfig, name: &str, both_endings: bool) {
    // Uninterrupted: 12 episodes (the replay buffer wraps around).
    let mut env = Osc::new();
    let mut a = DdpgAgent::new(cfg.clone(), 2, env.action_space()).unwrap();
    let mut g = guide();
    let mut sa = TrainerState::default();
    let ma: Vec<EpisodeMetrics> = train(
        &mut env,
        &mut a,
        Some(&mut g),
        &trainer(12),
        &mut sa,
        &mut NoHooks,
    )
    .unwrap();
    assert!(ma.iter().any(|m| m.guided_steps > 0));
    assert!(!both_endings || (ma.iter().any(|m| m.terminated) && ma.iter().any(|m| m.truncated)));

    // Interrupted: 5 episodes, checkpoint, drop everything, load, 7 more.
    let dir = scratch(name);
    let mut env = Osc::new();
    let mut b = DdpgAgent::new(cfg, 2, env.action_space()).unwrap();
    let mut g = guide();
    let mut sb = TrainerState::default();
    let first = train(
        &mut env,
        &mut b,
        Some(&mut g),
        &TrainerConfig {
            checkpoint_every: 5,
            ..trainer(5)
        },
        &mut sb,
        &mut SaveAt { dir: dir.clone() },
    )
    .unwrap();
    // a second save in the same directory replaces the first one's data files
    b.save_checkpoint(&dir, true, Some(&sb)).unwrap();
    drop(b);
    let (mut c, saved) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    let mut sc = saved.unwrap();
    assert_eq!(sc, sb);
    let mut env = Osc::new();
    let mut g = guide();
    let rest = train(
        &mut env,
        &mut c,
        Some(&mut g),
        &trainer(12),
        &mut sc,
        &mut NoHooks,
    )
    .unwrap();

    let joined: Vec<EpisodeMetrics> = first.into_iter().chain(rest).collect();
    assert_eq!(joined.len(), ma.len());
    for (x, y) in joined.iter().zip(&ma) {
        assert_eq!(format!("{x:?}"), format!("{y:?}"), "episode metrics differ");
    }
    assert_eq!(sc, sa);
    assert_eq!(c.updates(), a.updates());
    assert_eq!(
        c.parameters(),
        a.parameters(),
        "parameters differ after resume"
    );
    assert_eq!(
        c.twin_parameters(),
        a.twin_parameters(),
        "second critic differs after resume"
    );
    let bins: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        bins.len(),
        3,
        "sidecar + tensors + replay, old files removed: {bins:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The actor loaded alone (for evaluation: no critics, optimiser state or replay
/// buffer) acts as the whole agent loaded from the same checkpoint, bit for bit, for
/// DDPG and TD3; it reads no replay file, and refuses a damaged tensor file as the
/// whole agent does.
#[test]
fn the_actor_loaded_alone_acts_as_the_whole_agent() {
    // The smallest networks the update tests use.
    let small = DdpgConfig {
        actor_hidden: [8, 6],
        critic_hidden: [7, 5],
        replay_capacity: 100,
        batch_size: 4,
        min_replay: 4,
        gamma: 0.7,
        seed: 3,
        ..DdpgConfig::default()
    };
    let td3 = DdpgConfig {
        td3: Some(Td3Config::default()),
        ..small.clone()
    };
    let observations = [
        [0.0, 0.0],
        [0.3, -0.7],
        [-1.2, 2.5],
        [4.9, -4.9],
        [1e3, -1e3],
    ];
    for (name, cfg) in [("actor-ddpg", small), ("actor-td3", td3)] {
        let dir = scratch(name);
        let mut env = Osc::new();
        let mut agent = DdpgAgent::new(cfg, 2, env.action_space()).unwrap();
        let mut state = TrainerState::default();
        train(
            &mut env,
            &mut agent,
            None,
            &trainer(3),
            &mut state,
            &mut NoHooks,
        )
        .unwrap();
        assert!(agent.updates() > 0, "{name}: trained");
        agent.save_checkpoint(&dir, true, None).unwrap();
        let opts = LoadOptions {
            threads: Some(1),
            expect_obs_dim: Some(2),
            ..LoadOptions::default()
        };
        let (full, _) = DdpgAgent::load_checkpoint(&dir, &opts).unwrap();
        let actor = ActorPolicy::load_checkpoint(&dir, &opts).unwrap();
        assert_eq!((actor.obs_dim(), actor.action_dim()), (2, 1));
        assert_eq!(actor.parameters(), full.parameters()[0], "{name}");
        let bits = |a: Vec<f64>| a.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        let mut distinct = Vec::new();
        for obs in &observations {
            let want = full.act(obs).unwrap();
            assert_eq!(
                bits(actor.act(obs).unwrap()),
                bits(want.clone()),
                "{name} {obs:?}"
            );
            let mut policy = ActorPolicy::load_checkpoint(&dir, &opts).unwrap();
            let acted = helmsman_env::Policy::act(&mut policy, obs, &());
            assert_eq!(
                bits(acted),
                bits(want.clone()),
                "{name} {obs:?} as a policy"
            );
            distinct.push(want[0].to_bits());
        }
        distinct.dedup();
        assert!(
            distinct.len() > 2,
            "{name}: the actions tell observations apart"
        );
        let mut policy = actor;
        let nan = helmsman_env::Policy::act(&mut policy, &[1.0], &());
        assert!(nan.len() == 1 && nan[0].is_nan(), "{nan:?}");
        let err = ActorPolicy::load_checkpoint(
            &dir,
            &LoadOptions {
                expect_obs_dim: Some(3),
                ..opts.clone()
            },
        )
        .unwrap_err();
        assert!(
            matches!(&err, DdpgError::CheckpointMismatch { what, .. } if what == "observation dimension"),
            "{err}"
        );
        let files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .collect();
        let named = |prefix: &str| {
            files
                .iter()
                .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
                .unwrap()
                .clone()
        };
        // Without its replay file the whole agent cannot load; the actor alone can.
        std::fs::remove_file(named("replay-")).unwrap();
        assert!(DdpgAgent::load_checkpoint(&dir, &opts).is_err());
        let alone = ActorPolicy::load_checkpoint(&dir, &opts).unwrap();
        assert_eq!(alone.parameters(), full.parameters()[0]);
        let t = named("tensors-");
        let mut bad = std::fs::read(&t).unwrap();
        bad[100] ^= 1;
        std::fs::write(&t, &bad).unwrap();
        let err = ActorPolicy::load_checkpoint(&dir, &opts).unwrap_err();
        assert!(
            matches!(&err, DdpgError::CheckpointCorrupt { file, .. } if file == &t),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn corrupt_and_mismatched_checkpoints_give_clear_errors() {
    let dir = scratch("corrupt");
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    let agent = DdpgAgent::new(config(), 2, &space).unwrap();
    agent.save_checkpoint(&dir, true, None).unwrap();
    let (back, st) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert_eq!(back.parameters(), agent.parameters());
    assert!(st.is_none());
    let file = |prefix: &str| {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
            .unwrap()
    };

    // expected dimensions
    let err = DdpgAgent::load_checkpoint(
        &dir,
        &LoadOptions {
            expect_obs_dim: Some(3),
            ..LoadOptions::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(&err, DdpgError::CheckpointMismatch { what, .. } if what == "observation dimension"),
        "{err}"
    );
    let err = DdpgAgent::load_checkpoint(
        &dir,
        &LoadOptions {
            expect_action_space: Some(BoxSpace {
                low: vec![-1.0],
                high: vec![1.0],
            }),
            ..LoadOptions::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("action bounds"), "{err}");

    // flipped byte in the tensor file
    let t = file("tensors-");
    let good = std::fs::read(&t).unwrap();
    let mut bad = good.clone();
    bad[100] ^= 1;
    std::fs::write(&t, &bad).unwrap();
    let err = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&err, DdpgError::CheckpointCorrupt { file, .. } if file == &t),
        "{err}"
    );
    assert!(err.to_string().contains("checksum"), "{err}");
    std::fs::write(&t, &good).unwrap();

    // truncated replay file
    let r = file("replay-");
    let good_r = std::fs::read(&r).unwrap();
    std::fs::write(&r, &good_r[..good_r.len() / 2]).unwrap();
    let err = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert!(err.to_string().contains("replay-"), "{err}");
    std::fs::write(&r, &good_r).unwrap();

    // sidecar edits: schema version, network shape, garbage
    let side = dir.join("checkpoint.toml");
    let text = std::fs::read_to_string(&side).unwrap();
    std::fs::write(
        &side,
        text.replace("schema_version = 2", "schema_version = 7"),
    )
    .unwrap();
    let err = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "checkpoint mismatch in schema_version: expected 2, found 7"
    );
    sidecar_edits_fail_the_digest(&dir, &text);
    std::fs::write(&side, &text[..text.len() / 2]).unwrap();
    let err = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&err, DdpgError::CorruptSidecar { file, .. } if file == &side),
        "{err}"
    );
    std::fs::remove_file(&side).unwrap();
    let err = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&err, DdpgError::Io { path, .. } if path == &side),
        "{err}"
    );
    let source = std::error::Error::source(&err)
        .and_then(|s| s.downcast_ref::<std::io::Error>())
        .expect("the OS error kept as the source");
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Edited counters, an edited network shape and a removed digest line are refused,
/// naming the sidecar; a schema-1 sidecar (before the digest) still loads, but not one
/// lowered to schema 1 (with its digest line, or a caller's records). Leaves the sidecar
/// as `text`.
fn sidecar_edits_fail_the_digest(dir: &std::path::Path, text: &str) {
    let side = dir.join("checkpoint.toml");
    assert!(text.contains("\ndigest = \"fnv1a64:"), "{text}");
    let digest_line = text
        .lines()
        .find(|l| l.starts_with("digest = "))
        .expect("digest line");
    for edited in [
        text.replace("updates = 0", "updates = 40"),
        text.replace("actor_hidden = [16, 12]", "actor_hidden = [16, 13]"),
        text.replace(&format!("{digest_line}\n"), ""),
    ] {
        assert_ne!(edited, text);
        std::fs::write(&side, &edited).unwrap();
        let err = DdpgAgent::load_checkpoint(dir, &LoadOptions::default()).unwrap_err();
        assert!(
            matches!(&err, DdpgError::CheckpointCorrupt { file, .. } if *file == side),
            "{err}"
        );
        assert!(err.to_string().contains("digest"), "{err}");
        let err = helmsman_ddpg::checkpoint::saved_config(dir).unwrap_err();
        assert!(err.to_string().contains("digest"), "{err}");
    }
    // Schemas only go forward: a digested sidecar whose schema was lowered is refused
    // (the lower schema would skip the digest check).
    std::fs::write(
        &side,
        text.replace("schema_version = 2", "schema_version = 1"),
    )
    .unwrap();
    let err = DdpgAgent::load_checkpoint(dir, &LoadOptions::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "checkpoint mismatch in schema_version: expected 2, found 1"
    );
    let legacy = text
        .replace(&format!("{digest_line}\n"), "")
        .replace("schema_version = 2", "schema_version = 1");
    std::fs::write(&side, format!("{legacy}\n[records]\nschema_version = 1\n")).unwrap();
    let err = helmsman_ddpg::checkpoint::saved_records(dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        "checkpoint mismatch in schema_version: expected 2, found 1"
    );
    std::fs::write(&side, legacy).unwrap();
    DdpgAgent::load_checkpoint(dir, &LoadOptions::default()).expect("schema 1 loads");
    assert_eq!(
        helmsman_ddpg::checkpoint::saved_records(dir).expect("schema 1"),
        None
    );
    std::fs::write(&side, text).unwrap();
}

#[test]
fn a_lost_sidecar_is_an_error_and_stale_temporary_files_are_removed() {
    use helmsman_ddpg::checkpoint::{Presence, presence};
    let dir = scratch("presence");
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    assert_eq!(presence(&dir).unwrap(), Presence::Absent);
    let agent = DdpgAgent::new(config(), 2, &space).unwrap();
    // A temporary file of a writer that died (no process has a pid above 2^22).
    std::fs::create_dir_all(&dir).unwrap();
    let stale = dir.join(".tensors-0123.bin.tmp-4999999");
    std::fs::write(&stale, vec![0u8; 1024]).unwrap();
    agent.save_checkpoint(&dir, true, None).unwrap();
    assert_eq!(presence(&dir).unwrap(), Presence::Saved);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if std::path::Path::new("/proc/self").exists() {
        assert!(
            !stale.exists(),
            "the dead writer's file was kept: {names:?}"
        );
    }
    assert!(
        !names.iter().any(|n| n.starts_with('.')),
        "no marker or temporary file after a save: {names:?}"
    );
    std::fs::write(&stale, b"x").unwrap();
    DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    if std::path::Path::new("/proc/self").exists() {
        assert!(!stale.exists(), "a load removes it too");
    }
    // The sidecar is lost: not an empty folder but an error naming it.
    let side = dir.join("checkpoint.toml");
    std::fs::remove_file(&side).unwrap();
    let err = presence(&dir).unwrap_err();
    assert!(
        matches!(&err, DdpgError::MissingSidecar { sidecar, .. } if *sidecar == side),
        "{err}"
    );
    assert!(err.to_string().contains("tensors-"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An agent trained for 3 unguided episodes, so that its weights are not the initial ones.
fn briefly_trained(cfg: DdpgConfig, space: &BoxSpace) -> DdpgAgent {
    let mut env = Osc::new();
    let mut agent = DdpgAgent::new(cfg, 2, space).unwrap();
    train(
        &mut env,
        &mut agent,
        None,
        &trainer(3),
        &mut TrainerState::default(),
        &mut NoHooks,
    )
    .unwrap();
    agent
}

#[test]
fn transfer_copies_mapped_columns_and_zeroes_new_inputs() {
    let dir = scratch("transfer");
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    let old = briefly_trained(config(), &space);
    old.save_checkpoint(&dir, false, None).unwrap();

    // without the replay buffer, a load restores everything but an empty buffer
    let (back, _) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert_eq!(back.parameters(), old.parameters());
    assert_eq!(back.updates(), old.updates());
    assert!(back.replay().is_empty() && !old.replay().is_empty());

    // new layout: [old 1, new, old 0, new]
    let map = TransferMapping::new(vec![Some(1), None, Some(0), None]);
    let new_cfg = DdpgConfig {
        seed: 99,
        ..config()
    };
    let new = DdpgAgent::from_checkpoint_transfer(&dir, new_cfg.clone(), 4, &space, &map).unwrap();
    for (a, b, z) in [(0.3, -0.7, 5.0), (-1.0, 0.2, -3.0)] {
        let want = old.act(&[a, b]).unwrap();
        let got = new.act(&[b, z, a, -z]).unwrap();
        assert!(
            (want[0] - got[0]).abs() < 1e-5,
            "actor: {want:?} vs {got:?}"
        );
        let qw = old.q_value(&[a, b], &[0.5]).unwrap();
        let qg = new.q_value(&[b, z, a, 2.0 * z], &[0.5]).unwrap();
        assert!((qw - qg).abs() < 1e-5, "critic: {qw} vs {qg}");
    }
    let (al, _) = new.layouts();
    let [p, _, pt, _] = new.parameters();
    assert_eq!(p, pt, "targets start at the transferred networks");
    let w1 = al.block("w1").unwrap();
    let [po, ..] = old.parameters();
    for r in 0..16 {
        assert_eq!(p[w1.offset + r * 4 + 1], 0.0);
        assert_eq!(p[w1.offset + r * 4 + 3], 0.0);
        assert_eq!(p[w1.offset + r * 4], po[w1.offset + r * 2 + 1]);
        assert_eq!(p[w1.offset + r * 4 + 2], po[w1.offset + r * 2]);
    }
    assert_eq!(new.updates(), 0);
    assert!(new.replay().is_empty());
    // the appended layout maps the old inputs to themselves
    assert_eq!(
        TransferMapping::append(2, 4).inputs,
        vec![Some(0), Some(1), None, None]
    );

    // errors
    let e =
        DdpgAgent::from_checkpoint_transfer(&dir, new_cfg.clone(), 3, &space, &map).unwrap_err();
    assert!(e.to_string().contains("4 entries for 3 new inputs"), "{e}");
    let e = DdpgAgent::from_checkpoint_transfer(
        &dir,
        new_cfg.clone(),
        2,
        &space,
        &TransferMapping::new(vec![Some(0), Some(2)]),
    )
    .unwrap_err();
    assert!(e.to_string().contains("old input 2"), "{e}");
    let e = DdpgAgent::from_checkpoint_transfer(
        &dir,
        DdpgConfig {
            critic_hidden: [16, 16],
            ..new_cfg
        },
        4,
        &space,
        &map,
    )
    .unwrap_err();
    assert!(e.to_string().contains("hidden widths"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn td3_transfer_carries_the_second_critic_and_plain_checkpoints_load_into_td3() {
    let space = BoxSpace {
        low: vec![-2.0],
        high: vec![2.0],
    };
    let td3_cfg = DdpgConfig {
        td3: Some(Td3Config::default()),
        ..config()
    };
    let map = TransferMapping::append(2, 3);
    let w1_cols = |agent: &DdpgAgent, p: &[f32], col: usize| -> Vec<f32> {
        let (_, cl) = agent.layouts();
        let w1 = cl.block("w1").unwrap();
        let fan_in = w1.shape[1] as usize;
        (0..w1.shape[0] as usize)
            .map(|r| p[w1.offset + r * fan_in + col])
            .collect()
    };

    // TD3 → TD3: the second critic is remapped like the first
    let dir = scratch("transfer-td3");
    let old = briefly_trained(td3_cfg.clone(), &space);
    old.save_checkpoint(&dir, false, None).unwrap();
    let (back, _) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert_eq!(back.twin_parameters(), old.twin_parameters());
    let new = DdpgAgent::from_checkpoint_transfer(&dir, td3_cfg.clone(), 3, &space, &map).unwrap();
    let [oc2, _] = old.twin_parameters().unwrap();
    let [nc2, nc2t] = new.twin_parameters().unwrap();
    assert_eq!(nc2, nc2t);
    for col in 0..2 {
        assert_eq!(w1_cols(&new, &nc2, col), w1_cols(&old, &oc2, col));
    }
    assert!(w1_cols(&new, &nc2, 2).iter().all(|&w| w == 0.0));
    let _ = std::fs::remove_dir_all(&dir);

    // plain → TD3: the second critic keeps its fresh initialisation
    let dir = scratch("transfer-plain-td3");
    let plain = DdpgAgent::new(config(), 2, &space).unwrap();
    plain.save_checkpoint(&dir, false, None).unwrap();
    let new = DdpgAgent::from_checkpoint_transfer(&dir, td3_cfg.clone(), 3, &space, &map).unwrap();
    let [_, c1, ..] = new.parameters();
    let [c2, _] = new.twin_parameters().unwrap();
    assert_ne!(c1, c2);
    // the plain checkpoint still loads as what it is
    let (back, _) = DdpgAgent::load_checkpoint(&dir, &LoadOptions::default()).unwrap();
    assert!(back.twin_parameters().is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
