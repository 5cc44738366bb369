//! The bounds of the numeric command-line options: one table, each row the bound of a
//! config key and the options that take the same quantity, so that an option meets the
//! bound its config key meets (e.g. `maneuver --current-speed` and `current.speed`).
//! An option outside its bound is refused before any work starts, naming the option,
//! the value and the allowed range.

use anyhow::bail;

/// The bound of one quantity, shared by a config key and the options that set it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The config key whose bound this is.
    pub key: &'static str,
    /// The options (`subcommand --option`) that set the same quantity.
    pub options: &'static [&'static str],
    /// Lower end.
    pub lo: f64,
    /// Whether the lower end itself is outside.
    pub lo_open: bool,
    /// Upper end (included; `f64::INFINITY` for none).
    pub hi: f64,
    /// The allowed range in words, with its unit.
    pub allowed: &'static str,
}

impl Bound {
    /// Whether `v` is inside the bound (NaN and ±∞ never are).
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        v.is_finite() && above && v <= self.hi
    }

    /// `v` when inside the bound; else an error naming `option` and the allowed range.
    ///
    /// # Errors
    /// `v` outside the bound.
    pub fn check(&self, option: &str, v: f64) -> anyhow::Result<f64> {
        if !self.contains(v) {
            bail!(
                "{option} {v}: outside the allowed range {} (the bound of `{}`)",
                self.allowed,
                self.key
            );
        }
        Ok(v)
    }
}

/// Current speed: the environment's `current.speed` (and its random range), a study
/// cell's `speed` and fitting band.
pub const CURRENT_SPEED: Bound = Bound {
    key: "current.speed",
    options: &[
        "maneuver --current-speed",
        "evaluate --current-speed",
        "train --random-current",
    ],
    lo: 0.0,
    lo_open: false,
    hi: helmsman_env::MAX_CURRENT_SPEED,
    allowed: "0 to 10 m/s",
};

/// A residual run's authority, in rudder limits.
pub const AUTHORITY: Bound = Bound {
    key: "arm.authority",
    options: &["train --authority"],
    lo: 0.0,
    lo_open: true,
    hi: helmsman_env::residual::MAX_AUTHORITY,
    allowed: "> 0 and ≤ 2 rudder limits",
};

/// An evaluation episode's time limit.
pub const TIME_LIMIT: Bound = Bound {
    key: "scenario.time_limit",
    options: &["evaluate --time-limit"],
    lo: 0.0,
    lo_open: true,
    hi: helmsman_env::MAX_TIME_LIMIT,
    allowed: "> 0 and at most 1 000 000 s",
};

/// The factor on a path's waypoints.
pub const PATH_SCALE: Bound = Bound {
    key: "path.scale",
    options: &["evaluate --scale"],
    lo: 0.0,
    lo_open: true,
    hi: f64::INFINITY,
    allowed: "> 0",
};

/// The radius within which a straight path switches legs.
pub const ACCEPTANCE_RADIUS: Bound = Bound {
    key: "path.acceptance_radius",
    options: &["evaluate --acceptance-radius"],
    lo: 0.0,
    lo_open: true,
    hi: f64::INFINITY,
    allowed: "> 0 m",
};

/// A training's episode budget.
pub const EPISODES: Bound = Bound {
    key: "arm.learner.episodes",
    options: &["train --episodes"],
    lo: 1.0,
    lo_open: false,
    hi: f64::INFINITY,
    allowed: "≥ 1 episode",
};

/// Episodes between checkpoints.
pub const CHECKPOINT_EVERY: Bound = Bound {
    key: "arm.learner.checkpoint_every",
    options: &["train --checkpoint-every"],
    lo: 1.0,
    lo_open: false,
    hi: f64::INFINITY,
    allowed: "≥ 1 episode",
};

/// Every bound of the table.
pub const TABLE: &[Bound] = &[
    CURRENT_SPEED,
    AUTHORITY,
    TIME_LIMIT,
    PATH_SCALE,
    ACCEPTANCE_RADIUS,
    EPISODES,
    CHECKPOINT_EVERY,
];

impl Bound {
    /// A command-line value parser for `option`: a finite number inside the bound. A
    /// value outside is refused naming the option, the value and the allowed range.
    pub fn parser(self, option: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
        move |s| {
            let v = super::number(s)?;
            self.check(option, v).map_err(|e| e.to_string())
        }
    }

    /// As [`Bound::parser`], for a whole number.
    pub fn count_parser(
        self,
        option: &'static str,
    ) -> impl Fn(&str) -> Result<u64, String> + Clone {
        move |s| {
            let n: u64 = s
                .trim()
                .parse()
                .map_err(|_| format!("`{s}` is not a whole number ({})", self.allowed))?;
            self.check(option, n as f64).map_err(|e| e.to_string())?;
            Ok(n)
        }
    }
}

#[cfg(test)]
mod tests;
