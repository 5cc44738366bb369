//! The high-speed container ship of Son & Nomoto (MSS `container.m`).

use std::f64::consts::PI;

use crate::common::{check_finite, rudder_servo, sign};
use crate::equilibrium::surge_equilibrium;
use crate::{
    Current, InputLayout, RudderActuator, StateLayout, VesselError, VesselModel,
    derivatives_in_current,
};

/// Length L = 175 m.
const L: f64 = 175.0;

/// The single-screw high-speed container ship, L = 175 m, a port of MSS `container.m`
/// (Son & Nomoto 1982): surge, sway, roll and yaw with a propeller shaft.
///
/// Raw state `x = [u v r x y psi p phi delta n]`:
///
/// | i | name    | unit  | meaning                         |
/// |---|---------|-------|---------------------------------|
/// | 0 | `u`     | m/s   | surge speed (absolute)          |
/// | 1 | `v`     | m/s   | sway speed                      |
/// | 2 | `r`     | rad/s | yaw rate                        |
/// | 3 | `x`     | m     | north position                  |
/// | 4 | `y`     | m     | east position                   |
/// | 5 | `psi`   | rad   | heading                         |
/// | 6 | `p`     | rad/s | roll rate                       |
/// | 7 | `phi`   | rad   | roll angle                      |
/// | 8 | `delta` | rad   | actual rudder angle             |
/// | 9 | `n`     | rpm   | actual shaft speed (must be > 0)|
///
/// Input `ui = [delta_c n_c]`: rudder command (rad) and shaft command (rpm). The rudder
/// command is saturated at ±10°, the rudder rate at ±5°/s and the shaft command at
/// ±160 rpm. The shaft time constant is `T_m = 5.65/n` s (n in rps) above 0.3 rps
/// (18 rpm) and 18.83 s below. MSS rejects U ≤ 0 and n ≤ 0; the model also fails when
/// the propeller advance ratio J is zero (u = 0 with sway). A **positive rudder command
/// turns the ship to starboard (r > 0)**. MSS's kinematics move the ship with
/// `ẏ_n = sin ψ u + cos ψ cos φ v` and `ψ̇ = cos φ r`.
///
/// The roll mode has little restoring moment, and far above the service speed the model
/// can roll over: at the 160 rpm shaft saturation (about 14 m/s), a 10° turn followed by
/// centring the rudder takes the roll past 90° about two minutes in, at any step size,
/// and the state then diverges. [`crate::Stepper`] then reports
/// [`VesselError::NonFinite`](crate::VesselError::NonFinite) and keeps the last finite
/// state; hard-over turns held at 80–160 rpm heel 7–25° and stay finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Container {
    shaft_rpm: f64,
    cruise_u: f64,
    bounds: [(f64, f64); 2],
    actuator: RudderActuator,
}

impl Default for Container {
    fn default() -> Self {
        Self::new()
    }
}

impl Container {
    /// Length, m.
    pub const LENGTH: f64 = L;
    /// Nominal shaft speed of the cruise state, rpm.
    pub const NOMINAL_RPM: f64 = 80.0;
    /// Shaft command saturation, rpm.
    pub const MAX_RPM: f64 = 160.0;
    /// Rudder command saturation, degrees.
    pub const RUDDER_LIMIT_DEG: f64 = 10.0;
    /// Rudder rate saturation, degrees per second.
    pub const RUDDER_RATE_LIMIT_DEG: f64 = 5.0;
    /// MSS names of the state components.
    pub const STATE_NAMES: [&'static str; 10] =
        ["u", "v", "r", "x", "y", "psi", "p", "phi", "delta", "n"];
    /// MSS names of the input components.
    pub const INPUT_NAMES: [&'static str; 2] = ["delta_c", "n_c"];
    /// Where each quantity sits in the raw state.
    pub const STATE_LAYOUT: StateLayout = StateLayout::four_dof_with_shaft();
    /// Where each command sits in the raw input.
    pub const INPUT_LAYOUT: InputLayout = InputLayout {
        dim: 2,
        rudder: 0,
        shaft: Some(1),
        depth: None,
    };

    const BOUNDS: [(f64, f64); 2] = [
        (
            -Self::RUDDER_LIMIT_DEG * PI / 180.0,
            Self::RUDDER_LIMIT_DEG * PI / 180.0,
        ),
        (-Self::MAX_RPM, Self::MAX_RPM),
    ];

    /// The container ship cruising at 80 rpm.
    #[must_use]
    pub fn new() -> Self {
        // 80 rpm: the equilibrium is bracketed by [0.1, 30] m/s (checked by the tests),
        // so the fallback below is never taken.
        Self::with_cruise(Self::NOMINAL_RPM).unwrap_or(Self {
            shaft_rpm: Self::NOMINAL_RPM,
            cruise_u: 7.0,
            bounds: Self::BOUNDS,
            actuator: RudderActuator::Mss,
        })
    }

    /// The container ship whose cruise state is the surge equilibrium at shaft speed
    /// `rpm` (0 < rpm ≤ 160), found by bisection on u̇ = 0 with v = r = p = φ = δ = 0.
    pub fn with_cruise(rpm: f64) -> Result<Self, VesselError> {
        if !(rpm.is_finite() && rpm > 0.0 && rpm <= Self::MAX_RPM) {
            return Err(VesselError::OutOfRange {
                name: "container cruise shaft speed",
                value: rpm,
                allowed: "(0, 160] rpm",
            });
        }
        let mut me = Self {
            shaft_rpm: rpm,
            cruise_u: 0.0,
            bounds: Self::BOUNDS,
            actuator: RudderActuator::Mss,
        };
        let ui = [0.0, rpm];
        let cruise_u = surge_equilibrium("container", 1e-3, 30.0, |u| {
            let x = [u, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rpm];
            let mut dx = [0.0; 10];
            me.still_water(&x, &ui, &mut dx)?;
            Ok(dx[0])
        })?;
        me.cruise_u = cruise_u;
        Ok(me)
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

    /// Shaft speed of the cruise state, rpm.
    #[must_use]
    pub fn cruise_rpm(&self) -> f64 {
        self.shaft_rpm
    }

    /// Surge speed of the cruise state, m/s.
    #[must_use]
    pub fn cruise_speed(&self) -> f64 {
        self.cruise_u
    }

    /// MSS's `[xdot, U] = container(x, ui)` in still water. Validates like
    /// [`VesselModel::derivatives`].
    pub fn mss(&self, x: &[f64; 10], ui: &[f64; 2]) -> Result<([f64; 10], f64), VesselError> {
        check_finite("state", x)?;
        check_finite("input", ui)?;
        let mut dx = [0.0; 10];
        let u = self.still_water(x, ui, &mut dx)?;
        check_finite("derivative", &dx)?;
        Ok((dx, u))
    }

    /// The port of `container.m`. Returns U.
    #[allow(clippy::similar_names, clippy::too_many_lines)]
    fn still_water(
        &self,
        x: &[f64; 10],
        ui: &[f64; 2],
        xdot: &mut [f64; 10],
    ) -> Result<f64, VesselError> {
        // Normalization variables
        let big_u = (x[0].powi(2) + x[1].powi(2)).sqrt();

        // Check service speed
        if big_u <= 0.0 {
            return Err(VesselError::Singular {
                model: "container",
                quantity: "U",
                value: big_u,
                reason: "the ship must have speed through the water greater than zero",
            });
        }
        if x[9] <= 0.0 {
            return Err(VesselError::Singular {
                model: "container",
                quantity: "n",
                value: x[9],
                reason: "the propeller rpm must be greater than zero",
            });
        }

        let delta_max = Self::RUDDER_LIMIT_DEG; // deg
        let ddelta_max = Self::RUDDER_RATE_LIMIT_DEG; // deg/s
        let n_max = Self::MAX_RPM; // rpm

        // Nondimensional states and inputs
        let delta_c = ui[0];
        let mut n_c = ui[1] / 60.0 * L / big_u;

        let u = x[0] / big_u;
        let v = x[1] / big_u;
        let p = x[6] * L / big_u;
        let r = x[2] * L / big_u;
        let phi = x[7];
        let psi = x[5];
        let delta = x[8];
        let mut n = x[9] / 60.0 * L / big_u;

        // Parameters, hydrodynamic derivatives and main dimensions
        let m = 0.00792;
        let mx = 0.000238;
        let my = 0.007049;
        let ix = 0.0000176;
        let alphay = 0.05;
        let lx = 0.0313;
        let ly = 0.0313;
        let iz = 0.000456;
        let jx = 0.0000034;
        let jz = 0.000419;

        let g = 9.81;
        let nabla = 21222.0;
        let ar = 33.0376;
        let delta_ = 1.8219; // MSS `Delta` (rudder aspect ratio)
        let d = 6.533; // propeller diameter D
        let gm = 0.3 / L;
        let rho = 1025.0;
        let t = 0.175;

        let w = rho * g * nabla / (rho * L.powi(2) * big_u.powi(2) / 2.0);

        let xuu = -0.0004226;
        let xvr = -0.00311;
        let xrr = 0.00020;
        let xphiphi = -0.00020;
        let xvv = -0.00386;

        let kv = 0.0003026;
        let kr = -0.000063;
        let kp = -0.0000075;
        let kphi = -0.000021;
        let kvvv = 0.002843;
        let krrr = -0.0000462;
        let kvvr = -0.000588;
        let kvrr = 0.0010565;
        let kvvphi = -0.0012012;
        let kvphiphi = -0.0000793;
        let krrphi = -0.000243;
        let krphiphi = 0.00003569;

        let yv = -0.0116;
        let yr = 0.00242;
        let yp = 0.0;
        let yphi = -0.000063;
        let yvvv = -0.109;
        let yrrr = 0.00177;
        let yvvr = 0.0214;
        let yvrr = -0.0405;
        let yvvphi = 0.04605;
        let yvphiphi = 0.00304;
        let yrrphi = 0.009325;
        let yrphiphi = -0.001368;

        let nv = -0.0038545;
        let nr = -0.00222;
        let np = 0.000213;
        let nphi = -0.0001424;
        let nvvv = 0.001492;
        let nrrr = -0.00229;
        let nvvr = -0.0424;
        let nvrr = 0.00156;
        let nvvphi = -0.019058;
        let nvphiphi = -0.0053766;
        let nrrphi = -0.0038592;
        let nrphiphi = 0.0024195;

        let kk = 0.631;
        let epsilon = 0.921;
        let x_r = -0.5;
        let wp = 0.184;
        let tau = 1.09;
        let xp = -0.526;
        let cpv = 0.0;
        let cpr = 0.0;
        let ga = 0.088;
        let c_rr = -0.156;
        let c_rrrr = -0.275;
        let c_rrrv = 1.96;
        let c_rx = 0.71;
        let a_h = 0.237;
        let z_r = 0.033;
        let x_h = -0.48;

        // Masses and moments of inertia
        let m11 = m + mx;
        let m22 = m + my;
        let m32 = -my * ly;
        let m42 = my * alphay;
        let m33 = ix + jx;
        let m44 = iz + jz;

        // Rudder saturation and dynamics
        let delta_dot = rudder_servo(
            delta_c,
            delta,
            delta_max * PI / 180.0,
            self.actuator.rate_limit(ddelta_max * PI / 180.0),
        );

        // Shaft velocity saturation and dynamics (back to dimensional rps)
        n_c = n_c * big_u / L;
        n = n * big_u / L;
        if n_c.abs() >= n_max / 60.0 {
            n_c = sign(n_c) * n_max / 60.0;
        }
        let tm = if n > 0.3 { 5.65 / n } else { 18.83 };
        let n_dot = 1.0 / tm * (n_c - n) * 60.0;

        // Calculation of state derivatives
        let v_r = ga * v + c_rr * r + c_rrrr * r.powi(3) + c_rrrv * r.powi(2) * v;
        let u_p = u * ((1.0 - wp) + tau * ((v + xp * r).powi(2) + cpv * v + cpr * r));
        let j = u_p * big_u / (n * d);
        if j == 0.0 {
            return Err(VesselError::Singular {
                model: "container",
                quantity: "J",
                value: j,
                reason: "the propeller advance ratio is zero (no surge flow at the propeller); \
                         the rudder inflow divides by J^2",
            });
        }
        let k_t = 0.527 - 0.455 * j;
        let u_r = u_p * epsilon * (1.0 + 8.0 * kk * k_t / (PI * j.powi(2))).sqrt();
        let alpha_r = delta + (v_r / u_r).atan();
        let f_n = -((6.13 * delta_) / (delta_ + 2.25))
            * (ar / L.powi(2))
            * (u_r.powi(2) + v_r.powi(2))
            * alpha_r.sin();
        let thrust = 2.0 * rho * d.powi(4) / (big_u.powi(2) * L.powi(2) * rho) * k_t * n * n.abs();

        let (sd, cd) = delta.sin_cos();

        // Forces and moments
        let fx = xuu * u.powi(2)
            + (1.0 - t) * thrust
            + xvr * v * r
            + xvv * v.powi(2)
            + xrr * r.powi(2)
            + xphiphi * phi.powi(2)
            + c_rx * f_n * sd
            + (m + my) * v * r;

        let fy = yv * v
            + yr * r
            + yp * p
            + yphi * phi
            + yvvv * v.powi(3)
            + yrrr * r.powi(3)
            + yvvr * v.powi(2) * r
            + yvrr * v * r.powi(2)
            + yvvphi * v.powi(2) * phi
            + yvphiphi * v * phi.powi(2)
            + yrrphi * r.powi(2) * phi
            + yrphiphi * r * phi.powi(2)
            + (1.0 + a_h) * f_n * cd
            - (m + mx) * u * r;

        let fk = kv * v
            + kr * r
            + kp * p
            + kphi * phi
            + kvvv * v.powi(3)
            + krrr * r.powi(3)
            + kvvr * v.powi(2) * r
            + kvrr * v * r.powi(2)
            + kvvphi * v.powi(2) * phi
            + kvphiphi * v * phi.powi(2)
            + krrphi * r.powi(2) * phi
            + krphiphi * r * phi.powi(2)
            - (1.0 + a_h) * z_r * f_n * cd
            + mx * lx * u * r
            - w * gm * phi;

        let fn_ = nv * v
            + nr * r
            + np * p
            + nphi * phi
            + nvvv * v.powi(3)
            + nrrr * r.powi(3)
            + nvvr * v.powi(2) * r
            + nvrr * v * r.powi(2)
            + nvvphi * v.powi(2) * phi
            + nvphiphi * v * phi.powi(2)
            + nrrphi * r.powi(2) * phi
            + nrphiphi * r * phi.powi(2)
            + (x_r + a_h * x_h) * f_n * cd;

        // Dimensional state derivatives
        let det_m = m22 * m33 * m44 - m32.powi(2) * m44 - m42.powi(2) * m33;
        let uu = big_u.powi(2);
        let (spsi, cpsi) = psi.sin_cos();
        let cphi = phi.cos();

        xdot[0] = fx * (uu / L) / m11;
        xdot[1] = -((-m33 * m44 * fy + m32 * m44 * fk + m42 * m33 * fn_) / det_m) * (uu / L);
        xdot[2] = ((-m42 * m33 * fy + m32 * m42 * fk + fn_ * m22 * m33 - fn_ * m32.powi(2))
            / det_m)
            * (uu / L.powi(2));
        xdot[3] = (cpsi * u - spsi * cphi * v) * big_u;
        xdot[4] = (spsi * u + cpsi * cphi * v) * big_u;
        xdot[5] = cphi * r * (big_u / L);
        xdot[6] = ((-m32 * m44 * fy + fk * m22 * m44 - fk * m42.powi(2) + m32 * m42 * fn_) / det_m)
            * (uu / L.powi(2));
        xdot[7] = p * (big_u / L);
        xdot[8] = delta_dot;
        xdot[9] = n_dot;
        Ok(big_u)
    }
}

impl VesselModel for Container {
    fn name(&self) -> &'static str {
        "container"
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
            "container",
            &Self::STATE_LAYOUT,
            x,
            ui,
            current,
            dx,
            |x: &[f64; 10], ui: &[f64; 2], out: &mut [f64; 10]| {
                self.still_water(x, ui, out).map(|_| ())
            },
        )
    }

    fn cruise_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; 10];
        x[0] = self.cruise_u;
        x[9] = self.shaft_rpm;
        x
    }
    fn cruise_input(&self) -> Vec<f64> {
        vec![0.0, self.shaft_rpm]
    }
}
