//! The Mariner-class cargo vessel (MSS `mariner.m`).

use std::f64::consts::PI;

use crate::common::{check_finite, rudder_servo};
use crate::{
    Current, InputLayout, RudderActuator, StateLayout, VesselError, VesselModel,
    derivatives_in_current,
};

/// Length between perpendiculars L = 160.93 m.
const L: f64 = 160.93;

/// The Mariner-class cargo vessel, L = 160.93 m, a port of MSS `mariner.m`
/// (Chislett & Strøm-Tejsen 1965).
///
/// Raw state `x = [u v r x y psi delta]`:
///
/// | i | name    | unit  | meaning                                                  |
/// |---|---------|-------|----------------------------------------------------------|
/// | 0 | `u`     | m/s   | surge speed **perturbation** about the nominal speed U₀  |
/// | 1 | `v`     | m/s   | sway speed                                               |
/// | 2 | `r`     | rad/s | yaw rate                                                 |
/// | 3 | `x`     | m     | north position                                           |
/// | 4 | `y`     | m     | east position                                            |
/// | 5 | `psi`   | rad   | heading                                                  |
/// | 6 | `delta` | rad   | actual rudder angle                                      |
///
/// Input `ui = [delta_c]` (rad). As in MSS the model negates it internally
/// (`delta_c = -ui`), so a **positive command turns the ship to starboard (r > 0)** and
/// the rudder state settles at `delta = -ui`. The command is saturated at ±40°, the
/// rudder rate at ±5°/s. There is no shaft: the speed is kept by the model's surge
/// equation about U₀ (no propeller state).
///
/// The still-water derivative is MSS's exactly; see [`crate::current`] for the current.
#[derive(Debug, Clone, PartialEq)]
pub struct Mariner {
    u0: f64,
    bounds: [(f64, f64); 1],
    actuator: RudderActuator,
}

impl Default for Mariner {
    fn default() -> Self {
        Self::new()
    }
}

impl Mariner {
    /// Length between perpendiculars, m.
    pub const LENGTH: f64 = L;
    /// MSS's default nominal speed U₀ = 7.7175 m/s (15 knots).
    pub const NOMINAL_SPEED: f64 = 7.7175;
    /// Rudder command saturation, degrees.
    pub const RUDDER_LIMIT_DEG: f64 = 40.0;
    /// Rudder rate saturation, degrees per second.
    pub const RUDDER_RATE_LIMIT_DEG: f64 = 5.0;
    /// MSS names of the state components.
    pub const STATE_NAMES: [&'static str; 7] = ["u", "v", "r", "x", "y", "psi", "delta"];
    /// MSS names of the input components.
    pub const INPUT_NAMES: [&'static str; 1] = ["delta_c"];
    /// Where each quantity sits in the raw state.
    pub const STATE_LAYOUT: StateLayout = StateLayout::three_dof(false);
    /// Where each command sits in the raw input.
    pub const INPUT_LAYOUT: InputLayout = InputLayout {
        dim: 1,
        rudder: 0,
        shaft: None,
        depth: None,
    };

    /// The Mariner at MSS's default nominal speed U₀ = 7.7175 m/s.
    #[must_use]
    pub fn new() -> Self {
        let lim = Self::RUDDER_LIMIT_DEG * PI / 180.0;
        Self {
            u0: Self::NOMINAL_SPEED,
            bounds: [(-lim, lim)],
            actuator: RudderActuator::Mss,
        }
    }

    /// The Mariner linearised about another nominal speed `u0` (m/s, finite, > 0): MSS's
    /// optional third argument `U0`.
    pub fn with_nominal_speed(u0: f64) -> Result<Self, VesselError> {
        if !(u0.is_finite() && u0 > 0.0) {
            return Err(VesselError::OutOfRange {
                name: "Mariner nominal speed U0",
                value: u0,
                allowed: "finite and > 0 m/s",
            });
        }
        Ok(Self { u0, ..Self::new() })
    }

    /// This model with the rudder actuator `actuator` (default [`RudderActuator::Mss`]).
    #[must_use]
    pub fn with_actuator(self, actuator: RudderActuator) -> Self {
        Self { actuator, ..self }
    }

    /// The rudder actuator simulated.
    #[must_use]
    pub fn actuator(&self) -> RudderActuator {
        self.actuator
    }

    /// Nominal speed U₀ in m/s.
    #[must_use]
    pub fn nominal_speed(&self) -> f64 {
        self.u0
    }

    /// MSS's `[xdot, U] = mariner(x, ui, U0)` in still water: the state derivative and the
    /// speed U (m/s). Validates like [`VesselModel::derivatives`].
    pub fn mss(&self, x: &[f64; 7], ui: f64) -> Result<([f64; 7], f64), VesselError> {
        check_finite("state", x)?;
        check_finite("input", &[ui])?;
        let mut dx = [0.0; 7];
        let u = self.still_water(x, ui, &mut dx)?;
        check_finite("derivative", &dx)?;
        Ok((dx, u))
    }

    /// The port of `mariner.m`. Returns U.
    #[allow(clippy::many_single_char_names, clippy::similar_names)]
    fn still_water(&self, x: &[f64; 7], ui: f64, xdot: &mut [f64; 7]) -> Result<f64, VesselError> {
        let u0 = self.u0;
        // Normalization variables
        let big_u = ((u0 + x[0]).powi(2) + x[1].powi(2)).sqrt();
        if big_u.is_nan() || big_u <= 0.0 {
            return Err(VesselError::Singular {
                model: "mariner",
                quantity: "U",
                value: big_u,
                reason: "the model normalises by the speed through the water",
            });
        }

        // Nondimensional states and inputs
        let delta_c = -ui; // MSS: delta_c = -ui such that positive delta_c -> positive r

        let u = x[0] / big_u;
        let v = x[1] / big_u;
        let r = x[2] * L / big_u;
        let psi = x[5];
        let delta = x[6];

        // Parameters, hydrodynamic derivatives and main dimensions
        let delta_max = Self::RUDDER_LIMIT_DEG; // deg
        let ddelta_max = Self::RUDDER_RATE_LIMIT_DEG; // deg/s

        let m = 798e-5;
        let iz = 39.2e-5;
        let x_g = -0.023;

        let x_udot = -42e-5;
        let y_vdot = -748e-5;
        let n_vdot = 4.646e-5;
        let x_u = -184e-5;
        let y_rdot = -9.354e-5;
        let n_rdot = -43.8e-5;
        let x_uu = -110e-5;
        let y_v = -1160e-5;
        let n_v = -264e-5;
        let x_uuu = -215e-5;
        let y_r = -499e-5;
        let n_r = -166e-5;
        let x_vv = -899e-5;
        let y_vvv = -8078e-5;
        let n_vvv = 1636e-5;
        let x_rr = 18e-5;
        let y_vvr = 15356e-5;
        let n_vvr = -5483e-5;
        let x_dd = -95e-5;
        let y_vu = -1160e-5;
        let n_vu = -264e-5;
        let x_udd = -190e-5;
        let y_ru = -499e-5;
        let n_ru = -166e-5;
        let x_rv = 798e-5;
        let y_d = 278e-5;
        let n_d = -139e-5;
        let x_vd = 93e-5;
        let y_ddd = -90e-5;
        let n_ddd = 45e-5;
        let x_uvd = 93e-5;
        let y_ud = 556e-5;
        let n_ud = -278e-5;
        let y_uud = 278e-5;
        let n_uud = -139e-5;
        let y_vdd = -4e-5;
        let n_vdd = 13e-5;
        let y_vvd = 1190e-5;
        let n_vvd = -489e-5;
        let y_0 = -4e-5;
        let n_0 = 3e-5;
        let y_0u = -8e-5;
        let n_0u = 6e-5;
        let y_0uu = -4e-5;
        let n_0uu = 3e-5;

        // Masses and moments of inertia
        let m11 = m - x_udot;
        let m22 = m - y_vdot;
        let m23 = m * x_g - y_rdot;
        let m32 = m * x_g - n_vdot;
        let m33 = iz - n_rdot;

        // Rudder saturation and dynamics
        let delta_dot = rudder_servo(
            delta_c,
            delta,
            delta_max * PI / 180.0,
            self.actuator.rate_limit(ddelta_max * PI / 180.0),
        );

        // Forces and moments
        let fx = x_u * u
            + x_uu * u.powi(2)
            + x_uuu * u.powi(3)
            + x_vv * v.powi(2)
            + x_rr * r.powi(2)
            + x_rv * r * v
            + x_dd * delta.powi(2)
            + x_udd * u * delta.powi(2)
            + x_vd * v * delta
            + x_uvd * u * v * delta;

        let fy = y_v * v
            + y_r * r
            + y_vvv * v.powi(3)
            + y_vvr * v.powi(2) * r
            + y_vu * v * u
            + y_ru * r * u
            + y_d * delta
            + y_ddd * delta.powi(3)
            + y_ud * u * delta
            + y_uud * u.powi(2) * delta
            + y_vdd * v * delta.powi(2)
            + y_vvd * v.powi(2) * delta
            + (y_0 + y_0u * u + y_0uu * u.powi(2));

        let fn_ = n_v * v
            + n_r * r
            + n_vvv * v.powi(3)
            + n_vvr * v.powi(2) * r
            + n_vu * v * u
            + n_ru * r * u
            + n_d * delta
            + n_ddd * delta.powi(3)
            + n_ud * u * delta
            + n_uud * u.powi(2) * delta
            + n_vdd * v * delta.powi(2)
            + n_vvd * v.powi(2) * delta
            + (n_0 + n_0u * u + n_0uu * u.powi(2));

        // Dimensional state derivative
        let det_m22 = m22 * m33 - m23 * m32;
        let uu = big_u.powi(2);
        let (spsi, cpsi) = psi.sin_cos();

        xdot[0] = fx * (uu / L) / m11;
        xdot[1] = -(-m33 * fy + m23 * fn_) * (uu / L) / det_m22;
        xdot[2] = (-m32 * fy + m22 * fn_) * (uu / L.powi(2)) / det_m22;
        xdot[3] = (cpsi * (u0 / big_u + u) - spsi * v) * big_u;
        xdot[4] = (spsi * (u0 / big_u + u) + cpsi * v) * big_u;
        xdot[5] = r * (big_u / L);
        xdot[6] = delta_dot;
        Ok(big_u)
    }
}

impl VesselModel for Mariner {
    fn name(&self) -> &'static str {
        "mariner"
    }
    fn state_layout(&self) -> StateLayout {
        Self::STATE_LAYOUT
    }
    fn input_layout(&self) -> InputLayout {
        Self::INPUT_LAYOUT
    }
    fn state_names(&self) -> &'static [&'static str] {
        &Self::STATE_NAMES
    }
    fn input_names(&self) -> &'static [&'static str] {
        &Self::INPUT_NAMES
    }
    fn input_bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn length(&self) -> f64 {
        L
    }
    fn rudder_limit(&self) -> f64 {
        Self::RUDDER_LIMIT_DEG * PI / 180.0
    }
    fn rudder_rate_limit(&self) -> f64 {
        self.actuator
            .rate_limit(Self::RUDDER_RATE_LIMIT_DEG * PI / 180.0)
    }

    fn derivatives(
        &self,
        x: &[f64],
        ui: &[f64],
        current: &Current,
        dx: &mut [f64],
    ) -> Result<(), VesselError> {
        derivatives_in_current(
            "mariner",
            &Self::STATE_LAYOUT,
            x,
            ui,
            current,
            dx,
            |x: &[f64; 7], ui: &[f64; 1], out: &mut [f64; 7]| {
                self.still_water(x, ui[0], out).map(|_| ())
            },
        )
    }

    fn surge_reference(&self) -> Option<f64> {
        Some(self.u0)
    }
    /// MSS negates the command (`delta_c = -ui`) before its rudder servo.
    fn rudder_rate(&self, x: &[f64], ui: &[f64]) -> f64 {
        rudder_servo(-ui[0], x[6], self.rudder_limit(), self.rudder_rate_limit())
    }
    fn cruise_state(&self) -> Vec<f64> {
        vec![0.0; 7]
    }
    fn cruise_input(&self) -> Vec<f64> {
        vec![0.0]
    }
}
