//! The three vessels as [`VesselKind`] values: parsing their names at the edges, titles
//! for tables and figures, and the sign that shows a rudder state in its command's
//! convention. A leaf module.

use helmsman_env::VesselKind;

use crate::error::{Error, Result};

/// Every vessel, in the order of the thesis's tables.
pub const ALL: [VesselKind; 3] = [
    VesselKind::Mariner,
    VesselKind::Container,
    VesselKind::Tanker,
];

/// Parses a vessel name as written in files and on the command line.
///
/// ```
/// use helmsman_experiments::vessels::parse;
/// assert_eq!(parse("tanker").unwrap(), helmsman_env::VesselKind::Tanker);
/// assert!(parse("ferry").is_err());
/// ```
///
/// # Errors
/// [`Error::UnknownVessel`].
pub fn parse(name: &str) -> Result<VesselKind> {
    ALL.into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| Error::UnknownVessel {
            name: name.to_owned(),
        })
}

/// Display name of a vessel.
#[must_use]
pub fn title(kind: VesselKind) -> &'static str {
    match kind {
        VesselKind::Mariner => "Mariner",
        VesselKind::Tanker => "Tanker",
        VesselKind::Container => "Container",
    }
}

/// Factor that shows a vessel's rudder state in the sign convention of its command: the
/// MSS Mariner negates its command internally (δ settles at −δ_c), the other models do not.
#[must_use]
pub fn rudder_display_sign(kind: VesselKind) -> f64 {
    if kind == VesselKind::Mariner {
        -1.0
    } else {
        1.0
    }
}

/// Serde of a per-vessel table (`[train.by_vessel.<vessel>]`) as a list of
/// `(vessel, value)` pairs in the order of the vessels' names.
pub mod by_name {
    use helmsman_env::VesselKind;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::collections::BTreeMap;

    /// Writes the pairs as a table keyed by vessel name.
    ///
    /// # Errors
    /// The serialiser's.
    pub fn serialize<T: Serialize, S: Serializer>(
        v: &[(VesselKind, T)],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        v.iter()
            .map(|(k, t)| (k.name(), t))
            .collect::<BTreeMap<_, _>>()
            .serialize(s)
    }

    /// Reads a table keyed by vessel name; an unknown name is an error naming it.
    ///
    /// # Errors
    /// The deserialiser's, or an unknown vessel.
    pub fn deserialize<'de, T: Deserialize<'de>, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(VesselKind, T)>, D::Error> {
        BTreeMap::<String, T>::deserialize(d)?
            .into_iter()
            .map(|(k, t)| {
                super::parse(&k)
                    .map(|k| (k, t))
                    .map_err(serde::de::Error::custom)
            })
            .collect()
    }
}
