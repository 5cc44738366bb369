//! Population training: `P` independent DDPG/TD3 learners updated in lockstep, their
//! networks stacked so that every layer of all members is one batched matrix product.
//!
//! A [`Population`] holds the members' actors as one `[P, N_actor]` tensor and their
//! critics as one `[C·P, N_critic]` tensor (`C = 2` with TD3: the twin critics are one more
//! stacked block, critic-major, not a second pass), with the targets and the owned Adam
//! moments shaped alike. One [`Population::update`] samples every member's minibatch from
//! its own replay buffer and makes one update of every member: one forward and backward
//! pass of the stacked networks, one Adam step over the stacked parameters, one soft
//! target update for all.
//!
//! Each member keeps its own configuration, seed (initialisation, replay sampling,
//! exploration, target noise), replay buffer, exploration noise and guide schedule. The
//! members may differ in every scalar the networks do not share — learning rates, critic
//! weight decay, τ, γ, behaviour-cloning weight and floor, pre-activation penalty, target
//! noise, exploration noise, guide, seed, replay capacity, `min_replay`, action bounds —;
//! they must share the network shapes, the observation width (no zero-padding of shorter
//! observations is done), TD3 on or off and its `policy_delay`, the batch size, Adam's β₁,
//! β₂ and ε, the behaviour-cloning filters (`bc_q_filter`, `bc_demonstrations_only`), the
//! device and the thread count ([`DdpgError::PopulationMismatch`] names the first that
//! differs).
//!
//! Member `i` follows the update a single [`DdpgAgent`] with member `i`'s configuration
//! makes on the same minibatches, up to the summation order inside the matrix products
//! (`tests/integration/population.rs` checks 1e-5 relative over 20 updates); members never mix, so a
//! member's result does not depend on the others' data. [`Population::member_agent`]
//! exports a member as a [`DdpgAgent`] (for `best/`, `final/`, evaluation, transfer) and
//! [`Population::from_agents`] stacks agents, so a single-agent checkpoint can join a
//! population.
//!
//! # Example
//!
//! ```
//! use helmsman_ddpg::{DdpgConfig, Population};
//! use helmsman_env::BoxSpace;
//! use helmsman_rl::Transition;
//!
//! let space = BoxSpace { low: vec![-1.0], high: vec![1.0] };
//! let small = |seed| DdpgConfig { actor_hidden: [8, 8], critic_hidden: [8, 8],
//!     replay_capacity: 100, batch_size: 4, min_replay: 4, seed, ..DdpgConfig::default() };
//! let mut pop = Population::new(vec![small(1), small(2), small(3)], 2, &[space.clone()])?;
//! for i in 0..pop.len() {
//!     for k in 0..4 {
//!         let x = [0.1 * k as f64, -0.2];
//!         pop.observe(i, Transition { obs: &x, action: &[0.5], reward: -1.0, next_obs: &x,
//!             terminated: false, truncated: false, demonstration: false })?;
//!     }
//! }
//! let stats = pop.update()?; // one update of all three members
//! assert_eq!(stats.len(), 3);
//! assert_eq!(pop.updates(), 1);
//! // member 1 as an ordinary agent, acting exactly as the member does
//! let agent = pop.member_agent(1)?;
//! assert_eq!(agent.act(&[0.3, 0.1])?, pop.act(1, &[0.3, 0.1])?);
//! # Ok::<(), helmsman_ddpg::DdpgError>(())
//! ```

mod checkpoint;
mod stack;
mod update;

pub use checkpoint::POPULATION_SIDECAR_FILE;

use helmsman_env::BoxSpace;
use helmsman_rl::{
    ActionSource, Batch, Exploration, ReplayBuffer, RlError, Transition, UpdateStats,
};
use rand_chacha::ChaCha8Rng;
use tch::{Device, Tensor};

use crate::TorchStep;
use crate::adam::Adam;
use crate::agent::{ACTING, check_obs, denorm, rows_tensor, to_norm, try_to_vec};
use crate::config::DdpgConfig;
use crate::net::Layout;
use crate::rows::Rows;
use crate::{DdpgAgent, DdpgError};

/// What each member keeps apart from its networks.
#[derive(Debug)]
pub(crate) struct Member {
    pub(crate) config: DdpgConfig,
    pub(crate) action_low: Vec<f64>,
    pub(crate) action_high: Vec<f64>,
    pub(crate) replay: ReplayBuffer,
    pub(crate) exploration: Exploration,
    pub(crate) target_rng: ChaCha8Rng,
    pub(crate) last_actor_loss: f64,
    pub(crate) device_note: Option<String>,
}

/// Per-member scalars of the update, as rows of the stacked parameters.
#[derive(Debug)]
pub(crate) struct Hyper {
    /// Actor learning rate, `[P]`.
    pub(crate) actor_lr: Rows,
    /// Critic learning rate, `[C·P]`.
    pub(crate) critic_lr: Rows,
    /// Critic weight decay, `[C·P]`.
    pub(crate) critic_wd: Rows,
    /// Zero, `[P]` (the actor has no weight decay).
    pub(crate) actor_wd: Rows,
    /// τ, `[P]`.
    pub(crate) tau: Rows,
    /// τ, `[C·P]`.
    pub(crate) tau_critic: Rows,
    /// γ, `[P]`.
    pub(crate) gamma: Rows,
    /// Pre-activation penalty λ, `[P]`.
    pub(crate) preactivation_l2: Rows,
}

/// `P` DDPG/TD3 learners trained in lockstep with stacked networks (see the module docs).
#[derive(Debug)]
pub struct Population {
    pub(crate) members: Vec<Member>,
    pub(crate) obs_dim: usize,
    pub(crate) action_dim: usize,
    pub(crate) device: Device,
    pub(crate) actor_layout: Layout,
    pub(crate) critic_layout: Layout,
    /// Critics per member: 1, or 2 with TD3.
    pub(crate) critics: usize,
    /// `[P, N_actor]` (no gradient; [`Population::actor_leaves`] record it).
    pub(crate) actor: Tensor,
    /// `[C·P, N_critic]`, row `c·P + i` is critic `c` of member `i`.
    pub(crate) critic: Tensor,
    /// The blocks of `actor` as gradient-recording leaves ([`crate::stacked::leaves`]).
    pub(crate) actor_leaves: Vec<Tensor>,
    /// The blocks of `critic` likewise.
    pub(crate) critic_leaves: Vec<Tensor>,
    pub(crate) actor_target: Tensor,
    pub(crate) critic_target: Tensor,
    pub(crate) actor_adam: Adam,
    pub(crate) critic_adam: Adam,
    pub(crate) hyper: Hyper,
    pub(crate) updates: u64,
    pub(crate) batches: Vec<Batch>,
}

/// The step a failed copy of a member's row is attributed to ([`DdpgError::Torch`]).
const MEMBER_ROW: &str = "copying a member's parameters";

impl Population {
    /// A freshly initialised population, member `i` initialised exactly as
    /// `DdpgAgent::new(configs[i], obs_dim, space_i)` would be. `action_spaces` holds one
    /// box per member, or one for all.
    ///
    /// # Errors
    /// [`DdpgError::PopulationSize`] for no configs or a wrong number of boxes; what
    /// [`DdpgAgent::new`] refuses, attributed to the member; [`DdpgError::Memory`] for
    /// a population above the memory limit (estimated from the first member's
    /// configuration, before any member is allocated); and
    /// [`DdpgError::PopulationMismatch`] for members that cannot be stacked.
    pub fn new(
        configs: Vec<DdpgConfig>,
        obs_dim: usize,
        action_spaces: &[BoxSpace],
    ) -> Result<Self, DdpgError> {
        let p = configs.len();
        if p == 0 {
            return Err(DdpgError::PopulationSize {
                what: "configs",
                got: 0,
                expected: 1,
            });
        }
        if action_spaces.len() != 1 && action_spaces.len() != p {
            return Err(DdpgError::PopulationSize {
                what: "action_spaces",
                got: action_spaces.len(),
                expected: p,
            });
        }
        // The whole population is estimated before its first member is allocated.
        if let (Some(c), Some(space)) = (configs.first(), action_spaces.first()) {
            c.check_memory(obs_dim, space.low.len(), p)?;
        }
        let agents = configs
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                let space = &action_spaces[i.min(action_spaces.len() - 1)];
                DdpgAgent::new(c, obs_dim, space).map_err(|e| e.in_member(i))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::from_agents(agents)
    }

    /// Members.
    #[must_use]
    pub fn len(&self) -> usize {
        self.members.len()
    }
    /// Always false: a population has at least one member.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
    /// Observation width (shared).
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action width (shared).
    #[must_use]
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }
    /// Population updates performed (each updates every member once).
    #[must_use]
    pub fn updates(&self) -> u64 {
        self.updates
    }
    /// The device in use.
    #[must_use]
    pub fn device(&self) -> Device {
        self.device
    }
    /// Why the requested device was not used (CUDA requested but unavailable), if so.
    #[must_use]
    pub fn device_note(&self) -> Option<&str> {
        self.members.first().and_then(|m| m.device_note.as_deref())
    }
    /// Actor and critic layouts (shared).
    #[must_use]
    pub fn layouts(&self) -> (&Layout, &Layout) {
        (&self.actor_layout, &self.critic_layout)
    }
    /// Member `i`'s configuration, or `None` past the end.
    #[must_use]
    pub fn config(&self, i: usize) -> Option<&DdpgConfig> {
        self.members.get(i).map(|m| &m.config)
    }
    /// Member `i`'s replay buffer.
    #[must_use]
    pub fn replay(&self, i: usize) -> Option<&ReplayBuffer> {
        self.members.get(i).map(|m| &m.replay)
    }
    /// Member `i`'s exploration state.
    #[must_use]
    pub fn exploration(&self, i: usize) -> Option<&Exploration> {
        self.members.get(i).map(|m| &m.exploration)
    }
    /// Member `i`'s action box.
    #[must_use]
    pub fn action_space(&self, i: usize) -> Option<BoxSpace> {
        self.members.get(i).map(|m| BoxSpace {
            low: m.action_low.clone(),
            high: m.action_high.clone(),
        })
    }

    pub(crate) fn member(&self, i: usize) -> Result<&Member, DdpgError> {
        self.members.get(i).ok_or(DdpgError::PopulationSize {
            what: "member index",
            got: i + 1,
            expected: self.members.len(),
        })
    }

    fn member_mut(&mut self, i: usize) -> Result<&mut Member, DdpgError> {
        let p = self.members.len();
        self.members.get_mut(i).ok_or(DdpgError::PopulationSize {
            what: "member index",
            got: i + 1,
            expected: p,
        })
    }

    /// Copies of member `i`'s flat parameter vectors `(actor, critic, actor_target,
    /// critic_target)`, as [`DdpgAgent::parameters`] gives them.
    ///
    /// # Errors
    /// An index past the end; [`DdpgError::Torch`] if libtorch cannot copy them.
    pub fn parameters(&self, i: usize) -> Result<[Vec<f32>; 4], DdpgError> {
        self.member(i)?;
        let i = i as i64;
        Ok([
            self.actor_row(&self.actor, i)?,
            self.critic_row(&self.critic, i)?,
            self.actor_row(&self.actor_target, i)?,
            self.critic_row(&self.critic_target, i)?,
        ])
    }

    /// Row `r` of an actor-shaped stack (parameters, target or Adam moment), flat.
    fn actor_row(&self, t: &Tensor, r: i64) -> Result<Vec<f32>, DdpgError> {
        stack::member_row(t, r, self.actor_layout.numel())
            .and_then(|row| try_to_vec(&row))
            .at(MEMBER_ROW)
    }

    /// Row `r` of a critic-shaped stack, flat.
    fn critic_row(&self, t: &Tensor, r: i64) -> Result<Vec<f32>, DdpgError> {
        stack::member_row(t, r, self.critic_layout.numel())
            .and_then(|row| try_to_vec(&row))
            .at(MEMBER_ROW)
    }

    /// TD3 only: member `i`'s second critic and its target, as
    /// [`DdpgAgent::twin_parameters`] gives them.
    ///
    /// # Errors
    /// An index past the end; [`DdpgError::Torch`] if libtorch cannot copy them.
    pub fn twin_parameters(&self, i: usize) -> Result<Option<[Vec<f32>; 2]>, DdpgError> {
        self.member(i)?;
        let row = (self.len() + i) as i64;
        if self.critics != 2 {
            return Ok(None);
        }
        Ok(Some([
            self.critic_row(&self.critic, row)?,
            self.critic_row(&self.critic_target, row)?,
        ]))
    }

    /// Member `i`'s normalised greedy action; the same computation as the exported
    /// agent's, on the same parameters.
    fn actor_norm(&self, i: usize, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        self.member(i)?;
        check_obs(obs, self.obs_dim).map_err(|e| e.in_member(i))?;
        let x: Vec<f32> = obs.iter().map(|&v| v as f32).collect();
        let v = tch::no_grad(|| {
            let x = rows_tensor(&x, 1, self.obs_dim, self.device)?;
            // Rows are padded to 64-byte multiples (`stack::ROW_ALIGN`), so the member's
            // row has a lone agent's alignment and acts with its bits, without a copy.
            let out = self.actor_layout.actor(
                &stack::member_row(&self.actor, i as i64, self.actor_layout.numel())?,
                &x,
            )?;
            try_to_vec(&out)
        })
        .at(ACTING)
        .map_err(|e| e.in_member(i))?;
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(DdpgError::from(RlError::NonFinite {
                what: "actor output",
                index,
                value: f64::from(value),
            })
            .in_member(i));
        }
        Ok(v.into_iter().map(f64::from).collect())
    }

    /// Member `i`'s greedy action π(x) in physical units, equal to
    /// `self.member_agent(i)?.act(obs)`.
    ///
    /// # Errors
    /// An index past the end, a wrong observation length or non-finite values.
    pub fn act(&self, i: usize, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        let a = self.actor_norm(i, obs)?;
        let m = self.member(i)?;
        Ok(denorm(&a, &m.action_low, &m.action_high))
    }

    /// Member `i`'s exploration action (as [`helmsman_rl::Agent::explore`] of a single
    /// agent): π(x) plus the member's noise, or with a guide action the blend its
    /// schedule chooses.
    ///
    /// # Errors
    /// As [`Population::act`], and a guide action of the wrong width.
    pub fn explore(
        &mut self,
        i: usize,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), DdpgError> {
        let a = self.actor_norm(i, obs)?;
        let ad = self.action_dim;
        let m = self.member_mut(i)?;
        let g = match guide {
            Some(g) if g.len() != ad => {
                return Err(DdpgError::from(RlError::Dimension {
                    what: "guide action",
                    got: g.len(),
                    expected: ad,
                })
                .in_member(i));
            }
            Some(g) => Some(to_norm(g, &m.action_low, &m.action_high)),
            None => None,
        };
        let (e, src) = m
            .exploration
            .apply(&a, g.as_deref())
            .map_err(|e| DdpgError::from(e).in_member(i))?;
        Ok((denorm(&e, &m.action_low, &m.action_high), src))
    }

    /// Starts a training episode of member `i` (resets its noise, advances its schedule).
    ///
    /// # Errors
    /// An index past the end.
    pub fn begin_episode(&mut self, i: usize) -> Result<(), DdpgError> {
        self.member_mut(i)?.exploration.begin_episode();
        Ok(())
    }

    /// Stores a transition (physical action units) in member `i`'s replay buffer.
    ///
    /// # Errors
    /// An index past the end, wrong lengths or non-finite values.
    pub fn observe(&mut self, i: usize, t: Transition<'_>) -> Result<(), DdpgError> {
        let ad = self.action_dim;
        let m = self.member_mut(i)?;
        let bad = |e: RlError| DdpgError::from(e).in_member(i);
        if t.action.len() != ad {
            return Err(bad(RlError::Dimension {
                what: "action",
                got: t.action.len(),
                expected: ad,
            }));
        }
        if let Some((index, &value)) = t.action.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(bad(RlError::NonFinite {
                what: "action",
                index,
                value,
            }));
        }
        let a: Vec<f64> = to_norm(t.action, &m.action_low, &m.action_high)
            .into_iter()
            .map(|v| v.clamp(-1.0, 1.0))
            .collect();
        m.replay.push(Transition { action: &a, ..t }).map_err(bad)?;
        Ok(())
    }

    /// Whether member `i` holds enough transitions for an update.
    #[must_use]
    pub fn ready(&self, i: usize) -> bool {
        self.members.get(i).is_some_and(Member::ready)
    }

    /// Whether every member holds enough transitions for an update.
    #[must_use]
    pub fn ready_all(&self) -> bool {
        self.members.iter().all(Member::ready)
    }

    /// One update of every member, each on a minibatch sampled from its own replay
    /// buffer; the members' statistics in member order.
    ///
    /// # Errors
    /// [`DdpgError::NotReady`] (attributed to the first member not ready), and what
    /// [`Population::update_on`] returns.
    pub fn update(&mut self) -> Result<Vec<UpdateStats>, DdpgError> {
        let mut batches = std::mem::take(&mut self.batches);
        batches.resize_with(self.members.len(), Batch::default);
        let sampled = self
            .members
            .iter_mut()
            .zip(batches.iter_mut())
            .enumerate()
            .try_for_each(|(i, (m, b))| m.sample_into(b).map_err(|e| e.in_member(i)));
        let r = sampled.and_then(|()| self.update_on(&batches));
        self.batches = batches;
        r
    }
}

impl Member {
    fn need(&self) -> usize {
        self.config.batch_size.max(self.config.min_replay)
    }

    fn ready(&self) -> bool {
        self.replay.len() >= self.need()
    }

    fn sample_into(&mut self, batch: &mut Batch) -> Result<(), DdpgError> {
        if !self.ready() {
            return Err(DdpgError::NotReady {
                have: self.replay.len(),
                need: self.need(),
            });
        }
        self.replay.sample_into(self.config.batch_size, batch)?;
        Ok(())
    }
}

impl helmsman_rl::PopulationAgent for Population {
    type Error = DdpgError;

    fn members(&self) -> usize {
        self.len()
    }

    fn explore(
        &mut self,
        member: usize,
        obs: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), DdpgError> {
        Population::explore(self, member, obs, guide)
    }

    fn begin_episode(&mut self, member: usize) -> Result<(), DdpgError> {
        Population::begin_episode(self, member)
    }

    fn observe(&mut self, member: usize, t: Transition<'_>) -> Result<(), DdpgError> {
        Population::observe(self, member, t)
    }

    fn ready(&self) -> bool {
        self.ready_all()
    }

    fn update(&mut self) -> Result<Vec<UpdateStats>, DdpgError> {
        Population::update(self)
    }
}
