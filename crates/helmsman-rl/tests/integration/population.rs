//! The population loop against the single loop, with members of different episode
//! lengths, and across a resume.

use helmsman_env::{BoxSpace, Env, EnvError, Step};
use helmsman_rl::{
    ActionSource, Agent, EpisodeMetrics, MemberRun, NoHooks, PopulationHooks, RlError, TrainError,
    TrainerConfig, TrainerState, Transition, UpdateStats, train, train_population,
};

/// x' = x + u; reward = -|x'|; terminates when |x'| > 5; truncates itself after `limit` steps.
struct Walk {
    x: f64,
    t: u64,
    limit: u64,
    space: BoxSpace,
    seeds: Vec<u64>,
}
impl Walk {
    fn new(limit: u64) -> Self {
        Self {
            x: 0.0,
            t: 0,
            limit,
            space: BoxSpace {
                low: vec![-10.0],
                high: vec![10.0],
            },
            seeds: vec![],
        }
    }
}
impl Env for Walk {
    type Info = u64;
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    fn action_space(&self) -> &BoxSpace {
        &self.space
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

/// Pushes `push` per step, plus a drift that grows with its updates (so that when updates
/// happen shows in the trajectory); records what it saw.
#[derive(Debug, Clone, Default, PartialEq)]
struct Recorder {
    push: f64,
    stored: Vec<(f64, f64, bool, bool)>,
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
            None => (
                vec![self.push + 1e-3 * self.updates as f64],
                ActionSource::Noise,
            ),
        })
    }
    fn begin_episode(&mut self) {
        self.episodes += 1;
    }
    fn observe(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        self.stored
            .push((t.obs[0], t.action[0], t.terminated, t.truncated));
        Ok(())
    }
    fn ready(&self) -> bool {
        self.stored.len() >= 2
    }
    fn update(&mut self) -> Result<UpdateStats, RlError> {
        self.updates += 1;
        Ok(UpdateStats {
            critic_loss: self.updates as f64,
            actor_loss: 2.0,
            mean_q: 3.0,
        })
    }
}

fn rows(m: &[EpisodeMetrics]) -> Vec<String> {
    m.iter().map(EpisodeMetrics::to_csv_row).collect()
}

fn config(seed: u64, episodes: u64, warmup: u64) -> TrainerConfig {
    TrainerConfig {
        episodes,
        max_steps_per_episode: 0,
        warmup_steps: warmup,
        updates_per_step: 2,
        seed,
        checkpoint_every: 2,
    }
}

#[test]
fn one_member_trains_as_the_single_loop() {
    let mut env = Walk::new(10);
    let mut single = Recorder {
        push: 2.0,
        ..Default::default()
    };
    let mut state = TrainerState::default();
    let want = train(
        &mut env,
        &mut single,
        None,
        &config(1, 4, 4),
        &mut state,
        &mut NoHooks,
    )
    .unwrap();
    let mut penv = Walk::new(10);
    let mut pop = vec![Recorder {
        push: 2.0,
        ..Default::default()
    }];
    let mut runs = [MemberRun {
        env: &mut penv,
        guide: None,
        config: config(1, 4, 4),
        state: TrainerState::default(),
    }];
    let got = train_population(&mut runs, &mut pop, &mut NoHooks).unwrap();
    // rows, not values: the episodes without updates hold NaN means
    assert_eq!(got.len(), 1);
    assert_eq!(rows(&got[0]), rows(&want));
    assert!(want[0].mean_critic_loss.is_nan() && want[1].updates > 0);
    assert_eq!(runs[0].state, state);
    assert_eq!(pop[0], single);
    assert_eq!(penv.seeds, env.seeds);
}

#[derive(Default)]
struct Checkpoints(Vec<(Vec<Recorder>, Vec<TrainerState>)>);
impl PopulationHooks<Vec<Recorder>> for Checkpoints {
    fn on_checkpoint(&mut self, a: &Vec<Recorder>, s: &[TrainerState]) -> Result<(), String> {
        self.0.push((a.clone(), s.to_vec()));
        Ok(())
    }
}

/// Member 0 terminates after 3 steps, member 1 runs into its environment's limit of 10.
fn two_members() -> (Vec<Recorder>, [Walk; 2]) {
    let agents = vec![
        Recorder {
            push: 2.0,
            ..Default::default()
        },
        Recorder {
            push: 0.1,
            ..Default::default()
        },
    ];
    (agents, [Walk::new(10), Walk::new(10)])
}

fn run_two(
    agents: &mut Vec<Recorder>,
    envs: &mut [Walk; 2],
    states: [TrainerState; 2],
    hooks: &mut Checkpoints,
) -> Vec<Vec<EpisodeMetrics>> {
    let [e0, e1] = envs;
    let mut runs = [
        MemberRun {
            env: e0,
            guide: None,
            config: config(1, 4, 5),
            state: states[0],
        },
        MemberRun {
            env: e1,
            guide: None,
            config: config(2, 4, 5),
            state: states[1],
        },
    ];
    train_population(&mut runs, agents, hooks).unwrap()
}

#[test]
fn members_wait_for_each_other_at_episode_ends() {
    let (mut agents, mut envs) = two_members();
    let mut hooks = Checkpoints::default();
    let m = run_two(&mut agents, &mut envs, Default::default(), &mut hooks);
    assert_eq!((m[0].len(), m[1].len()), (4, 4));
    for (a, b) in m[0].iter().zip(&m[1]) {
        assert_eq!((a.length, a.terminated), (3, true));
        assert_eq!((b.length, b.truncated), (10, true));
        // both learn on each of the 10 steps of an episode, waiting or not
        assert_eq!(a.updates, b.updates);
    }
    // warm-up: member 0 has 3 and member 1 10 steps after the first episode; member 0
    // reaches its 5th step in the second episode's second step, so episode 0 has no
    // updates and episode 1 has 9 steps × 2
    assert_eq!((m[0][0].updates, m[0][1].updates), (0, 18));
    assert_eq!(agents[0].updates, agents[1].updates);
    assert_eq!(agents[0].updates, 18 + 2 * 20);
    assert_eq!(agents[0].stored.len(), 12);
    assert_eq!(agents[1].stored.len(), 40);
    assert_ne!(
        envs[0].seeds, envs[1].seeds,
        "each member its own reset seeds"
    );
    assert_eq!(hooks.0.len(), 2);
    assert_eq!(hooks.0[0].1[0].episode, 2);
}

#[test]
fn resumed_population_continues_exactly() {
    let (mut agents, mut envs) = two_members();
    let mut hooks = Checkpoints::default();
    let straight = run_two(&mut agents, &mut envs, Default::default(), &mut hooks);
    let (mut saved, states) = hooks.0[0].clone();
    let (_, mut fresh) = two_members();
    let resumed = run_two(
        &mut saved,
        &mut fresh,
        [states[0], states[1]],
        &mut Checkpoints::default(),
    );
    assert_eq!(resumed[0], straight[0][2..]);
    assert_eq!(resumed[1], straight[1][2..]);
    assert_eq!(saved, agents);
}

#[test]
fn members_must_share_the_budget() {
    let (mut agents, [mut e0, mut e1]) = two_members();
    let mut runs = [
        MemberRun {
            env: &mut e0,
            guide: None,
            config: config(1, 4, 5),
            state: TrainerState::default(),
        },
        MemberRun {
            env: &mut e1,
            guide: None,
            config: config(2, 5, 5),
            state: TrainerState::default(),
        },
    ];
    let err = train_population(&mut runs, &mut agents, &mut NoHooks).unwrap_err();
    assert!(
        matches!(
            &err,
            TrainError::MemberMismatch {
                member: 1,
                field: "episodes",
                expected: 4,
                found: 5
            }
        ),
        "{err}"
    );
    let err = train_population(&mut runs[..1], &mut agents, &mut NoHooks).unwrap_err();
    assert!(
        matches!(
            err,
            TrainError::MemberCount {
                runs: 1,
                members: 2
            }
        ),
        "{err}"
    );
}
