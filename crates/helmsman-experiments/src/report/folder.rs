//! Result folders replaced as a whole: a command that writes a result folder over an
//! older one (`helmsman tune-los --out`, `helmsman verdict --out`, a fidelity search's
//! results) leaves the old result or the new one after a kill at any step, never a mix
//! of the two.
//!
//! [`FolderWriter`] writes the new files into a sibling staging folder
//! (`.<name>.helmsman-new`, each file synced), then commits in three steps: the old
//! folder is renamed to a backup sibling (`.<name>.helmsman-old`), the staged folder is
//! renamed into place, and the backup is removed. A kill between the two renames leaves
//! the old result under the backup name; the next writer of the folder
//! ([`FolderWriter::begin`], or [`recover`]) puts it back before anything else, and
//! removes a staging folder left by a writer that did not commit, or a backup left
//! after the new folder was in place.
//!
//! Only a folder that holds nothing but the writer's result is replaced: the writer
//! names the entries it owns, and a folder holding any other entry is refused before
//! anything is written (so that no training run or other file is ever removed with an
//! old result). One writer at a time: [`FolderWriter::begin`] takes the operating
//! system's lock on a sibling file (`.<name>.helmsman-lock`, which stays once a writer
//! has begun; the folder itself cannot hold the lock, as it is swapped by renames) and
//! holds it until the writer is committed or dropped; a second writer is refused at
//! once, naming the holder's process id. (The lock is on the file, not its name: a lock file deleted by
//! hand while a writer holds it lets a second one in.)
//!
//! A refused [`FolderWriter::begin`] leaves nothing it created: the folder is checked
//! before the lock is taken, and checked again holding it (a writer may have changed it
//! in between); refused then, the writer removes the lock file and the parent folders it
//! created, the lock file while it still holds it (on Unix; elsewhere the lock file
//! stays). A writer that locked a lock file removed so in the meantime finds it gone
//! from its name and tries again on the file now there.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result, read_err, write_err};

/// The suffix of the staging sibling of a result folder.
const NEW: &str = "helmsman-new";
/// The suffix of the backup sibling of a result folder.
const OLD: &str = "helmsman-old";
/// The suffix of the lock sibling of a result folder.
const LOCK: &str = "helmsman-lock";

/// The sibling of `out` named `.<name>.<suffix>`.
fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{name}.{suffix}"))
}

/// Puts back the result folder `out` that a kill between the two renames of a commit
/// left under its backup name, and removes the staging and backup siblings that an
/// interrupted writer left.
///
/// # Errors
/// [`Error::Write`] for a sibling that cannot be renamed or removed.
pub fn recover(out: &Path) -> Result<()> {
    let (new, old) = (sibling(out, NEW), sibling(out, OLD));
    if old.exists() {
        if out.exists() {
            // The new result is in place; the backup was not yet removed.
            std::fs::remove_dir_all(&old).map_err(write_err(&old))?;
        } else {
            std::fs::rename(&old, out).map_err(write_err(out))?;
        }
    }
    if new.exists() {
        std::fs::remove_dir_all(&new).map_err(write_err(&new))?;
    }
    Ok(())
}

/// A result folder being written: files go to the staging folder until
/// [`FolderWriter::commit`] replaces the old folder with it (see the module
/// documentation). Dropped without a commit, it removes its staging folder and leaves
/// the old result as it was.
#[derive(Debug)]
pub struct FolderWriter {
    out: PathBuf,
    staging: PathBuf,
    committed: bool,
    _held: crate::lock::Lock,
}

impl FolderWriter {
    /// Starts a new result for folder `out`, whose entries (top-level names) are those
    /// for which `owned` is true: recovers what an interrupted writer left
    /// ([`recover`]), refuses a folder holding anything else, and creates an empty
    /// staging folder.
    ///
    /// # Errors
    /// [`Error::Locked`] while another writer holds the folder, naming its process id;
    /// [`Error::NotAResultFolder`] naming the first entry that is not the writer's,
    /// [`Error::Read`] for an unreadable folder, [`Error::Write`] for a sibling that
    /// cannot be created, renamed or removed.
    pub fn begin(out: &Path, owned: impl Fn(&str) -> bool) -> Result<Self> {
        // A folder named without a last component (`.`, `..`): by its real path.
        let named;
        let out = if out.file_name().is_some() {
            out
        } else {
            named = out.canonicalize().map_err(write_err(out))?;
            &named
        };
        if out.file_name().is_none() {
            let e = std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a result folder");
            return Err(write_err(out)(e));
        }
        // Before anything is created: a refused writer leaves nothing behind. A folder
        // that vanishes meanwhile (another writer's commit) is checked under the lock.
        match check_entries(out, &owned) {
            Err(Error::Read { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {}
            checked => checked?,
        }
        let held = hold(out)?;
        if let Err(e) = recover(out).and_then(|()| check_entries(out, &owned)) {
            held.undo();
            return Err(e);
        }
        let staging = sibling(out, NEW);
        if let Err(e) = std::fs::create_dir_all(&staging) {
            held.undo();
            return Err(write_err(&staging)(e));
        }
        Ok(Self {
            out: out.to_path_buf(),
            staging,
            committed: false,
            _held: held.lock,
        })
    }

    /// Where the file `rel` will be once the result is committed (for messages).
    #[must_use]
    pub fn path(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.out.join(rel)
    }

    /// Writes `text` to the file `rel` of the new result (synced; folders created).
    ///
    /// # Errors
    /// [`Error::Write`] naming the staged file.
    pub fn write(&self, rel: impl AsRef<Path>, text: &str) -> Result<()> {
        super::write_text(&self.staging.join(rel), text)
    }

    /// Replaces the old result with the new one (see the module documentation).
    ///
    /// # Errors
    /// [`Error::Write`] for a rename or removal that fails; the old result is then in
    /// place, or under its backup name for the next writer to put back.
    pub fn commit(self) -> Result<()> {
        self.commit_steps(usize::MAX)
    }

    /// The writer gone as by a kill while staging: its staging folder stays, its lock
    /// is released (as the kernel releases a killed process's locks).
    #[cfg(test)]
    fn killed(mut self) {
        self.committed = true;
    }

    /// [`FolderWriter::commit`], stopped (as by a kill: nothing cleaned up) after `steps`
    /// of its three steps.
    fn commit_steps(mut self, steps: usize) -> Result<()> {
        let old = sibling(&self.out, OLD);
        self.committed = true;
        sync_dir(&self.staging);
        if self.out.exists() {
            std::fs::rename(&self.out, &old).map_err(write_err(&self.out))?;
        }
        if steps == 1 {
            return Ok(());
        }
        std::fs::rename(&self.staging, &self.out).map_err(write_err(&self.out))?;
        if let Some(parent) = self.out.parent() {
            sync_dir(parent);
        }
        if steps == 2 {
            return Ok(());
        }
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(write_err(&old))?;
        }
        Ok(())
    }
}

impl Drop for FolderWriter {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Refuses folder `out` when it holds an entry for which `owned` is false (naming the
/// first, sorted) or cannot be read (e.g. it is a file); a missing `out` passes.
fn check_entries(out: &Path, owned: impl Fn(&str) -> bool) -> Result<()> {
    if !out.exists() {
        return Ok(());
    }
    let entries = std::fs::read_dir(out).map_err(read_err(out))?;
    let mut names: Vec<String> = entries
        .map(|e| {
            e.map(|e| e.file_name().to_string_lossy().into_owned())
                .map_err(read_err(out))
        })
        .collect::<Result<_>>()?;
    names.sort();
    match names.into_iter().find(|n| !owned(n)) {
        Some(entry) => Err(Error::NotAResultFolder {
            dir: out.to_path_buf(),
            entry,
        }),
        None => Ok(()),
    }
}

/// How often [`hold`] tries again when its lock file was removed under it (each time by
/// a refused writer that created it; any real contention is a refusal at once).
const HOLD_TRIES: usize = 8;

/// A result folder's lock, with what taking it created.
#[derive(Debug)]
struct Held {
    lock: crate::lock::Lock,
    /// The lock file.
    path: PathBuf,
    /// Whether this writer created the lock file.
    created_file: bool,
    /// The folders this writer created for it, deepest first.
    created_dirs: Vec<PathBuf>,
}

impl Held {
    /// Releases the lock and removes what taking it created: the lock file while still
    /// holding it (so that no other writer can hold a lock on it alone: one that opened
    /// it meanwhile finds it gone when its lock is granted, see [`hold`]), then the
    /// folders that are left empty. Not on platforms where [`crate::lock::Lock::is_at`]
    /// cannot tell (not Unix): the lock file stays there.
    fn undo(self) {
        if cfg!(unix) && self.created_file {
            let _ = std::fs::remove_file(&self.path);
        }
        drop(self.lock);
        for dir in &self.created_dirs {
            let _ = std::fs::remove_dir(dir);
        }
    }
}

/// Takes the lock of result folder `out` (its sibling lock file, created with its parent
/// folder) and writes this process's id into it.
fn hold(out: &Path) -> Result<Held> {
    let path = sibling(out, LOCK);
    let mut created_dirs = Vec::new();
    if let Some(parent) = path.parent() {
        created_dirs = parent
            .ancestors()
            .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(parent).map_err(write_err(parent))?;
    }
    for _ in 0..HOLD_TRIES {
        let created_file = match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(_) => true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => false,
            Err(e) => return Err(write_err(&path)(e)),
        };
        let Some(lock) =
            crate::lock::try_lock(&path, crate::lock::Mode::Exclusive).map_err(write_err(&path))?
        else {
            return Err(Error::Locked {
                run: out.to_path_buf(),
                pid: crate::lock::holder_pid(&path),
            });
        };
        if !lock.is_at(&path).map_err(write_err(&path))? {
            // Removed by a refused writer after this one opened it: the lock guards nothing.
            continue;
        }
        let held = Held {
            lock,
            path,
            created_file,
            created_dirs,
        };
        // Informational only (the lock is the kernel's): the holder's id, for the message.
        if let Err(e) = std::fs::write(&held.path, format!("{}\n", std::process::id())) {
            let e = write_err(&held.path)(e);
            held.undo();
            return Err(e);
        }
        return Ok(held);
    }
    Err(Error::Locked {
        run: out.to_path_buf(),
        pid: crate::lock::holder_pid(&path),
    })
}

/// Syncs a folder's entries to disk (best effort: not every platform can).
fn sync_dir(dir: &Path) {
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("helmsman-folder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp");
        dir
    }

    /// Every file under `dir` with its text, sorted.
    fn files(dir: &Path) -> Vec<(String, String)> {
        let mut out = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).expect("read").flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    let rel = p.strip_prefix(dir).expect("inside").display().to_string();
                    out.push((rel, std::fs::read_to_string(&p).expect("text")));
                }
            }
        }
        out.sort();
        out
    }

    const REPORT: [&str; 3] = ["report.md", "report.csv", "parts"];

    fn write_result(out: &Path, tag: &str, parts: usize) -> FolderWriter {
        let w = FolderWriter::begin(out, |n| REPORT.contains(&n)).expect("begin");
        w.write("report.md", &format!("{tag} md")).expect("md");
        w.write("report.csv", &format!("{tag} csv")).expect("csv");
        for i in 0..parts {
            w.write(Path::new("parts").join(format!("{i}.md")), tag)
                .expect("part");
        }
        w
    }

    /// A kill before the commit, or after any of its steps, leaves the old result or the
    /// new one, whole; the next writer finds the folder as one of the two.
    #[test]
    fn a_kill_at_any_step_leaves_the_old_result_or_the_new_one() {
        let dir = temp("kill");
        let out = dir.join("result");
        write_result(&out, "old", 3).commit().expect("first result");
        let old = files(&out);
        let new = {
            let other = dir.join("other");
            write_result(&other, "new", 1).commit().expect("reference");
            files(&other)
        };
        assert_ne!(old, new);
        for steps in 0..=3 {
            let w = write_result(&out, "new", 1);
            match steps {
                // Killed while staging: the writer is gone, its staging folder stays.
                0 => w.killed(),
                s => w.commit_steps(s).expect("commit steps"),
            }
            // What a reader finds at once: the old result, the new one, or (between
            // the renames) none, the old one under its backup name.
            let now = if out.exists() {
                files(&out)
            } else {
                Vec::new()
            };
            assert!(
                now == old || now == new || (steps == 1 && now.is_empty()),
                "after {steps} steps: {now:?}"
            );
            recover(&out).expect("recover");
            let now = files(&out);
            let expect = if steps >= 2 { &new } else { &old };
            assert_eq!(&now, expect, "after {steps} steps, recovered");
            let names: Vec<_> = std::fs::read_dir(&dir)
                .expect("dir")
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            assert!(
                names.iter().all(|n| [
                    "result",
                    "other",
                    ".result.helmsman-lock",
                    ".other.helmsman-lock"
                ]
                .contains(&n.as_str())),
                "left behind: {names:?}"
            );
            // Back to the old result for the next step.
            write_result(&out, "old", 3).commit().expect("old again");
            assert_eq!(files(&out), old);
        }
        // A failed writer (dropped without commit) leaves the old result and no staging.
        drop(write_result(&out, "new", 1));
        assert_eq!(files(&out), old);
        assert!(!sibling(&out, NEW).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A second writer of a folder is refused while the first one is writing it, naming
    /// the first one's process id, and writes nothing; once the first is committed (or
    /// dropped), the next writer may begin.
    #[test]
    fn a_second_writer_is_refused_while_the_first_writes() {
        let dir = temp("second");
        let out = dir.join("result");
        write_result(&out, "old", 1).commit().expect("first result");
        let old = files(&out);
        let first = write_result(&out, "new", 2);
        let e = FolderWriter::begin(&out, |n| REPORT.contains(&n)).expect_err("second writer");
        assert!(
            matches!(&e, Error::Locked { run, pid: Some(p) } if run == &out && *p == std::process::id()),
            "{e}"
        );
        assert_eq!(files(&out), old);
        first.commit().expect("first commits");
        assert_ne!(files(&out), old);
        write_result(&out, "third", 1)
            .commit()
            .expect("the next writer");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The names in folder `dir`, sorted.
    fn listing(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("listing")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// A refused writer leaves its parent folder as it found it: no lock file, no
    /// staging folder, whatever refused it (a folder holding other entries, a file in the
    /// result's place, another writer holding the folder).
    #[test]
    fn a_refused_begin_leaves_the_parent_folder_unchanged() {
        let dir = temp("refused");
        let owned = |n: &str| REPORT.contains(&n);
        let foreign = dir.join("foreign");
        std::fs::create_dir_all(foreign.join("runs")).expect("a run");
        let file = dir.join("file");
        std::fs::write(&file, "not a folder").expect("file");
        let before = listing(&dir);
        assert!(matches!(
            FolderWriter::begin(&foreign, owned),
            Err(Error::NotAResultFolder { entry, .. }) if entry == "runs"
        ));
        assert!(matches!(
            FolderWriter::begin(&file, owned),
            Err(Error::Read { path, .. }) if path == file
        ));
        assert_eq!(listing(&dir), before);
        assert_eq!(listing(&foreign), ["runs"]);
        // Refused by another writer: the holder's lock file stays, nothing is added.
        let out = dir.join("result");
        let first = write_result(&out, "first", 1);
        let before = listing(&dir);
        assert!(matches!(
            FolderWriter::begin(&out, owned),
            Err(Error::Locked { .. })
        ));
        assert_eq!(listing(&dir), before);
        first.commit().expect("commit");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Refused only under the lock (a folder the recovery puts back holds another
    /// entry): the lock file that writer created is removed again, and the next writer
    /// of that name takes a lock on a file of its own.
    #[cfg(unix)]
    #[test]
    fn a_writer_refused_under_the_lock_removes_the_lock_file_it_created() {
        let dir = temp("refused-locked");
        let out = dir.join("result");
        let backup = sibling(&out, OLD);
        std::fs::create_dir_all(backup.join("runs")).expect("a hand-made backup");
        let e = FolderWriter::begin(&out, |n| REPORT.contains(&n)).expect_err("refused");
        assert!(
            matches!(&e, Error::NotAResultFolder { entry, .. } if entry == "runs"),
            "{e}"
        );
        // The backup was put back (recovery); no lock file was left.
        assert_eq!(listing(&dir), ["result"]);
        // Taking a lock creates missing parent folders; undone, they go again.
        let nested = dir.join("a").join("b").join("result");
        let held = hold(&nested).expect("hold");
        assert!(held.created_file && held.created_dirs.len() == 2);
        assert_eq!(
            crate::lock::holder_pid(&held.path),
            Some(std::process::id())
        );
        held.undo();
        assert_eq!(listing(&dir), ["result"]);
        // Nothing was created: nothing is removed.
        std::fs::remove_dir_all(&out).expect("clear");
        write_result(&out, "a", 1).commit().expect("a result");
        let held = hold(&out).expect("hold");
        assert!(!held.created_file && held.created_dirs.is_empty());
        held.undo();
        assert_eq!(listing(&dir), [".result.helmsman-lock", "result"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A folder holding anything but the writer's result is refused before anything is
    /// written, naming the entry.
    #[test]
    fn a_folder_holding_other_entries_is_refused_and_kept() {
        let dir = temp("foreign");
        let out = dir.join("result");
        std::fs::create_dir_all(out.join("runs").join("a")).expect("a run");
        std::fs::write(out.join("report.md"), "old").expect("old");
        let e = FolderWriter::begin(&out, |n| REPORT.contains(&n))
            .expect_err("a folder with runs")
            .to_string();
        assert!(
            e.contains("runs") && e.contains(&out.display().to_string()),
            "{e}"
        );
        assert!(out.join("runs").join("a").is_dir());
        assert_eq!(
            std::fs::read_to_string(out.join("report.md")).expect("r"),
            "old"
        );
        assert!(!sibling(&out, NEW).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
