//! Progress of a study's long phases (tuning a cell's laws, scoring a cell's rows): a bar
//! per cell on a terminal; without one (a log file, CI, a batch job), a plain line at
//! every step, so that a log shows the study moving.

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::time::Instant;

/// The bars of one study run.
#[derive(Debug)]
pub struct Progress {
    multi: MultiProgress,
    started: Instant,
    study: String,
}

/// One phase of one cell (`tuning Mariner, 0.9 m/s`), `len` steps long.
#[derive(Debug)]
pub struct Phase {
    bar: ProgressBar,
    label: String,
    started: Instant,
}

impl Progress {
    /// The progress of study `study`, its clock started now.
    #[must_use]
    pub fn new(study: &str) -> Self {
        Self {
            multi: MultiProgress::new(),
            started: Instant::now(),
            study: study.to_owned(),
        }
    }

    /// A phase of `len` steps labelled `label`.
    #[must_use]
    pub fn phase(&self, label: String, len: u64) -> Phase {
        let bar = self.multi.add(ProgressBar::new(len));
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>40} [{bar:24}] {pos}/{len} {elapsed_precise} eta {eta_precise}  {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(format!("{}: {label}", self.study));
        Phase {
            bar,
            label: format!("{}: {label}", self.study),
            started: self.started,
        }
    }
}

impl Phase {
    /// A phase that shows nothing (a caller with no study run around it).
    #[must_use]
    pub fn hidden() -> Self {
        Self {
            bar: ProgressBar::hidden(),
            label: String::new(),
            started: Instant::now(),
        }
    }

    /// One step done, `what` it was (`LOS tuned`, `ars-residual seed 3 scored`).
    pub fn step(&self, what: &str) {
        self.bar.inc(1);
        if self.label.is_empty() {
            return;
        }
        if self.bar.is_hidden() {
            eprintln!(
                "{}: {what} ({}/{}, {:.0} s)",
                self.label,
                self.bar.position(),
                self.bar.length().unwrap_or(0),
                self.started.elapsed().as_secs_f64()
            );
        } else {
            self.bar.set_message(what.to_owned());
        }
    }

    /// The phase is over (the bar is left standing with `done`).
    pub fn finish(&self) {
        self.bar.finish_with_message("done");
    }
}
