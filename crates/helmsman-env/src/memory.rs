//! The memory bound: what would allocate a large block (a replay buffer, a population
//! of agents, a vector of environments) estimates its size first and is refused above
//! one limit, naming the figure, instead of ending the process when the allocation
//! fails.
//!
//! The limit is [`DEFAULT_MEMORY_LIMIT`] (16 GiB), raised or lowered by the environment
//! variable [`MEMORY_LIMIT_ENV`] (`HELMSMAN_MEMORY_LIMIT`): a whole number of bytes,
//! optionally with a binary suffix `K`, `M`, `G` or `T` (`KiB`, `MiB`, … read the same),
//! e.g. `HELMSMAN_MEMORY_LIMIT=64G`. A value that does not parse is an error naming the
//! variable, never a silent default.
//!
//! ```
//! use helmsman_env::memory::check_memory_with;
//! assert!(check_memory_with("a replay buffer", 1 << 20, 1 << 30).is_ok());
//! let e = check_memory_with("a replay buffer", 1 << 31, 1 << 30).unwrap_err();
//! assert!(e.to_string().contains("2.0 GiB"));
//! ```

/// The environment variable that sets the memory limit.
pub const MEMORY_LIMIT_ENV: &str = "HELMSMAN_MEMORY_LIMIT";

/// The memory limit without [`MEMORY_LIMIT_ENV`]: 16 GiB.
pub const DEFAULT_MEMORY_LIMIT: u64 = 16 << 30;

/// Why an allocation is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MemoryError {
    /// The estimated size exceeds the limit.
    #[error(
        "{what} would take about {} ({bytes} bytes), above the memory limit of {} \
         ({limit} bytes); make it smaller, or raise the limit with {MEMORY_LIMIT_ENV} \
         (bytes, or with a suffix K, M, G, T; default 16G)",
        human(*bytes),
        human(*limit)
    )]
    TooLarge {
        /// What would be allocated, with the figures it is sized by.
        what: String,
        /// The estimate, bytes.
        bytes: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// [`MEMORY_LIMIT_ENV`] holds no size.
    #[error(
        "{MEMORY_LIMIT_ENV} = {value:?} is not a memory size (expected a whole number of \
         bytes, optionally with a suffix K, M, G or T, e.g. 64G)"
    )]
    BadLimit {
        /// The variable's value.
        value: String,
    },
}

/// `bytes` in GiB or MiB, one decimal.
fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", b / f64::from(1u32 << 30))
    } else {
        format!("{:.1} MiB", b / f64::from(1u32 << 20))
    }
}

/// Parses a memory size: bytes, or with a binary suffix (`K`, `M`, `G`, `T`, optionally
/// followed by `iB` or `B`).
#[must_use]
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let t = t
        .strip_suffix("iB")
        .or_else(|| t.strip_suffix('B'))
        .unwrap_or(t);
    let (digits, shift) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                _ => return None,
            };
            (&t[..i], shift)
        }
        _ => (t, 0),
    };
    let n: u64 = digits.trim().parse().ok()?;
    n.checked_mul(1u64 << shift)
}

/// The memory limit in force: [`MEMORY_LIMIT_ENV`] when set, else
/// [`DEFAULT_MEMORY_LIMIT`].
///
/// # Errors
/// [`MemoryError::BadLimit`] for a value that does not parse.
pub fn memory_limit() -> Result<u64, MemoryError> {
    match std::env::var(MEMORY_LIMIT_ENV) {
        Ok(v) => parse_size(&v).ok_or(MemoryError::BadLimit { value: v }),
        Err(_) => Ok(DEFAULT_MEMORY_LIMIT),
    }
}

/// Refuses an allocation of about `bytes` for `what` above the limit in force.
///
/// # Errors
/// [`MemoryError::TooLarge`], or the limit's [`MemoryError::BadLimit`].
pub fn check_memory(what: impl FnOnce() -> String, bytes: u64) -> Result<(), MemoryError> {
    let limit = memory_limit()?;
    if bytes > limit {
        return Err(MemoryError::TooLarge {
            what: what(),
            bytes,
            limit,
        });
    }
    Ok(())
}

/// [`check_memory`] against the given `limit`.
///
/// # Errors
/// [`MemoryError::TooLarge`].
pub fn check_memory_with(what: &str, bytes: u64, limit: u64) -> Result<(), MemoryError> {
    if bytes > limit {
        return Err(MemoryError::TooLarge {
            what: what.to_owned(),
            bytes,
            limit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes_and_nothing_else() {
        assert_eq!(parse_size("1024"), Some(1024));
        assert_eq!(parse_size("64G"), Some(64 << 30));
        assert_eq!(parse_size(" 3 MiB"), Some(3 << 20));
        assert_eq!(parse_size("2k"), Some(2048));
        assert_eq!(parse_size("1TB"), Some(1 << 40));
        for bad in ["", "G", "1.5G", "-1", "12X", "lots", "99999999999T"] {
            assert_eq!(parse_size(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn an_estimate_above_the_limit_is_refused_naming_both_figures() {
        check_memory_with("x", 100, 100).expect("at the limit");
        let e = check_memory_with("a replay buffer of 9 transitions", 3 << 30, 1 << 30)
            .expect_err("above")
            .to_string();
        assert!(
            e.contains("a replay buffer of 9 transitions")
                && e.contains("3.0 GiB")
                && e.contains("1.0 GiB")
                && e.contains(MEMORY_LIMIT_ENV),
            "{e}"
        );
    }
}
