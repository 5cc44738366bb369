//! Population checkpoints: every member as a single-agent checkpoint, one generation at a
//! time.
//!
//! A population checkpoint is a directory holding
//!
//! - `population.toml` — format name, schema version, member count, update count and the
//!   generation folder the members are in;
//! - `gen-<g>/member-<i>/` — member `i` as an ordinary single-agent checkpoint
//!   ([`crate::DdpgAgent::save_checkpoint`], with its trainer counters), which
//!   [`crate::DdpgAgent::load_checkpoint`] reads unchanged.
//!
//! A save writes a new generation and then renames the sidecar over the old one, so an
//! interrupted save leaves the previous generation loadable; other generations are removed
//! after the sidecar is written. As a member's sidecar, `population.toml` carries a digest
//! of itself (schema 2; schema 1, without it, still loads), and a folder with generations
//! but no `population.toml` is an error ([`Population::presence`]), not an empty one.
//! Loading stacks the members again ([`Population::from_agents`]): training continues
//! bitwise as if never stopped (CPU, same thread count, replay buffers included).

use std::fs;
use std::path::{Path, PathBuf};

use helmsman_rl::TrainerState;
use serde::{Deserialize, Serialize};

use super::Population;
use crate::checkpoint::{LoadOptions, Presence, integrity, remove_stale_temp_files, write_atomic};
use crate::{DdpgAgent, DdpgError};

/// The population sidecar's file name inside a checkpoint directory.
pub const POPULATION_SIDECAR_FILE: &str = "population.toml";
const FORMAT: &str = "helmsman-ddpg-population";
const SCHEMA: u32 = 2;
/// The layout before the digest: still loaded, without the digest check.
const LEGACY_SCHEMA: u32 = 1;

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    format: String,
    schema_version: u32,
    members: usize,
    updates: u64,
    generation: u64,
}

fn gen_dir(dir: &Path, generation: u64) -> PathBuf {
    dir.join(format!("gen-{generation}"))
}

fn member_dir(gdir: &Path, i: usize) -> PathBuf {
    gdir.join(format!("member-{i:03}"))
}

fn read_sidecar(dir: &Path) -> Result<Sidecar, DdpgError> {
    let path = dir.join(POPULATION_SIDECAR_FILE);
    let text = fs::read_to_string(&path).map_err(|source| DdpgError::Io {
        path: path.clone(),
        source,
    })?;
    let (digest, rest) = integrity::split_digest(&text);
    let sc: Sidecar = toml::from_str(&rest).map_err(|e| DdpgError::CorruptSidecar {
        file: path.clone(),
        source: Box::new(e),
    })?;
    // A legacy sidecar has no digest line: one with it had its schema lowered.
    let legacy = sc.schema_version == LEGACY_SCHEMA && digest.is_none();
    if sc.format != FORMAT || !(sc.schema_version == SCHEMA || legacy) {
        return Err(DdpgError::CheckpointMismatch {
            what: "population checkpoint format and schema".into(),
            expected: format!("{FORMAT} {SCHEMA}"),
            found: format!("{} {}", sc.format, sc.schema_version),
        });
    }
    if !legacy {
        integrity::verify_digest(&path, digest.as_deref(), &rest)?;
    }
    Ok(sc)
}

impl Population {
    /// Saves the whole population into `dir` (created if missing): every member with its
    /// replay buffer if `include_replay` (needed for an exact resume) and, if given, its
    /// trainer counters (`trainers[i]` for member `i`).
    ///
    /// # Errors
    /// [`DdpgError::PopulationSize`] for a wrong number of trainer states,
    /// [`DdpgError::Io`] if a file cannot be written (the previous checkpoint in `dir`
    /// then stays loadable), the errors of [`Population::presence`] and of reading the
    /// previous sidecar (a damaged one is not silently overwritten).
    pub fn save_checkpoint(
        &self,
        dir: &Path,
        include_replay: bool,
        trainers: Option<&[TrainerState]>,
    ) -> Result<(), DdpgError> {
        if let Some(t) = trainers {
            if t.len() != self.len() {
                return Err(DdpgError::PopulationSize {
                    what: "trainer states",
                    got: t.len(),
                    expected: self.len(),
                });
            }
        }
        let generation = match Self::presence(dir)? {
            Presence::Saved => read_sidecar(dir)?.generation + 1,
            Presence::Absent => 0,
        };
        std::fs::create_dir_all(dir).map_err(|source| DdpgError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        remove_stale_temp_files(dir, false);
        integrity::begin_save(dir, POPULATION_SIDECAR_FILE)?;
        let gdir = gen_dir(dir, generation);
        for i in 0..self.len() {
            self.member_agent(i)?
                .save_checkpoint(
                    &member_dir(&gdir, i),
                    include_replay,
                    trainers.map(|t| &t[i]),
                )
                .map_err(|e| e.in_member(i))?;
        }
        let sc = Sidecar {
            format: FORMAT.into(),
            schema_version: SCHEMA,
            members: self.len(),
            updates: self.updates,
            generation,
        };
        let path = dir.join(POPULATION_SIDECAR_FILE);
        let text = toml::to_string(&sc).map_err(|e| DdpgError::Serialize {
            path: path.clone(),
            source: Box::new(e),
        })?;
        write_atomic(&path, integrity::with_digest(&text).as_bytes())?;
        integrity::end_save(dir);
        if let Ok(rd) = fs::read_dir(dir) {
            let keep = format!("gen-{generation}");
            for e in rd.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with("gen-") && name != keep {
                    crate::checkpoint::crash::point();
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
        Ok(())
    }

    /// Loads a population saved by [`Population::save_checkpoint`]; returns it with the
    /// members' trainer counters (`None` where a member saved none). `options` apply to
    /// every member.
    ///
    /// # Errors
    /// As [`DdpgAgent::load_checkpoint`] (attributed to the member),
    /// [`DdpgError::CheckpointMismatch`] for another format or a member count or update
    /// count that disagrees with the sidecar.
    pub fn load_checkpoint(
        dir: &Path,
        options: &LoadOptions,
    ) -> Result<(Self, Vec<Option<TrainerState>>), DdpgError> {
        remove_stale_temp_files(dir, false);
        let sc = read_sidecar(dir)?;
        let gdir = gen_dir(dir, sc.generation);
        let mut agents = Vec::with_capacity(sc.members);
        let mut trainers = Vec::with_capacity(sc.members);
        for i in 0..sc.members {
            let (a, t) = DdpgAgent::load_checkpoint(&member_dir(&gdir, i), options)
                .map_err(|e| e.in_member(i))?;
            agents.push(a);
            trainers.push(t);
        }
        let pop = Self::from_agents(agents)?;
        if pop.updates != sc.updates {
            return Err(DdpgError::CheckpointMismatch {
                what: "population update count".into(),
                expected: sc.updates.to_string(),
                found: pop.updates.to_string(),
            });
        }
        Ok((pop, trainers))
    }

    /// Whether `dir` holds a population checkpoint (see
    /// [`crate::checkpoint::presence`]).
    ///
    /// # Errors
    /// [`DdpgError::MissingSidecar`] for generation folders whose `population.toml` was
    /// lost; [`DdpgError::Io`] for an unreadable folder.
    pub fn presence(dir: &Path) -> Result<Presence, DdpgError> {
        integrity::presence(dir, POPULATION_SIDECAR_FILE, |n| n.starts_with("gen-"))
    }

    /// The directory of member `i`'s single-agent checkpoint inside the population
    /// checkpoint `dir` (for reading one member without the others).
    ///
    /// # Errors
    /// As reading the sidecar; an index past the member count.
    pub fn member_checkpoint_dir(dir: &Path, i: usize) -> Result<PathBuf, DdpgError> {
        let sc = read_sidecar(dir)?;
        if i >= sc.members {
            return Err(DdpgError::PopulationSize {
                what: "member index",
                got: i + 1,
                expected: sc.members,
            });
        }
        Ok(member_dir(&gen_dir(dir, sc.generation), i))
    }
}
