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
//! Beside that limit, an allocation is refused when it would not fit in what the
//! operating system still lets this process have ([`process_room`], on Linux): under its
//! address-space limit (`ulimit -v`, the soft `RLIMIT_AS`, less the address space it
//! already maps) and under its cgroup's memory limit (a batch job's memory cap, cgroup
//! v2 `memory.max` or v1 `memory.limit_in_bytes`, less what the cgroup uses). Past
//! either, the allocation would end the process (an abort inside libtorch, or the
//! kernel's out-of-memory kill) instead of an error.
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
    /// The estimated size exceeds what the operating system still lets the process have.
    #[error(
        "{what} would take about {} ({bytes} bytes), more than this process may still \
         allocate under {bound}: about {} ({room} bytes) left; run it with more memory, or \
         make it smaller",
        human(*bytes),
        human(*room)
    )]
    NoRoom {
        /// What would be allocated, with the figures it is sized by.
        what: String,
        /// The estimate, bytes.
        bytes: u64,
        /// What the process may still allocate, bytes.
        room: u64,
        /// The limit that leaves that room.
        bound: &'static str,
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

/// Refuses an allocation of about `bytes` for `what` above the limit in force, or
/// beyond what the operating system still lets the process have ([`process_room`]).
///
/// # Errors
/// [`MemoryError::TooLarge`], [`MemoryError::NoRoom`], or the limit's
/// [`MemoryError::BadLimit`].
pub fn check_memory(what: impl FnOnce() -> String, bytes: u64) -> Result<(), MemoryError> {
    let limit = memory_limit()?;
    if bytes > limit {
        return Err(MemoryError::TooLarge {
            what: what(),
            bytes,
            limit,
        });
    }
    if let Some(room) = process_room().filter(|r| bytes > r.bytes) {
        return Err(MemoryError::NoRoom {
            what: what(),
            bytes,
            room: room.bytes,
            bound: room.bound,
        });
    }
    Ok(())
}

/// What the operating system still lets this process allocate, and which limit says so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Room {
    /// Bytes left.
    pub bytes: u64,
    /// The limit, in words.
    pub bound: &'static str,
}

/// The address-space limit, in words.
const ADDRESS_SPACE: &str = "its address-space limit (ulimit -v)";
/// The cgroup memory limit, in words.
const CGROUP: &str = "its cgroup's memory limit (a batch job's memory cap)";

/// The smaller of the rooms left under the address-space limit and the cgroup's memory
/// limit; `None` where neither limit is set or they cannot be read (not Linux).
#[must_use]
pub fn process_room() -> Option<Room> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let address = read("/proc/self/limits")
        .zip(read("/proc/self/status"))
        .and_then(|(limits, status)| address_space_room(&limits, &status))
        .map(|bytes| Room {
            bytes,
            bound: ADDRESS_SPACE,
        });
    let cgroup = cgroup_room().map(|bytes| Room {
        bytes,
        bound: CGROUP,
    });
    [address, cgroup]
        .into_iter()
        .flatten()
        .min_by_key(|r| r.bytes)
}

/// The room under the soft address-space limit (`Max address space` of
/// `/proc/self/limits`), less the address space mapped (`VmSize` of
/// `/proc/self/status`); `None` when unlimited or unreadable.
fn address_space_room(limits: &str, status: &str) -> Option<u64> {
    let soft = first_number_after(limits, "Max address space")?;
    let kib = first_number_after(status, "VmSize:")?;
    Some(soft.saturating_sub(kib.saturating_mul(1024)))
}

/// The first whitespace-separated word after `prefix` on the first line of `text` that
/// starts with it, read as a whole number; `None` when no line starts with `prefix`, or
/// that word is missing or not a number (e.g. `unlimited`).
fn first_number_after(text: &str, prefix: &str) -> Option<u64> {
    text.lines()
        .find_map(|l| l.strip_prefix(prefix))?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// The room under this process's cgroup memory limit (v2, else v1); `None` when there
/// is none or it cannot be read.
fn cgroup_room() -> Option<u64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let mut files = Vec::new();
    for line in own.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        if controllers.is_empty() {
            files.extend(cgroup_files(
                path,
                "/sys/fs/cgroup",
                "memory.max",
                "memory.current",
            ));
        } else if controllers.split(',').any(|c| c == "memory") {
            files.extend(cgroup_files(
                path,
                "/sys/fs/cgroup/memory",
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            ));
        }
    }
    files.into_iter().find_map(|(max, used)| {
        let stat = used.with_file_name("memory.stat");
        let max = std::fs::read_to_string(max).ok()?;
        let used = std::fs::read_to_string(used).ok()?;
        let stat = std::fs::read_to_string(stat).unwrap_or_default();
        cgroup_room_of(&max, &used, &stat)
    })
}

/// The limit and usage files of the cgroup at `path` under `mount`, then those at the
/// mount's root (inside a container the process's cgroup is the mount's root).
fn cgroup_files(
    path: &str,
    mount: &str,
    max: &str,
    used: &str,
) -> [(std::path::PathBuf, std::path::PathBuf); 2] {
    let root = std::path::Path::new(mount);
    let own = root.join(path.trim_start_matches('/'));
    [
        (own.join(max), own.join(used)),
        (root.join(max), root.join(used)),
    ]
}

/// The room a cgroup's limit text (`max`, or bytes; v1's "no limit" is a figure near
/// 2^63) leaves over its usage text, less the page cache its `memory.stat` counts
/// (`file` in v2, `total_cache` or `cache` in v1), which the kernel reclaims before it
/// refuses memory; `None` without a limit or for unreadable text.
fn cgroup_room_of(max: &str, used: &str, stat: &str) -> Option<u64> {
    let max: u64 = max.trim().parse().ok().filter(|&m| m < 1 << 62)?;
    let used: u64 = used.trim().parse().ok()?;
    let stat_of = |key: &str| {
        stat.lines().find_map(|l| {
            let (k, v) = l.split_once(' ')?;
            (k == key).then(|| v.trim().parse::<u64>().ok()).flatten()
        })
    };
    let cache = stat_of("file")
        .or_else(|| stat_of("total_cache"))
        .or_else(|| stat_of("cache"))
        .unwrap_or(0);
    Some(max.saturating_sub(used.saturating_sub(cache)))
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
    fn the_room_under_an_address_space_limit_is_the_limit_less_what_is_mapped() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max cpu time              unlimited            unlimited            seconds\n\
                      Max address space         4294967296           unlimited            bytes\n";
        let status = "Name:\thelmsman\nVmPeak:\t 2000000 kB\nVmSize:\t 1048576 kB\n";
        assert_eq!(address_space_room(limits, status), Some(3 << 30));
        let unlimited = limits.replace("4294967296 ", "unlimited  ");
        assert_eq!(address_space_room(&unlimited, status), None);
        // Mapped beyond the limit (it was lowered after): no room, never an underflow.
        let small = limits.replace("4294967296", "1048576   ");
        assert_eq!(address_space_room(&small, status), Some(0));
        assert_eq!(address_space_room("", status), None);
    }

    #[test]
    fn the_first_number_after_a_prefix_is_read_from_the_first_line_that_has_it() {
        let text = "Name:\thelmsman\nVmPeak:\t 2000000 kB\nVmSize:\t 1048576 kB\nVmSize:\t 7 kB\n";
        assert_eq!(first_number_after(text, "VmSize:"), Some(1_048_576));
        assert_eq!(first_number_after(text, "VmPeak:"), Some(2_000_000));
        // A prefix that starts no line (only ones inside a line do not count).
        assert_eq!(first_number_after(text, "kB"), None);
        assert_eq!(first_number_after("", "VmSize:"), None);
        // Malformed lines: no word, a word that is no whole number, a negative or
        // overflowing figure; the first matching line decides, a later one is not tried.
        for bad in [
            "VmSize:\n",
            "VmSize:   \t \n",
            "VmSize:\t12x4 kB\n",
            "VmSize:\t-5 kB\n",
            "VmSize:\t1.5 kB\n",
            "VmSize:\t99999999999999999999999 kB\n",
            "VmSize:\tunlimited\nVmSize:\t5 kB\n",
        ] {
            assert_eq!(first_number_after(bad, "VmSize:"), None, "{bad:?}");
        }
    }

    #[test]
    fn the_room_under_a_cgroup_limit_is_the_limit_less_the_usage() {
        let gib = |n: u64| n << 30;
        assert_eq!(
            cgroup_room_of("8589934592\n", "1073741824\n", ""),
            Some(gib(7))
        );
        // The page cache is reclaimed first: it leaves room (v2 `file`, v1 `total_cache`).
        let v2 = "anon 536870912\nfile 536870912\nkernel 0\n";
        assert_eq!(
            cgroup_room_of("8589934592\n", "1073741824\n", v2),
            Some(gib(15) / 2)
        );
        let v1 = "cache 1\nrss 536870912\ntotal_cache 536870912\n";
        assert_eq!(
            cgroup_room_of("8589934592\n", "1073741824\n", v1),
            Some(gib(15) / 2)
        );
        assert_eq!(cgroup_room_of("max\n", "1073741824\n", ""), None);
        assert_eq!(cgroup_room_of("9223372036854771712\n", "5\n", ""), None);
        assert_eq!(cgroup_room_of("100\n", "200\n", ""), Some(0));
        assert_eq!(cgroup_room_of("", "1", ""), None);
    }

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
