//! Serde helpers for fixed-length arrays in configuration files that refuse a wrong
//! number of elements. Serde's own `[T; N]` stops reading after `N` elements, and the
//! TOML reader then drops the rest silently (`speed_range = [0, 1, 2]` would read as
//! `[0, 1]`); these read the whole array and fail, naming the length, unless it has
//! exactly `N` elements.
//!
//! ```
//! #[derive(serde::Deserialize)]
//! struct Range {
//!     #[serde(deserialize_with = "helmsman_env::exact::array")]
//!     r: [f64; 2],
//! }
//! assert!(toml::from_str::<Range>("r = [0.0, 1.0]").is_ok());
//! let e = toml::from_str::<Range>("r = [0.0, 1.0, 2.0]").err().unwrap();
//! assert!(e.to_string().contains("invalid length 3"), "{e}");
//! ```

use serde::de::{Deserialize, Deserializer, Error, Expected};

/// "an array of exactly N elements".
struct Len(usize);

impl Expected for Len {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "an array of exactly {} elements", self.0)
    }
}

fn to_array<T, E: Error, const N: usize>(v: Vec<T>) -> Result<[T; N], E> {
    let len = v.len();
    v.try_into().map_err(|_| E::invalid_length(len, &Len(N)))
}

/// `#[serde(deserialize_with = "helmsman_env::exact::array")]` for a `[T; N]` field.
///
/// # Errors
/// The deserializer's error, or an invalid length unless there are exactly `N` elements.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    to_array(Vec::<T>::deserialize(d)?)
}

/// `#[serde(deserialize_with = "helmsman_env::exact::arrays")]` for a `Vec<[T; N]>` field
/// (e.g. waypoints `[[north, east], ...]`).
///
/// # Errors
/// The deserializer's error, or an invalid length for an inner array of another length.
pub fn arrays<'de, D, T, const N: usize>(d: D) -> Result<Vec<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Vec::<Vec<T>>::deserialize(d)?
        .into_iter()
        .map(to_array)
        .collect()
}
