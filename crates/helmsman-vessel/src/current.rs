//! Constant, irrotational ocean current.
//!
//! # How the current enters the models
//!
//! The raw state holds the velocity of the hull **relative to the ground**, expressed in
//! the body frame: ν = (u, v, r) (for the Mariner, `x[0]` is the perturbation of the
//! ground-relative surge speed about U₀). The hydrodynamics of MSS's models are written
//! for still water, so with a current they are evaluated at the velocity relative to the
//! water, ν_r = ν − ν_c (thesis eq. 2.34–2.35). For a current that is constant in NED and
//! irrotational the model reads
//!
//! ```text
//! ν̇_r = f_MSS(ν_r, …)          (MSS's equations, unchanged, at the relative velocity)
//! ν̇   = ν̇_r + ν̇_c             (what the raw state integrates)
//! η̇   = R(ψ) ν = R(ψ) ν_r + V_c (kinematics with the ground velocity)
//! ```
//!
//! With the current flowing towards β_c at speed V_c, its body components are
//! `u_c = V_c cos(β_c − ψ)`, `v_c = V_c sin(β_c − ψ)` and r_c = 0. Since V_c and β_c are
//! constant, only the heading changes them:
//!
//! ```text
//! u̇_c =  V_c sin(β_c − ψ) ψ̇ =  v_c ψ̇
//! v̇_c = −V_c cos(β_c − ψ) ψ̇ = −u_c ψ̇          (ψ̇ = r for the 3-DOF models)
//! ```
//!
//! The container ship also rolls, and MSS moves it with `ẏ_n = sin ψ u + cos ψ cos φ v`
//! (sway contributes `v cos φ` to horizontal motion). To make the current carry the hull
//! exactly at V_c in that kinematics, its sway component is taken as
//! `v_c = V_c sin(β_c − ψ) / cos φ`, whose rate is
//! `v̇_c = −V_c cos(β_c − ψ) ψ̇ / cos φ + V_c sin(β_c − ψ) sin φ φ̇ / cos² φ`
//! with `ψ̇ = r cos φ` and `φ̇ = p`. At φ = 0 this is the 3-DOF formula. The current is
//! undefined at |φ| ≥ 90° (an error is returned there).
//!
//! Consequences, checked by property tests: the motion relative to the water is the
//! still-water motion (the hull drifts with the water), and a zero current reproduces
//! MSS bit for bit (the current code path is skipped).

/// A constant, irrotational ocean current in NED.
///
/// `speed` in m/s; `direction` β_c in radians, the direction the water flows
/// **towards**, measured clockwise from north. Its body-frame components are
/// `u_c = V_c cos(β_c − ψ)`, `v_c = V_c sin(β_c − ψ)` and the models use the
/// relative velocity `ν_r = ν − ν_c` (thesis eq. 2.35). See the [module docs](self)
/// for the full formulation.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Current {
    /// Current speed V_c in m/s (≥ 0).
    pub speed: f64,
    /// Direction the current flows towards, radians clockwise from north.
    pub direction: f64,
}

impl Current {
    /// No current.
    pub const NONE: Current = Current {
        speed: 0.0,
        direction: 0.0,
    };

    /// A current of `speed` m/s flowing towards `direction` (radians clockwise from north).
    #[must_use]
    pub fn new(speed: f64, direction: f64) -> Self {
        Self { speed, direction }
    }

    /// A current of `speed` m/s flowing towards `direction_deg` degrees clockwise from north.
    #[must_use]
    pub fn from_degrees(speed: f64, direction_deg: f64) -> Self {
        Self {
            speed,
            direction: direction_deg.to_radians(),
        }
    }

    /// `true` when the current speed is exactly zero (the models then skip the current
    /// terms, which reproduces MSS exactly).
    #[must_use]
    pub fn is_none(&self) -> bool {
        self.speed == 0.0
    }

    /// Current velocity in NED, `[north, east]` in m/s.
    #[must_use]
    pub fn ned(&self) -> [f64; 2] {
        let (s, c) = self.direction.sin_cos();
        [self.speed * c, self.speed * s]
    }

    /// Current velocity in the body frame of a vessel with heading `psi`, `[u_c, v_c]`
    /// (upright hull, φ = 0).
    #[must_use]
    pub fn body(&self, psi: f64) -> [f64; 2] {
        let (s, c) = (self.direction - psi).sin_cos();
        [self.speed * c, self.speed * s]
    }
}
