//! The Esso Osaka 190 000 dwt tanker (MSS `tanker.m`).

use crate::common::{check_finite, rudder_servo, sign};
use crate::equilibrium::surge_equilibrium;
use crate::{
    Current, InputLayout, RudderActuator, StateLayout, VesselError, VesselModel,
    derivatives_in_current,
};

/// Length L = 304.8 m.
const L: f64 = 304.8;

/// MATLAB's `deg2rad`.
fn deg2rad(d: f64) -> f64 {
    d * std::f64::consts::PI / 180.0
}

/// The Esso 190 000 dwt tanker, L = 304.8 m, draft 18.46 m, a port of MSS `tanker.m`
/// (Van Berlekom & Goddard 1972), including its shallow-water terms.
///
/// Raw state `x = [u v r x y psi delta n]`:
///
/// | i | name    | unit  | meaning                              |
/// |---|---------|-------|--------------------------------------|
/// | 0 | `u`     | m/s   | surge speed (absolute, must be > 0)  |
/// | 1 | `v`     | m/s   | sway speed                           |
/// | 2 | `r`     | rad/s | yaw rate                             |
/// | 3 | `x`     | m     | north position                       |
/// | 4 | `y`     | m     | east position                        |
/// | 5 | `psi`   | rad   | heading                              |
/// | 6 | `delta` | rad   | actual rudder angle                  |
/// | 7 | `n`     | rpm   | actual shaft speed                   |
///
/// Input `ui = [delta_c n_c h]`: rudder command (rad), shaft command (rpm) and water
/// depth h (m, ≥ 18.5 m; MSS's guard, the draft is 18.46 m). The rudder command is
/// saturated at ±10°, the rudder rate at ±2.33°/s, the shaft command at ±80 rpm, and the
/// shaft follows a first-order lag with T_m = 50 s. A **positive rudder command turns the
/// tanker to port (r < 0)**, unlike the Mariner and the container ship. The propeller
/// terms `YT`, `NT` give a side force and yaw moment at zero rudder, so the cruise state
/// is a surge equilibrium only: the tanker slowly turns with the rudder amidships.
#[derive(Debug, Clone, PartialEq)]
pub struct Tanker {
    depth: f64,
    shaft_rpm: f64,
    cruise_u: f64,
    bounds: [(f64, f64); 3],
    actuator: RudderActuator,
}

impl Default for Tanker {
    fn default() -> Self {
        Self::new()
    }
}

impl Tanker {
    /// Length, m.
    pub const LENGTH: f64 = L;
    /// Draft, m.
    pub const DRAFT: f64 = 18.46;
    /// Smallest water depth MSS accepts, m.
    pub const MIN_DEPTH: f64 = 18.5;
    /// Nominal (and maximum) shaft speed, rpm.
    pub const NOMINAL_RPM: f64 = 80.0;
    /// Shaft command saturation, rpm.
    pub const MAX_RPM: f64 = 80.0;
    /// Depth used for the cruise state by [`Tanker::new`], m.
    pub const NOMINAL_DEPTH: f64 = 200.0;
    /// Rudder command saturation, degrees.
    pub const RUDDER_LIMIT_DEG: f64 = 10.0;
    /// Rudder rate saturation, degrees per second.
    pub const RUDDER_RATE_LIMIT_DEG: f64 = 2.33;
    /// MSS names of the state components.
    pub const STATE_NAMES: [&'static str; 8] = ["u", "v", "r", "x", "y", "psi", "delta", "n"];
    /// MSS names of the input components.
    pub const INPUT_NAMES: [&'static str; 3] = ["delta_c", "n_c", "h"];
    /// Where each quantity sits in the raw state.
    pub const STATE_LAYOUT: StateLayout = StateLayout::three_dof(true);
    /// Where each command sits in the raw input.
    pub const INPUT_LAYOUT: InputLayout = InputLayout {
        dim: 3,
        rudder: 0,
        shaft: Some(1),
        depth: Some(2),
    };

    /// The tanker cruising in 200 m of water at 80 rpm.
    #[must_use]
    pub fn new() -> Self {
        // 80 rpm in 200 m of water: the equilibrium is bracketed by [0.1, 30] m/s
        // (checked by the tests), so the fallback below is never taken.
        Self::with_cruise(Self::NOMINAL_RPM, Self::NOMINAL_DEPTH).unwrap_or(Self {
            depth: Self::NOMINAL_DEPTH,
            shaft_rpm: Self::NOMINAL_RPM,
            cruise_u: 8.0,
            bounds: Self::BOUNDS,
            actuator: RudderActuator::Mss,
        })
    }

    const BOUNDS: [(f64, f64); 3] = [
        (
            -Self::RUDDER_LIMIT_DEG * std::f64::consts::PI / 180.0,
            Self::RUDDER_LIMIT_DEG * std::f64::consts::PI / 180.0,
        ),
        (-Self::MAX_RPM, Self::MAX_RPM),
        (Self::MIN_DEPTH, f64::INFINITY),
    ];

    /// The tanker whose cruise state is the surge equilibrium at shaft speed `rpm`
    /// (0 < rpm ≤ 80) in water of depth `depth` (m, ≥ 18.5), found by bisection on u̇ = 0
    /// with v = r = δ = 0 and n = `rpm`.
    pub fn with_cruise(rpm: f64, depth: f64) -> Result<Self, VesselError> {
        if !(rpm.is_finite() && rpm > 0.0 && rpm <= Self::MAX_RPM) {
            return Err(VesselError::OutOfRange {
                name: "tanker cruise shaft speed",
                value: rpm,
                allowed: "(0, 80] rpm",
            });
        }
        if !(depth.is_finite() && depth >= Self::MIN_DEPTH) {
            return Err(VesselError::OutOfRange {
                name: "tanker water depth",
                value: depth,
                allowed: ">= 18.5 m (MSS; the draft is 18.46 m)",
            });
        }
        let mut me = Self {
            depth,
            shaft_rpm: rpm,
            cruise_u: 0.0,
            bounds: Self::BOUNDS,
            actuator: RudderActuator::Mss,
        };
        let ui = [0.0, rpm, depth];
        let cruise_u = surge_equilibrium("tanker", 1e-3, 30.0, |u| {
            let x = [u, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rpm];
            let mut dx = [0.0; 8];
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

    /// Water depth used by [`VesselModel::cruise_input`], m.
    #[must_use]
    pub fn depth(&self) -> f64 {
        self.depth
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

    /// MSS's `[xdot, U] = tanker(x, ui)` in still water. Validates like
    /// [`VesselModel::derivatives`].
    pub fn mss(&self, x: &[f64; 8], ui: &[f64; 3]) -> Result<([f64; 8], f64), VesselError> {
        check_finite("state", x)?;
        check_finite("input", ui)?;
        let mut dx = [0.0; 8];
        let u = self.still_water(x, ui, &mut dx)?;
        check_finite("derivative", &dx)?;
        Ok((dx, u))
    }

    /// The port of `tanker.m`. Returns U.
    #[allow(clippy::similar_names, clippy::too_many_lines)]
    fn still_water(
        &self,
        x: &[f64; 8],
        ui: &[f64; 3],
        xdot: &mut [f64; 8],
    ) -> Result<f64, VesselError> {
        // Dimensional states and inputs
        let u = x[0];
        let v = x[1];
        let r = x[2];
        let psi = x[5];
        let delta = x[6];
        let n = x[7] / 60.0; // rps
        let big_u = (x[0].powi(2) + x[1].powi(2)).sqrt();

        let delta_c = ui[0];
        let mut n_c = ui[1] / 60.0; // rps
        let h = ui[2];

        // Parameters, hydrodynamic derivatives and main dimensions
        let delta_max = Self::RUDDER_LIMIT_DEG; // deg
        let ddelta_max = Self::RUDDER_RATE_LIMIT_DEG; // deg/s
        let n_max = Self::MAX_RPM; // rpm

        let t = 0.22;
        let tm = 50.0;
        let t_draft = Self::DRAFT;

        let cun = 0.605;
        let cnn = 38.2;

        let tuu = -0.00695;
        let tun = -0.00063;
        let tnn = 0.0000354;

        let mut m11 = 1.050; // 1 - Xudot
        let mut m22 = 2.020; // 1 - Yvdot
        let mut m33 = 0.1232; // kz^2 - Nrdot

        let d11 = 2.020; // 1 + Xvr
        let d22 = -0.752; // Yur - 1
        let d33 = -0.231; // Nur - xG

        let xuuz = -0.0061;
        let y_t = 0.04;
        let n_t = -0.02;
        let xuu = -0.0377;
        let yvv = -2.400;
        let nvr = -0.300;
        let xvv = 0.3;
        let yuv = -1.205;
        let nuv = -0.451;
        let xudotz = -0.05;
        let yvdotz = -0.387;
        let nrdotz = -0.0045;
        let yurz = 0.182;
        let nurz = -0.047;
        let xvrz = 0.387;
        let yvvz = -1.5;
        let nvrz = -0.120;
        let xccdd = -0.093;
        let mut yuvz = 0.0;
        let nuvz = -0.241;
        let xccbd = 0.152;
        let yccd = 0.208;
        let nccd = -0.098;
        let xvvzz = 0.0125;
        let yccbbd = -2.16;
        let nccbbd = 0.688;
        let yccbbdz = -0.191;
        let nccbbdz = 0.344;

        // Additional terms in shallow water
        if h < Self::MIN_DEPTH {
            return Err(VesselError::Singular {
                model: "tanker",
                quantity: "h",
                value: h,
                reason: "the water depth must be at least 18.5 m (the draft is 18.46 m)",
            });
        }
        let z = t_draft / (h - t_draft);
        if z >= 0.8 {
            yuvz = -0.85 * (1.0 - 0.8 / z);
        }

        // Rudder saturation and dynamics
        let delta_dot = rudder_servo(
            delta_c,
            delta,
            deg2rad(delta_max),
            self.actuator.rate_limit(deg2rad(ddelta_max)),
        );

        // Shaft saturation and dynamics
        if n_c.abs() >= n_max / 60.0 {
            n_c = sign(n_c) * n_max / 60.0;
        }
        let n_dot = 1.0 / tm * (n_c - n) * 60.0;

        // Forces and moments
        if u <= 0.0 {
            return Err(VesselError::Singular {
                model: "tanker",
                quantity: "u",
                value: u,
                reason: "the model divides by the surge speed through the water (beta = atan(v/u))",
            });
        }

        let beta = (v / u).atan();
        let g_t = 1.0 / L * tuu * u.powi(2) + tun * u * n + L * tnn * n.abs() * n;
        let c2 = cun * u * n + cnn * n.powi(2);
        if c2 < 0.0 {
            return Err(VesselError::Singular {
                model: "tanker",
                quantity: "c^2",
                value: c2,
                reason: "the propeller-race velocity c = sqrt(cun*u*n + cnn*n^2) is imaginary \
                         (shaft reversing at forward speed)",
            });
        }
        let c = c2.sqrt();
        let cc = c.abs() * c;

        let g_x = 1.0 / L
            * (xuu * u.powi(2)
                + L * d11 * v * r
                + xvv * v.powi(2)
                + xccdd * cc * delta.powi(2)
                + xccbd * cc * beta * delta
                + L * g_t * (1.0 - t)
                + xuuz * u.powi(2) * z
                + L * xvrz * v * r * z
                + xvvzz * v.powi(2) * z.powi(2));

        let g_y = 1.0 / L
            * (yuv * u * v
                + yvv * v.abs() * v
                + yccd * cc * delta
                + L * d22 * u * r
                + yccbbd * cc * beta.abs() * beta * delta.abs()
                + y_t * g_t * L
                + L * yurz * u * r * z
                + yuvz * u * v * z
                + yvvz * v.abs() * v * z
                + yccbbdz * cc * beta.abs() * beta * delta.abs() * z);

        let g_ln = nuv * u * v
            + L * nvr * v.abs() * r
            + nccd * cc * delta
            + L * d33 * u * r
            + nccbbd * cc * beta.abs() * beta * delta.abs()
            + L * n_t * g_t
            + L * nurz * u * r * z
            + nuvz * u * v * z
            + L * nvrz * v.abs() * r * z
            + nccbbdz * cc * beta.abs() * beta * delta.abs() * z;

        m11 -= xudotz * z;
        m22 -= yvdotz * z;
        m33 -= nrdotz * z;

        // Dimensional state derivative
        let (spsi, cpsi) = psi.sin_cos();
        xdot[0] = g_x / m11;
        xdot[1] = g_y / m22;
        xdot[2] = g_ln / (L.powi(2) * m33);
        xdot[3] = cpsi * u - spsi * v;
        xdot[4] = spsi * u + cpsi * v;
        xdot[5] = r;
        xdot[6] = delta_dot;
        xdot[7] = n_dot;
        Ok(big_u)
    }
}

impl VesselModel for Tanker {
    fn name(&self) -> &'static str {
        "tanker"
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
        deg2rad(Self::RUDDER_LIMIT_DEG)
    }
    fn rudder_rate_limit(&self) -> f64 {
        self.actuator
            .rate_limit(deg2rad(Self::RUDDER_RATE_LIMIT_DEG))
    }

    fn derivatives(
        &self,
        x: &[f64],
        ui: &[f64],
        current: &Current,
        dx: &mut [f64],
    ) -> Result<(), VesselError> {
        derivatives_in_current(
            "tanker",
            &Self::STATE_LAYOUT,
            x,
            ui,
            current,
            dx,
            |x: &[f64; 8], ui: &[f64; 3], out: &mut [f64; 8]| {
                self.still_water(x, ui, out).map(|_| ())
            },
        )
    }

    fn cruise_state(&self) -> Vec<f64> {
        vec![self.cruise_u, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, self.shaft_rpm]
    }
    fn cruise_input(&self) -> Vec<f64> {
        vec![0.0, self.shaft_rpm, self.depth]
    }
}
