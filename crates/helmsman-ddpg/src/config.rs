//! The DDPG configuration with the thesis values (§3.2.1) as defaults.

use helmsman_rl::{GuideConfig, NoiseConfig};
use serde::{Deserialize, Serialize};

use crate::DdpgError;

/// Where the networks live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DeviceRequest {
    /// The CPU (default; deterministic with a fixed thread count).
    #[default]
    Cpu,
    /// The first CUDA device; falls back to the CPU with a note when none is available.
    Cuda,
}

/// TD3 refinements of DDPG (Fujimoto et al., 2018): clipped double-Q learning with two
/// critics, target policy smoothing and delayed actor updates. Off in the thesis
/// configuration; every field has the paper's default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Td3Config {
    /// Standard deviation of the Gaussian noise added to the target action π'(x'), in
    /// normalised action units (default 0.2; 0 turns smoothing off).
    pub target_noise: f64,
    /// The target noise is clipped to ±this, normalised units (default 0.5).
    pub target_noise_clip: f64,
    /// The actor and the target networks are updated once every this many critic
    /// updates (default 2; 1 updates them every time).
    pub policy_delay: u32,
}

impl Default for Td3Config {
    fn default() -> Self {
        Self {
            target_noise: 0.2,
            target_noise_clip: 0.5,
            policy_delay: 2,
        }
    }
}

impl Td3Config {
    fn validate(&self) -> Result<(), DdpgError> {
        let bad = |field, value, allowed| {
            Err(DdpgError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        if !(self.target_noise.is_finite() && self.target_noise >= 0.0) {
            return bad("td3.target_noise", self.target_noise, "finite and >= 0");
        }
        if !(self.target_noise_clip.is_finite() && self.target_noise_clip >= 0.0) {
            return bad(
                "td3.target_noise_clip",
                self.target_noise_clip,
                "finite and >= 0",
            );
        }
        if self.policy_delay == 0 || self.policy_delay > 1000 {
            return bad(
                "td3.policy_delay",
                self.policy_delay as f64,
                "1 to 1000 updates",
            );
        }
        Ok(())
    }
}

/// DDPG hyper-parameters. Defaults are the thesis values (§3.2.1) and, where the thesis is
/// silent, those of Lillicrap et al. (2016); `configs/agents/ddpg-thesis.toml` lists them all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdpgConfig {
    /// Actor hidden layer widths, exactly two, each 1 to 4096 (default [400, 300]).
    #[serde(deserialize_with = "helmsman_env::exact::array")]
    pub actor_hidden: [usize; 2],
    /// Critic hidden layer widths, exactly two, each 1 to 4096; the action enters at the
    /// second (default [400, 300]).
    #[serde(deserialize_with = "helmsman_env::exact::array")]
    pub critic_hidden: [usize; 2],
    /// Actor Adam learning rate (default 1e-4).
    pub actor_lr: f64,
    /// Critic Adam learning rate (default 1e-3).
    pub critic_lr: f64,
    /// L2 weight decay on the critic, added to its gradient (default 0: the thesis does not
    /// use it; Lillicrap et al. use 1e-2).
    pub critic_weight_decay: f64,
    /// Adam β₁ (default 0.9).
    pub adam_beta1: f64,
    /// Adam β₂ (default 0.999).
    pub adam_beta2: f64,
    /// Adam ε (default 1e-8).
    pub adam_eps: f64,
    /// Discount factor γ (default 0.99).
    pub gamma: f64,
    /// Soft target update rate τ (default 1e-3).
    pub tau: f64,
    /// Minibatch size, 1 to 65 536 (default 64).
    pub batch_size: usize,
    /// Replay capacity in transitions, `batch_size` to 10 000 000 (default 1 000 000;
    /// the buffer is allocated whole when the agent is built).
    pub replay_capacity: usize,
    /// Updates start once the buffer holds this many transitions, and never before it
    /// holds `batch_size`; at most `replay_capacity` (default 64).
    pub min_replay: usize,
    /// Half-width of the uniform initialisation of the output layers (default 3e-3).
    pub final_layer_init: f64,
    /// Exploration noise, in normalised action units (default OU θ 0.15, σ 0.2, μ 0, dt 1).
    pub noise: NoiseConfig,
    /// Guided training (thesis eq. 3.21); absent: off (default).
    pub guide: Option<GuideConfig>,
    /// TD3 refinements (twin critics, target smoothing, delayed actor); absent: plain
    /// DDPG as in the thesis (default).
    pub td3: Option<Td3Config>,
    /// Weight λ of a penalty `λ·mean(z²)` on the actor's pre-tanh outputs `z`, added to
    /// the actor loss. It keeps the actor out of tanh saturation (bang-bang rudder);
    /// dimensionless (default 0: off, as in the thesis).
    pub actor_preactivation_l2: f64,
    /// Behaviour cloning during guided training: weight β of the term
    /// `β·p·mean|Q|·mean((π(x) − u)²)` added to the actor loss, where `u` are the stored
    /// actions of the minibatch, `p` the current guide probability (0 without a guide, so
    /// the term fades out with the guide) and `mean|Q|` (no gradient) makes β independent
    /// of the reward scale, as in TD3+BC (Fujimoto & Gu, 2021). With ω = 1 the stored
    /// actions of guided steps are the guide's, so the actor learns to imitate it while
    /// the critic learns its value. Dimensionless (default 0: off, as in the thesis).
    pub bc_weight: f64,
    /// The factor `p` of the behaviour-cloning term never drops below this, so that a
    /// floor of cloning the replayed actions stays after the hand-over (TD3+BC's constant
    /// regulariser; 0.04 with β = 10 is its usual strength). Without a guide the term is
    /// off whatever the floor. In [0, 1]; default 0: the term ends with the guide.
    pub bc_floor: f64,
    /// Q-filter on the behaviour-cloning term (Nair et al., 2018): a minibatch row is
    /// cloned only where the critic values its stored action above the actor's,
    /// `Q(x, u) > Q(x, π(x))`, so the actor may leave the replayed behaviour wherever its
    /// critic finds something better and keeps to it elsewhere. The term's mean is still
    /// over the whole minibatch (rows filtered out count as zero). Default false: every
    /// row is cloned.
    pub bc_q_filter: bool,
    /// Clone only demonstrations: the behaviour-cloning term is the mean over the
    /// minibatch rows whose stored action was the guide's (replay flag `demonstration`),
    /// as DDPGfD keeps demonstrations apart from the agent's own experience, so that after
    /// the hand-over the floor pulls the actor towards the guide and not towards its own
    /// noisy past actions. A minibatch without such rows adds no cloning. Default false:
    /// every row is cloned.
    pub bc_demonstrations_only: bool,
    /// Seed of initialisation, replay sampling and exploration (default 0; at most 2⁶³ − 1).
    pub seed: u64,
    /// Device (default cpu).
    pub device: DeviceRequest,
    /// Intra-op threads libtorch uses in this process (default 1, so that two trainings
    /// run side by side on two cores). This is a process-wide libtorch setting.
    pub threads: usize,
}

impl Default for DdpgConfig {
    fn default() -> Self {
        Self {
            actor_hidden: [400, 300],
            critic_hidden: [400, 300],
            actor_lr: 1e-4,
            critic_lr: 1e-3,
            critic_weight_decay: 0.0,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            adam_eps: 1e-8,
            gamma: 0.99,
            tau: 1e-3,
            batch_size: 64,
            replay_capacity: 1_000_000,
            min_replay: 64,
            final_layer_init: 3e-3,
            noise: NoiseConfig::default(),
            guide: None,
            td3: None,
            actor_preactivation_l2: 0.0,
            bc_weight: 0.0,
            bc_floor: 0.0,
            bc_q_filter: false,
            bc_demonstrations_only: false,
            seed: 0,
            device: DeviceRequest::Cpu,
            threads: 1,
        }
    }
}

/// Largest hidden layer width.
const MAX_WIDTH: usize = 4096;
/// Largest minibatch.
const MAX_BATCH: usize = 65_536;
/// Largest replay capacity, transitions.
const MAX_REPLAY: usize = 10_000_000;

/// Copies of each network's parameters an agent holds: online, target, gradient and
/// Adam's two moments.
const PARAM_COPIES: u64 = 5;
/// Activations of one update per minibatch row and hidden unit (the actor and critic
/// forward and backward passes, and the target networks'), a generous count.
const ACTIVATION_COPIES: u64 = 12;

fn out_of_range(field: &'static str, value: f64, allowed: &'static str) -> Result<(), DdpgError> {
    Err(DdpgError::OutOfRange {
        field,
        value,
        allowed,
    })
}

impl DdpgConfig {
    /// Parses a TOML document (unknown keys are errors).
    ///
    /// # Errors
    /// [`DdpgError::Parse`] with the parser's error, or from [`DdpgConfig::validate`].
    pub fn from_toml_str(text: &str) -> Result<Self, DdpgError> {
        let c: Self = toml::from_str(text).map_err(|e| DdpgError::Parse {
            source: Box::new(e),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`DdpgError::OutOfRange`] naming the first bad key, its value and the allowed
    /// range; [`DdpgError::Section`] for invalid noise or guide parameters.
    pub fn validate(&self) -> Result<(), DdpgError> {
        self.validate_optimiser()?;
        self.validate_learning()?;
        if let Some(t) = &self.td3 {
            t.validate()?;
        }
        self.validate_sizes()?;
        self.noise.validate().map_err(|source| DdpgError::Section {
            section: "noise",
            source,
        })?;
        if let Some(g) = &self.guide {
            g.validate().map_err(|source| DdpgError::Section {
                section: "guide",
                source,
            })?;
        }
        Ok(())
    }

    /// The estimated memory of one agent of this configuration for observations of
    /// `obs_dim` and actions of `action_dim` components, bytes: its replay buffer
    /// (`replay_capacity` × (2 `obs_dim` + `action_dim` + 1) `f32` and three flags per
    /// transition), its networks (parameters of the actor and the critic, two critics
    /// for TD3, five copies each: online, target, gradient, Adam's moments; `f32`) and
    /// the activations of one update (`batch_size` × hidden widths, twelve copies).
    /// Saturating: an absurd configuration estimates `u64::MAX`.
    #[must_use]
    pub fn memory_estimate(&self, obs_dim: usize, action_dim: usize) -> u64 {
        let (o, a) = (obs_dim as u64, action_dim as u64);
        let [h1, h2] = self.actor_hidden.map(|w| w as u64);
        let [c1, c2] = self.critic_hidden.map(|w| w as u64);
        let mul = u64::saturating_mul;
        let sum = |v: &[u64]| v.iter().fold(0u64, |t, &x| t.saturating_add(x));
        let transition = sum(&[mul(4, sum(&[mul(2, o), a, 1])), 3]);
        let replay = mul(self.replay_capacity as u64, transition);
        let actor = sum(&[mul(h1, o), h1, mul(h2, h1), h2, mul(a, h2), a]);
        let critic = sum(&[mul(c1, o), c1, mul(c2, c1), mul(c2, a), c2, c2, 1]);
        let critics = if self.td3.is_some() { 2 } else { 1 };
        let params = mul(mul(4, PARAM_COPIES), sum(&[actor, mul(critics, critic)]));
        let widths = sum(&[h1, h2, mul(critics, sum(&[c1, c2]))]);
        let activations = mul(mul(4 * ACTIVATION_COPIES, self.batch_size as u64), widths);
        sum(&[replay, params, activations])
    }

    /// Refuses a population of `members` agents of this configuration (1 for one agent)
    /// whose [`DdpgConfig::memory_estimate`] exceeds the memory limit
    /// ([`helmsman_env::memory`]), before anything is allocated.
    ///
    /// # Errors
    /// [`DdpgError::Memory`] naming the estimate, the figures it is sized by and the
    /// limit.
    pub fn check_memory(
        &self,
        obs_dim: usize,
        action_dim: usize,
        members: usize,
    ) -> Result<(), DdpgError> {
        let one = self.memory_estimate(obs_dim, action_dim);
        let bytes = one.saturating_mul(members as u64);
        helmsman_env::memory::check_memory(
            || {
                let agent = format!(
                    "replay_capacity = {}, actor_hidden = {:?}, critic_hidden = {:?}, \
                     batch_size = {}, {obs_dim} observations, {action_dim} actions",
                    self.replay_capacity, self.actor_hidden, self.critic_hidden, self.batch_size
                );
                if members == 1 {
                    format!("a DDPG agent ({agent})")
                } else {
                    format!("a population of {members} DDPG agents ({agent} each)")
                }
            },
            bytes,
        )?;
        Ok(())
    }

    fn validate_optimiser(&self) -> Result<(), DdpgError> {
        for (k, v) in [
            ("actor_lr", self.actor_lr),
            ("critic_lr", self.critic_lr),
            ("adam_eps", self.adam_eps),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return out_of_range(k, v, "finite and > 0");
            }
        }
        for (k, v) in [
            ("adam_beta1", self.adam_beta1),
            ("adam_beta2", self.adam_beta2),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return out_of_range(k, v, "[0, 1)");
            }
        }
        if !(self.critic_weight_decay.is_finite() && self.critic_weight_decay >= 0.0) {
            return out_of_range(
                "critic_weight_decay",
                self.critic_weight_decay,
                "finite and >= 0",
            );
        }
        Ok(())
    }

    fn validate_learning(&self) -> Result<(), DdpgError> {
        if !(self.gamma.is_finite() && (0.0..=1.0).contains(&self.gamma)) {
            return out_of_range("gamma", self.gamma, "[0, 1]");
        }
        if !(self.tau.is_finite() && self.tau > 0.0 && self.tau <= 1.0) {
            return out_of_range("tau", self.tau, "(0, 1]");
        }
        for (k, v) in [
            ("final_layer_init", self.final_layer_init),
            ("actor_preactivation_l2", self.actor_preactivation_l2),
            ("bc_weight", self.bc_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return out_of_range(k, v, "finite and >= 0");
            }
        }
        if !(self.bc_floor.is_finite() && (0.0..=1.0).contains(&self.bc_floor)) {
            return out_of_range("bc_floor", self.bc_floor, "[0, 1]");
        }
        Ok(())
    }

    fn validate_sizes(&self) -> Result<(), DdpgError> {
        for (k, widths) in [
            ("actor_hidden", self.actor_hidden),
            ("critic_hidden", self.critic_hidden),
        ] {
            if let Some(&w) = widths.iter().find(|&&w| w == 0 || w > MAX_WIDTH) {
                return out_of_range(k, w as f64, "widths 1 to 4096");
            }
        }
        if self.batch_size == 0 || self.batch_size > MAX_BATCH {
            return out_of_range("batch_size", self.batch_size as f64, "1 to 65536");
        }
        if self.replay_capacity < self.batch_size {
            return Err(DdpgError::ReplayCapacity {
                capacity: self.replay_capacity,
                batch_size: self.batch_size,
            });
        }
        if self.replay_capacity > MAX_REPLAY {
            return out_of_range(
                "replay_capacity",
                self.replay_capacity as f64,
                "batch_size to 10 000 000 transitions",
            );
        }
        if self.min_replay > self.replay_capacity {
            return out_of_range(
                "min_replay",
                self.min_replay as f64,
                "at most replay_capacity (else no update ever starts)",
            );
        }
        if self.threads == 0 || self.threads > 1024 {
            return out_of_range("threads", self.threads as f64, "1 to 1024");
        }
        if self.seed > i64::MAX as u64 {
            return Err(DdpgError::Seed { seed: self.seed });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use helmsman_env::memory::DEFAULT_MEMORY_LIMIT;

    /// The shipped default agent of a 6-observation, 1-action task fits the default limit
    /// many times over; its estimate counts the replay buffer and the networks.
    #[test]
    fn the_memory_estimate_counts_replay_networks_and_activations() {
        let c = DdpgConfig::default();
        let est = c.memory_estimate(6, 1);
        let replay = 1_000_000 * (4 * (2 * 6 + 1 + 1) + 3);
        assert!(est > replay && est < DEFAULT_MEMORY_LIMIT / 8, "{est}");
        // TD3's second critic, a wider network and a larger buffer all cost more.
        let td3 = DdpgConfig {
            td3: Some(Td3Config::default()),
            ..c.clone()
        };
        assert!(td3.memory_estimate(6, 1) > est);
        let wide = DdpgConfig {
            actor_hidden: [4096, 4096],
            ..c.clone()
        };
        assert!(wide.memory_estimate(6, 1) > est + 5 * 4 * 4096 * 4096);
        assert_eq!(c.memory_estimate(usize::MAX, 1), u64::MAX);
    }

    /// An agent or a population above the limit is refused naming the estimate, the
    /// figures it is sized by and the limit; a population is the members' sum.
    #[test]
    fn agents_and_populations_above_the_memory_limit_are_refused() {
        let big = DdpgConfig {
            replay_capacity: MAX_REPLAY,
            ..DdpgConfig::default()
        };
        big.validate().expect("a valid configuration");
        let one = big.memory_estimate(1000, 2);
        assert!(one > DEFAULT_MEMORY_LIMIT, "{one}");
        let e = big.check_memory(1000, 2, 1).expect_err("above").to_string();
        assert!(
            e.contains("a DDPG agent (replay_capacity = 10000000")
                && e.contains("1000 observations")
                && e.contains("GiB")
                && e.contains("HELMSMAN_MEMORY_LIMIT"),
            "{e}"
        );
        let c = DdpgConfig::default();
        let each = c.memory_estimate(6, 1);
        let members = usize::try_from(DEFAULT_MEMORY_LIMIT / each + 1).expect("fits");
        c.check_memory(6, 1, members - 1).expect("within the limit");
        let e = c
            .check_memory(6, 1, members)
            .expect_err("above")
            .to_string();
        assert!(
            e.contains(&format!("a population of {members} DDPG agents")),
            "{e}"
        );
    }
}
