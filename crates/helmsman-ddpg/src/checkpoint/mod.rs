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
use helmsman_rl::rng::RngState;
use helmsman_rl::{ExplorationState, TrainerState};
use serde::{Deserialize, Serialize};

use crate::DdpgError;
use crate::config::{DdpgConfig, DeviceRequest};

#[cfg(feature = "torch")]
mod agent_io;
pub mod crash;
pub mod integrity;

#[cfg(feature = "torch")]
pub(crate) use agent_io::read_nets;
pub use integrity::{FIRST_SAVE_MARKER, Presence, remove_stale_temp_files};

/// Version of the checkpoint layout written; loading another version is refused, except
/// [`LEGACY_SCHEMA_VERSION`].
pub const CHECKPOINT_SCHEMA_VERSION: u32 = 2;
/// The layout before the sidecar digest: still loaded, without the digest check.
pub const LEGACY_SCHEMA_VERSION: u32 = 1;
/// The sidecar's file name inside a checkpoint directory.
pub const SIDECAR_FILE: &str = "checkpoint.toml";
const FORMAT: &str = "helmsman-ddpg-checkpoint";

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

fn mismatch(what: impl Into<String>, expected: impl ToString, found: impl ToString) -> DdpgError {
    DdpgError::CheckpointMismatch {
        what: what.into(),
        expected: expected.to_string(),
        found: found.to_string(),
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

/// The records saved with the checkpoint of `dir` by [`DdpgAgent::save_checkpoint_with`](crate::DdpgAgent::save_checkpoint_with)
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
