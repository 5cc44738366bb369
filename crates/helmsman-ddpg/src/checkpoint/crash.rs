//! Crash injection: end the process at a chosen file-system step of a save.
//!
//! What a kill leaves behind is only testable if the kill can land on every step of
//! every write. With the environment variable [`CRASH_ENV`] set to `n`, the `n`-th
//! crash point this process passes (counted from 1) ends it at once with exit status
//! [`CRASH_EXIT_STATUS`], as a kill would: no destructors, no clean-up, no flushing of
//! buffered output, the run lock left behind. Without the variable a crash point costs
//! one atomic increment.
//!
//! The crash points are the steps after which the files on disk differ:
//!
//! - in [`super::write_atomic`], once the temporary file is written and synced (before
//!   the rename), and once it is renamed (before the folder is synced);
//! - before each removal of a superseded data file, a first-save marker or a stale
//!   population member folder.
//!
//! Every write of a checkpoint, of `best/` and `final/`, and of the experiments' run
//! records (`training.csv`, `env.toml`, `best-score.toml`, …) goes through these, so a
//! test that runs a training once per `n` until it finishes without crashing has killed
//! it at every step of every write (the `helmsman-experiments` integration test
//! `a_kill_at_every_file_system_step_resumes_bitwise` does).
//!
//! A value that is not a positive integer is ignored with one line on stderr.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// The environment variable that arms the crash: the 1-based index of the crash point
/// at which the process ends.
pub const CRASH_ENV: &str = "HELMSMAN_CRASH_AT";

/// The exit status of a process ended by [`CRASH_ENV`].
pub const CRASH_EXIT_STATUS: i32 = 86;

static PASSED: AtomicU64 = AtomicU64::new(0);

fn armed() -> Option<u64> {
    static AT: OnceLock<Option<u64>> = OnceLock::new();
    *AT.get_or_init(|| {
        let text = std::env::var(CRASH_ENV).ok()?;
        match text.trim().parse::<u64>() {
            Ok(n) if n > 0 => Some(n),
            _ => {
                eprintln!("{CRASH_ENV}={text:?} ignored: not a positive integer");
                None
            }
        }
    })
}

/// Passes one crash point; ends the process when it is the armed one.
pub(crate) fn point() {
    let n = PASSED.fetch_add(1, Ordering::Relaxed) + 1;
    if armed() == Some(n) {
        std::process::exit(CRASH_EXIT_STATUS);
    }
}

/// The number of crash points this process has passed.
#[must_use]
pub fn passed() -> u64 {
    PASSED.load(Ordering::Relaxed)
}
