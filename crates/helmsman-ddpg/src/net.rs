//! The actor and critic of thesis §3.2.1, each stored as one flat `f32` parameter vector.
//!
//! Actor:  `h1 = relu(W1·x + b1)`, `h2 = relu(W2·h1 + b2)`, `π(x) = tanh(W3·h2 + b3)`
//! (normalised action in [−1, 1]; the agent scales it to the action bounds).
//!
//! Critic: `h1 = relu(W1·x + b1)`, `h2 = relu(W2x·h1 + W2u·u + b2)`, `Q = W3·h2 + b3`
//! (the action `u`, normalised to [−1, 1], enters at the second layer).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use tch::{Device, Kind, TchError, Tensor};

/// Which network a [`Layout`] describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NetKind {
    /// π(x).
    Actor,
    /// Q(x, u).
    Critic,
}

/// One named parameter block inside the flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// Name (`w1`, `b1`, `w2`, `w2u`, `b2`, `w3`, `b3`).
    pub name: &'static str,
    /// Shape (`[out, in]` for weights, `[out]` for biases).
    pub shape: Vec<i64>,
    /// Offset in the flat vector.
    pub offset: usize,
    /// Half-width of the uniform initialisation.
    pub init: f64,
}

impl Block {
    /// Number of elements.
    #[must_use]
    pub fn numel(&self) -> usize {
        self.shape.iter().product::<i64>() as usize
    }
}

/// The blocks of a network, in storage order.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Actor or critic.
    pub kind: NetKind,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Hidden widths.
    pub hidden: [usize; 2],
    /// Blocks.
    pub blocks: Vec<Block>,
}

impl Layout {
    /// The layout of an actor or critic; hidden layers initialised U(±1/sqrt(fan_in)) and
    /// the output layer U(±`final_init`), as in Lillicrap et al.
    #[must_use]
    pub fn new(
        kind: NetKind,
        obs_dim: usize,
        action_dim: usize,
        hidden: [usize; 2],
        final_init: f64,
    ) -> Self {
        let (o, a, h1, h2) = (
            obs_dim as i64,
            action_dim as i64,
            hidden[0] as i64,
            hidden[1] as i64,
        );
        let f1 = 1.0 / (obs_dim as f64).sqrt();
        let mut spec: Vec<(&'static str, Vec<i64>, f64)> =
            vec![("w1", vec![h1, o], f1), ("b1", vec![h1], f1)];
        match kind {
            NetKind::Actor => {
                let f2 = 1.0 / (hidden[0] as f64).sqrt();
                spec.extend([
                    ("w2", vec![h2, h1], f2),
                    ("b2", vec![h2], f2),
                    ("w3", vec![a, h2], final_init),
                    ("b3", vec![a], final_init),
                ]);
            }
            NetKind::Critic => {
                let f2 = 1.0 / ((hidden[0] + action_dim) as f64).sqrt();
                spec.extend([
                    ("w2", vec![h2, h1], f2),
                    ("w2u", vec![h2, a], f2),
                    ("b2", vec![h2], f2),
                    ("w3", vec![1, h2], final_init),
                    ("b3", vec![1], final_init),
                ]);
            }
        }
        let mut offset = 0;
        let blocks = spec
            .into_iter()
            .map(|(name, shape, init)| {
                let b = Block {
                    name,
                    shape,
                    offset,
                    init,
                };
                offset += b.numel();
                b
            })
            .collect();
        Self {
            kind,
            obs_dim,
            action_dim,
            hidden,
            blocks,
        }
    }

    /// Total number of parameters.
    #[must_use]
    pub fn numel(&self) -> usize {
        self.blocks.iter().map(Block::numel).sum()
    }

    /// The block called `name`.
    #[must_use]
    pub fn block(&self, name: &str) -> Option<&Block> {
        self.blocks.iter().find(|b| b.name == name)
    }

    /// Fresh parameters drawn from `rng` (independent of libtorch's global generator).
    #[must_use]
    pub fn init(&self, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.numel());
        for b in &self.blocks {
            for _ in 0..b.numel() {
                let u: f64 = rng.random_range(-1.0..1.0);
                out.push((u * b.init) as f32);
            }
        }
        out
    }

    /// Views of the blocks of a flat parameter tensor.
    fn views(&self, params: &Tensor) -> Result<Vec<Tensor>, TchError> {
        self.blocks
            .iter()
            .map(|b| {
                params
                    .f_narrow(0, b.offset as i64, b.numel() as i64)?
                    .f_view(b.shape.as_slice())
            })
            .collect()
    }

    /// Actor forward pass: `x` is `[n, obs_dim]`, the result `[n, action_dim]` in [−1, 1].
    ///
    /// # Errors
    /// libtorch's, for parameters or inputs of other shapes than the layout's, or an
    /// allocation that fails.
    pub fn actor(&self, params: &Tensor, x: &Tensor) -> Result<Tensor, TchError> {
        self.actor_preactivation(params, x)?.f_tanh()
    }

    /// The actor's output before the tanh: `π(x) = tanh(z)`, `z` is `[n, action_dim]`.
    ///
    /// # Errors
    /// As [`Layout::actor`].
    pub fn actor_preactivation(&self, params: &Tensor, x: &Tensor) -> Result<Tensor, TchError> {
        debug_assert_eq!(self.kind, NetKind::Actor);
        let v = self.views(params)?;
        let h1 = x.f_linear(&v[0], Some(&v[1]))?.f_relu()?;
        let h2 = h1.f_linear(&v[2], Some(&v[3]))?.f_relu()?;
        h2.f_linear(&v[4], Some(&v[5]))
    }

    /// Critic forward pass: `x` is `[n, obs_dim]`, `u` `[n, action_dim]`; the result `[n, 1]`.
    ///
    /// # Errors
    /// As [`Layout::actor`].
    pub fn critic(&self, params: &Tensor, x: &Tensor, u: &Tensor) -> Result<Tensor, TchError> {
        debug_assert_eq!(self.kind, NetKind::Critic);
        let v = self.views(params)?;
        let h1 = x.f_linear(&v[0], Some(&v[1]))?.f_relu()?;
        let hx = h1.f_linear(&v[2], Some(&v[4]))?;
        let hu = u.f_matmul(&v[3].f_tr()?)?;
        let h2 = hx.f_add(&hu)?.f_relu()?;
        h2.f_linear(&v[5], Some(&v[6]))
    }
}

/// A flat parameter tensor on `device` that requires gradients.
///
/// # Errors
/// libtorch's, for an allocation that fails (or a device it cannot use).
pub fn param_tensor(values: &[f32], device: Device) -> Result<Tensor, TchError> {
    Tensor::f_from_slice(values)?
        .f_to_device(device)?
        .f_to_kind(Kind::Float)?
        .f_set_requires_grad(true)
}

/// Soft target update `θ' ← (1 − τ)·θ' + τ·θ` in place (thesis eq. 2.29).
///
/// # Errors
/// libtorch's, for tensors of different shapes or devices.
pub fn soft_update(target: &mut Tensor, online: &Tensor, tau: f64) -> Result<(), TchError> {
    tch::no_grad(|| target.f_lerp_(online, tau).map(drop))
}

/// Floating-point operations of one forward pass of a layout for a batch of `n`
/// (2 per multiply-add in the weight products; activations and biases not counted).
#[must_use]
pub fn forward_flops(layout: &Layout, n: usize) -> u64 {
    layout
        .blocks
        .iter()
        .filter(|b| b.shape.len() == 2)
        .map(|b| 2 * n as u64 * b.numel() as u64)
        .sum()
}
