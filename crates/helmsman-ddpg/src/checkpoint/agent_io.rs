//! Saving and loading an agent's checkpoint: the tensor file and the agent's state
//! (needs libtorch: the `torch` feature).

use std::fs;
use std::path::{Path, PathBuf};

use helmsman_env::BoxSpace;
use helmsman_rl::replay::{FNV_OFFSET, fnv1a};
use helmsman_rl::rng::RngState;
use helmsman_rl::{Exploration, ReplayBuffer, TrainerState};
use tch::Tensor;

use super::{
    CHECKPOINT_SCHEMA_VERSION, FORMAT, FileRef, LoadOptions, SIDECAR_FILE, Sidecar, integrity,
    io_err, mismatch, read_sidecar, remove_data_files_except, remove_stale_temp_files,
    write_atomic,
};
use crate::adam::Adam;
use crate::agent::{ActorPolicy, DdpgAgent, check_dims, resolve_device, try_to_vec};
use crate::config::DdpgConfig;
use crate::net::{Layout, NetKind, param_tensor};
use crate::{DdpgError, TorchStep};

const TENSOR_MAGIC: &[u8; 8] = b"HMTENS01";
const TENSOR_NAMES: [&str; 8] = [
    "actor",
    "critic",
    "actor_target",
    "critic_target",
    "actor_adam_m",
    "actor_adam_v",
    "critic_adam_m",
    "critic_adam_v",
];
/// The tensors a TD3 checkpoint adds after [`TENSOR_NAMES`].
const TWIN_TENSOR_NAMES: [&str; 4] = [
    "critic2",
    "critic2_target",
    "critic2_adam_m",
    "critic2_adam_v",
];

fn hash_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(FNV_OFFSET, bytes))
}

fn encode_tensors(entries: &[(&str, Vec<f32>)]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(TENSOR_MAGIC);
    out.extend_from_slice(&(entries.len() as u32).to_le_bytes());
    for (name, data) in entries {
        out.extend_from_slice(&(name.len() as u16).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&(data.len() as u64).to_le_bytes());
        for x in data {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let sum = fnv1a(FNV_OFFSET, &out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

fn decode_tensors(file: &Path, bytes: &[u8]) -> Result<NamedTensors, DdpgError> {
    let corrupt = |reason: String| DdpgError::CheckpointCorrupt {
        file: file.to_path_buf(),
        reason,
    };
    if bytes.len() < 20 || &bytes[..8] != TENSOR_MAGIC {
        return Err(corrupt("not a tensor file (bad magic or too short)".into()));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let mut sum = [0u8; 8];
    sum.copy_from_slice(tail);
    if u64::from_le_bytes(sum) != fnv1a(FNV_OFFSET, body) {
        return Err(corrupt(
            "checksum mismatch (file damaged or truncated)".into(),
        ));
    }
    let mut pos = 8;
    let mut take = |n: usize| -> Result<&[u8], DdpgError> {
        let s = body
            .get(pos..pos + n)
            .ok_or_else(|| corrupt("unexpected end of data".into()))?;
        pos += n;
        Ok(s)
    };
    let count = u32::from_le_bytes(take(4)?.try_into().unwrap_or([0; 4])) as usize;
    let mut out = Vec::with_capacity(count.min(64));
    for _ in 0..count {
        let nlen = u16::from_le_bytes(take(2)?.try_into().unwrap_or([0; 2])) as usize;
        let name = String::from_utf8(take(nlen)?.to_vec())
            .map_err(|_| corrupt("tensor name not UTF-8".into()))?;
        let numel = u64::from_le_bytes(take(8)?.try_into().unwrap_or([0; 8])) as usize;
        let raw = take(
            numel
                .checked_mul(4)
                .ok_or_else(|| corrupt("tensor too large".into()))?,
        )?;
        let data: Vec<f32> = raw
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        out.push((name, data));
    }
    Ok(out)
}

impl DdpgAgent {
    /// Saves a checkpoint into directory `dir` (created if missing), optionally with the
    /// replay buffer (needed for exact resumption) and the trainer counters.
    ///
    /// # Errors
    /// [`DdpgError::Io`] if a file cannot be written; the previous checkpoint in `dir`
    /// then stays loadable.
    pub fn save_checkpoint(
        &self,
        dir: &Path,
        include_replay: bool,
        trainer: Option<&TrainerState>,
    ) -> Result<(), DdpgError> {
        self.save_checkpoint_with(dir, include_replay, trainer, None)
    }

    /// [`DdpgAgent::save_checkpoint`], with the caller's `records` (a TOML table) saved in
    /// the sidecar, under its digest: they are renamed into place with the agent, in one
    /// step, and [`saved_records`](super::saved_records) reads them back.
    ///
    /// # Errors
    /// As [`DdpgAgent::save_checkpoint`].
    pub fn save_checkpoint_with(
        &self,
        dir: &Path,
        include_replay: bool,
        trainer: Option<&TrainerState>,
        records: Option<&toml::Table>,
    ) -> Result<(), DdpgError> {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        remove_stale_temp_files(dir, false);
        integrity::begin_save(dir, SIDECAR_FILE)?;
        let mut entries: Vec<(&str, Vec<f32>)> = TENSOR_NAMES
            .iter()
            .zip([
                &self.actor,
                &self.critic,
                &self.actor_target,
                &self.critic_target,
                &self.actor_adam.m,
                &self.actor_adam.v,
                &self.critic_adam.m,
                &self.critic_adam.v,
            ])
            .map(|(n, t)| Ok((*n, try_to_vec(t).at(SAVING)?)))
            .collect::<Result<_, DdpgError>>()?;
        if let Some(tw) = &self.twin {
            for (n, t) in TWIN_TENSOR_NAMES
                .iter()
                .zip([&tw.critic, &tw.target, &tw.adam.m, &tw.adam.v])
            {
                entries.push((*n, try_to_vec(t).at(SAVING)?));
            }
        }
        let tensor_bytes = encode_tensors(&entries);
        let tensor_sum = hash_hex(&tensor_bytes);
        let tensor_file = format!("tensors-{tensor_sum}.bin");
        write_atomic(&dir.join(&tensor_file), &tensor_bytes)?;
        let replay = if include_replay {
            let mut bytes = Vec::new();
            self.replay.write_to(&mut bytes)?;
            let sum = hash_hex(&bytes);
            let file = format!("replay-{sum}.bin");
            write_atomic(&dir.join(&file), &bytes)?;
            Some(FileRef {
                file,
                checksum: sum,
            })
        } else {
            None
        };
        let sidecar = Sidecar {
            format: FORMAT.into(),
            schema_version: CHECKPOINT_SCHEMA_VERSION,
            obs_dim: self.obs_dim,
            action_dim: self.action_dim(),
            action_low: self.action_low.clone(),
            action_high: self.action_high.clone(),
            updates: self.updates,
            actor_adam_step: self.actor_adam.step,
            critic_adam_step: self.critic_adam.step,
            tensor_names: entries.iter().map(|(n, _)| (*n).to_string()).collect(),
            tensor_lengths: entries.iter().map(|(_, d)| d.len()).collect(),
            tensors: FileRef {
                file: tensor_file.clone(),
                checksum: tensor_sum,
            },
            replay: replay.clone(),
            trainer: trainer.copied(),
            exploration: self.exploration.state(),
            config: self.config.clone(),
            critic2_adam_step: self.twin.as_ref().map(|t| t.adam.step),
            target_noise_rng: self.twin.as_ref().map(|_| RngState::of(&self.target_rng)),
            last_actor_loss: self.twin.as_ref().map(|_| self.last_actor_loss),
            records: records.cloned(),
        };
        let text = toml::to_string(&sidecar).map_err(|e| DdpgError::Serialize {
            path: dir.join(SIDECAR_FILE),
            source: Box::new(e),
        })?;
        let header = format!(
            "# Helmsman DDPG checkpoint sidecar (schema {CHECKPOINT_SCHEMA_VERSION}); data in {tensor_file}{}.\n",
            replay
                .as_ref()
                .map(|r| format!(" and {}", r.file))
                .unwrap_or_default()
        );
        let signed = integrity::with_digest(&format!("{header}{text}"));
        write_atomic(&dir.join(SIDECAR_FILE), signed.as_bytes())?;
        integrity::end_save(dir);
        let mut keep = vec![tensor_file.as_str()];
        keep.extend(replay.as_ref().map(|r| r.file.as_str()));
        remove_data_files_except(dir, &keep);
        Ok(())
    }

    /// Reads and checks what [`DdpgAgent::load_checkpoint`] and
    /// [`ActorPolicy::load_checkpoint`] both need: the sidecar and the tensor file,
    /// against each other and the load options (see the former's errors).
    fn read_checked(dir: &Path, options: &LoadOptions) -> Result<Checked, DdpgError> {
        remove_stale_temp_files(dir, false);
        let (sc, side_path) = read_sidecar(dir)?;
        if let Some(o) = options.expect_obs_dim {
            if o != sc.obs_dim {
                return Err(mismatch("observation dimension", o, sc.obs_dim));
            }
        }
        if let Some(space) = &options.expect_action_space {
            if space.low != sc.action_low || space.high != sc.action_high {
                return Err(mismatch(
                    "action bounds",
                    format!("{:?}..{:?}", space.low, space.high),
                    format!("{:?}..{:?}", sc.action_low, sc.action_high),
                ));
            }
        }
        if sc.action_low.len() != sc.action_dim || sc.action_high.len() != sc.action_dim {
            return Err(mismatch(
                "action bound lengths",
                sc.action_dim,
                sc.action_low.len(),
            ));
        }
        let mut config = sc.config.clone();
        if let Some(d) = options.device {
            config.device = d;
        }
        if let Some(t) = options.threads {
            config.threads = t;
        }
        let space = BoxSpace {
            low: sc.action_low.clone(),
            high: sc.action_high.clone(),
        };
        config.validate()?;
        check_dims(sc.obs_dim, &space)?;
        let numel = |kind, hidden| {
            Layout::new(
                kind,
                sc.obs_dim,
                sc.action_dim,
                hidden,
                config.final_layer_init,
            )
            .numel()
        };
        let (na, nc) = (
            numel(NetKind::Actor, config.actor_hidden),
            numel(NetKind::Critic, config.critic_hidden),
        );
        let (tensors, tensor_path) = read_tensor_file(dir, &sc.tensors)?;
        let mut names: Vec<&str> = TENSOR_NAMES.to_vec();
        let mut lens = vec![na, nc, na, nc, na, na, nc, nc];
        if config.td3.is_some() {
            names.extend(TWIN_TENSOR_NAMES);
            lens.extend([nc; 4]);
        }
        if tensors.len() != names.len() {
            return Err(DdpgError::CheckpointCorrupt {
                file: tensor_path,
                reason: format!(
                    "holds {} tensors, expected {} for its configuration",
                    tensors.len(),
                    names.len()
                ),
            });
        }
        for ((name, data), (want, len)) in tensors.iter().zip(names.iter().zip(lens)) {
            if name != want {
                return Err(mismatch("tensor name", want, name));
            }
            if data.len() != len {
                return Err(mismatch(
                    format!("length of tensor {name} (network shape from config and dimensions)"),
                    len,
                    data.len(),
                ));
            }
            if let Some(i) = data.iter().position(|x| !x.is_finite()) {
                return Err(DdpgError::CheckpointCorrupt {
                    file: tensor_path,
                    reason: format!("tensor {name} holds a non-finite value at {i}"),
                });
            }
        }
        Ok(Checked {
            sc,
            side_path,
            config,
            space,
            tensors,
        })
    }

    /// Loads a checkpoint written by [`DdpgAgent::save_checkpoint`]; returns the agent and
    /// the saved trainer counters. Without a saved replay buffer the buffer starts empty.
    ///
    /// # Errors
    /// [`DdpgError::Io`] for missing files; [`DdpgError::CheckpointCorrupt`] (a damaged
    /// data file, or a sidecar that fails its digest),
    /// [`DdpgError::CorruptSidecar`] or [`DdpgError::CorruptState`] for damaged ones;
    /// [`DdpgError::CheckpointMismatch`] naming the field that differs (format, schema
    /// version, tensor names or lengths, dimensions, expected bounds).
    pub fn load_checkpoint(
        dir: &Path,
        options: &LoadOptions,
    ) -> Result<(Self, Option<TrainerState>), DdpgError> {
        let Checked {
            sc,
            side_path,
            config,
            space,
            tensors,
        } = Self::read_checked(dir, options)?;
        let mut agent = DdpgAgent::new(config, sc.obs_dim, &space)?;
        let dev = agent.device;
        let flat = |i: usize| {
            Tensor::f_from_slice(&tensors[i].1)
                .and_then(|t| t.f_to_device(dev))
                .at(LOADING)
        };
        let param = |i: usize| param_tensor(&tensors[i].1, dev).at(LOADING);
        agent.actor = param(0)?;
        agent.critic = param(1)?;
        agent.actor_target = flat(2)?;
        agent.critic_target = flat(3)?;
        agent.actor_adam = Adam {
            m: flat(4)?,
            v: flat(5)?,
            step: sc.actor_adam_step,
        };
        agent.critic_adam = Adam {
            m: flat(6)?,
            v: flat(7)?,
            step: sc.critic_adam_step,
        };
        if let Some(tw) = agent.twin.as_mut() {
            let (Some(step), Some(rng)) = (sc.critic2_adam_step, &sc.target_noise_rng) else {
                return Err(DdpgError::CheckpointCorrupt {
                    file: side_path.clone(),
                    reason: "a TD3 checkpoint must record critic2_adam_step and target_noise_rng"
                        .into(),
                });
            };
            tw.critic = param(8)?;
            tw.target = flat(9)?;
            tw.adam = Adam {
                m: flat(10)?,
                v: flat(11)?,
                step,
            };
            agent.target_rng = rng.to_rng();
            agent.last_actor_loss = sc.last_actor_loss.unwrap_or(0.0);
        }
        agent.updates = sc.updates;
        agent.exploration =
            Exploration::from_state(&sc.exploration).map_err(|e| DdpgError::CorruptState {
                file: side_path.clone(),
                what: "exploration state",
                source: Box::new(e),
            })?;
        if sc.exploration.noise.value.len() != sc.action_dim {
            return Err(mismatch(
                "noise dimension",
                sc.action_dim,
                sc.exploration.noise.value.len(),
            ));
        }
        if let Some(r) = &sc.replay {
            let path = dir.join(&r.file);
            let bytes = fs::read(&path).map_err(io_err(&path))?;
            if hash_hex(&bytes) != r.checksum {
                return Err(DdpgError::CheckpointCorrupt {
                    file: path,
                    reason: "checksum does not match the sidecar".into(),
                });
            }
            let buf =
                ReplayBuffer::read_from(bytes.as_slice()).map_err(|e| DdpgError::CorruptState {
                    file: path.clone(),
                    what: "replay buffer",
                    source: Box::new(e),
                })?;
            if buf.obs_dim() != sc.obs_dim || buf.action_dim() != sc.action_dim {
                return Err(mismatch(
                    "replay buffer widths",
                    format!("({}, {})", sc.obs_dim, sc.action_dim),
                    format!("({}, {})", buf.obs_dim(), buf.action_dim()),
                ));
            }
            if buf.capacity() != sc.config.replay_capacity {
                return Err(mismatch(
                    "replay capacity",
                    sc.config.replay_capacity,
                    buf.capacity(),
                ));
            }
            agent.replay = buf;
        }
        Ok((agent, sc.trainer))
    }
}

/// A checkpoint's sidecar and tensor file, read and checked against each other and
/// the load options, with the saved configuration under the options' overrides.
struct Checked {
    sc: Sidecar,
    side_path: PathBuf,
    config: DdpgConfig,
    space: BoxSpace,
    tensors: NamedTensors,
}

impl ActorPolicy {
    /// Loads the actor of a checkpoint written by [`DdpgAgent::save_checkpoint`], its
    /// sidecar and tensor file checked as [`DdpgAgent::load_checkpoint`] checks them,
    /// without building the rest of the agent: no critics, targets, optimiser state or
    /// replay buffer (a saved replay file is not read). Sets libtorch's process-wide
    /// intra-op thread count to the configuration's (or the options') `threads`.
    ///
    /// # Errors
    /// Those of [`DdpgAgent::load_checkpoint`] for the sidecar and the tensor file.
    pub fn load_checkpoint(dir: &Path, options: &LoadOptions) -> Result<Self, DdpgError> {
        let c = DdpgAgent::read_checked(dir, options)?;
        tch::set_num_threads(c.config.threads as i32);
        let (device, _) = resolve_device(c.config.device);
        let layout = Layout::new(
            NetKind::Actor,
            c.sc.obs_dim,
            c.sc.action_dim,
            c.config.actor_hidden,
            c.config.final_layer_init,
        );
        Ok(Self {
            actor: param_tensor(&c.tensors[0].1, device).at(LOADING)?,
            action_low: c.sc.action_low,
            action_high: c.sc.action_high,
            device,
            layout,
        })
    }
}

/// The steps a failed libtorch call is attributed to ([`DdpgError::Torch`]).
const SAVING: &str = "reading the networks for a checkpoint";
/// See [`SAVING`].
const LOADING: &str = "loading a checkpoint's networks";

/// Named flat tensors as stored.
type NamedTensors = Vec<(String, Vec<f32>)>;

/// Reads and verifies the tensor file named by a sidecar.
fn read_tensor_file(dir: &Path, r: &FileRef) -> Result<(NamedTensors, PathBuf), DdpgError> {
    let path = dir.join(&r.file);
    let bytes = fs::read(&path).map_err(io_err(&path))?;
    if hash_hex(&bytes) != r.checksum {
        return Err(DdpgError::CheckpointCorrupt {
            file: path,
            reason: "checksum does not match the sidecar".into(),
        });
    }
    Ok((decode_tensors(&path, &bytes)?, path))
}

/// The actor and critic parameter vectors `(actor, critic)` and the dimensions stored in a
/// checkpoint, without building an agent (used by transfer learning).
pub(crate) struct SavedNets {
    pub obs_dim: usize,
    pub action_low: Vec<f64>,
    pub config: DdpgConfig,
    pub actor: Vec<f32>,
    pub critic: Vec<f32>,
    /// The second critic of a TD3 checkpoint.
    pub critic2: Option<Vec<f32>>,
}

pub(crate) fn read_nets(dir: &Path) -> Result<SavedNets, DdpgError> {
    let (sc, _) = read_sidecar(dir)?;
    let (mut tensors, _) = read_tensor_file(dir, &sc.tensors)?;
    if tensors.len() < 2 || tensors[0].0 != "actor" || tensors[1].0 != "critic" {
        return Err(mismatch(
            "tensor names",
            "actor, critic, ...",
            tensors
                .iter()
                .map(|t| t.0.clone())
                .collect::<Vec<_>>()
                .join(", "),
        ));
    }
    let critic2 = tensors
        .iter_mut()
        .find(|t| t.0 == TWIN_TENSOR_NAMES[0])
        .map(|t| std::mem::take(&mut t.1));
    let critic = std::mem::take(&mut tensors[1].1);
    let actor = std::mem::take(&mut tensors[0].1);
    Ok(SavedNets {
        obs_dim: sc.obs_dim,
        action_low: sc.action_low,
        config: sc.config,
        actor,
        critic,
        critic2,
    })
}
