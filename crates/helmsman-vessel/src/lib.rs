//! Marine surface vessel models ported from Fossen's Marine Systems Simulator (MSS):
//! the Mariner-class cargo vessel, the Esso 190 000 dwt tanker and a high-speed
//! container ship, behind one [`VesselModel`] trait, with a constant irrotational ocean
//! current, MSS's actuator limits, fixed-step RK4/Euler [`Stepper`]s and the standard
//! maneuvers ([`maneuver`]: rudder step, zig-zag, turning circle), and [`VesselBatch`]
//! ([`batch`]), which steps N vessels of one model four at a time in SIMD lanes with
//! the scalar stepper's bits.
//!
//! Raw states and inputs keep MSS's ordering and units, so results compare with MSS row
//! by row:
//!
//! | model       | state `x`                                  | input `ui`                  |
//! |-------------|--------------------------------------------|-----------------------------|
//! | [`Mariner`]   | `u v r x y psi delta` (u: perturbation)    | `delta_c`                   |
//! | [`Tanker`]    | `u v r x y psi delta n` (n in rpm)         | `delta_c n_c h` (h: depth m)|
//! | [`Container`] | `u v r x y psi p phi delta n` (n in rpm)   | `delta_c n_c`               |
//!
//! Positions in metres (x north, y east), angles in radians, rates per second. With zero
//! current every derivative is MSS's to rounding; a current enters through the relative
//! velocity ν_r = ν − ν_c (see [`current`] for the derivation).
//!
//! ```
//! use helmsman_vessel::{Current, Integrator, Stepper, Tanker, VesselModel};
//!
//! let ship = Tanker::new(); // 80 rpm in 200 m of water
//! let mut x = ship.cruise_state();
//! let mut ui = ship.cruise_input();
//! ship.set_rudder_command(&mut ui, 10f64.to_radians());
//! let current = Current::from_degrees(0.5, 90.0); // 0.5 m/s towards east
//! let mut stepper = Stepper::for_model(&ship, Integrator::Rk4, 0.1).unwrap();
//! for _ in 0..600 {
//!     stepper.step(&ship, &mut x, &ui, &current).unwrap();
//! }
//! // A positive rudder command turns the tanker to port.
//! assert!(ship.velocity(&x).r < 0.0);
//! assert!((ship.rudder_angle(&x) - 10f64.to_radians()).abs() < 1e-9);
//! ```

mod actuator;
pub mod batch;
mod common;
mod container;
pub mod current;
mod divergence;
mod equilibrium;
#[cfg(feature = "nalgebra")]
pub mod interop;
mod layout;
pub mod maneuver;
mod mariner;
mod stepper;
mod tanker;

pub use actuator::RudderActuator;
pub use batch::{BatchModel, LaneMath, VesselBatch};
pub use container::Container;
pub use current::{Current, derivatives_in_current};
pub use divergence::{CAPSIZE_ROLL, Divergence, MAX_PLAUSIBLE_SPEED};
pub use layout::{InputLayout, RollIndices, StateLayout};
pub use mariner::Mariner;
pub use stepper::{Integrator, Stepper};
pub use tanker::Tanker;

/// The README's example, run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

use thiserror::Error;

/// Errors reported by vessel models, steppers and maneuvers.
///
/// No variant wraps an I/O error, so the enum is `Clone` and `PartialEq` (an episode's
/// termination reason keeps it).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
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
    /// The state or input lies outside the model's domain: the model divides by a
    /// quantity that has collapsed (speed through the water U or u, shaft speed n,
    /// propeller advance ratio J), or MSS rejects it (tanker water depth h < 18.5 m).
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
    /// A parameter lies outside its allowed range (a non-positive time step, a depth
    /// below MSS's limit, a negative current speed, …).
    #[error("{name} = {value} is outside its allowed range: {allowed}")]
    OutOfRange {
        /// The parameter, as the caller names it (e.g. `"dt"`, `"tanker depth"`).
        name: &'static str,
        /// The value received.
        value: f64,
        /// The allowed range, in words with units (e.g. `"finite and > 0 s"`).
        allowed: &'static str,
    },
    /// An integrator name other than `rk4` or `euler`.
    #[error("unknown integrator `{name}` (expected rk4 or euler)")]
    UnknownIntegrator {
        /// The name received.
        name: String,
    },
    /// The surge equation has no root in the searched bracket of speeds.
    #[error(
        "{model}: no surge equilibrium in [{lo}, {hi}] m/s \
         (u_dot = {udot_lo} at {lo}, {udot_hi} at {hi})"
    )]
    NoEquilibrium {
        /// Model name.
        model: &'static str,
        /// Lower end of the bracket, m/s.
        lo: f64,
        /// Upper end of the bracket, m/s.
        hi: f64,
        /// u̇ at `lo`, m/s².
        udot_lo: f64,
        /// u̇ at `hi`, m/s².
        udot_hi: f64,
    },
    /// A maneuver's vessel state diverged (a capsize, or a step the integrator cannot
    /// take); the error keeps the time, the roll and the trajectory up to it.
    #[error("{0}")]
    Diverged(Box<Divergence>),
    /// A rudder command does not change the vessel's heading, so the turning sense of
    /// a maneuver cannot be found.
    #[error("{model}: a rudder command of {command} rad does not change the heading")]
    RudderIneffective {
        /// Model name.
        model: &'static str,
        /// The command tried, rad.
        command: f64,
    },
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
///
/// # Velocities and the ocean current
///
/// The raw state holds the hull's velocity **relative to the ground** in the body frame
/// (for the Mariner, `x[0]` is its perturbation about the nominal speed U₀);
/// [`VesselModel::velocity`] returns it in absolute terms. The hydrodynamic forces are
/// MSS's, evaluated at the velocity relative to the water ν_r = ν − ν_c, where
/// ν_c = (V_c cos(β_c − ψ), V_c sin(β_c − ψ), 0) is the constant, irrotational current
/// in the body frame; the raw state integrates ν̇ = ν̇_r + ν̇_c with
/// ν̇_c = (v_c ψ̇, −u_c ψ̇, 0), and the position integrates η̇ = R(ψ)ν. The container
/// ship's roll modifies this slightly; see [`current`] for the derivation. A current
/// of speed exactly zero reproduces MSS.
///
/// # Indexing
///
/// The accessors ([`VesselModel::pose`], [`VesselModel::velocity`], …) index the raw
/// state directly and panic, like slice indexing, if it is shorter than
/// [`VesselModel::state_dim`]; [`VesselModel::derivatives`] checks all lengths and
/// returns [`VesselError::Dimension`] instead.
pub trait VesselModel: Send + Sync {
    /// Short lower-case model name (`"mariner"`, `"tanker"`, `"container"`).
    fn name(&self) -> &'static str;
    /// Where u, v, r, x, y, ψ, δ (and n, p, φ where the model has them) sit in the raw
    /// state; the provided accessors read the state through it.
    fn state_layout(&self) -> StateLayout;
    /// Where the rudder command (and shaft command, water depth) sit in the raw input.
    fn input_layout(&self) -> InputLayout;
    /// MSS names of the raw state components, in order.
    fn state_names(&self) -> &'static [&'static str];
    /// MSS names of the raw input components, in order.
    fn input_names(&self) -> &'static [&'static str];
    /// Lower/upper bounds of each raw input component (SI units, radians, rpm): MSS's
    /// saturation limits (commands beyond them are clamped by the model), and for the
    /// tanker's depth `[18.5, ∞)` m.
    fn input_bounds(&self) -> &[(f64, f64)];
    /// Length between perpendiculars L_pp in metres.
    fn length(&self) -> f64;
    /// Rudder angle saturation |δ| ≤ limit, radians (MSS clamps the command to it).
    fn rudder_limit(&self) -> f64;
    /// Rudder rate saturation |δ̇| ≤ limit, rad/s.
    fn rudder_rate_limit(&self) -> f64;

    /// Writes ẋ = f(x, ui, current) into `dx`. Fails, without writing NaN, on
    /// non-finite input or a state outside the model's domain.
    ///
    /// Models written for still water implement it with [`derivatives_in_current`].
    fn derivatives(
        &self,
        x: &[f64],
        ui: &[f64],
        current: &Current,
        dx: &mut [f64],
    ) -> Result<(), VesselError>;

    /// Cruise state: the Mariner at its nominal speed, the others at the surge
    /// equilibrium of the nominal shaft speed (found by the model itself).
    fn cruise_state(&self) -> Vec<f64>;
    /// The input that holds the cruise state with zero rudder.
    fn cruise_input(&self) -> Vec<f64>;

    /// Length of the raw state vector ([`StateLayout::dim`]).
    fn state_dim(&self) -> usize {
        self.state_layout().dim
    }
    /// Length of the raw input vector ([`InputLayout::dim`]).
    fn input_dim(&self) -> usize {
        self.input_layout().dim
    }
    /// The surge speed the raw state's u is a perturbation about (the Mariner's U₀),
    /// or `None` when the raw u is the absolute surge speed (the default).
    fn surge_reference(&self) -> Option<f64> {
        None
    }
    /// Pose η from a raw state.
    fn pose(&self, x: &[f64]) -> Pose {
        let l = self.state_layout();
        Pose {
            north: x[l.north],
            east: x[l.east],
            psi: x[l.psi],
        }
    }
    /// Absolute body velocity ν (ground-relative) from a raw state.
    fn velocity(&self, x: &[f64]) -> BodyVelocity {
        let l = self.state_layout();
        BodyVelocity {
            u: match self.surge_reference() {
                Some(u0) => u0 + x[l.u],
                None => x[l.u],
            },
            v: x[l.v],
            r: x[l.r],
        }
    }
    /// Rudder angle δ in radians.
    fn rudder_angle(&self, x: &[f64]) -> f64 {
        x[self.state_layout().delta]
    }
    /// Rudder rate δ̇ in rad/s for state `x` and input `ui` (the actuator's response).
    ///
    /// The default is MSS's rudder servo: the command saturated at
    /// [`VesselModel::rudder_limit`], a unit-gain first-order lag δ̇ = δ_c − δ (time
    /// constant 1 s) whose rate is saturated at [`VesselModel::rudder_rate_limit`].
    fn rudder_rate(&self, x: &[f64], ui: &[f64]) -> f64 {
        common::rudder_servo(
            ui[self.input_layout().rudder],
            x[self.state_layout().delta],
            self.rudder_limit(),
            self.rudder_rate_limit(),
        )
    }
    /// Shaft speed n in rpm, for models with a shaft.
    fn shaft_speed(&self, x: &[f64]) -> Option<f64> {
        self.state_layout().shaft.map(|i| x[i])
    }
    /// Sets the rudder-command component of a raw input vector.
    fn set_rudder_command(&self, ui: &mut [f64], delta_c: f64) {
        ui[self.input_layout().rudder] = delta_c;
    }
    /// Writes a pose and absolute velocity into a raw state (the rest unchanged).
    fn set_pose_velocity(&self, x: &mut [f64], pose: Pose, nu: BodyVelocity) {
        let l = self.state_layout();
        x[l.u] = match self.surge_reference() {
            Some(u0) => nu.u - u0,
            None => nu.u,
        };
        x[l.v] = nu.v;
        x[l.r] = nu.r;
        x[l.north] = pose.north;
        x[l.east] = pose.east;
        x[l.psi] = pose.psi;
    }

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
