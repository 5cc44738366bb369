//! Where each physical quantity sits in a model's raw state and input vectors.

/// Indices of the roll rate p and roll angle φ, for models with roll.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RollIndices {
    /// Roll rate p, rad/s.
    pub p: usize,
    /// Roll angle φ, rad.
    pub phi: usize,
}

/// Indices of u, v, r, x, y, ψ, δ, n, p, φ in a model's raw state (MSS order).
///
/// The provided methods of [`crate::VesselModel`] (pose, velocity, rudder angle, shaft
/// speed, …) read the raw state through this description, so a model states only its
/// layout and its equations.
///
/// ```
/// use helmsman_vessel::{Container, Mariner, VesselModel};
///
/// let l = Container::new().state_layout();
/// assert_eq!((l.psi, l.delta, l.shaft), (5, 8, Some(9)));
/// assert_eq!(l.roll.map(|r| (r.p, r.phi)), Some((6, 7)));
/// assert_eq!(Mariner::new().state_layout().shaft, None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StateLayout {
    /// Length of the raw state vector.
    pub dim: usize,
    /// Surge speed u, m/s (for the Mariner a perturbation about U₀).
    pub u: usize,
    /// Sway speed v, m/s.
    pub v: usize,
    /// Yaw rate r, rad/s.
    pub r: usize,
    /// North position x, m.
    pub north: usize,
    /// East position y, m.
    pub east: usize,
    /// Heading ψ, rad.
    pub psi: usize,
    /// Actual rudder angle δ, rad.
    pub delta: usize,
    /// Actual shaft speed n, rpm, for models with a shaft.
    pub shaft: Option<usize>,
    /// Roll rate and angle, for models with roll.
    pub roll: Option<RollIndices>,
}

impl StateLayout {
    /// The 3-DOF layout `u v r x y psi delta` followed by an optional shaft `n`
    /// (Mariner: no shaft, 7 states; Tanker: shaft at 7, 8 states).
    #[must_use]
    pub const fn three_dof(shaft: bool) -> Self {
        Self {
            dim: if shaft { 8 } else { 7 },
            u: 0,
            v: 1,
            r: 2,
            north: 3,
            east: 4,
            psi: 5,
            delta: 6,
            shaft: if shaft { Some(7) } else { None },
            roll: None,
        }
    }

    /// The 4-DOF layout `u v r x y psi p phi delta n` of MSS's container ship.
    #[must_use]
    pub const fn four_dof_with_shaft() -> Self {
        Self {
            dim: 10,
            u: 0,
            v: 1,
            r: 2,
            north: 3,
            east: 4,
            psi: 5,
            delta: 8,
            shaft: Some(9),
            roll: Some(RollIndices { p: 6, phi: 7 }),
        }
    }
}

/// Indices of the commands in a model's raw input vector.
///
/// ```
/// use helmsman_vessel::{Tanker, VesselModel};
/// let l = Tanker::new().input_layout();
/// assert_eq!((l.rudder, l.shaft, l.depth), (0, Some(1), Some(2)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct InputLayout {
    /// Length of the raw input vector.
    pub dim: usize,
    /// Rudder command δ_c, rad.
    pub rudder: usize,
    /// Shaft speed command n_c, rpm, for models with a shaft.
    pub shaft: Option<usize>,
    /// Water depth h, m, for models with shallow-water terms.
    pub depth: Option<usize>,
}
