//! The current's terms of [`crate::current`] for four vessels at once, in the scalar
//! code's operation order, and the trait the batched models implement.

use super::lanes::{LANES, Trig, V, mask, neg};
use crate::{Current, StateLayout, VesselModel};
use wide::CmpGt;

/// Four vessels' currents, with the terms that stay constant over a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneCurrent {
    speed: V,
    direction: V,
    /// All bits set where the speed is exactly zero (the scalar code skips the current).
    none: V,
    /// Whether no lane has a current.
    all_none: bool,
    /// The NED components, `Current::ned` per lane.
    north: V,
    east: V,
}

impl LaneCurrent {
    /// The currents of four lanes (checked by the caller).
    pub(crate) fn new(c: &[Current; LANES]) -> Self {
        let ned = c.map(|c| c.ned());
        Self {
            speed: V::new(c.map(|c| c.speed)),
            direction: V::new(c.map(|c| c.direction)),
            none: mask(c.map(|c| c.is_none())),
            all_none: c.iter().all(Current::is_none),
            north: V::new(ned.map(|n| n[0])),
            east: V::new(ned.map(|n| n[1])),
        }
    }
}

/// A vessel model written for four lanes: MSS's still-water equations, lane by lane in
/// the scalar model's operation order.
pub(crate) trait LaneModel<const D: usize, const I: usize>: VesselModel + Clone {
    /// Where the quantities sit in the state (with roll or upright).
    const LAYOUT: StateLayout;
    /// Writes the still-water ẋ of four lanes into `out`; returns a mask of the lanes
    /// where the scalar model would fail (outside its domain), or may.
    fn still_water<T: Trig>(&self, x: &[V; D], ui: &[V; I], out: &mut [V; D]) -> V;
}

/// `derivatives_in_current` for four lanes: ẋ in `out`, and a mask of the lanes where
/// the scalar evaluation could fail. Non-finite results are not masked here; the
/// stepper checks the step's result.
pub(crate) fn derivatives<T: Trig, M: LaneModel<D, I>, const D: usize, const I: usize>(
    model: &M,
    x: &[V; D],
    ui: &[V; I],
    c: &LaneCurrent,
    out: &mut [V; D],
) -> V {
    if c.all_none {
        return model.still_water::<T>(x, ui, out);
    }
    let l = M::LAYOUT;
    let mut xr = *x;
    match l.roll {
        None => {
            let (s, co) = T::sin_cos(c.direction - x[l.psi]);
            let (uc, vc) = (c.speed * co, c.speed * s);
            xr[l.u] = c.none.blend(x[l.u], x[l.u] - uc);
            xr[l.v] = c.none.blend(x[l.v], x[l.v] - vc);
            let bad = model.still_water::<T>(&xr, ui, out);
            let psi_dot = x[l.r];
            out[l.u] = c.none.blend(out[l.u], out[l.u] + vc * psi_dot);
            out[l.v] = c.none.blend(out[l.v], out[l.v] - uc * psi_dot);
            add_drift(l, c, out);
            bad
        }
        Some(roll) => {
            let (psi, p, phi) = (x[l.psi], x[roll.p], x[roll.phi]);
            let (sphi, cphi) = T::sin_cos(phi);
            let singular = !c.none & !cphi.cmp_gt(V::splat(1e-9));
            let (sa, ca) = T::sin_cos(c.direction - psi);
            let vcur = c.speed;
            let uc = vcur * ca;
            let vc = vcur * sa / cphi;
            xr[l.u] = c.none.blend(x[l.u], x[l.u] - uc);
            xr[l.v] = c.none.blend(x[l.v], x[l.v] - vc);
            let bad = model.still_water::<T>(&xr, ui, out);
            let psi_dot = x[l.r] * cphi;
            let du = vcur * sa * psi_dot;
            let dv = neg(vcur) * ca * psi_dot / cphi + vcur * sa * sphi * p / (cphi * cphi);
            out[l.u] = c.none.blend(out[l.u], out[l.u] + du);
            out[l.v] = c.none.blend(out[l.v], out[l.v] + dv);
            add_drift(l, c, out);
            bad | singular
        }
    }
}

/// Adds the current's NED velocity to the position rates of the lanes with a current.
fn add_drift<const D: usize>(l: StateLayout, c: &LaneCurrent, out: &mut [V; D]) {
    out[l.north] = c.none.blend(out[l.north], out[l.north] + c.north);
    out[l.east] = c.none.blend(out[l.east], out[l.east] + c.east);
}

/// A mask of the lanes where `x <= 0` or `x` is NaN.
pub(crate) fn not_positive(x: V) -> V {
    !x.cmp_gt(V::ZERO)
}
