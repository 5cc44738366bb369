//! One update of every member of a population, on stacked networks.

use helmsman_rl::{Batch, UpdateStats};
use tch::{Device, Kind, Tensor};

use super::Population;
use crate::DdpgError;
use crate::adam::RowAdamParams;
use crate::agent::{target_noise, to_vec};
use crate::rows::Rows;
use crate::stacked::{self, repeat_rows};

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
) -> Tensor {
    let n = batches[0].size;
    let mut v = Vec::with_capacity(batches.len() * n * cols);
    for b in batches {
        v.extend_from_slice(f(b));
    }
    Tensor::from_slice(&v)
        .to_device(dev)
        .view([batches.len() as i64, n as i64, cols as i64])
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

    fn stack_batches(&self, batches: &[Batch]) -> Stacked {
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
        Stacked {
            x: stack_field(batches, |b| &b.obs, od, dev),
            u: stack_field(batches, |b| &b.actions, ad, dev),
            r: stack_field(batches, |b| &b.rewards, 1, dev),
            x2: stack_field(batches, |b| &b.next_obs, od, dev),
            term: stack_field(batches, |b| &b.terminated, 1, dev),
            demo: Tensor::from_slice(&flat).to_device(dev).view([
                batches.len() as i64,
                n as i64,
                1,
            ]),
            demos,
        }
    }

    /// Each member's clipped target-policy noise from its own generator, `[P, n, ad]`;
    /// `None` when no member draws any (TD3 off or zero noise everywhere).
    fn target_noise(&mut self, n: usize) -> Option<Tensor> {
        let (ad, dev) = (self.action_dim, self.device);
        let mut any = false;
        let rows: Vec<Tensor> = self
            .members
            .iter_mut()
            .map(
                |m| match target_noise(m.config.td3.as_ref(), &mut m.target_rng, n, ad, dev) {
                    Some(t) => {
                        any = true;
                        t
                    }
                    None => Tensor::zeros([n as i64, ad as i64], (Kind::Float, dev)),
                },
            )
            .collect();
        any.then(|| Tensor::stack(&rows, 0))
    }

    /// `y = r + γ·(1 − terminated)·min_c Q'_c(x', clip(π'(x') + ε))`, `[P, n, 1]`.
    fn targets(&self, s: &Stacked, eps: Option<&Tensor>) -> Tensor {
        tch::no_grad(|| {
            let actor = stacked::views(&self.actor_layout, &self.actor_target);
            let mut u2 = stacked::actor(&actor, &s.x2);
            if let Some(e) = eps {
                u2 = (u2 + e).clamp(-1.0, 1.0);
            }
            let c = self.critics as i64;
            let q2 = stacked::critic(
                &stacked::views(&self.critic_layout, &self.critic_target),
                &repeat_rows(&s.x2, c),
                &repeat_rows(&u2, c),
            );
            let p = self.len() as i64;
            let mut q2c = q2.narrow(0, 0, p);
            if c == 2 {
                q2c = q2c.minimum(&q2.narrow(0, p, p));
            }
            let not_done = s.term.neg() + 1.0;
            &s.r + self.hyper.gamma.mul(&(q2c * not_done))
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
        let s = self.stack_batches(batches);
        let eps = self.target_noise(batches[0].size);
        let y = self.targets(&s, eps.as_ref());
        let (p, c) = (self.len() as i64, self.critics as i64);
        let q = stacked::critic(
            &self.critic_leaves,
            &repeat_rows(&s.x, c),
            &repeat_rows(&s.u, c),
        );
        // [C·P]: the loss of every critic of every member
        let losses = (&q - repeat_rows(&y, c))
            .square()
            .mean_dim(ROW_DIMS, false, Kind::Float);
        let mean_q = tch::no_grad(|| q.narrow(0, 0, p).mean_dim(ROW_DIMS, false, Kind::Float));
        let stats = to_vec(&Tensor::cat(&[losses.detach(), mean_q], 0));
        let (cl, mq) = stats.split_at(losses.size()[0] as usize);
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
        let gc = stacked::block_grads(&losses.sum(Kind::Float), &self.critic_leaves);
        let (b1, b2, e) = self.adam_shared();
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
        );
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

    fn adam_shared(&self) -> (f64, f64, f64) {
        let c = &self.members[0].config;
        (c.adam_beta1, c.adam_beta2, c.adam_eps)
    }

    /// The actor step of every member and the soft target updates.
    fn actor_step(&mut self, s: &Stacked) -> Result<(), DdpgError> {
        let (p, ad) = (self.len() as i64, self.action_dim);
        let dev = self.device;
        let z = stacked::actor_preactivation(&self.actor_leaves, &s.x);
        let pi = z.tanh();
        let critic1 = stacked::narrow_rows(&self.critic_leaves, 0, p);
        let q_pi = stacked::critic(&critic1, &s.x, &pi);
        // [P]: the actor loss of every member
        let mut loss = q_pi.mean_dim(ROW_DIMS, false, Kind::Float).neg();
        let coef = self.bc_coefficients();
        if coef.iter().any(|&b| b > 0.0) {
            let scale = tch::no_grad(|| q_pi.abs().mean_dim(ROW_DIMS, false, Kind::Float));
            let mut sq = (&pi - &s.u).square();
            if self.members[0].config.bc_q_filter {
                let keep = tch::no_grad(|| {
                    stacked::critic(&critic1, &s.x, &s.u)
                        .gt_tensor(&q_pi)
                        .to_kind(Kind::Float)
                });
                sq *= keep;
            }
            let (term, coef) = if self.members[0].config.bc_demonstrations_only {
                let per = (sq * &s.demo).sum_dim_intlist(ROW_DIMS, false, Kind::Float);
                // a member without demonstration rows adds no cloning
                let coef: Vec<f64> = coef
                    .iter()
                    .zip(&s.demos)
                    .map(|(&b, &d)| if d > 0 { b / (d * ad) as f64 } else { 0.0 })
                    .collect();
                (per, coef)
            } else {
                (sq.mean_dim(ROW_DIMS, false, Kind::Float), coef)
            };
            let coef = Rows::new(coef, dev);
            loss += coef.mul(&(term * scale));
        }
        if !self.hyper.preactivation_l2.is_zero() {
            let pen = z.square().mean_dim(ROW_DIMS, false, Kind::Float);
            loss += self.hyper.preactivation_l2.mul(&pen);
        }
        let al = to_vec(&loss);
        if let Some((i, &value)) = al.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DdpgError::Diverged {
                what: "actor loss",
                value: f64::from(value),
            }
            .in_member(i));
        }
        let ga = stacked::block_grads(&loss.sum(Kind::Float), &self.actor_leaves);
        let (b1, b2, e) = self.adam_shared();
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
        );
        for (m, &l) in self.members.iter_mut().zip(&al) {
            m.last_actor_loss = f64::from(l);
        }
        tch::no_grad(|| {
            self.hyper
                .tau_critic
                .lerp_(&mut self.critic_target, &self.critic);
            self.hyper.tau.lerp_(&mut self.actor_target, &self.actor);
        });
        Ok(())
    }
}
