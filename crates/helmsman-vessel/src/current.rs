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
//!
//! [`derivatives_in_current`] applies this to any model written for still water.

use crate::common::{check_current, check_finite, check_len};
use crate::{RollIndices, StateLayout, VesselError};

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

/// Evaluates a model written for still water in a current: the one place where the
/// current enters every model (see the [module docs](self) for the formulation).
///
/// Checks the lengths (`N` states, `M` inputs, `N` derivatives), that the state, input
/// and current are finite and the current speed is ≥ 0, then calls `still_water` at the
/// relative velocity ν_r = ν − ν_c, adds ν̇_c to the velocity rates and V_c to the
/// position rates, and writes the result into `dx` only if it is finite. With a zero
/// current `still_water` is called on the state itself, so the result is the model's
/// bit for bit. Models with roll ([`StateLayout::roll`]) use the roll-corrected sway
/// component and fail with [`VesselError::Singular`] at |φ| ≥ 90°.
///
/// `model` names the model in errors.
///
/// ```
/// use helmsman_vessel::{Current, StateLayout, VesselError, derivatives_in_current};
///
/// // A hull that keeps its velocity through the water (no forces).
/// let layout = StateLayout::three_dof(false);
/// let drift = |x: &[f64; 7], _ui: &[f64; 1], dx: &mut [f64; 7]| {
///     let (s, c) = x[5].sin_cos();
///     *dx = [0.0, 0.0, 0.0, c * x[0] - s * x[1], s * x[0] + c * x[1], x[2], 0.0];
///     Ok::<(), VesselError>(())
/// };
/// let x = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]; // 2 m/s north over ground
/// let mut dx = [0.0; 7];
/// let current = Current::new(1.0, std::f64::consts::FRAC_PI_2); // 1 m/s towards east
/// derivatives_in_current("drift", &layout, &x, &[0.0], &current, &mut dx, drift)?;
/// // Relative to the water the hull moves at (2, −1) m/s; over ground at (2, 0) m/s.
/// assert!((dx[3] - 2.0).abs() < 1e-12 && dx[4].abs() < 1e-12);
/// # Ok::<(), VesselError>(())
/// ```
///
/// # Errors
/// [`VesselError::Dimension`], [`VesselError::NonFinite`] (state, input, current or
/// derivative), [`VesselError::OutOfRange`] for a negative current speed, and whatever
/// `still_water` returns.
pub fn derivatives_in_current<const N: usize, const M: usize>(
    model: &'static str,
    layout: &StateLayout,
    x: &[f64],
    ui: &[f64],
    current: &Current,
    dx: &mut [f64],
    still_water: impl FnOnce(&[f64; N], &[f64; M], &mut [f64; N]) -> Result<(), VesselError>,
) -> Result<(), VesselError> {
    check_len("state", x.len(), N)?;
    check_len("input", ui.len(), M)?;
    check_len("derivative buffer", dx.len(), N)?;
    check_finite("state", x)?;
    check_finite("input", ui)?;
    check_current(current)?;
    let mut xs = [0.0; N];
    xs.copy_from_slice(x);
    let mut us = [0.0; M];
    us.copy_from_slice(ui);
    let mut out = [0.0; N];
    if current.is_none() {
        still_water(&xs, &us, &mut out)?;
    } else {
        match layout.roll {
            None => upright(layout, &xs, &us, current, &mut out, still_water)?,
            Some(roll) => rolling(
                model,
                layout,
                roll,
                &xs,
                &us,
                current,
                &mut out,
                still_water,
            )?,
        }
    }
    check_finite("derivative", &out)?;
    dx.copy_from_slice(&out);
    Ok(())
}

/// The 3-DOF correction: ν_c = (u_c, v_c, 0), ν̇_c = (v_c r, −u_c r, 0).
fn upright<const N: usize, const M: usize>(
    l: &StateLayout,
    xs: &[f64; N],
    us: &[f64; M],
    current: &Current,
    out: &mut [f64; N],
    still_water: impl FnOnce(&[f64; N], &[f64; M], &mut [f64; N]) -> Result<(), VesselError>,
) -> Result<(), VesselError> {
    // For the Mariner x[u] is a perturbation of the surge speed, so
    // U0 + x_r[u] = (U0 + x[u]) − u_c: the same subtraction.
    let [uc, vc] = current.body(xs[l.psi]);
    let mut xr = *xs;
    xr[l.u] -= uc;
    xr[l.v] -= vc;
    still_water(&xr, us, out)?;
    let psi_dot = xs[l.r];
    let [vn, ve] = current.ned();
    out[l.u] += vc * psi_dot;
    out[l.v] -= uc * psi_dot;
    out[l.north] += vn;
    out[l.east] += ve;
    Ok(())
}

/// The 4-DOF correction with roll: v_c = V_c sin(β_c − ψ)/cos φ, ψ̇ = r cos φ, φ̇ = p.
#[allow(clippy::too_many_arguments)]
fn rolling<const N: usize, const M: usize>(
    model: &'static str,
    l: &StateLayout,
    roll: RollIndices,
    xs: &[f64; N],
    us: &[f64; M],
    current: &Current,
    out: &mut [f64; N],
    still_water: impl FnOnce(&[f64; N], &[f64; M], &mut [f64; N]) -> Result<(), VesselError>,
) -> Result<(), VesselError> {
    let (psi, p, phi) = (xs[l.psi], xs[roll.p], xs[roll.phi]);
    let (sphi, cphi) = phi.sin_cos();
    if cphi.is_nan() || cphi <= 1e-9 {
        return Err(VesselError::Singular {
            model,
            quantity: "phi",
            value: phi,
            reason: "the current's sway component is undefined at |phi| >= 90 deg",
        });
    }
    let (sa, ca) = (current.direction - psi).sin_cos();
    let vcur = current.speed;
    let uc = vcur * ca;
    let vc = vcur * sa / cphi;
    let mut xr = *xs;
    xr[l.u] -= uc;
    xr[l.v] -= vc;
    still_water(&xr, us, out)?;
    let psi_dot = xs[l.r] * cphi;
    let [vn, ve] = current.ned();
    out[l.u] += vcur * sa * psi_dot;
    out[l.v] += -vcur * ca * psi_dot / cphi + vcur * sa * sphi * p / (cphi * cphi);
    out[l.north] += vn;
    out[l.east] += ve;
    Ok(())
}
