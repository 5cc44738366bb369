//! Transfer learning across observation layouts (thesis §3.2.4: straight-line → curved
//! path following, where the curved task adds inputs).
//!
//! [`DdpgAgent::from_checkpoint_transfer`](crate::DdpgAgent::from_checkpoint_transfer) builds an agent for a new observation layout
//! from a saved one. A [`TransferMapping`] says, for every *new* input `i`, which *old*
//! input `j` it is (`Some(j)`) or that it is new (`None`):
//!
//! - the first-layer weight columns of actor and critic are copied from old column `j`
//!   to new column `i`; columns of new inputs are zero, so at the start the transferred
//!   networks compute exactly what the old ones computed on the mapped inputs, whatever
//!   the new inputs hold;
//! - every other weight and bias (hidden, action and output layers) is copied unchanged;
//!   hidden widths and the action dimension must therefore match the checkpoint;
//! - a TD3 agent's second critic is transferred in the same way when the checkpoint has
//!   one; from a plain DDPG checkpoint it keeps its fresh initialisation;
//! - the target networks start equal to the transferred networks (Algorithm 3, line 2),
//!   the Adam moments, replay buffer, exploration state and counters start fresh, and the
//!   new configuration's learning rates, noise and seed apply.

#[cfg(feature = "torch")]
mod build;

/// For every new observation input, the old input it maps to (`None`: a new input whose
/// first-layer weights start at zero). Several new inputs may map to the same old one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TransferMapping {
    /// `inputs[i] = Some(j)`: new input `i` ← old input `j`.
    pub inputs: Vec<Option<usize>>,
}

impl TransferMapping {
    /// An explicit mapping.
    #[must_use]
    pub fn new(inputs: Vec<Option<usize>>) -> Self {
        Self { inputs }
    }

    /// The old `old_dim` inputs keep their positions; inputs `old_dim..new_dim` are new.
    #[must_use]
    pub fn append(old_dim: usize, new_dim: usize) -> Self {
        Self {
            inputs: (0..new_dim).map(|i| (i < old_dim).then_some(i)).collect(),
        }
    }
}
