//! Serialisable state of the ChaCha8 random generators used throughout the crate.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::RlError;

/// The complete state of a [`ChaCha8Rng`]: seed, stream and word position.
///
/// Restoring it with [`RngState::to_rng`] continues the random sequence exactly where
/// [`RngState::of`] captured it. Serialised as one string
/// `"chacha8:<64 hex seed>:<stream>:<word position>"` so that it survives formats whose
/// integers are limited to 64 signed bits (TOML).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct RngState {
    /// The 32-byte seed.
    pub seed: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// Position in the stream, in 32-bit words.
    pub word_pos: u128,
}

impl RngState {
    /// Captures the state of `rng`.
    #[must_use]
    pub fn of(rng: &ChaCha8Rng) -> Self {
        Self {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos(),
        }
    }

    /// Rebuilds a generator in exactly this state.
    #[must_use]
    pub fn to_rng(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos);
        rng
    }
}

impl From<RngState> for String {
    fn from(s: RngState) -> Self {
        let hex: String = s.seed.iter().map(|b| format!("{b:02x}")).collect();
        format!("chacha8:{hex}:{}:{}", s.stream, s.word_pos)
    }
}

impl TryFrom<String> for RngState {
    type Error = RlError;
    fn try_from(s: String) -> Result<Self, RlError> {
        let bad = |reason: &'static str| RlError::RngState {
            state: s.clone(),
            reason,
        };
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 4 || parts[0] != "chacha8" {
            return Err(bad("expected chacha8:<seed>:<stream>:<word_pos>"));
        }
        if parts[1].len() != 64 || !parts[1].is_ascii() {
            return Err(bad("seed must be 64 hex digits"));
        }
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&parts[1][2 * i..2 * i + 2], 16)
                .map_err(|_| bad("seed must be 64 hex digits"))?;
        }
        let stream = parts[2]
            .parse()
            .map_err(|_| bad("stream is not an unsigned integer"))?;
        let word_pos = parts[3]
            .parse()
            .map_err(|_| bad("word position is not an unsigned integer"))?;
        Ok(Self {
            seed,
            stream,
            word_pos,
        })
    }
}

/// Derives a well-mixed 64-bit value from `seed` and a `salt` (SplitMix64 finaliser),
/// used to give independent generators (replay, noise, per-episode reset seeds)
/// distinct seeds from one user seed.
#[must_use]
pub fn mix_seed(seed: u64, salt: u64) -> u64 {
    let mut z = seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A [`ChaCha8Rng`] seeded from `seed` and `salt` via [`mix_seed`].
#[must_use]
pub fn seeded_rng(seed: u64, salt: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(mix_seed(seed, salt))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn state_round_trips_and_continues_sequence() {
        let mut rng = seeded_rng(3, 1);
        for _ in 0..17 {
            let _: u64 = rng.random();
        }
        let text: String = RngState::of(&rng).into();
        let mut restored = RngState::try_from(text).unwrap().to_rng();
        let a: Vec<u32> = (0..10).map(|_| rng.random()).collect();
        let b: Vec<u32> = (0..10).map(|_| restored.random()).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn malformed_state_is_rejected() {
        assert!(RngState::try_from("chacha8:zz:0:0".to_string()).is_err());
        assert!(RngState::try_from("pcg:00:0:0".to_string()).is_err());
    }
}
