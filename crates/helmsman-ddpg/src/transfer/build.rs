//! Building an agent from a checkpoint through a [`TransferMapping`] (needs libtorch:
//! the `torch` feature).

use std::path::Path;

use helmsman_env::BoxSpace;

use super::TransferMapping;
use crate::adam::Adam;
use crate::agent::{DdpgAgent, target_tensor};
use crate::checkpoint::read_nets;
use crate::config::DdpgConfig;
use crate::net::{Layout, NetKind, param_tensor};
use crate::{DdpgError, TorchStep};

/// Copies `old` (laid out by `old_l`) into the layout `new_l`, remapping the `w1` columns.
fn remap(old_l: &Layout, old: &[f32], new_l: &Layout, map: &[Option<usize>]) -> Vec<f32> {
    let mut out = vec![0.0f32; new_l.numel()];
    for nb in &new_l.blocks {
        let ob = old_l
            .block(nb.name)
            .expect("layouts of the same kind have the same blocks");
        if nb.name == "w1" {
            let rows = nb.shape[0] as usize;
            let (ncols, ocols) = (new_l.obs_dim, old_l.obs_dim);
            for r in 0..rows {
                for (i, m) in map.iter().enumerate() {
                    if let Some(j) = *m {
                        out[nb.offset + r * ncols + i] = old[ob.offset + r * ocols + j];
                    }
                }
            }
        } else {
            out[nb.offset..nb.offset + nb.numel()]
                .copy_from_slice(&old[ob.offset..ob.offset + ob.numel()]);
        }
    }
    out
}

impl DdpgAgent {
    /// Builds an agent for `obs_dim` observations from the checkpoint in `dir`, mapping
    /// inputs as `mapping` says (see the [module docs](crate::transfer)).
    ///
    /// # Errors
    /// [`DdpgError::TransferInputs`] if the mapping's length is not `obs_dim`,
    /// [`DdpgError::TransferSource`] if it names an old input that does not exist,
    /// [`DdpgError::TransferActions`] or [`DdpgError::TransferHidden`] if the action
    /// dimension or hidden widths differ from the checkpoint's; checkpoint errors as in [`DdpgAgent::load_checkpoint`].
    pub fn from_checkpoint_transfer(
        dir: &Path,
        config: DdpgConfig,
        obs_dim: usize,
        action_space: &BoxSpace,
        mapping: &TransferMapping,
    ) -> Result<Self, DdpgError> {
        let saved = read_nets(dir)?;
        if mapping.inputs.len() != obs_dim {
            return Err(DdpgError::TransferInputs {
                entries: mapping.inputs.len(),
                inputs: obs_dim,
            });
        }
        if let Some((i, j)) = mapping
            .inputs
            .iter()
            .enumerate()
            .find_map(|(i, m)| m.filter(|&j| j >= saved.obs_dim).map(|j| (i, j)))
        {
            return Err(DdpgError::TransferSource {
                input: i,
                old: j,
                old_inputs: saved.obs_dim,
            });
        }
        if action_space.dim() != saved.action_low.len() {
            return Err(DdpgError::TransferActions {
                dim: action_space.dim(),
                saved: saved.action_low.len(),
            });
        }
        if config.actor_hidden != saved.config.actor_hidden
            || config.critic_hidden != saved.config.critic_hidden
        {
            return Err(DdpgError::TransferHidden {
                actor: config.actor_hidden,
                critic: config.critic_hidden,
                saved_actor: saved.config.actor_hidden,
                saved_critic: saved.config.critic_hidden,
            });
        }
        let ad = action_space.dim();
        let old_a = Layout::new(
            NetKind::Actor,
            saved.obs_dim,
            ad,
            saved.config.actor_hidden,
            saved.config.final_layer_init,
        );
        let old_c = Layout::new(
            NetKind::Critic,
            saved.obs_dim,
            ad,
            saved.config.critic_hidden,
            saved.config.final_layer_init,
        );
        if old_a.numel() != saved.actor.len()
            || old_c.numel() != saved.critic.len()
            || saved
                .critic2
                .as_ref()
                .is_some_and(|c2| c2.len() != old_c.numel())
        {
            return Err(DdpgError::CheckpointMismatch {
                what: "network sizes".into(),
                expected: format!("{} / {}", old_a.numel(), old_c.numel()),
                found: format!("{} / {}", saved.actor.len(), saved.critic.len()),
            });
        }
        let mut agent = DdpgAgent::new(config, obs_dim, action_space)?;
        let a = remap(&old_a, &saved.actor, &agent.actor_layout, &mapping.inputs);
        let c = remap(&old_c, &saved.critic, &agent.critic_layout, &mapping.inputs);
        let dev = agent.device;
        let step = "building the transferred networks";
        agent.actor = param_tensor(&a, dev).at(step)?;
        agent.critic = param_tensor(&c, dev).at(step)?;
        agent.actor_target = target_tensor(&a, dev).at(step)?;
        agent.critic_target = target_tensor(&c, dev).at(step)?;
        // A TD3 agent takes the checkpoint's second critic; from a plain DDPG checkpoint
        // its second critic keeps the fresh initialisation (a copy of the first would
        // receive identical updates and never differ from it).
        if let (Some(tw), Some(c2)) = (agent.twin.as_mut(), &saved.critic2) {
            let c2 = remap(&old_c, c2, &agent.critic_layout, &mapping.inputs);
            tw.critic = param_tensor(&c2, dev).at(step)?;
            tw.target = target_tensor(&c2, dev).at(step)?;
            tw.adam = Adam::new(&tw.critic).at(step)?;
        }
        Ok(agent)
    }
}
