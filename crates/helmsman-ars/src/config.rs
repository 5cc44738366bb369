//! The search's hyper-parameters.

use serde::{Deserialize, Serialize};

use crate::ArsError;

/// Hyper-parameters of augmented random search (ARS V1-t of Mania, Guy & Recht, 2018:
/// antithetic directions, the best `top` of them, steps scaled by the spread of their
/// returns). Defaults in brackets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArsConfig {
    /// Directions δ sampled per generation, N \[16\]. Each costs two candidates.
    pub directions: usize,
    /// Directions kept for the update, the `top` with the highest max(r₊, r₋), 1 ≤ b ≤ N
    /// \[8\].
    pub top: usize,
    /// Episodes each candidate is scored on \[6\]: the mean return over them. Every
    /// candidate of a generation meets the same episodes (common random numbers), so
    /// the difference r₊ − r₋ compares the two on equal terms.
    pub episodes: usize,
    /// Exploration noise ν: the candidates of direction δ are θ ± ν·δ, δ ~ N(0, I), in
    /// the policy's parameter units \[0.03\].
    pub noise: f64,
    /// Step size α: θ ← θ + α/(b·σ_R)·Σ (r₊ − r₋)·δ over the kept directions, σ_R the
    /// standard deviation of their 2b returns \[0.01\].
    pub step_size: f64,
    /// Seed of the search's generator (directions and episode seeds) \[0\].
    pub seed: u64,
}

impl Default for ArsConfig {
    fn default() -> Self {
        Self {
            directions: 16,
            top: 8,
            episodes: 6,
            noise: 0.03,
            step_size: 0.01,
            seed: 0,
        }
    }
}

/// Largest number of directions per generation, a bound on memory and on a typo.
pub const MAX_DIRECTIONS: usize = 4096;
/// Largest number of episodes per candidate.
pub const MAX_EPISODES: usize = 10_000;

impl ArsConfig {
    /// Checks every bound.
    ///
    /// # Errors
    /// [`ArsError::Config`] naming the first setting out of range.
    pub fn validate(&self) -> Result<(), ArsError> {
        let bad = |field, value: String, allowed| {
            Err(ArsError::Config {
                field,
                value,
                allowed,
            })
        };
        if !(1..=MAX_DIRECTIONS).contains(&self.directions) {
            return bad(
                "directions",
                self.directions.to_string(),
                "1 to 4096 directions per generation",
            );
        }
        if !(1..=self.directions).contains(&self.top) {
            return bad(
                "top",
                self.top.to_string(),
                "at least 1 and at most `directions`",
            );
        }
        if !(1..=MAX_EPISODES).contains(&self.episodes) {
            return bad(
                "episodes",
                self.episodes.to_string(),
                "1 to 10000 episodes per candidate",
            );
        }
        for (field, v) in [("noise", self.noise), ("step_size", self.step_size)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v.to_string(), "finite and > 0");
            }
        }
        Ok(())
    }
}
