//! Byte-for-byte comparison of run folders, for the kill-and-resume tests.

use std::path::{Path, PathBuf};

/// Every file under `dir` (recursively; lock files aside) with its bytes, sorted by path
/// relative to `dir`.
pub fn contents(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .file_name()
                .is_some_and(|n| n != helmsman_experiments::run_store::LOCK_FILE)
            {
                let bytes = std::fs::read(&p).expect("read");
                out.push((p.strip_prefix(dir).expect("inside").to_path_buf(), bytes));
            }
        }
    }
    out.sort();
    out
}

/// Asserts that `got` holds the same files with the same bytes as `expected`; `after`
/// says what happened before (named in the message).
pub fn assert_same_files(expected: &[(PathBuf, Vec<u8>)], got: &[(PathBuf, Vec<u8>)], after: &str) {
    let names = |c: &[(PathBuf, Vec<u8>)]| c.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(names(got), names(expected), "files after {after}");
    for ((p, a), (_, b)) in expected.iter().zip(got) {
        assert!(a == b, "{} differs after {after}", p.display());
    }
}
