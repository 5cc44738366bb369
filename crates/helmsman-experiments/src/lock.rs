//! One writer by the operating system: advisory locks (`flock`) held for the life of a
//! guard value and released by the kernel when the process ends, however it ends.
//! A lock is never a file's presence: deleting a lock file lets no second writer in.
//!
//! - a training run locks its own folder ([`crate::run_store::RunDir::lock`]);
//! - a study locks its results folder: the whole study (and its report) exclusively, a
//!   job of a Slurm array (a tuning, a training) shared, so the jobs of one array run
//!   side by side and no second whole study runs beside them;
//! - a replaced result folder ([`crate::report::FolderWriter`]) locks a sibling file,
//!   as the folder itself is swapped by renames while it is written.
//!
//! ```
//! use helmsman_experiments::lock::{self, Mode};
//! let dir = std::env::temp_dir().join(format!("helmsman-lock-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let first = lock::try_lock(&dir, Mode::Exclusive)?;
//! assert!(first.is_some());
//! // A second exclusive or shared lock is refused while the first is held …
//! assert!(lock::try_lock(&dir, Mode::Shared)?.is_none());
//! drop(first);
//! // … and shared locks go together.
//! let a = lock::try_lock(&dir, Mode::Shared)?;
//! let b = lock::try_lock(&dir, Mode::Shared)?;
//! assert!(a.is_some() && b.is_some());
//! # drop((a, b));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), std::io::Error>(())
//! ```

use std::fs::{File, TryLockError};
use std::path::Path;

/// How a lock is shared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Mode {
    /// One holder only, and no shared holder beside it.
    Exclusive,
    /// Any number of shared holders, and no exclusive one beside them.
    Shared,
}

/// A held lock; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct Lock {
    _file: File,
}

/// Takes the lock on `path` (a folder, or an existing file) at once, or returns `None`
/// when another holder's lock stands in the way. Never waits.
///
/// # Errors
/// The I/O error of opening `path` or of the lock call itself (e.g. a file system
/// without locks).
pub fn try_lock(path: &Path, mode: Mode) -> std::io::Result<Option<Lock>> {
    let file = File::open(path)?;
    let taken = match mode {
        Mode::Exclusive => file.try_lock(),
        Mode::Shared => file.try_lock_shared(),
    };
    match taken {
        Ok(()) => Ok(Some(Lock { _file: file })),
        Err(TryLockError::WouldBlock) => Ok(None),
        Err(TryLockError::Error(e)) => Err(e),
    }
}

impl Lock {
    /// Whether the locked file is still the one named `path` (same device and inode), so
    /// that a lock taken on a file another writer removed between this one's opening and
    /// locking it is told apart from the lock on the file now at `path`. Always true
    /// where the platform does not say (not Unix).
    ///
    /// # Errors
    /// The I/O error of reading the locked file's or `path`'s metadata, other than
    /// `path` not existing (then false).
    pub fn is_at(&self, path: &Path) -> std::io::Result<bool> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt as _;
            let held = self._file.metadata()?;
            match std::fs::metadata(path) {
                Ok(now) => Ok(now.dev() == held.dev() && now.ino() == held.ino()),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
                Err(e) => Err(e),
            }
        }
        #[cfg(not(unix))]
        {
            let _ = path;
            Ok(true)
        }
    }
}

/// The process id a lock's holder wrote into `path` (its lock file: the id as decimal
/// text, surrounding whitespace ignored), for a refusal's message; `None` when the
/// file cannot be read or holds no process id (empty, or anything else). Informational
/// only: the lock is the kernel's, never this text.
#[must_use]
pub fn holder_pid(path: &Path) -> Option<u32> {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.trim().parse().ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_holder_pid_is_read_from_a_lock_file_and_nothing_else_passes_for_one() {
        let dir = std::env::temp_dir().join(format!("helmsman-lock-holder-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp");
        let file = dir.join("lock");
        std::fs::write(&file, "4242\n").expect("pid");
        assert_eq!(holder_pid(&file), Some(4242));
        std::fs::write(&file, "  17 ").expect("pid");
        assert_eq!(holder_pid(&file), Some(17));
        for bad in [
            "",
            "\n",
            "pid 12\n",
            "12 13\n",
            "-3\n",
            "1.5\n",
            "99999999999\n",
        ] {
            std::fs::write(&file, bad).expect("garbage");
            assert_eq!(holder_pid(&file), None, "{bad:?}");
        }
        std::fs::write(&file, [0xff, 0xfe, b'1']).expect("not text");
        assert_eq!(holder_pid(&file), None);
        assert_eq!(holder_pid(&dir.join("absent")), None);
        // A folder is no lock file either.
        assert_eq!(holder_pid(&dir), None);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn a_lock_knows_whether_its_file_is_still_the_one_at_its_path() {
        let dir = std::env::temp_dir().join(format!("helmsman-lock-at-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp");
        let file = dir.join("lock");
        std::fs::write(&file, "").expect("lock file");
        let held = try_lock(&file, Mode::Exclusive)
            .expect("lock")
            .expect("free");
        assert!(held.is_at(&file).expect("at"));
        // Rewritten in place: still the same file.
        std::fs::write(&file, "12\n").expect("rewrite");
        assert!(held.is_at(&file).expect("at"));
        assert!(!held.is_at(&dir).expect("another file"));
        std::fs::remove_file(&file).expect("remove");
        assert!(!held.is_at(&file).expect("removed"));
        // A new file under the old name is another file, free to lock.
        std::fs::write(&file, "").expect("new lock file");
        assert!(!held.is_at(&file).expect("replaced"));
        let other = try_lock(&file, Mode::Exclusive).expect("lock");
        assert!(other.is_some_and(|o| o.is_at(&file).expect("at")));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
