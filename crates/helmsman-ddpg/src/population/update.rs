//! One update of every member of a population, on stacked networks.

use helmsman_rl::{Batch, UpdateStats};
use tch::{Device, Kind, TchError, Tensor};

use super::Population;
use crate::adam::RowAdamParams;
use crate::agent::{ACTOR, CRITIC, MINIBATCH, TARGETS, target_noise, try_to_vec};
use crate::rows::Rows;
use crate::stacked::{self, repeat_rows};
use crate::{DdpgError, TorchStep};

/// The dimensions of one member's minibatch in a `[rows, n, width]` tensor.
const ROW_DIMS: &[i64] = &[1, 2];

/// The members' minibatches as `[P, n, width]` tensors.
struct Stacked {
    x: Tensor,
    u: Tensor,
    r: Tensor,
    x2: Tensor,
    term: Tensor,
    /// `[P, n, 1]`, 1 on demonstration rows (zeros where a batch has no such column).
    demo: Tensor,
    /// Demonstration rows per member.
    demos: Vec<usize>,
}

fn stack_field(
    batches: &[Batch],
    f: impl Fn(&Batch) -> &[f32],
    cols: usize,
    dev: Device,
) -> Result<Tensor, TchError> {
    let n = batches[0].size;
    let mut v = Vec::with_capacity(batches.len() * n * cols);
    for b in batches {
        v.extend_from_slice(f(b));
    }
    Tensor::f_from_slice(&v)?.f_to_device(dev)?.f_view([
        batches.len() as i64,
        n as i64,
        cols as i64,
    ])
}

impl Population {
    fn check_batches(&self, batches: &[Batch]) -> Result<(), DdpgError> {
        if batches.len() != self.len() {
            return Err(DdpgError::PopulationSize {
                what: "batches",
                got: batches.len(),
                expected: self.len(),
            });
        }
        let n = batches[0].size;
        for (i, b) in batches.iter().enumerate() {
            let ok = b.obs_dim == self.obs_dim
                && b.action_dim == self.action_dim
                && b.size == n
                && n > 0
                && b.obs.len() == n * b.obs_dim
                && b.next_obs.len() == n * b.obs_dim
                && b.actions.len() == n * b.action_dim
                && b.rewards.len() == n
                && b.terminated.len() == n
                && (b.demonstration.is_empty() || b.demonstration.len() == n);
            if !ok {
                return Err(DdpgError::BatchShape {
                    member: i,
                    rows: n.max(1),
                    obs_dim: self.obs_dim,
                    action_dim: self.action_dim,
                    got_rows: b.size,
                    got_obs_dim: b.obs_dim,
                    got_action_dim: b.action_dim,
                });
            }
        }
        Ok(())
    }

    fn stack_batches(&self, batches: &[Batch]) -> Result<Stacked, TchError> {
        let (od, ad, dev) = (self.obs_dim, self.action_dim, self.device);
        let n = batches[0].size;
        let zeros = vec![0.0f32; n];
        let demo_of = |b: &Batch| -> Vec<f32> {
            if b.demonstration.is_empty() {
                zeros.clone()
            } else {
                b.demonstration.clone()
            }
        };
        let demo_rows: Vec<Vec<f32>> = batches.iter().map(demo_of).collect();
        let demos = demo_rows
            .iter()
            .map(|d| d.iter().filter(|&&v| v > 0.5).count())
            .collect();
        let flat: Vec<f32> = demo_rows.concat();
        Ok(Stacked {
            x: stack_field(batches, |b| &b.obs, od, dev)?,
            u: stack_field(batches, |b| &b.actions, ad, dev)?,
            r: stack_field(batches, |b| &b.rewards, 1, dev)?,
            x2: stack_field(batches, |b| &b.next_obs, od, dev)?,
            term: stack_field(batches, |b| &b.terminated, 1, dev)?,
            demo: Tensor::f_from_slice(&flat)?.f_to_device(dev)?.f_view([
                batches.len() as i64,
                n as i64,
                1,
            ])?,
            demos,
        })
    }

    /// Each member's clipped target-policy noise from its own generator, `[P, n, ad]`;
    /// `None` when no member draws any (TD3 off or zero noise everywhere).
    fn target_noise(&mut self, n: usize) -> Result<Option<Tensor>, TchError> {
        let (ad, dev) = (self.action_dim, self.device);
        let mut any = false;
        let rows: Vec<Tensor> = self
            .members
            .iter_mut()
            .map(
                |m| match target_noise(m.config.td3.as_ref(), &mut m.target_rng, n, ad, dev)? {
                    Some(t) => {
                        any = true;
                        Ok(t)
                    }
                    None => Tensor::f_zeros([n as i64, ad as i64], (Kind::Float, dev)),
                },
            )
            .collect::<Result<_, TchError>>()?;
        if any {
            Tensor::f_stack(&rows, 0).map(Some)
        } else {
            Ok(None)
        }
    }

    /// `y = r + γ·(1 − terminated)·min_c Q'_c(x', clip(π'(x') + ε))`, `[P, n, 1]`.
    fn targets(&self, s: &Stacked, eps: Option<&Tensor>) -> Result<Tensor, TchError> {
        tch::no_grad(|| {
            let actor = stacked::views(&self.actor_layout, &self.actor_target)?;
            let mut u2 = stacked::actor(&actor, &s.x2)?;
            if let Some(e) = eps {
                u2 = u2.f_add(e)?.f_clamp(-1.0, 1.0)?;
            }
            let c = self.critics as i64;
            let q2 = stacked::critic(
                &stacked::views(&self.critic_layout, &self.critic_target)?,
                &repeat_rows(&s.x2, c)?,
                &repeat_rows(&u2, c)?,
            )?;
            let p = self.len() as i64;
            let mut q2c = q2.f_narrow(0, 0, p)?;
            if c == 2 {
                q2c = q2c.f_minimum(&q2.f_narrow(0, p, p)?)?;
            }
            let not_done = s.term.f_neg()?.f_add_scalar(1.0)?;
            s.r.f_add(&self.hyper.gamma.mul(&q2c.f_mul(&not_done)?)?)
        })
    }

    /// The behaviour-cloning coefficient `β·max(p, floor)` of every member (0 without a
    /// guide), as the single agent computes it.
    fn bc_coefficients(&self) -> Vec<f64> {
        self.members
            .iter()
            .map(|m| {
                let c = &m.config;
                match c.guide {
                    Some(_) => c.bc_weight * m.exploration.guide_probability().max(c.bc_floor),
                    None => 0.0,
                }
            })
            .collect()
    }

    /// One update of every member on explicit minibatches, one per member (normalised
    /// actions, as stored, all of one size): member `i` makes the update
    /// [`crate::DdpgAgent::update_on`] of a single agent with its configuration makes on
    /// `batches[i]`, all members in one pass of the stacked networks. Returns the
    /// members' statistics in member order.
    ///
    /// # Errors
    /// [`DdpgError::PopulationSize`] for a wrong number of batches,
    /// [`DdpgError::BatchShape`] for batches that do not fit, and [`DdpgError::Member`] with
    /// [`DdpgError::Diverged`] for the first member whose loss is not finite (parameters
    /// are then unchanged if a critic loss was the non-finite one).
    pub fn update_on(&mut self, batches: &[Batch]) -> Result<Vec<UpdateStats>, DdpgError> {
        self.check_batches(batches)?;
        let s = self.stack_batches(batches).at(MINIBATCH)?;
        let eps = self.target_noise(batches[0].size).at(MINIBATCH)?;
        let y = self.targets(&s, eps.as_ref()).at(TARGETS)?;
        let (losses, stats) = self.critic_losses(&s, &y).at(CRITIC)?;
        let (cl, mq) = stats.split_at(stats.len() - self.len());
        let critic_loss: Vec<f64> = (0..self.len())
            .map(|i| {
                let l: Vec<f64> = (0..self.critics)
                    .map(|k| f64::from(cl[k * self.len() + i]))
                    .collect();
                if l.len() == 2 {
                    0.5 * (l[0] + l[1])
                } else {
                    l[0]
                }
            })
            .collect();
        if let Some((i, &value)) = critic_loss.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DdpgError::Diverged {
                what: "critic loss",
                value,
            }
            .in_member(i));
        }
        let (b1, b2, e) = self.adam_shared();
        (|| {
            let gc = stacked::block_grads(&losses.f_sum(Kind::Float)?, &self.critic_leaves)?;
            self.critic_adam.step_blocks(
                &mut self.critic,
                &self.critic_layout,
                &gc,
                &RowAdamParams {
                    lr: &self.hyper.critic_lr,
                    weight_decay: &self.hyper.critic_wd,
                    beta1: b1,
                    beta2: b2,
                    eps: e,
                },
            )
        })()
        .at(CRITIC)?;
        let delay = self.members[0]
            .config
            .td3
            .as_ref()
            .map_or(1, |t| u64::from(t.policy_delay));
        if self.updates % delay == 0 {
            self.actor_step(&s)?;
        }
        self.updates += 1;
        Ok((0..self.len())
            .map(|i| UpdateStats {
                critic_loss: critic_loss[i],
                actor_loss: self.members[i].last_actor_loss,
                mean_q: f64::from(mq[i]),
            })
            .collect())
    }

    /// The loss of every critic of every member (`[C·P]`, with gradients) and, read back,
    /// those losses followed by every member's mean `Q(x, u)`.
    fn critic_losses(&self, s: &Stacked, y: &Tensor) -> Result<(Tensor, Vec<f32>), TchError> {
        let (p, c) = (self.len() as i64, self.critics as i64);
        let q = stacked::critic(
            &self.critic_leaves,
            &repeat_rows(&s.x, c)?,
            &repeat_rows(&s.u, c)?,
        )?;
        // [C·P]: the loss of every critic of every member
        let losses =
            q.f_sub(&repeat_rows(y, c)?)?
                .f_square()?
                .f_mean_dim(ROW_DIMS, false, Kind::Float)?;
        let mean_q = tch::no_grad(|| {
            q.f_narrow(0, 0, p)?
                .f_mean_dim(ROW_DIMS, false, Kind::Float)
        })?;
        let stats = try_to_vec(&Tensor::f_cat(&[losses.f_detach()?, mean_q], 0)?)?;
        Ok((losses, stats))
    }

    fn adam_shared(&self) -> (f64, f64, f64) {
        let c = &self.members[0].config;
        (c.adam_beta1, c.adam_beta2, c.adam_eps)
    }

    /// The actor step of every member and the soft target updates.
    fn actor_step(&mut self, s: &Stacked) -> Result<(), DdpgError> {
        let loss = self.actor_losses(s).at(ACTOR)?;
        let al = try_to_vec(&loss).at(ACTOR)?;
        if let Some((i, &value)) = al.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DdpgError::Diverged {
                what: "actor loss",
                value: f64::from(value),
            }
            .in_member(i));
        }
        let (b1, b2, e) = self.adam_shared();
        (|| {
            let ga = stacked::block_grads(&loss.f_sum(Kind::Float)?, &self.actor_leaves)?;
            self.actor_adam.step_blocks(
                &mut self.actor,
                &self.actor_layout,
                &ga,
                &RowAdamParams {
                    lr: &self.hyper.actor_lr,
                    weight_decay: &self.hyper.actor_wd,
                    beta1: b1,
                    beta2: b2,
                    eps: e,
                },
            )
        })()
        .at(ACTOR)?;
        for (m, &l) in self.members.iter_mut().zip(&al) {
            m.last_actor_loss = f64::from(l);
        }
        tch::no_grad(|| {
            self.hyper
                .tau_critic
                .lerp_(&mut self.critic_target, &self.critic)?;
            self.hyper.tau.lerp_(&mut self.actor_target, &self.actor)
        })
        .at("the soft target update")
    }

    /// `[P]`: the actor loss of every member (see [`crate::DdpgAgent::update_on`]).
    fn actor_losses(&self, s: &Stacked) -> Result<Tensor, TchError> {
        let (p, ad) = (self.len() as i64, self.action_dim);
        let dev = self.device;
        let z = stacked::actor_preactivation(&self.actor_leaves, &s.x)?;
        let pi = z.f_tanh()?;
        let critic1 = stacked::narrow_rows(&self.critic_leaves, 0, p)?;
        let q_pi = stacked::critic(&critic1, &s.x, &pi)?;
        // [P]: the actor loss of every member
        let mut loss = q_pi.f_mean_dim(ROW_DIMS, false, Kind::Float)?.f_neg()?;
        let coef = self.bc_coefficients();
        if coef.iter().any(|&b| b > 0.0) {
            let scale = tch::no_grad(|| q_pi.f_abs()?.f_mean_dim(ROW_DIMS, false, Kind::Float))?;
            let mut sq = pi.f_sub(&s.u)?.f_square()?;
            if self.members[0].config.bc_q_filter {
                let keep = tch::no_grad(|| {
                    stacked::critic(&critic1, &s.x, &s.u)?
                        .f_gt_tensor(&q_pi)?
                        .f_to_kind(Kind::Float)
                })?;
                let _ = sq.f_mul_(&keep)?;
            }
            let (term, coef) = if self.members[0].config.bc_demonstrations_only {
                let per = sq
                    .f_mul(&s.demo)?
                    .f_sum_dim_intlist(ROW_DIMS, false, Kind::Float)?;
                // a member without demonstration rows adds no cloning
                let coef: Vec<f64> = coef
                    .iter()
                    .zip(&s.demos)
                    .map(|(&b, &d)| if d > 0 { b / (d * ad) as f64 } else { 0.0 })
                    .collect();
                (per, coef)
            } else {
                (sq.f_mean_dim(ROW_DIMS, false, Kind::Float)?, coef)
            };
            let coef = Rows::new(coef, dev)?;
            let _ = loss.f_add_(&coef.mul(&term.f_mul(&scale)?)?)?;
        }
        if !self.hyper.preactivation_l2.is_zero() {
            let pen = z.f_square()?.f_mean_dim(ROW_DIMS, false, Kind::Float)?;
            let _ = loss.f_add_(&self.hyper.preactivation_l2.mul(&pen)?)?;
        }
        Ok(loss)
    }
}
