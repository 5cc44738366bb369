//! The sweeps an interrupted `helmsman tune-los` had finished, kept so that the same
//! command run again resumes with the sweeps still to do.
//!
//! Each finished sweep (one law in one cell of the study) is written atomically to
//! `.<out>.helmsman-partial/<law>-<cell>.csv`, beside the result folder `<out>`, under a
//! key: the digest of everything the sweep's numbers depend on (the version, the study's
//! digest, the cell, the identified base tuning, the grid's points).
//! A rerun takes a kept sweep only when its key is the one it would compute and its
//! rows are as many as the grid's points, each number read back to the same bits
//! (shortest round-trip text); anything else is swept again. The folder is removed once
//! the result is committed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Result, write_err};
use crate::tuning::{GridPoint, Tuning};

/// The kept sweeps of one result folder.
#[derive(Debug)]
pub struct Partial {
    dir: PathBuf,
}

/// One kept sweep: its points and the seconds it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Kept {
    /// The grid points, in the grid's order.
    pub points: Vec<GridPoint>,
    /// Wall time of the sweep when it ran, s.
    pub secs: f64,
}

impl Partial {
    /// The kept sweeps of result folder `out` (its sibling folder; nothing is created).
    #[must_use]
    pub fn of(out: &Path) -> Self {
        Self {
            dir: crate::report::partial_dir(out),
        }
    }

    fn file(&self, block: &str) -> PathBuf {
        self.dir.join(format!("{block}.csv"))
    }

    /// The sweep kept for `block` under `key`, when it holds one number set per point
    /// of `grid` (with `benchmarks` benchmark scores each).
    #[must_use]
    pub fn get(&self, block: &str, key: &str, grid: &[Tuning], benchmarks: usize) -> Option<Kept> {
        let text = std::fs::read_to_string(self.file(block)).ok()?;
        let mut lines = text.lines();
        if lines.next()? != format!("key = {key}") {
            return None;
        }
        let secs: f64 = lines.next()?.strip_prefix("secs = ")?.parse().ok()?;
        let rows: Vec<&str> = lines.collect();
        if rows.len() != grid.len() {
            return None;
        }
        let points = rows
            .iter()
            .zip(grid)
            .map(|(row, &at)| {
                let numbers: Vec<f64> = row
                    .split(',')
                    .map(str::parse)
                    .collect::<std::result::Result<_, _>>()
                    .ok()?;
                let (&validation, benchmark) = numbers.split_first()?;
                (benchmark.len() == benchmarks).then(|| GridPoint {
                    at,
                    validation,
                    benchmark: benchmark.to_vec(),
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Kept { points, secs })
    }

    /// Keeps the finished sweep of `block` under `key` (atomically).
    ///
    /// # Errors
    /// [`crate::Error::Write`].
    pub fn put(&self, block: &str, key: &str, kept: &Kept) -> Result<()> {
        let mut s = format!("key = {key}\nsecs = {:?}\n", kept.secs);
        for p in &kept.points {
            let _ = write!(s, "{:?}", p.validation);
            for b in &p.benchmark {
                let _ = write!(s, ",{b:?}");
            }
            s.push('\n');
        }
        std::fs::create_dir_all(&self.dir).map_err(write_err(&self.dir))?;
        let path = self.file(block);
        helmsman_ddpg::checkpoint::write_atomic(&path, s.as_bytes()).map_err(|source| {
            crate::Error::Agent {
                what: "could not write",
                path,
                source,
            }
        })
    }

    /// How many sweeps are kept.
    #[must_use]
    pub fn count(&self) -> usize {
        std::fs::read_dir(&self.dir).map_or(0, |d| {
            d.flatten()
                .filter(|e| e.path().extension().is_some_and(|x| x == "csv"))
                .count()
        })
    }

    /// Where the sweeps are kept (for messages).
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Removes the kept sweeps (after the result is committed).
    ///
    /// # Errors
    /// [`crate::Error::Write`] when the folder exists and cannot be removed.
    pub fn clear(&self) -> Result<()> {
        crate::report::remove_folder(&self.dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use helmsman_los::GuidanceKind;

    fn grid() -> Vec<Tuning> {
        [0.05, 0.1]
            .iter()
            .map(|&lambda| Tuning {
                guidance: GuidanceKind::Los,
                lambda,
                lookahead_lpp: 2.5,
                gain: None,
                compensate_sideslip: false,
            })
            .collect()
    }

    /// A kept sweep reads back to the same bits; another key, grid or shape, or a
    /// damaged file, is no kept sweep.
    #[test]
    fn a_kept_sweep_reads_back_bit_for_bit_under_its_key_only() {
        let dir = std::env::temp_dir().join(format!("helmsman-partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let out = dir.join("tuned");
        let partial = Partial::of(&out);
        let g = grid();
        let kept = Kept {
            points: g
                .iter()
                .map(|&at| GridPoint {
                    at,
                    validation: 0.1 + at.lambda / 3.0,
                    benchmark: vec![1.0 / 3.0, -2.5e-300],
                })
                .collect(),
            secs: 12.345_678_9,
        };
        assert_eq!(partial.get("los-mariner-none", "k1", &g, 2), None);
        partial.put("los-mariner-none", "k1", &kept).expect("put");
        assert_eq!(partial.count(), 1);
        assert_eq!(
            partial.get("los-mariner-none", "k1", &g, 2),
            Some(kept.clone())
        );
        assert_eq!(
            partial.get("los-mariner-none", "k2", &g, 2),
            None,
            "another key"
        );
        assert_eq!(
            partial.get("los-mariner-none", "k1", &g[..1], 2),
            None,
            "another grid"
        );
        assert_eq!(
            partial.get("los-mariner-none", "k1", &g, 3),
            None,
            "another shape"
        );
        let file = partial.file("los-mariner-none");
        let text = std::fs::read_to_string(&file).expect("kept");
        std::fs::write(&file, text.replacen(",", ",x", 1)).expect("damage");
        assert_eq!(
            partial.get("los-mariner-none", "k1", &g, 2),
            None,
            "damaged"
        );
        assert!(!out.exists(), "nothing written into the result folder");
        partial.clear().expect("clear");
        assert!(!partial.dir().exists());
        partial.clear().expect("clearing nothing is fine");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
