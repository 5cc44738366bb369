//! Surge equilibrium of a shaft-driven model: the root of u̇(u) = 0.

use crate::VesselError;

/// Finds the surge speed u in `[lo, hi]` where `udot(u) = 0`, by bisection, given
/// `udot(lo) > 0` (thrust exceeds resistance) and `udot(hi) < 0`.
///
/// Bisection halves the bracket until it no longer shrinks in floating point, so the
/// result is the equilibrium to the last bit (≤ 200 evaluations).
pub(crate) fn surge_equilibrium(
    model: &'static str,
    lo: f64,
    hi: f64,
    udot: impl Fn(f64) -> Result<f64, VesselError>,
) -> Result<f64, VesselError> {
    let (mut a, mut b) = (lo, hi);
    let (fa, fb) = (udot(a)?, udot(b)?);
    if !(fa > 0.0 && fb < 0.0) {
        return Err(VesselError::NoEquilibrium {
            model,
            lo,
            hi,
            udot_lo: fa,
            udot_hi: fb,
        });
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = udot(m)?;
        if fm == 0.0 {
            return Ok(m);
        }
        if fm > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    // The endpoint with the smaller residual.
    if udot(a)?.abs() <= udot(b)?.abs() {
        Ok(a)
    } else {
        Ok(b)
    }
}
