//! The benchmark runs an interrupted `helmsman fidelity` had finished, kept beside its
//! result folder so that the same command run again resumes with the runs still to do.
//!
//! The finished runs are written atomically to `.<out>.helmsman-partial/fidelity-runs.csv`
//! every few runs and when a stop is requested: one line per run, named by everything its
//! numbers depend on (the version, the run's settings, the step budgets), each number in
//! shortest round-trip text, under a digest of all lines. A rerun takes a kept run only
//! when the file's digest matches and the line's name is the one it would compute; a
//! file that does not match is ignored and every run done again. The folder is removed
//! once the result folder is written.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::simulate::{RunScores, SimKey};
use crate::error::Result;

/// The file of the kept runs inside the partial folder.
const FILE: &str = "fidelity-runs.csv";

/// The finished runs of one result folder.
#[derive(Debug)]
pub struct KeptRuns {
    dir: PathBuf,
    runs: Mutex<BTreeMap<String, RunScores>>,
}

/// The name of a run in the file: everything its numbers depend on.
#[must_use]
pub fn name(key: &SimKey, limits: [usize; 3]) -> String {
    format!("{}|{key:?}|{limits:?}", env!("CARGO_PKG_VERSION"))
}

fn line(name: &str, r: &RunScores) -> String {
    let mut s = format!("{name}\t");
    for v in r.scores.iter().flatten() {
        let _ = write!(s, "{v:?},");
    }
    let _ = writeln!(s, "{},{}", r.steps, r.reached_end);
    s
}

fn parse_line(l: &str) -> Option<(String, RunScores)> {
    let (name, numbers) = l.split_once('\t')?;
    let f: Vec<&str> = numbers.split(',').collect();
    if f.len() != 11 {
        return None;
    }
    let mut scores = [[0.0; 3]; 3];
    for (i, s) in scores.iter_mut().flatten().enumerate() {
        *s = f[i].parse().ok()?;
    }
    let r = RunScores {
        scores,
        steps: f[9].parse().ok()?,
        reached_end: f[10].parse().ok()?,
    };
    Some((name.to_owned(), r))
}

fn parse(text: &str) -> Option<BTreeMap<String, RunScores>> {
    let (head, body) = text.split_once('\n')?;
    if head.strip_prefix("digest = ")? != crate::study::file::digest(body) {
        return None;
    }
    body.lines().map(parse_line).collect()
}

impl KeptRuns {
    /// The runs kept beside result folder `out` (none when there is no readable, matching
    /// file; nothing is created).
    #[must_use]
    pub fn of(out: &Path) -> Self {
        let dir = crate::report::partial_dir(out);
        let runs = std::fs::read_to_string(dir.join(FILE))
            .ok()
            .and_then(|t| parse(&t))
            .unwrap_or_default();
        Self {
            dir,
            runs: Mutex::new(runs),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, RunScores>> {
        self.runs
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The kept run named `name`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<RunScores> {
        self.lock().get(name).copied()
    }

    /// Keeps a finished run (in memory; [`KeptRuns::save`] writes them).
    pub fn put(&self, name: String, r: RunScores) {
        self.lock().insert(name, r);
    }

    /// Runs kept.
    #[must_use]
    pub fn count(&self) -> usize {
        self.lock().len()
    }

    /// The partial folder.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes the kept runs (atomically: temporary file, fsync, rename).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save(&self) -> Result<()> {
        let body: String = self.lock().iter().map(|(n, r)| line(n, r)).collect();
        let text = format!("digest = {}\n{body}", crate::study::file::digest(&body));
        crate::report::write_text(&self.dir.join(FILE), &text)
    }

    /// Removes the partial folder (once the result is written).
    ///
    /// # Errors
    /// The folder cannot be removed.
    pub fn clear(&self) -> Result<()> {
        crate::report::remove_folder(&self.dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_runs_read_back_bit_for_bit_and_a_changed_file_is_ignored() {
        let out = std::env::temp_dir().join(format!("helmsman-fid-kept-{}", std::process::id()));
        let k = KeptRuns::of(&out);
        let _ = k.clear();
        let r = RunScores {
            scores: [
                [0.1 + 0.2, -1.5, 1e-300],
                [f64::NAN, 2.0, 3.0],
                [4.0, 5.0, 1.0 / 3.0],
            ],
            steps: 2999,
            reached_end: true,
        };
        k.put("a|x".into(), r);
        k.save().expect("save");
        let back = KeptRuns::of(&out);
        assert_eq!(back.count(), 1);
        let b = back.get("a|x").expect("kept");
        for (x, y) in b.scores.iter().flatten().zip(r.scores.iter().flatten()) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        assert_eq!((b.steps, b.reached_end), (2999, true));
        assert!(back.get("a|y").is_none());
        // An edited number without a matching digest: nothing is kept.
        let f = back.dir().join(FILE);
        let text = std::fs::read_to_string(&f).expect("file");
        std::fs::write(&f, text.replace("2999", "2998")).expect("edit");
        assert_eq!(KeptRuns::of(&out).count(), 0);
        back.clear().expect("clear");
        assert!(!back.dir().exists());
    }
}
