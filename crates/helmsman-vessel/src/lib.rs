//! Marine surface vessel models ported from Fossen's Marine Systems Simulator (MSS).
//!
//! **Contract draft** — the public API below is what the rest of the workspace codes
//! against; the models themselves are being ported (see issue "Vessel dynamics crate").
//!
//! Raw states and inputs keep MSS's ordering and units:
//!
//! | model     | state `x`                                  | input `ui`                  |
//! |-----------|--------------------------------------------|-----------------------------|
//! | Mariner   | `u v r x y psi delta` (u: perturbation)    | `delta_c`                   |
//! | Tanker    | `u v r x y psi delta n` (n in rpm)         | `delta_c n_c h` (h: depth m)|
//! | Container | `u v r x y psi p phi delta n` (n in rpm)   | `delta_c n_c`               |

use thiserror::Error;

/// Errors reported by vessel models and steppers.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VesselError {
    /// A state or input component was NaN or infinite.
    #[error("non-finite {what}[{index}] = {value}")]
    NonFinite {
        /// `"state"` or `"input"`.
        what: &'static str,
        /// Component index in MSS order.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The model divides by a quantity that has collapsed (speed U, shaft speed n).
    #[error("{model}: {quantity} = {value} is outside the model's domain ({reason})")]
    Singular {
        /// Model name.
        model: &'static str,
        /// Name of the quantity (e.g. `"U"`, `"n"`).
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// Why the model cannot be evaluated.
        reason: &'static str,
    },
    /// A buffer had the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which buffer.
        what: &'static str,
        /// Length received.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// An invalid parameter (e.g. a non-positive time step or depth).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}

/// A constant, irrotational ocean current in NED.
///
/// `speed` in m/s; `direction` β_c in radians, the direction the water flows
/// **towards**, measured clockwise from north. Its body-frame components are
/// `u_c = V_c cos(β_c − ψ)`, `v_c = V_c sin(β_c − ψ)` and the models use the
/// relative velocity `ν_r = ν − ν_c` (thesis eq. 2.35).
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

    /// Current velocity in NED, `[north, east]` in m/s.
    #[must_use]
    pub fn ned(&self) -> [f64; 2] {
        let (s, c) = self.direction.sin_cos();
        [self.speed * c, self.speed * s]
    }

    /// Current velocity in the body frame of a vessel with heading `psi`, `[u_c, v_c]`.
    #[must_use]
    pub fn body(&self, psi: f64) -> [f64; 2] {
        let (s, c) = (self.direction - psi).sin_cos();
        [self.speed * c, self.speed * s]
    }
}

/// Planar pose η = (north, east, heading) in m, m, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// North position x in metres.
    pub north: f64,
    /// East position y in metres.
    pub east: f64,
    /// Heading ψ in radians.
    pub psi: f64,
}

/// Absolute body-frame velocity ν = (u, v, r) relative to the ground, in m/s, m/s, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Surge speed u in m/s (absolute, not a perturbation).
    pub u: f64,
    /// Sway speed v in m/s.
    pub v: f64,
    /// Yaw rate r in rad/s.
    pub r: f64,
}

/// A vessel model with MSS state/input ordering and units.
///
/// Implementations are cheap to share (`Send + Sync`), hold no per-step mutable
/// state and never allocate in [`VesselModel::derivatives`].
pub trait VesselModel: Send + Sync {
    /// Short lower-case model name (`"mariner"`, `"tanker"`, `"container"`).
    fn name(&self) -> &'static str;
    /// Length of the raw state vector.
    fn state_dim(&self) -> usize;
    /// Length of the raw input vector.
    fn input_dim(&self) -> usize;
    /// MSS names of the raw state components, in order.
    fn state_names(&self) -> &'static [&'static str];
    /// MSS names of the raw input components, in order.
    fn input_names(&self) -> &'static [&'static str];
    /// Lower/upper bounds of each raw input component (SI units, radians, rpm).
    fn input_bounds(&self) -> &[(f64, f64)];
    /// Length between perpendiculars L_pp in metres.
    fn length(&self) -> f64;
    /// Rudder angle saturation |δ| ≤ limit, radians.
    fn rudder_limit(&self) -> f64;
    /// Rudder rate saturation |δ̇| ≤ limit, rad/s.
    fn rudder_rate_limit(&self) -> f64;

    /// Writes ẋ = f(x, ui, current) into `dx`. Fails, without writing NaN, on
    /// non-finite input or a state outside the model's domain.
    fn derivatives(
        &self,
        x: &[f64],
        ui: &[f64],
        current: &Current,
        dx: &mut [f64],
    ) -> Result<(), VesselError>;

    /// Pose η from a raw state.
    fn pose(&self, x: &[f64]) -> Pose;
    /// Absolute body velocity ν (ground-relative) from a raw state.
    fn velocity(&self, x: &[f64]) -> BodyVelocity;
    /// Rudder angle δ in radians.
    fn rudder_angle(&self, x: &[f64]) -> f64;
    /// Rudder rate δ̇ in rad/s for state `x` and input `ui` (the actuator's response).
    fn rudder_rate(&self, x: &[f64], ui: &[f64]) -> f64;
    /// Shaft speed n in rpm, for models with a shaft.
    fn shaft_speed(&self, x: &[f64]) -> Option<f64>;

    /// Cruise state: the Mariner at its nominal speed, the others at the surge
    /// equilibrium of the nominal shaft speed (found by the model itself).
    fn cruise_state(&self) -> Vec<f64>;
    /// The input that holds the cruise state with zero rudder.
    fn cruise_input(&self) -> Vec<f64>;
    /// Sets the rudder-command component of a raw input vector.
    fn set_rudder_command(&self, ui: &mut [f64], delta_c: f64);
    /// Writes a pose and absolute velocity into a raw state (the rest unchanged).
    fn set_pose_velocity(&self, x: &mut [f64], pose: Pose, nu: BodyVelocity);

    /// Speed over ground U = sqrt(u² + v²), m/s.
    fn speed(&self, x: &[f64]) -> f64 {
        let nu = self.velocity(x);
        nu.u.hypot(nu.v)
    }
    /// Sideslip β = atan2(v, u), radians (ground-relative velocity).
    fn sideslip(&self, x: &[f64]) -> f64 {
        let nu = self.velocity(x);
        nu.v.atan2(nu.u)
    }
    /// Course over ground χ = ψ + β, radians.
    fn course(&self, x: &[f64]) -> f64 {
        self.pose(x).psi + self.sideslip(x)
    }
}
