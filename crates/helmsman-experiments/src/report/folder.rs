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
//! system's lock on a sibling file (`.<name>.helmsman-lock`, which stays; the folder
//! itself cannot hold the lock, as it is swapped by renames) and holds it until the
//! writer is committed or dropped; a second writer is refused at once, naming the
//! holder's process id. (The lock is on the file, not its name: helmsman never removes
//! it, and a lock file deleted by hand while a writer holds it lets a second one in.)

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
        let held = hold(out)?;
        recover(out)?;
        if out.exists() {
            let entries = std::fs::read_dir(out).map_err(read_err(out))?;
            let mut names: Vec<String> = entries
                .map(|e| {
                    e.map(|e| e.file_name().to_string_lossy().into_owned())
                        .map_err(read_err(out))
                })
                .collect::<Result<_>>()?;
            names.sort();
            if let Some(entry) = names.into_iter().find(|n| !owned(n)) {
                return Err(Error::NotAResultFolder {
                    dir: out.to_path_buf(),
                    entry,
                });
            }
        }
        let staging = sibling(out, NEW);
        std::fs::create_dir_all(&staging).map_err(write_err(&staging))?;
        Ok(Self {
            out: out.to_path_buf(),
            staging,
            committed: false,
            _held: held,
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

/// Takes the lock of result folder `out` (its sibling lock file, created with its parent
/// folder) and writes this process's id into it.
fn hold(out: &Path) -> Result<crate::lock::Lock> {
    let path = sibling(out, LOCK);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(write_err(parent))?;
    }
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(write_err(&path))?;
    let Some(held) =
        crate::lock::try_lock(&path, crate::lock::Mode::Exclusive).map_err(write_err(&path))?
    else {
        return Err(Error::Locked {
            run: out.to_path_buf(),
            pid: crate::lock::holder_pid(&path),
        });
    };
    // Informational only (the lock is the kernel's): the holder's id, for the message.
    use std::io::Write as _;
    file.set_len(0)
        .and_then(|()| writeln!(file, "{}", std::process::id()))
        .map_err(write_err(&path))?;
    Ok(held)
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
