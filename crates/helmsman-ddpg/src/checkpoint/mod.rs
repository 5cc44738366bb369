//! Exact-resume checkpoints.
//!
//! A checkpoint is a directory holding
//!
//! - `checkpoint.toml` — the sidecar: a digest of the rest of it, format name,
//!   [`CHECKPOINT_SCHEMA_VERSION`], the full
//!   [`DdpgConfig`], dimensions and action bounds, update counters, Adam step counts,
//!   exploration state (noise value and generator, guide schedule counters), the optional
//!   [`TrainerState`], and the names and checksums of the data files;
//! - `tensors-<hash>.bin` — actor, critic, both targets and the four Adam moment vectors
//!   (`f32`, little endian, checksummed); with TD3 also the second critic, its target and
//!   its two Adam moment vectors;
//! - `replay-<hash>.bin` — optionally, the replay buffer with its sampler state.
//!
//! Every file is written to a temporary name, synced and renamed; the sidecar is renamed
//! last and data files carry their content hash in their name, so an interrupted save
//! leaves the previous checkpoint loadable. Data files no longer referenced are removed,
//! and so are the temporary files of writers that are no longer alive.
//!
//! The sidecar's first key is a digest of the rest of it (see [`integrity`]), so an
//! edited or damaged sidecar is refused on load; a folder whose sidecar was lost is told
//! apart from an interrupted first save by [`presence`]. Sidecars of schema 1 (written
//! before the digest) still load, without that check.
//!
//! Saving with the replay buffer and loading gives an agent whose further training is
//! bitwise identical to never having stopped (CPU, same thread count).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use helmsman_env::BoxSpace;
use helmsman_rl::replay::{FNV_OFFSET, fnv1a};
use helmsman_rl::rng::RngState;
use helmsman_rl::{Exploration, ExplorationState, ReplayBuffer, TrainerState};
use serde::{Deserialize, Serialize};
use tch::Tensor;

use crate::DdpgError;
use crate::adam::Adam;
use crate::agent::{DdpgAgent, to_vec};
use crate::config::{DdpgConfig, DeviceRequest};
use crate::net::param_tensor;

pub mod crash;
pub mod integrity;
pub use integrity::{FIRST_SAVE_MARKER, Presence, remove_stale_temp_files};

/// Version of the checkpoint layout written; loading another version is refused, except
/// [`LEGACY_SCHEMA_VERSION`].
pub const CHECKPOINT_SCHEMA_VERSION: u32 = 2;
/// The layout before the sidecar digest: still loaded, without the digest check.
pub const LEGACY_SCHEMA_VERSION: u32 = 1;
/// The sidecar's file name inside a checkpoint directory.
pub const SIDECAR_FILE: &str = "checkpoint.toml";
const FORMAT: &str = "helmsman-ddpg-checkpoint";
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

/// Overrides applied when loading a checkpoint.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// Run on this device instead of the saved one.
    pub device: Option<DeviceRequest>,
    /// Use this many libtorch threads instead of the saved number.
    pub threads: Option<usize>,
    /// Refuse the checkpoint unless its observation width is this.
    pub expect_obs_dim: Option<usize>,
    /// Refuse the checkpoint unless its action bounds are these.
    pub expect_action_space: Option<BoxSpace>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRef {
    file: String,
    checksum: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    format: String,
    schema_version: u32,
    obs_dim: usize,
    action_dim: usize,
    action_low: Vec<f64>,
    action_high: Vec<f64>,
    updates: u64,
    actor_adam_step: u64,
    critic_adam_step: u64,
    tensor_names: Vec<String>,
    tensor_lengths: Vec<usize>,
    tensors: FileRef,
    replay: Option<FileRef>,
    trainer: Option<TrainerState>,
    exploration: ExplorationState,
    config: DdpgConfig,
    /// TD3 only: the Adam step count of the second critic.
    #[serde(default)]
    critic2_adam_step: Option<u64>,
    /// TD3 only: the generator of the target-policy noise.
    #[serde(default)]
    target_noise_rng: Option<RngState>,
    /// TD3 only: the loss of the latest actor update (reported between delayed updates).
    #[serde(default)]
    last_actor_loss: Option<f64>,
    /// The caller's records saved with the agent (see [`DdpgAgent::save_checkpoint_with`]),
    /// covered by the sidecar's digest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    records: Option<toml::Table>,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> DdpgError + '_ {
    move |source| DdpgError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically: temporary file (`.<name>.tmp-<pid>`), fsync,
/// rename; the temporary file is removed when any of these fails.
///
/// # Errors
/// [`DdpgError::Io`] naming `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DdpgError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    let renamed = written.and_then(|()| {
        crash::point();
        fs::rename(&tmp, path)
    });
    if let Err(source) = renamed {
        // A full disk must not stay full of temporary files.
        let _ = fs::remove_file(&tmp);
        return Err(DdpgError::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    crash::point();
    if let Some(dir) = path.parent() {
        if let Ok(d) = fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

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

fn mismatch(what: impl Into<String>, expected: impl ToString, found: impl ToString) -> DdpgError {
    DdpgError::CheckpointMismatch {
        what: what.into(),
        expected: expected.to_string(),
        found: found.to_string(),
    }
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
    /// step, and [`saved_records`] reads them back.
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
            .map(|(n, t)| (*n, to_vec(t)))
            .collect();
        if let Some(tw) = &self.twin {
            entries.extend(
                TWIN_TENSOR_NAMES
                    .iter()
                    .zip([&tw.critic, &tw.target, &tw.adam.m, &tw.adam.v])
                    .map(|(n, t)| (*n, to_vec(t))),
            );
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
        let mut agent = DdpgAgent::new(config, sc.obs_dim, &space)?;

        let (tensors, tensor_path) = read_tensor_file(dir, &sc.tensors)?;
        let (na, nc) = (agent.actor_layout.numel(), agent.critic_layout.numel());
        let mut names: Vec<&str> = TENSOR_NAMES.to_vec();
        let mut lens = vec![na, nc, na, nc, na, na, nc, nc];
        if agent.twin.is_some() {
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
        let dev = agent.device;
        let flat = |i: usize| Tensor::from_slice(&tensors[i].1).to_device(dev);
        agent.actor = param_tensor(&tensors[0].1, dev);
        agent.critic = param_tensor(&tensors[1].1, dev);
        agent.actor_target = flat(2);
        agent.critic_target = flat(3);
        agent.actor_adam = Adam {
            m: flat(4),
            v: flat(5),
            step: sc.actor_adam_step,
        };
        agent.critic_adam = Adam {
            m: flat(6),
            v: flat(7),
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
            tw.critic = param_tensor(&tensors[8].1, dev);
            tw.target = flat(9);
            tw.adam = Adam {
                m: flat(10),
                v: flat(11),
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

/// The agent configuration a checkpoint was saved with, read from its sidecar alone.
///
/// # Errors
/// [`DdpgError::Io`] without a sidecar, [`DdpgError::CorruptSidecar`] for one that
/// does not parse, [`DdpgError::CheckpointCorrupt`] for one that fails its digest,
/// [`DdpgError::CheckpointMismatch`] for another format or schema.
pub fn saved_config(dir: &Path) -> Result<DdpgConfig, DdpgError> {
    Ok(read_sidecar(dir)?.0.config)
}

/// The trainer counters saved in the checkpoint of `dir` (`None` when it saved none),
/// read from its sidecar alone (digest checked).
///
/// # Errors
/// As [`saved_config`].
pub fn saved_trainer(dir: &Path) -> Result<Option<TrainerState>, DdpgError> {
    Ok(read_sidecar(dir)?.0.trainer)
}

/// The records saved with the checkpoint of `dir` by [`DdpgAgent::save_checkpoint_with`]
/// (`None` when it saved none), read from its sidecar alone (digest checked).
///
/// # Errors
/// As [`saved_config`].
pub fn saved_records(dir: &Path) -> Result<Option<toml::Table>, DdpgError> {
    Ok(read_sidecar(dir)?.0.records)
}

/// Whether `dir` holds a checkpoint: [`Presence::Absent`] for no folder, an empty one or
/// the files of an interrupted first save; [`Presence::Saved`] when it has a sidecar.
///
/// # Errors
/// [`DdpgError::MissingSidecar`] for data files whose sidecar was lost (never a silent
/// fresh start), [`DdpgError::Io`] for an unreadable folder.
pub fn presence(dir: &Path) -> Result<Presence, DdpgError> {
    integrity::presence(dir, SIDECAR_FILE, is_data_file)
}

/// Removes the data files in `dir` that its sidecar does not name: what a save killed
/// between its first data file and its last removal leaves behind (the new save's files
/// before its sidecar was renamed, the previous save's after). For a caller that holds
/// the folder's lock, so that no save is in progress; a folder without a sidecar, or
/// whose sidecar does not verify, is left as it is (loading it reports why). Returns
/// the files removed.
pub fn remove_unreferenced_data_files(dir: &Path) -> Vec<PathBuf> {
    let Ok((sc, _)) = read_sidecar(dir) else {
        return Vec::new();
    };
    let mut keep = vec![sc.tensors.file.as_str()];
    keep.extend(sc.replay.as_ref().map(|r| r.file.as_str()));
    remove_data_files_except(dir, &keep)
}

/// Removes every data file of `dir` not in `keep`; returns those removed.
fn remove_data_files_except(dir: &Path, keep: &[&str]) -> Vec<PathBuf> {
    let Ok(rd) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if is_data_file(&name) && !keep.contains(&name.as_str()) {
            crash::point();
            if fs::remove_file(e.path()).is_ok() {
                removed.push(e.path());
            }
        }
    }
    removed
}

/// Whether `name` is a data file of a checkpoint (`tensors-*.bin`, `replay-*.bin`).
fn is_data_file(name: &str) -> bool {
    (name.starts_with("tensors-") || name.starts_with("replay-")) && name.ends_with(".bin")
}

/// Reads and parses the sidecar of `dir` and checks its format, schema version and
/// digest; returns it with its path.
fn read_sidecar(dir: &Path) -> Result<(Sidecar, PathBuf), DdpgError> {
    let side_path = dir.join(SIDECAR_FILE);
    let text = fs::read_to_string(&side_path).map_err(io_err(&side_path))?;
    let (digest, rest) = integrity::split_digest(&text);
    let sc: Sidecar = toml::from_str(&rest).map_err(|e| DdpgError::CorruptSidecar {
        file: side_path.clone(),
        source: Box::new(e),
    })?;
    if sc.format != FORMAT {
        return Err(mismatch("format", FORMAT, &sc.format));
    }
    match sc.schema_version {
        CHECKPOINT_SCHEMA_VERSION => {
            integrity::verify_digest(&side_path, digest.as_deref(), &rest)?;
        }
        // A sidecar of the legacy layout has no digest line and no caller's records: one
        // that has either was written by a later version and had its schema lowered
        // (schemas only go forward), which would skip the digest check.
        LEGACY_SCHEMA_VERSION if digest.is_none() && sc.records.is_none() => {}
        other => {
            return Err(mismatch("schema_version", CHECKPOINT_SCHEMA_VERSION, other));
        }
    }
    Ok((sc, side_path))
}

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
