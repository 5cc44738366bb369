//! The DDPG agent: networks, targets, owned Adam state, replay and exploration.

use helmsman_env::{BoxSpace, Policy};
use helmsman_rl::rng::seeded_rng;
use helmsman_rl::{Batch, Exploration, ReplayBuffer, RlError, UpdateStats};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tch::{Device, Kind, TchError, Tensor};

use crate::adam::{Adam, AdamParams};
use crate::config::{DdpgConfig, DeviceRequest, Td3Config};
use crate::net::{Layout, NetKind, param_tensor, soft_update};
use crate::{DdpgError, TorchStep};

mod rl_agent;

const INIT_SALT: u64 = 0x494e_4954;
pub(crate) const TARGET_NOISE_SALT: u64 = 0x5444_3353;

/// The second critic of TD3, with its target and Adam state.
#[derive(Debug)]
pub(crate) struct TwinCritic {
    pub(crate) critic: Tensor,
    pub(crate) target: Tensor,
    pub(crate) adam: Adam,
}

/// Resolves a [`DeviceRequest`]: the device to use and, on fallback, why.
#[must_use]
pub fn resolve_device(request: DeviceRequest) -> (Device, Option<String>) {
    match request {
        DeviceRequest::Cpu => (Device::Cpu, None),
        DeviceRequest::Cuda => {
            if tch::Cuda::is_available() {
                (Device::Cuda(0), None)
            } else {
                (
                    Device::Cpu,
                    Some("CUDA was requested but libtorch reports no usable CUDA device; running on the CPU".to_string()),
                )
            }
        }
    }
}

/// A DDPG learner (Lillicrap et al.; thesis Algorithm 3) for `obs_dim` observations and a
/// box of actions; with [`DdpgConfig::td3`] set, the TD3 variant (two critics, the smaller
/// of their target values, smoothed target actions, delayed actor updates).
///
/// Internally the actor outputs and the critic consumes actions normalised to [−1, 1]
/// (`u_norm = (u − mid)/half_width` per component); [`DdpgAgent::act`] and the
/// [`Agent`](helmsman_rl::Agent) methods speak physical units. Stored actions are clipped to the bounds.
#[derive(Debug)]
pub struct DdpgAgent {
    pub(crate) config: DdpgConfig,
    pub(crate) obs_dim: usize,
    pub(crate) action_low: Vec<f64>,
    pub(crate) action_high: Vec<f64>,
    pub(crate) device: Device,
    pub(crate) device_note: Option<String>,
    pub(crate) actor_layout: Layout,
    pub(crate) critic_layout: Layout,
    pub(crate) actor: Tensor,
    pub(crate) critic: Tensor,
    pub(crate) actor_target: Tensor,
    pub(crate) critic_target: Tensor,
    pub(crate) actor_adam: Adam,
    pub(crate) critic_adam: Adam,
    pub(crate) replay: ReplayBuffer,
    pub(crate) exploration: Exploration,
    pub(crate) updates: u64,
    pub(crate) batch: Batch,
    pub(crate) twin: Option<TwinCritic>,
    pub(crate) target_rng: ChaCha8Rng,
    pub(crate) last_actor_loss: f64,
}

impl DdpgAgent {
    /// Builds a freshly initialised agent.
    ///
    /// Sets libtorch's process-wide intra-op thread count to `config.threads`.
    ///
    /// # Errors
    /// The configuration's errors (see [`DdpgConfig::validate`]);
    /// [`DdpgError::OutOfRange`] for zero `obs_dim`; [`DdpgError::ActionBoundsLength`] or
    /// [`DdpgError::ActionBound`] for action bounds that are not finite with `low < high`;
    /// [`DdpgError::Memory`] for an agent above the memory limit
    /// ([`DdpgConfig::check_memory`]); [`DdpgError::Torch`] naming the network whose
    /// allocation libtorch could not make.
    pub fn new(
        config: DdpgConfig,
        obs_dim: usize,
        action_space: &BoxSpace,
    ) -> Result<Self, DdpgError> {
        config.validate()?;
        check_dims(obs_dim, action_space)?;
        let (low, high) = (action_space.low.clone(), action_space.high.clone());
        let action_dim = low.len();
        // Estimated and refused above the memory limit before anything is allocated.
        config.check_memory(obs_dim, action_dim, 1)?;
        tch::set_num_threads(config.threads as i32);
        let (device, device_note) = resolve_device(config.device);
        let actor_layout = Layout::new(
            NetKind::Actor,
            obs_dim,
            action_dim,
            config.actor_hidden,
            config.final_layer_init,
        );
        let critic_layout = Layout::new(
            NetKind::Critic,
            obs_dim,
            action_dim,
            config.critic_hidden,
            config.final_layer_init,
        );
        let mut rng = seeded_rng(config.seed, INIT_SALT);
        let a0 = actor_layout.init(&mut rng);
        let c0 = critic_layout.init(&mut rng);
        // Drawn after the first critic, so that plain DDPG initialises as before.
        let twin = match config.td3 {
            Some(_) => {
                let c1 = critic_layout.init(&mut rng);
                let step = "building the second critic";
                let critic = param_tensor(&c1, device).at(step)?;
                Some(TwinCritic {
                    adam: Adam::new(&critic).at(step)?,
                    target: target_tensor(&c1, device).at(step)?,
                    critic,
                })
            }
            None => None,
        };
        let target_rng = seeded_rng(config.seed, TARGET_NOISE_SALT);
        let actor = param_tensor(&a0, device).at("building the actor")?;
        let critic = param_tensor(&c0, device).at("building the critic")?;
        let actor_target = target_tensor(&a0, device).at("building the target networks")?;
        let critic_target = target_tensor(&c0, device).at("building the target networks")?;
        let actor_adam = Adam::new(&actor).at("building the optimiser state")?;
        let critic_adam = Adam::new(&critic).at("building the optimiser state")?;
        let replay = ReplayBuffer::new(config.replay_capacity, obs_dim, action_dim, config.seed)?;
        let exploration = Exploration::new(
            config.noise.clone(),
            config.guide.clone(),
            action_dim,
            config.seed,
        )?;
        Ok(Self {
            actor_adam,
            critic_adam,
            config,
            obs_dim,
            action_low: low,
            action_high: high,
            device,
            device_note,
            actor_layout,
            critic_layout,
            actor,
            critic,
            actor_target,
            critic_target,
            replay,
            exploration,
            updates: 0,
            batch: Batch::default(),
            twin,
            target_rng,
            last_actor_loss: 0.0,
        })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &DdpgConfig {
        &self.config
    }
    /// Observation width.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action width.
    #[must_use]
    pub fn action_dim(&self) -> usize {
        self.action_low.len()
    }
    /// The action box.
    #[must_use]
    pub fn action_space(&self) -> BoxSpace {
        BoxSpace {
            low: self.action_low.clone(),
            high: self.action_high.clone(),
        }
    }
    /// The device in use.
    #[must_use]
    pub fn device(&self) -> Device {
        self.device
    }
    /// Why the requested device was not used (CUDA requested but unavailable), if so.
    #[must_use]
    pub fn device_note(&self) -> Option<&str> {
        self.device_note.as_deref()
    }
    /// Updates performed.
    #[must_use]
    pub fn updates(&self) -> u64 {
        self.updates
    }
    /// The replay buffer.
    #[must_use]
    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }
    /// The exploration state (noise, guide schedule, counters).
    #[must_use]
    pub fn exploration(&self) -> &Exploration {
        &self.exploration
    }
    /// Actor and critic layouts.
    #[must_use]
    pub fn layouts(&self) -> (&Layout, &Layout) {
        (&self.actor_layout, &self.critic_layout)
    }

    /// Copies of the flat parameter vectors `(actor, critic, actor_target, critic_target)`.
    #[must_use]
    pub fn parameters(&self) -> [Vec<f32>; 4] {
        [
            &self.actor,
            &self.critic,
            &self.actor_target,
            &self.critic_target,
        ]
        .map(to_vec)
    }

    /// TD3 only: copies of the second critic and its target, `(critic2, critic2_target)`.
    #[must_use]
    pub fn twin_parameters(&self) -> Option<[Vec<f32>; 2]> {
        self.twin
            .as_ref()
            .map(|t| [to_vec(&t.critic), to_vec(&t.target)])
    }

    fn check_obs(&self, obs: &[f64]) -> Result<(), DdpgError> {
        check_obs(obs, self.obs_dim)
    }

    fn to_norm(&self, u: &[f64]) -> Vec<f64> {
        to_norm(u, &self.action_low, &self.action_high)
    }
    fn denorm(&self, a: &[f64]) -> Vec<f64> {
        denorm(a, &self.action_low, &self.action_high)
    }

    /// The normalised deterministic action π(x) ∈ [−1, 1]ᵐ.
    fn actor_norm(&self, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        actor_norm(&self.actor_layout, &self.actor, self.device, obs)
    }

    /// The critic's value Q(x, u) of physical action `u` (diagnostics, tests).
    ///
    /// # Errors
    /// Wrong lengths or non-finite inputs.
    pub fn q_value(&self, obs: &[f64], action: &[f64]) -> Result<f64, DdpgError> {
        self.check_obs(obs)?;
        if action.len() != self.action_dim() {
            return Err(RlError::Dimension {
                what: "action",
                got: action.len(),
                expected: self.action_dim(),
            }
            .into());
        }
        let x: Vec<f32> = obs.iter().map(|&v| v as f32).collect();
        let u: Vec<f32> = self.to_norm(action).iter().map(|&v| v as f32).collect();
        let q = tch::no_grad(|| {
            let x = rows_tensor(&x, 1, self.obs_dim, self.device)?;
            let u = rows_tensor(&u, 1, self.action_dim(), self.device)?;
            self.critic_layout
                .critic(&self.critic, &x, &u)?
                .f_double_value(&[0, 0])
        });
        q.at("evaluating the critic")
    }

    /// The greedy action π(x) in physical units.
    ///
    /// # Errors
    /// Wrong observation length or non-finite values.
    pub fn act(&self, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        Ok(self.denorm(&self.actor_norm(obs)?))
    }

    /// `y = r + γ·(1 − terminated)·Q'(x', π'(x'))` from the target networks, without
    /// gradients. With TD3, `π'(x')` gets the clipped noise `eps` (then is clipped to the
    /// box) and `Q'` is the smaller of the two target critics.
    fn targets(
        &self,
        r: &Tensor,
        x2: &Tensor,
        term: &Tensor,
        eps: Option<&Tensor>,
    ) -> Result<Tensor, TchError> {
        tch::no_grad(|| {
            let mut u2 = self.actor_layout.actor(&self.actor_target, x2)?;
            if let Some(e) = eps {
                u2 = u2.f_add(e)?.f_clamp(-1.0, 1.0)?;
            }
            let mut q2 = self.critic_layout.critic(&self.critic_target, x2, &u2)?;
            if let Some(t) = &self.twin {
                q2 = q2.f_minimum(&self.critic_layout.critic(&t.target, x2, &u2)?)?;
            }
            let not_done = term.f_neg()?.f_add_scalar(1.0)?;
            r.f_add(&q2.f_mul(&not_done)?.f_mul_scalar(self.config.gamma)?)
        })
    }

    /// The critic targets `y` the next update on `batch` would regress to: terminated rows
    /// do not bootstrap, truncated ones do. With TD3 they include the target noise that
    /// update would draw (the generator is not advanced).
    ///
    /// # Errors
    /// A batch whose widths do not fit the agent.
    pub fn td_targets(&self, batch: &Batch) -> Result<Vec<f32>, DdpgError> {
        self.check_batch(batch)?;
        let (n, od) = (batch.size, self.obs_dim);
        let dev = self.device;
        let t = |v: &[f32], cols: usize| rows_tensor(v, n, cols, dev).at(MINIBATCH);
        let mut rng = self.target_rng.clone();
        let eps = target_noise(
            self.config.td3.as_ref(),
            &mut rng,
            batch.size,
            self.action_dim(),
            dev,
        )
        .at(MINIBATCH)?;
        let y = self
            .targets(
                &t(&batch.rewards, 1)?,
                &t(&batch.next_obs, od)?,
                &t(&batch.terminated, 1)?,
                eps.as_ref(),
            )
            .at(TARGETS)?;
        try_to_vec(&y).at(TARGETS)
    }

    fn check_batch(&self, batch: &Batch) -> Result<(), DdpgError> {
        let ok = batch.obs_dim == self.obs_dim
            && batch.action_dim == self.action_dim()
            && batch.size > 0
            && batch.obs.len() == batch.size * batch.obs_dim
            && batch.next_obs.len() == batch.size * batch.obs_dim
            && batch.actions.len() == batch.size * batch.action_dim
            && batch.rewards.len() == batch.size
            && batch.terminated.len() == batch.size
            && (batch.demonstration.is_empty() || batch.demonstration.len() == batch.size);
        if ok {
            Ok(())
        } else {
            Err(DdpgError::BatchMismatch {
                rows: batch.size,
                obs_dim: batch.obs_dim,
                action_dim: batch.action_dim,
                agent_obs_dim: self.obs_dim,
                agent_action_dim: self.action_dim(),
            })
        }
    }

    /// One DDPG update on an explicit minibatch (normalised actions, as stored):
    /// critic towards `y = r + γ·(1 − terminated)·Q'(x', π'(x'))`, actor along
    /// `∇θ [mean Q(x, π(x)) − λ·mean(z²) − β·p·mean|Q|·mean((π(x) − u)²)]` (`z` the
    /// pre-tanh output, λ = [`DdpgConfig::actor_preactivation_l2`], β =
    /// [`DdpgConfig::bc_weight`], `p` the current guide probability, at least
    /// [`DdpgConfig::bc_floor`]; with [`DdpgConfig::bc_q_filter`] only rows with
    /// `Q(x, u) > Q(x, π(x))` count in the last mean, and with
    /// [`DdpgConfig::bc_demonstrations_only`] it is the mean over the demonstration rows
    /// alone; a batch without the demonstration column has none), then soft target
    /// updates. With TD3 both
    /// critics regress to the clipped double-Q target, and the actor (with the first
    /// critic) and all targets are updated only every `policy_delay`-th call; the reported
    /// actor loss is then that of the latest actor update.
    ///
    /// # Errors
    /// [`DdpgError::Diverged`] for a non-finite loss (parameters are then unchanged
    /// only if the critic loss was the non-finite one); [`DdpgError::Torch`] naming the
    /// step (the minibatch, the targets, the critic or actor update, the soft target
    /// update) whose libtorch call failed (an allocation, a shape).
    pub fn update_on(&mut self, batch: &Batch) -> Result<UpdateStats, DdpgError> {
        let (n, od, ad) = (batch.size, self.obs_dim, self.action_dim());
        self.check_batch(batch)?;
        let dev = self.device;
        let t = |v: &[f32], cols: usize| rows_tensor(v, n, cols, dev).at(MINIBATCH);
        let (x, u, r, x2, term) = (
            t(&batch.obs, od)?,
            t(&batch.actions, ad)?,
            t(&batch.rewards, 1)?,
            t(&batch.next_obs, od)?,
            t(&batch.terminated, 1)?,
        );
        let eps = target_noise(
            self.config.td3.as_ref(),
            &mut self.target_rng,
            batch.size,
            ad,
            dev,
        )
        .at(MINIBATCH)?;
        let y = self.targets(&r, &x2, &term, eps.as_ref()).at(TARGETS)?;
        let (critic_loss, twin_loss, cl, mean_q) = self.critic_losses(&x, &u, &y).at(CRITIC)?;
        if !cl.is_finite() {
            return Err(DdpgError::Diverged {
                what: "critic loss",
                value: cl,
            });
        }
        let c = &self.config;
        let cp = AdamParams {
            lr: c.critic_lr,
            beta1: c.adam_beta1,
            beta2: c.adam_beta2,
            eps: c.adam_eps,
            weight_decay: c.critic_weight_decay,
        };
        let ap = AdamParams {
            lr: c.actor_lr,
            weight_decay: 0.0,
            ..cp
        };
        (|| {
            let gc = Tensor::f_run_backward(&[&critic_loss], &[&self.critic], false, false)?;
            self.critic_adam.step(&mut self.critic, &gc[0], &cp)?;
            if let (Some(tw), Some(l)) = (self.twin.as_mut(), twin_loss) {
                let g = Tensor::f_run_backward(&[&l], &[&tw.critic], false, false)?;
                tw.adam.step(&mut tw.critic, &g[0], &cp)?;
            }
            Ok::<(), TchError>(())
        })()
        .at(CRITIC)?;

        let delay = self
            .config
            .td3
            .as_ref()
            .map_or(1, |t| u64::from(t.policy_delay));
        if self.updates % delay == 0 {
            let (actor_loss, al) = self.actor_loss(batch, &x, &u).at(ACTOR)?;
            if !al.is_finite() {
                return Err(DdpgError::Diverged {
                    what: "actor loss",
                    value: al,
                });
            }
            let ga =
                Tensor::f_run_backward(&[&actor_loss], &[&self.actor], false, false).at(ACTOR)?;
            self.actor_adam
                .step(&mut self.actor, &ga[0], &ap)
                .at(ACTOR)?;
            self.last_actor_loss = al;

            let tau = self.config.tau;
            (|| {
                soft_update(&mut self.critic_target, &self.critic, tau)?;
                if let Some(tw) = self.twin.as_mut() {
                    soft_update(&mut tw.target, &tw.critic, tau)?;
                }
                soft_update(&mut self.actor_target, &self.actor, tau)
            })()
            .at("the soft target update")?;
        }
        self.updates += 1;
        Ok(UpdateStats {
            critic_loss: cl,
            actor_loss: self.last_actor_loss,
            mean_q,
        })
    }

    /// The critic's loss on the minibatch (and the second critic's, with TD3), the
    /// reported critic loss (their mean) and the mean of `Q(x, u)`.
    #[allow(clippy::type_complexity)]
    fn critic_losses(
        &self,
        x: &Tensor,
        u: &Tensor,
        y: &Tensor,
    ) -> Result<(Tensor, Option<Tensor>, f64, f64), TchError> {
        let q = self.critic_layout.critic(&self.critic, x, u)?;
        let critic_loss = q.f_sub(y)?.f_square()?.f_mean(Kind::Float)?;
        let mut cl = critic_loss.f_double_value(&[])?;
        let twin_loss = match &self.twin {
            Some(tw) => {
                let q1 = self.critic_layout.critic(&tw.critic, x, u)?;
                Some(q1.f_sub(y)?.f_square()?.f_mean(Kind::Float)?)
            }
            None => None,
        };
        if let Some(l) = &twin_loss {
            cl = 0.5 * (cl + l.f_double_value(&[])?);
        }
        if !cl.is_finite() {
            return Ok((critic_loss, twin_loss, cl, f64::NAN));
        }
        let mean_q = tch::no_grad(|| q.f_mean(Kind::Float))?.f_double_value(&[])?;
        Ok((critic_loss, twin_loss, cl, mean_q))
    }

    /// The actor's loss on the minibatch (see [`DdpgAgent::update_on`]) and its value.
    fn actor_loss(&self, batch: &Batch, x: &Tensor, u: &Tensor) -> Result<(Tensor, f64), TchError> {
        let c = &self.config;
        let ad = self.action_dim();
        let z = self.actor_layout.actor_preactivation(&self.actor, x)?;
        let pi = z.f_tanh()?;
        let q_pi = self.critic_layout.critic(&self.critic, x, &pi)?;
        let mut actor_loss = q_pi.f_mean(Kind::Float)?.f_neg()?;
        // Off without a guide: there is nothing to clone.
        let bc = match c.guide {
            Some(_) => c.bc_weight * self.exploration.guide_probability().max(c.bc_floor),
            None => 0.0,
        };
        if bc > 0.0 {
            let scale = tch::no_grad(|| q_pi.f_abs()?.f_mean(Kind::Float))?.f_double_value(&[])?;
            let sq = pi.f_sub(u)?.f_square()?;
            let sq = if c.bc_q_filter {
                // rows whose stored action the critic prefers to the actor's
                let keep = tch::no_grad(|| {
                    self.critic_layout
                        .critic(&self.critic, x, u)?
                        .f_gt_tensor(&q_pi)?
                        .f_to_kind(Kind::Float)
                })?;
                sq.f_mul(&keep)?
            } else {
                sq
            };
            if c.bc_demonstrations_only {
                let demos = batch.demonstration.iter().filter(|&&d| d > 0.5).count();
                if demos > 0 {
                    let mask = rows_tensor(&batch.demonstration, batch.size, 1, self.device)?;
                    let per_demo = sq
                        .f_mul(&mask)?
                        .f_sum(Kind::Float)?
                        .f_div_scalar(demos as f64 * ad as f64)?;
                    let _ = actor_loss.f_add_(&per_demo.f_mul_scalar(bc * scale)?)?;
                }
            } else {
                let _ = actor_loss.f_add_(&sq.f_mean(Kind::Float)?.f_mul_scalar(bc * scale)?)?;
            }
        }
        if c.actor_preactivation_l2 > 0.0 {
            let pen = z
                .f_square()?
                .f_mean(Kind::Float)?
                .f_mul_scalar(c.actor_preactivation_l2)?;
            let _ = actor_loss.f_add_(&pen)?;
        }
        let al = actor_loss.f_double_value(&[])?;
        Ok((actor_loss, al))
    }

    /// The greedy policy, borrowed, for evaluation between training runs.
    #[must_use]
    pub fn as_policy(&self) -> BorrowedPolicy<'_> {
        BorrowedPolicy { agent: self }
    }

    /// Consumes the agent and returns its greedy policy for evaluation.
    #[must_use]
    pub fn into_policy(self) -> GreedyPolicy {
        GreedyPolicy { agent: self }
    }
}

/// Refuses a zero observation width and action bounds that are not finite with
/// `low < high`.
pub(crate) fn check_dims(obs_dim: usize, space: &BoxSpace) -> Result<(), DdpgError> {
    if obs_dim == 0 {
        return Err(DdpgError::OutOfRange {
            field: "observation dimension",
            value: 0.0,
            allowed: ">= 1",
        });
    }
    let (low, high) = (&space.low, &space.high);
    if low.is_empty() || low.len() != high.len() {
        return Err(DdpgError::ActionBoundsLength {
            low: low.len(),
            high: high.len(),
        });
    }
    for (i, (l, h)) in low.iter().zip(high).enumerate() {
        if !(l.is_finite() && h.is_finite() && l < h) {
            return Err(DdpgError::ActionBound {
                index: i,
                low: *l,
                high: *h,
            });
        }
    }
    Ok(())
}

/// The normalised deterministic action π(x) ∈ [−1, 1]ᵐ of actor parameters `actor`
/// (laid out by `layout`) on `device`.
fn actor_norm(
    layout: &Layout,
    actor: &Tensor,
    device: Device,
    obs: &[f64],
) -> Result<Vec<f64>, DdpgError> {
    check_obs(obs, layout.obs_dim)?;
    let x: Vec<f32> = obs.iter().map(|&v| v as f32).collect();
    let v = tch::no_grad(|| {
        let x = rows_tensor(&x, 1, layout.obs_dim, device)?;
        try_to_vec(&layout.actor(actor, &x)?)
    })
    .at(ACTING)?;
    if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(RlError::NonFinite {
            what: "actor output",
            index,
            value: f64::from(value),
        }
        .into());
    }
    Ok(v.into_iter().map(f64::from).collect())
}

/// A trained actor alone, for evaluation: the greedy policy of a [`DdpgAgent`] without
/// its critics, targets, optimiser state and replay buffer, loaded from a checkpoint by
/// [`ActorPolicy::load_checkpoint`]. Its actions are those of the agent's
/// [`DdpgAgent::act`], bit for bit (the same forward pass on the same parameters); as a
/// [`Policy`], a failure yields an all-NaN action as for [`GreedyPolicy`].
#[derive(Debug)]
pub struct ActorPolicy {
    pub(crate) action_low: Vec<f64>,
    pub(crate) action_high: Vec<f64>,
    pub(crate) device: Device,
    pub(crate) layout: Layout,
    pub(crate) actor: Tensor,
}

impl ActorPolicy {
    /// Observation width.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.layout.obs_dim
    }
    /// Action width.
    #[must_use]
    pub fn action_dim(&self) -> usize {
        self.action_low.len()
    }
    /// The device in use.
    #[must_use]
    pub fn device(&self) -> Device {
        self.device
    }
    /// A copy of the actor's flat parameter vector.
    #[must_use]
    pub fn parameters(&self) -> Vec<f32> {
        to_vec(&self.actor)
    }

    /// The greedy action π(x) in physical units.
    ///
    /// # Errors
    /// Wrong observation length or non-finite values.
    pub fn act(&self, obs: &[f64]) -> Result<Vec<f64>, DdpgError> {
        let a = actor_norm(&self.layout, &self.actor, self.device, obs)?;
        Ok(denorm(&a, &self.action_low, &self.action_high))
    }
}

impl<I> Policy<I> for ActorPolicy {
    fn act(&mut self, observation: &[f64], _info: &I) -> Vec<f64> {
        ActorPolicy::act(self, observation).unwrap_or_else(|_| vec![f64::NAN; self.action_dim()])
    }
}

/// Clipped Gaussian target-policy noise (TD3) for `n` rows of `ad` actions, drawn from
/// `rng`; `None` without TD3 or with zero noise.
pub(crate) fn target_noise(
    td3: Option<&Td3Config>,
    rng: &mut ChaCha8Rng,
    n: usize,
    ad: usize,
    device: Device,
) -> Result<Option<Tensor>, TchError> {
    let Some(t) = td3 else {
        return Ok(None);
    };
    if t.target_noise == 0.0 {
        return Ok(None);
    }
    let eps: Vec<f32> = (0..n * ad)
        .map(|_| {
            let z: f64 = StandardNormal.sample(rng);
            (z * t.target_noise).clamp(-t.target_noise_clip, t.target_noise_clip) as f32
        })
        .collect();
    rows_tensor(&eps, n, ad, device).map(Some)
}

/// Checks an observation's length and finiteness.
pub(crate) fn check_obs(obs: &[f64], obs_dim: usize) -> Result<(), DdpgError> {
    if obs.len() != obs_dim {
        return Err(RlError::Dimension {
            what: "observation",
            got: obs.len(),
            expected: obs_dim,
        }
        .into());
    }
    if let Some((index, &value)) = obs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(RlError::NonFinite {
            what: "observation",
            index,
            value,
        }
        .into());
    }
    Ok(())
}

/// Physical actions to normalised ones: `(u − mid)/half_width` per component.
pub(crate) fn to_norm(u: &[f64], low: &[f64], high: &[f64]) -> Vec<f64> {
    u.iter()
        .zip(low.iter().zip(high))
        .map(|(u, (l, h))| (u - 0.5 * (l + h)) / (0.5 * (h - l)))
        .collect()
}

/// Normalised actions to physical ones, clipped to the bounds.
pub(crate) fn denorm(a: &[f64], low: &[f64], high: &[f64]) -> Vec<f64> {
    a.iter()
        .zip(low.iter().zip(high))
        .map(|(a, (l, h))| (0.5 * (l + h) + 0.5 * (h - l) * a).clamp(*l, *h))
        .collect()
}

/// The values of `t`, flat, as `f32` on the CPU; empty if libtorch fails (for the
/// accessors that cannot report an error; every path that uses the values for training,
/// acting or saving goes through [`try_to_vec`]).
pub(crate) fn to_vec(t: &Tensor) -> Vec<f32> {
    try_to_vec(t).unwrap_or_default()
}

/// The values of `t`, flat, as `f32` on the CPU.
pub(crate) fn try_to_vec(t: &Tensor) -> Result<Vec<f32>, TchError> {
    let flat = t
        .f_detach()?
        .f_to_device(Device::Cpu)?
        .f_to_kind(Kind::Float)?
        .f_contiguous()?
        .f_view([-1])?;
    Vec::<f32>::try_from(&flat)
}

/// `values` as an `[n, cols]` `f32` tensor on `device` (a minibatch, an observation).
pub(crate) fn rows_tensor(
    values: &[f32],
    n: usize,
    cols: usize,
    device: Device,
) -> Result<Tensor, TchError> {
    Tensor::f_from_slice(values)?
        .f_to_device(device)?
        .f_view([n as i64, cols as i64])
}

/// A flat target-network tensor on `device`, without gradients.
pub(crate) fn target_tensor(values: &[f32], device: Device) -> Result<Tensor, TchError> {
    param_tensor(values, device)?.f_set_requires_grad(false)
}

/// The steps a failed libtorch call is attributed to ([`DdpgError::Torch`]).
pub(crate) const MINIBATCH: &str = "copying the minibatch";
/// See [`MINIBATCH`].
pub(crate) const TARGETS: &str = "computing the critic targets";
/// See [`MINIBATCH`].
pub(crate) const CRITIC: &str = "the critic update";
/// See [`MINIBATCH`].
pub(crate) const ACTOR: &str = "the actor update";
/// See [`MINIBATCH`].
pub(crate) const ACTING: &str = "computing the actor's action";

/// The greedy actor of a [`DdpgAgent`] as a [`Policy`] for evaluation. A failure (wrong
/// observation length, non-finite observation) yields an all-NaN action, which
/// environments reject with a clear error instead of acting on it.
#[derive(Debug)]
pub struct GreedyPolicy {
    agent: DdpgAgent,
}

impl GreedyPolicy {
    /// The wrapped agent.
    #[must_use]
    pub fn agent(&self) -> &DdpgAgent {
        &self.agent
    }
}

impl<I> Policy<I> for GreedyPolicy {
    fn act(&mut self, observation: &[f64], _info: &I) -> Vec<f64> {
        self.agent
            .act(observation)
            .unwrap_or_else(|_| vec![f64::NAN; self.agent.action_dim()])
    }
}

/// The greedy actor of a borrowed [`DdpgAgent`] as a [`Policy`]; failures yield an all-NaN
/// action as for [`GreedyPolicy`].
#[derive(Debug, Clone, Copy)]
pub struct BorrowedPolicy<'a> {
    agent: &'a DdpgAgent,
}

impl<I> Policy<I> for BorrowedPolicy<'_> {
    fn act(&mut self, observation: &[f64], _info: &I) -> Vec<f64> {
        self.agent
            .act(observation)
            .unwrap_or_else(|_| vec![f64::NAN; self.agent.action_dim()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> DdpgAgent {
        let config = DdpgConfig {
            actor_hidden: [8, 8],
            critic_hidden: [8, 8],
            replay_capacity: 64,
            batch_size: 3,
            min_replay: 3,
            ..DdpgConfig::default()
        };
        let space = BoxSpace {
            low: vec![-1.0],
            high: vec![1.0],
        };
        DdpgAgent::new(config, 2, &space).expect("agent")
    }

    fn batch() -> Batch {
        Batch {
            size: 3,
            obs_dim: 2,
            action_dim: 1,
            obs: vec![0.1; 6],
            actions: vec![0.2; 3],
            rewards: vec![1.0; 3],
            next_obs: vec![0.3; 6],
            terminated: vec![0.0; 3],
            truncated: vec![0.0; 3],
            demonstration: vec![],
            slots: vec![],
        }
    }

    fn step_of(e: &DdpgError) -> Option<&'static str> {
        match e {
            DdpgError::Torch { step, .. } => Some(step),
            _ => None,
        }
    }

    /// A libtorch call that fails (here: networks of the wrong size, which libtorch
    /// refuses as it would an allocation) comes back as an error naming the step, from
    /// acting and from each part of an update, instead of a panic.
    #[test]
    fn a_failing_libtorch_call_is_an_error_naming_the_step() {
        let wrong = |n: i64| Tensor::zeros([n], (Kind::Float, Device::Cpu));
        let mut agent = small();
        agent.update_on(&batch()).expect("a sound agent updates");

        let mut broken = small();
        broken.actor = wrong(3);
        let e = broken.act(&[0.0, 0.0]).expect_err("actor of 3 parameters");
        assert_eq!(step_of(&e), Some(ACTING), "{e}");
        assert!(
            e.to_string()
                .starts_with("libtorch failed while computing the actor's action: ")
        );

        let mut broken = small();
        broken.critic = wrong(5);
        let e = broken
            .update_on(&batch())
            .expect_err("critic of 5 parameters");
        assert_eq!(step_of(&e), Some(CRITIC), "{e}");
        assert_eq!(broken.updates(), 0);

        let mut broken = small();
        broken.critic_target = wrong(5);
        let e = broken.update_on(&batch()).expect_err("target critic of 5");
        assert_eq!(step_of(&e), Some(TARGETS), "{e}");

        let mut broken = small();
        broken.actor = wrong(7);
        let e = broken
            .update_on(&batch())
            .expect_err("actor of 7 parameters");
        assert_eq!(step_of(&e), Some(ACTOR), "{e}");
        assert!(
            std::error::Error::source(&e).is_some(),
            "libtorch's error is kept"
        );
    }

    /// An allocation libtorch cannot make (the optimiser state of a 4 PiB parameter
    /// view, beyond any address space) is an error through the fallible calls, not an
    /// abort or a panic.
    #[test]
    fn an_allocation_libtorch_cannot_make_is_an_error() {
        let huge = Tensor::zeros([1], (Kind::Float, Device::Cpu)).expand([1i64 << 50], false);
        let e = Adam::new(&huge)
            .at("building the optimiser state")
            .expect_err("4 PiB of moments");
        assert_eq!(step_of(&e), Some("building the optimiser state"));
        let text = e.to_string();
        assert!(text.contains("allocate"), "{text}");
    }
}
