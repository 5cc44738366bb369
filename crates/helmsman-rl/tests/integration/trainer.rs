//! The training loop's bookkeeping against a scripted environment and a recording agent.

use helmsman_env::{BoxSpace, Env, EnvError, Policy, Step};
use helmsman_rl::{
    ActionSource, Agent, EpisodeMetrics, FnPolicy, RlError, TrainHooks, TrainerConfig,
    TrainerState, Transition, UpdateStats, train,
};

/// x' = x + u; reward = -|x'|; terminates when |x'| > 5; truncates itself after `limit` steps.
struct Walk {
    x: f64,
    t: u64,
    limit: u64,
    obs: BoxSpace,
    act: BoxSpace,
    seeds: Vec<u64>,
}
impl Walk {
    fn new(limit: u64) -> Self {
        Self {
            x: 0.0,
            t: 0,
            limit,
            obs: BoxSpace {
                low: vec![-10.0],
                high: vec![10.0],
            },
            act: BoxSpace {
                low: vec![-1.0],
                high: vec![1.0],
            },
            seeds: vec![],
        }
    }
}
impl Env for Walk {
    type Info = u64;
    fn observation_space(&self) -> &BoxSpace {
        &self.obs
    }
    fn action_space(&self) -> &BoxSpace {
        &self.act
    }
    fn reset(&mut self, seed: u64) -> Result<(Vec<f64>, u64), EnvError> {
        self.seeds.push(seed);
        self.x = 0.0;
        self.t = 0;
        Ok((vec![0.0], 0))
    }
    fn step(&mut self, a: &[f64]) -> Result<Step<u64>, EnvError> {
        self.x += a[0];
        self.t += 1;
        Ok(Step {
            observation: vec![self.x],
            reward: -self.x.abs(),
            terminated: self.x.abs() > 5.0,
            truncated: self.t >= self.limit,
            info: self.t,
        })
    }
}

/// Always pushes `+push`; guided actions pass through unchanged; records what it saw.
#[derive(Default)]
struct Recorder {
    push: f64,
    stored: Vec<(f64, f64, f64, bool, bool)>,
    demonstrations: Vec<bool>,
    episodes: u64,
    updates: u64,
}
impl Agent for Recorder {
    type Error = RlError;
    fn act(&mut self, _obs: &[f64]) -> Result<Vec<f64>, RlError> {
        Ok(vec![self.push])
    }
    fn explore(
        &mut self,
        _obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), RlError> {
        Ok(match guide {
            Some(g) => (g.to_vec(), ActionSource::Guided),
            None => (vec![self.push], ActionSource::Noise),
        })
    }
    fn begin_episode(&mut self) {
        self.episodes += 1;
    }
    fn observe(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        self.demonstrations.push(t.demonstration);
        self.stored.push((
            t.obs[0],
            t.action[0],
            t.next_obs[0],
            t.terminated,
            t.truncated,
        ));
        Ok(())
    }
    fn ready(&self) -> bool {
        self.stored.len() >= 2
    }
    fn update(&mut self) -> Result<UpdateStats, RlError> {
        self.updates += 1;
        Ok(UpdateStats {
            critic_loss: 1.0,
            actor_loss: 2.0,
            mean_q: 3.0,
        })
    }
}

#[derive(Default)]
struct Count {
    steps: u64,
    episodes: Vec<EpisodeMetrics>,
    checkpoints: Vec<TrainerState>,
}
impl TrainHooks<Recorder> for Count {
    fn on_step(&mut self, _p: &helmsman_rl::StepProgress) {
        self.steps += 1;
    }
    fn on_episode(&mut self, m: &EpisodeMetrics) {
        self.episodes.push(m.clone());
    }
    fn on_checkpoint(&mut self, _a: &Recorder, s: &TrainerState) -> Result<(), String> {
        self.checkpoints.push(*s);
        Ok(())
    }
}

#[test]
fn termination_truncation_warmup_and_counters() {
    // push 2 per step: |x| > 5 after 3 steps → terminated; the env truncates at 10.
    let mut env = Walk::new(10);
    let mut agent = Recorder {
        push: 2.0,
        ..Default::default()
    };
    let cfg = TrainerConfig {
        episodes: 3,
        max_steps_per_episode: 0,
        warmup_steps: 4,
        updates_per_step: 2,
        seed: 1,
        checkpoint_every: 2,
    };
    let mut state = TrainerState::default();
    let mut hooks = Count::default();
    let m = train(&mut env, &mut agent, None, &cfg, &mut state, &mut hooks).unwrap();
    assert_eq!(m.len(), 3);
    for e in &m {
        assert_eq!((e.length, e.terminated, e.truncated), (3, true, false));
        assert_eq!(e.episode_return, -(2.0 + 4.0 + 6.0));
    }
    // updates start at total step 4: episode 0 none, episode 1 steps 4..6 → 3 steps × 2
    assert_eq!(m[0].updates, 0);
    assert!(m[0].mean_critic_loss.is_nan());
    assert_eq!(m[1].updates, 6);
    assert_eq!(m[1].mean_q, 3.0);
    assert_eq!(
        state,
        TrainerState {
            episode: 3,
            total_steps: 9,
            total_updates: 12
        }
    );
    assert_eq!(hooks.steps, 9);
    assert_eq!(
        hooks.checkpoints,
        vec![TrainerState {
            episode: 2,
            total_steps: 6,
            total_updates: 6
        }]
    );
    assert_eq!(agent.episodes, 3);
    // the last transition of each episode is terminated; next_obs of step k is obs of step k+1
    assert_eq!(agent.stored[2], (4.0, 2.0, 6.0, true, false));
    assert!(
        agent.demonstrations.iter().all(|d| !d),
        "the agent's own actions are no demonstrations"
    );
    assert_eq!(agent.stored[1], (2.0, 2.0, 4.0, false, false));
    // distinct, reproducible reset seeds
    assert_eq!(env.seeds.len(), 3);
    assert_ne!(env.seeds[0], env.seeds[1]);
    assert_eq!(m[2].reset_seed, env.seeds[2]);
    assert_eq!(
        EpisodeMetrics::CSV_HEADER.split(',').count(),
        m[0].to_csv_row().split(',').count()
    );
}

#[test]
fn trainer_limit_truncates_and_env_truncation_is_kept() {
    let mut env = Walk::new(1000);
    let mut agent = Recorder {
        push: 0.5,
        ..Default::default()
    };
    let cfg = TrainerConfig {
        episodes: 1,
        max_steps_per_episode: 4,
        warmup_steps: 0,
        updates_per_step: 1,
        seed: 0,
        checkpoint_every: 0,
    };
    let mut state = TrainerState::default();
    let m = train(
        &mut env,
        &mut agent,
        None,
        &cfg,
        &mut state,
        &mut helmsman_rl::NoHooks,
    )
    .unwrap();
    assert_eq!(
        (m[0].length, m[0].terminated, m[0].truncated),
        (4, false, true)
    );
    assert!(agent.stored.last().unwrap().4);
    assert!(agent.stored[..3].iter().all(|s| !s.4 && !s.3));

    let mut env = Walk::new(2);
    let m = train(
        &mut env,
        &mut Recorder {
            push: 0.5,
            ..Default::default()
        },
        None,
        &cfg,
        &mut TrainerState::default(),
        &mut helmsman_rl::NoHooks,
    )
    .unwrap();
    assert_eq!((m[0].length, m[0].truncated), (2, true));
}

#[test]
fn guide_actions_reach_the_agent_and_resume_continues_at_episode() {
    let mut env = Walk::new(3);
    let mut agent = Recorder {
        push: 0.0,
        ..Default::default()
    };
    let mut guide = FnPolicy(|obs: &[f64], info: &u64| vec![0.1 + obs[0] + *info as f64]);
    let cfg = TrainerConfig {
        episodes: 2,
        max_steps_per_episode: 0,
        warmup_steps: 100,
        updates_per_step: 1,
        seed: 5,
        checkpoint_every: 0,
    };
    let mut state = TrainerState {
        episode: 1,
        total_steps: 3,
        total_updates: 0,
    };
    let g: &mut dyn Policy<u64> = &mut guide;
    let m = train(
        &mut env,
        &mut agent,
        Some(g),
        &cfg,
        &mut state,
        &mut helmsman_rl::NoHooks,
    )
    .unwrap();
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].episode, 1);
    assert_eq!(m[0].guided_steps, 3);
    assert_eq!(m[0].reset_seed, helmsman_rl::trainer::episode_seed(5, 1));
    // step 1: obs 0, info 0 → 0.1; step 2: obs 0.1, info 1 → 1.2
    assert!((agent.stored[0].1 - 0.1).abs() < 1e-12);
    assert!((agent.stored[1].1 - 1.2).abs() < 1e-12);
    assert_eq!(
        agent.demonstrations,
        vec![true; 3],
        "guided steps are demonstrations"
    );
}

/// Asks to stop once `after` episodes are done.
struct StopAfter {
    after: u64,
    seen: u64,
    asked: u64,
}
impl TrainHooks<Recorder> for StopAfter {
    fn on_episode(&mut self, _m: &EpisodeMetrics) {
        self.seen += 1;
    }
    fn stop_requested(&mut self) -> bool {
        self.asked += 1;
        self.seen >= self.after
    }
}

#[test]
fn a_stop_request_ends_the_loop_at_an_episode_boundary_and_it_resumes_exactly() {
    let cfg = TrainerConfig {
        episodes: 5,
        max_steps_per_episode: 0,
        warmup_steps: 4,
        updates_per_step: 1,
        seed: 3,
        checkpoint_every: 0,
    };
    let agent = || Recorder {
        push: 1.5,
        ..Default::default()
    };
    let (mut env, mut whole) = (Walk::new(10), agent());
    let mut s_whole = TrainerState::default();
    let all = train(
        &mut env,
        &mut whole,
        None,
        &cfg,
        &mut s_whole,
        &mut Count::default(),
    )
    .unwrap();
    let (mut env, mut parts) = (Walk::new(10), agent());
    let mut state = TrainerState::default();
    let mut stop = StopAfter {
        after: 2,
        seen: 0,
        asked: 0,
    };
    let err = train(&mut env, &mut parts, None, &cfg, &mut state, &mut stop).unwrap_err();
    assert!(
        matches!(err, helmsman_rl::TrainError::Stopped { episode: 2 }),
        "{err}"
    );
    assert_eq!(state.episode, 2);
    assert_eq!(stop.asked, 2, "asked after each episode");
    let rest = train(
        &mut env,
        &mut parts,
        None,
        &cfg,
        &mut state,
        &mut Count::default(),
    )
    .unwrap();
    assert_eq!(rest.len(), 3);
    assert_eq!(state, s_whole);
    // Debug text: a NaN loss of an episode without updates compares equal too.
    assert_eq!(format!("{:?}", &rest[..]), format!("{:?}", &all[2..]));
    // Not asked after the last episode: a finished run is never reported as stopped.
    let mut done = TrainerState::default();
    let mut late = StopAfter {
        after: 5,
        seen: 0,
        asked: 0,
    };
    let (mut env, mut a) = (Walk::new(10), agent());
    assert_eq!(
        train(&mut env, &mut a, None, &cfg, &mut done, &mut late)
            .unwrap()
            .len(),
        5
    );
    assert_eq!(late.asked, 4);
}
