//! A graceful stop on SIGINT (Ctrl-C), SIGTERM or SIGHUP for the commands that train.
//!
//! After [`install`], the first signal sets a flag and prints a note; every training
//! checks it after each episode ([`requested`]), writes its resumable checkpoint at that
//! episode boundary and its records, and stops with an error, so the command exits with
//! status 130 and running it again resumes bitwise as if never stopped. Trainings not
//! started yet are not started. A second signal exits at once (status 130; the last
//! checkpoint written stays resumable, as after a kill).

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// The exit status of a command stopped by a signal (128 + SIGINT).
pub const EXIT_STATUS: u8 = 130;

/// Installs the handler (once per process; later calls return the first result).
///
/// # Errors
/// [`crate::Error::Signal`] when the handler cannot be installed.
pub fn install() -> crate::Result<()> {
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                if STOP.swap(true, Ordering::SeqCst) {
                    eprintln!("helmsman: interrupted again: exiting at once");
                    std::process::exit(i32::from(EXIT_STATUS));
                }
                eprintln!(
                    "helmsman: interrupted: finishing the current step (an episode, a \
                     sweep), then keeping what is done (interrupt again to exit at once)"
                );
            })
            .map_err(|e| e.to_string())
        })
        .clone()
        .map_err(|reason| crate::Error::Signal { reason })
}

/// Whether a stop was requested.
#[must_use]
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}
