//! Why a search step failed.

use helmsman_env::EnvError;

/// An error of the search: a bad setting, returns that cannot update it, a state that
/// cannot be resumed, or a failed episode.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ArsError {
    /// A setting outside its allowed range.
    #[error("ARS setting {field} = {value} is out of range: {allowed}")]
    Config {
        /// The setting.
        field: &'static str,
        /// Its value, as written.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The returns told for a generation are unusable; the search is unchanged.
    #[error("returns of generation {generation}: {reason}")]
    Returns {
        /// The generation they were told for.
        generation: u64,
        /// What is wrong with them.
        reason: String,
    },
    /// Returns told for another generation than the one asked last.
    #[error("returns told for generation {got}, but the search is at generation {expected}")]
    Generation {
        /// The search's generation.
        expected: u64,
        /// The generation of the returns.
        got: u64,
    },
    /// A saved state that does not fit the search it is resumed into.
    #[error("cannot resume the search: {reason}")]
    State {
        /// What does not fit.
        reason: String,
    },
    /// An episode failed.
    #[error("episode of seed {seed} failed")]
    Episode {
        /// The episode's seed.
        seed: u64,
        /// The environment's error.
        #[source]
        source: EnvError,
    },
}
