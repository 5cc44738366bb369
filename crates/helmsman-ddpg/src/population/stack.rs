//! Stacking agents into a population and exporting members as agents.

use tch::{Device, TchError, Tensor};

use super::{Hyper, Member, Population};
use crate::adam::Adam;
use crate::agent::{DdpgAgent, TwinCritic};
use crate::net::param_tensor;
use crate::rows::Rows;
use crate::{DdpgError, TorchStep};

/// The step a failed stacking is attributed to ([`DdpgError::Torch`]).
const STACKING: &str = "stacking the population's networks";

/// The first thing that member `a` (index `i`) does not share with member 0, if any.
fn mismatch(first: &DdpgAgent, a: &DdpgAgent, i: usize) -> Option<DdpgError> {
    let (c0, c) = (&first.config, &a.config);
    let delay = |c: &crate::DdpgConfig| c.td3.as_ref().map(|t| t.policy_delay);
    let checks: [(&'static str, String, String); 15] = [
        ("obs_dim", first.obs_dim.to_string(), a.obs_dim.to_string()),
        (
            "action_dim",
            first.action_dim().to_string(),
            a.action_dim().to_string(),
        ),
        (
            "actor_hidden",
            format!("{:?}", c0.actor_hidden),
            format!("{:?}", c.actor_hidden),
        ),
        (
            "critic_hidden",
            format!("{:?}", c0.critic_hidden),
            format!("{:?}", c.critic_hidden),
        ),
        (
            "td3.policy_delay (none: TD3 off)",
            format!("{:?}", delay(c0)),
            format!("{:?}", delay(c)),
        ),
        (
            "batch_size",
            c0.batch_size.to_string(),
            c.batch_size.to_string(),
        ),
        (
            "adam_beta1",
            c0.adam_beta1.to_string(),
            c.adam_beta1.to_string(),
        ),
        (
            "adam_beta2",
            c0.adam_beta2.to_string(),
            c.adam_beta2.to_string(),
        ),
        ("adam_eps", c0.adam_eps.to_string(), c.adam_eps.to_string()),
        (
            "bc_q_filter",
            c0.bc_q_filter.to_string(),
            c.bc_q_filter.to_string(),
        ),
        (
            "bc_demonstrations_only",
            c0.bc_demonstrations_only.to_string(),
            c.bc_demonstrations_only.to_string(),
        ),
        (
            "device",
            format!("{:?}", first.device),
            format!("{:?}", a.device),
        ),
        ("threads", c0.threads.to_string(), c.threads.to_string()),
        ("updates", first.updates.to_string(), a.updates.to_string()),
        (
            "actor Adam steps",
            first.actor_adam.step.to_string(),
            a.actor_adam.step.to_string(),
        ),
    ];
    let critic_steps = |a: &DdpgAgent| {
        format!(
            "{} {:?}",
            a.critic_adam.step,
            a.twin.as_ref().map(|t| t.adam.step)
        )
    };
    checks
        .into_iter()
        .chain(std::iter::once((
            "critic Adam steps",
            critic_steps(first),
            critic_steps(a),
        )))
        .find(|(_, e, f)| e != f)
        .map(|(field, expected, found)| DdpgError::PopulationMismatch {
            member: i,
            field,
            expected,
            found,
        })
}

/// Floats a stacked row is padded to a multiple of: 16 f32 are 64 bytes, so every row of
/// a stack starts at the same alignment as a lone agent's parameters (libtorch aligns its
/// CPU allocations to 64 bytes). Some CPUs' matrix kernels (seen on AVX2 without
/// AVX-512) round differently with the alignment of their operands, and a member must
/// compute the same bits at any place of any population.
pub(crate) const ROW_ALIGN: i64 = 16;

/// Rows of one tensor per agent, stacked along a new first dimension, each row padded
/// with zeros to a multiple of [`ROW_ALIGN`] floats (the padding is never read: every
/// use goes through the layout's block views or [`member_row`]).
fn stack(rows: &[&Tensor]) -> Result<Tensor, TchError> {
    tch::no_grad(|| {
        let detached = rows
            .iter()
            .map(|t| t.f_detach())
            .collect::<Result<Vec<_>, _>>()?;
        let t = Tensor::f_stack(&detached, 0)?;
        let width = t.size().get(1).copied().unwrap_or(0);
        let pad = (ROW_ALIGN - width % ROW_ALIGN) % ROW_ALIGN;
        if pad == 0 {
            Ok(t)
        } else {
            t.f_constant_pad_nd([0, pad])
        }
    })
}

/// Row `r` of stacked parameters without its padding: the first `numel` values.
pub(crate) fn member_row(t: &Tensor, r: i64, numel: usize) -> Result<Tensor, TchError> {
    t.f_get(r)?.f_narrow(0, 0, numel as i64)
}

impl Hyper {
    fn of(agents: &[DdpgAgent], critics: usize, device: Device) -> Result<Self, TchError> {
        let rows = |f: &dyn Fn(&crate::DdpgConfig) -> f64| {
            Rows::new(agents.iter().map(|a| f(&a.config)).collect(), device)
        };
        let critic_lr = rows(&|c| c.critic_lr)?;
        let critic_wd = rows(&|c| c.critic_weight_decay)?;
        let tau = rows(&|c| c.tau)?;
        Ok(Self {
            actor_lr: rows(&|c| c.actor_lr)?,
            critic_lr: critic_lr.repeat(critics, device)?,
            critic_wd: critic_wd.repeat(critics, device)?,
            actor_wd: Rows::Uniform(0.0),
            tau_critic: tau.repeat(critics, device)?,
            tau,
            gamma: rows(&|c| c.gamma)?,
            preactivation_l2: rows(&|c| c.actor_preactivation_l2)?,
        })
    }
}

impl Population {
    /// Stacks agents into a population; every member continues exactly where its agent
    /// stands (networks, targets, Adam moments and steps, replay buffer, exploration and
    /// target-noise generators). Agents loaded from checkpoints of the same run can be
    /// stacked again after a restart.
    ///
    /// # Errors
    /// [`DdpgError::PopulationSize`] for no agents, [`DdpgError::PopulationMismatch`]
    /// naming the first thing a member does not share with member 0 (network shapes,
    /// observation width, TD3 and its delay, batch size, Adam's β and ε, the cloning
    /// filters, device, threads, update and Adam step counts).
    pub fn from_agents(agents: Vec<DdpgAgent>) -> Result<Self, DdpgError> {
        let Some(first) = agents.first() else {
            return Err(DdpgError::PopulationSize {
                what: "agents",
                got: 0,
                expected: 1,
            });
        };
        if let Some(e) = agents
            .iter()
            .enumerate()
            .skip(1)
            .find_map(|(i, a)| mismatch(first, a, i))
        {
            return Err(e);
        }
        let critics = if first.twin.is_some() { 2 } else { 1 };
        let device = first.device;
        let hyper = Hyper::of(&agents, critics, device).at(STACKING)?;
        let twins = |f: fn(&TwinCritic) -> &Tensor| -> Vec<&Tensor> {
            agents
                .iter()
                .filter_map(|a| a.twin.as_ref().map(f))
                .collect()
        };
        let critic_rows = |f: fn(&DdpgAgent) -> &Tensor, g: fn(&TwinCritic) -> &Tensor| {
            let mut rows: Vec<&Tensor> = agents.iter().map(f).collect();
            rows.extend(twins(g));
            stack(&rows).at(STACKING)
        };
        let actor_rows = |f: fn(&DdpgAgent) -> &Tensor| {
            stack(&agents.iter().map(f).collect::<Vec<_>>()).at(STACKING)
        };
        let actor = actor_rows(|a| &a.actor)?;
        let actor_target = actor_rows(|a| &a.actor_target)?;
        let actor_m = actor_rows(|a| &a.actor_adam.m)?;
        let actor_v = actor_rows(|a| &a.actor_adam.v)?;
        let critic = critic_rows(|a| &a.critic, |t| &t.critic)?;
        let critic_target = critic_rows(|a| &a.critic_target, |t| &t.target)?;
        let critic_m = critic_rows(|a| &a.critic_adam.m, |t| &t.adam.m)?;
        let critic_v = critic_rows(|a| &a.critic_adam.v, |t| &t.adam.v)?;
        let actor_leaves = crate::stacked::leaves(&first.actor_layout, &actor).at(STACKING)?;
        let critic_leaves = crate::stacked::leaves(&first.critic_layout, &critic).at(STACKING)?;
        let (actor_step, critic_step, updates) =
            (first.actor_adam.step, first.critic_adam.step, first.updates);
        let (obs_dim, action_dim) = (first.obs_dim, first.action_dim());
        let (actor_layout, critic_layout) =
            (first.actor_layout.clone(), first.critic_layout.clone());
        let members = agents
            .into_iter()
            .map(|a| Member {
                action_low: a.action_low,
                action_high: a.action_high,
                replay: a.replay,
                exploration: a.exploration,
                target_rng: a.target_rng,
                last_actor_loss: a.last_actor_loss,
                device_note: a.device_note,
                config: a.config,
            })
            .collect();
        Ok(Self {
            members,
            obs_dim,
            action_dim,
            device,
            critics,
            actor_leaves,
            critic_leaves,
            actor_layout,
            critic_layout,
            actor,
            critic,
            actor_target,
            critic_target,
            actor_adam: Adam {
                m: actor_m,
                v: actor_v,
                step: actor_step,
            },
            critic_adam: Adam {
                m: critic_m,
                v: critic_v,
                step: critic_step,
            },
            hyper,
            updates,
            batches: Vec::new(),
        })
    }

    /// Member `i` as a single [`DdpgAgent`]: its configuration, networks, targets, Adam
    /// moments and steps, replay buffer, exploration and target-noise generators and
    /// counters, copied. The agent saves the checkpoints that the single-agent loading
    /// code reads ([`DdpgAgent::save_checkpoint`]), acts as the member does and, trained
    /// on, makes the updates the member would make.
    ///
    /// # Errors
    /// An index past the end; what [`DdpgAgent::new`] refuses in the member's
    /// configuration (it was accepted once, so only a changed libtorch would).
    pub fn member_agent(&self, i: usize) -> Result<DdpgAgent, DdpgError> {
        let m = self.member(i)?;
        let space = helmsman_env::BoxSpace {
            low: m.action_low.clone(),
            high: m.action_high.clone(),
        };
        let mut a = DdpgAgent::new(m.config.clone(), self.obs_dim, &space)?;
        let dev = a.device;
        let arow = |t: &Tensor, r: usize| self.actor_row(t, r as i64);
        let crow = |t: &Tensor, r: usize| self.critic_row(t, r as i64);
        let step = "exporting a member as an agent";
        let flat = |v: Vec<f32>| {
            Tensor::f_from_slice(&v)
                .and_then(|t| t.f_to_device(dev))
                .at(step)
        };
        let param = |v: Vec<f32>| param_tensor(&v, dev).at(step);
        a.actor = param(arow(&self.actor, i)?)?;
        a.actor_target = flat(arow(&self.actor_target, i)?)?;
        a.critic = param(crow(&self.critic, i)?)?;
        a.critic_target = flat(crow(&self.critic_target, i)?)?;
        a.actor_adam = Adam {
            m: flat(arow(&self.actor_adam.m, i)?)?,
            v: flat(arow(&self.actor_adam.v, i)?)?,
            step: self.actor_adam.step,
        };
        a.critic_adam = Adam {
            m: flat(crow(&self.critic_adam.m, i)?)?,
            v: flat(crow(&self.critic_adam.v, i)?)?,
            step: self.critic_adam.step,
        };
        let twin_row = self.len() + i;
        if let Some(tw) = a.twin.as_mut() {
            tw.critic = param(crow(&self.critic, twin_row)?)?;
            tw.target = flat(crow(&self.critic_target, twin_row)?)?;
            tw.adam = Adam {
                m: flat(crow(&self.critic_adam.m, twin_row)?)?,
                v: flat(crow(&self.critic_adam.v, twin_row)?)?,
                step: self.critic_adam.step,
            };
        }
        a.replay = m.replay.clone();
        a.exploration = m.exploration.clone();
        a.target_rng = m.target_rng.clone();
        a.last_actor_loss = m.last_actor_loss;
        a.updates = self.updates;
        Ok(a)
    }
}
