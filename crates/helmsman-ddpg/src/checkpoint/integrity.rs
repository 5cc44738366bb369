//! Integrity of checkpoint folders: the digest line of a sidecar, the marker of a first
//! save in progress (so that a lost sidecar is told apart from a save that never
//! finished), and the removal of temporary files that interrupted writes left behind.
//!
//! - **Digest.** A sidecar's first key is `digest = "fnv1a64:<16 hex digits>"`, the
//!   FNV-1a 64-bit hash of the sidecar's text without that line. The sidecar records the
//!   hash of every data file it names, so the digest covers the counters, the
//!   configuration and, through those hashes, the tensors and the replay buffer. An
//!   edited or damaged sidecar fails its digest on load. (FNV-1a guards against edits
//!   and damage, not against someone forging a checkpoint on purpose.)
//! - **First save.** A save into a folder without a sidecar first writes
//!   [`FIRST_SAVE_MARKER`] and removes it once the sidecar is in place. A folder with
//!   data files, no sidecar and no marker has lost its sidecar: [`super::presence`]
//!   reports it as an error instead of an empty folder.
//! - **Temporary files.** [`super::write_atomic`] writes `.<name>.tmp-<pid>` and renames
//!   it; a kill between the two leaves the temporary file. [`remove_stale_temp_files`]
//!   removes those of processes that are no longer alive (or all of them, for a caller
//!   that holds the folder's lock).

use std::fs;
use std::path::{Path, PathBuf};

use helmsman_rl::replay::{FNV_OFFSET, fnv1a};

use crate::DdpgError;

/// Marker file of a first save in progress in a checkpoint folder.
pub const FIRST_SAVE_MARKER: &str = ".first-save";
const DIGEST_LINE: &str = "digest = \"";
const DIGEST_PREFIX: &str = "fnv1a64:";

/// What a checkpoint folder holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Presence {
    /// No checkpoint: no folder, a folder without data files, or only the files of a
    /// first save that was interrupted.
    Absent,
    /// A sidecar (loading checks it and the files it names).
    Saved,
}

/// The digest of a sidecar's text (without its digest line).
fn digest_of(text: &str) -> String {
    format!("{DIGEST_PREFIX}{:016x}", fnv1a(FNV_OFFSET, text.as_bytes()))
}

/// `text` with its digest line inserted after the leading comment lines.
#[cfg_attr(not(feature = "torch"), allow(dead_code))]
pub(crate) fn with_digest(text: &str) -> String {
    let digest = digest_of(text);
    let mut split = 0;
    for line in text.split_inclusive('\n') {
        if !line.starts_with('#') {
            break;
        }
        split += line.len();
    }
    format!(
        "{}{DIGEST_LINE}{digest}\"\n{}",
        &text[..split],
        &text[split..]
    )
}

/// A sidecar's text split into its recorded digest (if it has a digest line) and the
/// rest, which is what the digest covers and what is parsed.
pub(crate) fn split_digest(text: &str) -> (Option<String>, String) {
    let mut rest = String::with_capacity(text.len());
    let mut recorded = None;
    for line in text.split_inclusive('\n') {
        match line.strip_prefix(DIGEST_LINE) {
            Some(v) if recorded.is_none() => {
                recorded = Some(v.trim_end().trim_end_matches('"').to_owned());
            }
            _ => rest.push_str(line),
        }
    }
    (recorded, rest)
}

/// Checks the digest of sidecar `file` (`recorded`, and the text it covers).
///
/// # Errors
/// [`DdpgError::CheckpointCorrupt`] naming the file when the digest is missing or does
/// not match.
pub(crate) fn verify_digest(
    file: &Path,
    recorded: Option<&str>,
    rest: &str,
) -> Result<(), DdpgError> {
    let corrupt = |reason: String| DdpgError::CheckpointCorrupt {
        file: file.to_path_buf(),
        reason,
    };
    let Some(recorded) = recorded else {
        return Err(corrupt(
            "no digest line: the sidecar was edited or damaged; restore it, or delete the \
             folder to start this agent again"
                .into(),
        ));
    };
    let computed = digest_of(rest);
    if recorded == computed {
        Ok(())
    } else {
        Err(corrupt(format!(
            "digest mismatch (recorded {recorded}, computed {computed}): the sidecar was \
             edited or damaged; restore it, or delete the folder to start this agent again"
        )))
    }
}

/// Whether `dir` holds a checkpoint with sidecar `sidecar`; `is_data` tells the names of
/// its data files (or folders).
///
/// # Errors
/// [`DdpgError::MissingSidecar`] for data files without a sidecar that no interrupted
/// first save explains; [`DdpgError::Io`] for an unreadable folder.
pub(crate) fn presence(
    dir: &Path,
    sidecar: &str,
    is_data: impl Fn(&str) -> bool,
) -> Result<Presence, DdpgError> {
    let side = dir.join(sidecar);
    if side.is_file() {
        return Ok(Presence::Saved);
    }
    if !dir.is_dir() || dir.join(FIRST_SAVE_MARKER).is_file() {
        return Ok(Presence::Absent);
    }
    let io = |source| DdpgError::Io {
        path: dir.to_path_buf(),
        source,
    };
    for e in fs::read_dir(dir).map_err(io)? {
        let e = e.map_err(io)?;
        if is_data(&e.file_name().to_string_lossy()) {
            return Err(DdpgError::MissingSidecar {
                sidecar: side,
                data: e.path(),
            });
        }
    }
    Ok(Presence::Absent)
}

/// Writes the first-save marker into `dir` when it has no `sidecar` yet.
///
/// # Errors
/// [`DdpgError::Io`].
#[cfg_attr(not(feature = "torch"), allow(dead_code))]
pub(crate) fn begin_save(dir: &Path, sidecar: &str) -> Result<(), DdpgError> {
    if dir.join(sidecar).is_file() {
        return Ok(());
    }
    super::write_atomic(
        &dir.join(FIRST_SAVE_MARKER),
        b"a first save into this checkpoint folder is in progress or was interrupted\n",
    )
}

/// Removes the first-save marker of `dir` (once its sidecar is written).
#[cfg_attr(not(feature = "torch"), allow(dead_code))]
pub(crate) fn end_save(dir: &Path) {
    let marker = dir.join(FIRST_SAVE_MARKER);
    if marker.exists() {
        super::crash::point();
        let _ = fs::remove_file(marker);
    }
}

/// The process id in the name of a temporary file of [`super::write_atomic`]
/// (`.<name>.tmp-<pid>`), or `None` for any other name.
fn temp_pid(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    let (_, pid) = name.rsplit_once(".tmp-")?;
    pid.parse().ok()
}

/// Whether process `pid` is alive. Where that cannot be told (no `/proc`), every
/// process counts as alive, so nothing of a running writer is removed.
fn alive(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new("/proc").join(pid.to_string()).exists()
}

/// Removes the temporary files of interrupted atomic writes in `dir` (not in its
/// subfolders): those whose writer process is no longer alive, or, with `all` (for a
/// caller holding the folder's lock, so that no other process writes there), those of
/// every other process. Returns the files removed; files that cannot be removed stay.
pub fn remove_stale_temp_files(dir: &Path, all: bool) -> Vec<PathBuf> {
    let Ok(rd) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let own = std::process::id();
    rd.flatten()
        .filter(|e| {
            temp_pid(&e.file_name().to_string_lossy())
                .is_some_and(|pid| pid != own && (all || !alive(pid)))
        })
        .map(|e| e.path())
        .filter(|p| fs::remove_file(p).is_ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_covers_every_line_but_its_own() {
        let text = "# comment\nupdates = 5\n[config]\nseed = 1\n";
        let signed = with_digest(text);
        let lines: Vec<&str> = signed.lines().collect();
        assert_eq!(lines[0], "# comment");
        assert!(lines[1].starts_with("digest = \"fnv1a64:"), "{signed}");
        let (recorded, rest) = split_digest(&signed);
        assert_eq!(rest, text);
        let file = Path::new("checkpoint.toml");
        verify_digest(file, recorded.as_deref(), &rest).expect("untouched");
        let edited = signed.replace("updates = 5", "updates = 6");
        let (recorded, rest) = split_digest(&edited);
        let e = verify_digest(file, recorded.as_deref(), &rest).expect_err("edited");
        assert!(e.to_string().contains("digest mismatch"), "{e}");
        let (recorded, rest) = split_digest(text);
        assert!(recorded.is_none());
        let e = verify_digest(file, None, &rest).expect_err("no digest");
        assert!(e.to_string().contains("no digest line"), "{e}");
        // The digest is FNV-1a 64 of the text without the digest line (independent
        // check of one value: the empty text hashes to the offset basis).
        assert_eq!(digest_of(""), "fnv1a64:cbf29ce484222325");
    }

    #[test]
    fn temporary_files_of_dead_processes_are_removed() {
        let dir = std::env::temp_dir().join(format!("helmsman-ddpg-tmp-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("dir");
        // A pid above the kernel's maximum (2^22) is never alive.
        let dead = dir.join(".tensors-ab.bin.tmp-4999999");
        let own = dir.join(format!(".checkpoint.toml.tmp-{}", std::process::id()));
        let other = dir.join("tensors-ab.bin");
        for p in [&dead, &own, &other] {
            fs::write(p, b"x").expect("write");
        }
        assert_eq!(temp_pid(".a.tmp-12"), Some(12));
        assert_eq!(temp_pid("a.tmp-12"), None);
        assert_eq!(temp_pid(".a.tmp-x"), None);
        assert!(alive(std::process::id()));
        let removed = remove_stale_temp_files(&dir, false);
        if Path::new("/proc/self").exists() {
            assert_eq!(removed, vec![dead.clone()]);
            assert!(!dead.exists());
        }
        assert!(
            own.exists() && other.exists(),
            "a live writer's file is kept"
        );
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn data_without_a_sidecar_is_an_error_unless_a_first_save_was_interrupted() {
        let dir = std::env::temp_dir().join(format!("helmsman-ddpg-pres-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let data = |n: &str| n.starts_with("tensors-");
        assert_eq!(
            presence(&dir, "s.toml", data).expect("none"),
            Presence::Absent
        );
        fs::create_dir_all(&dir).expect("dir");
        assert_eq!(
            presence(&dir, "s.toml", data).expect("empty"),
            Presence::Absent
        );
        fs::write(dir.join("tensors-1.bin"), b"x").expect("w");
        let e = presence(&dir, "s.toml", data).expect_err("sidecar lost");
        assert!(
            matches!(&e, DdpgError::MissingSidecar { sidecar, .. } if *sidecar == dir.join("s.toml")),
            "{e}"
        );
        begin_save(&dir, "s.toml").expect("marker");
        assert_eq!(
            presence(&dir, "s.toml", data).expect("interrupted first save"),
            Presence::Absent
        );
        fs::write(dir.join("s.toml"), b"").expect("w");
        end_save(&dir);
        assert!(!dir.join(FIRST_SAVE_MARKER).exists());
        assert_eq!(
            presence(&dir, "s.toml", data).expect("saved"),
            Presence::Saved
        );
        let _ = fs::remove_dir_all(&dir);
    }
}
