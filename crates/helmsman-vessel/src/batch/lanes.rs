//! Four f64 lanes and the operations the batched models need, each equal lane by lane
//! to the scalar operation it stands for (IEEE-754 arithmetic and square root are
//! correctly rounded in both; the transcendental functions are std's, per lane).

use wide::{CmpGe, CmpGt, CmpLt, f64x4};

/// Four vessels' values of one quantity.
pub(crate) type V = f64x4;

/// The number of lanes of [`V`].
pub(crate) const LANES: usize = 4;

/// A lane mask: all bits set where true.
pub(crate) fn mask(b: [bool; LANES]) -> V {
    let t = f64::from_bits(u64::MAX);
    V::new(b.map(|b| if b { t } else { 0.0 }))
}

/// The lanes of a mask, as booleans.
pub(crate) fn lanes(m: V) -> [bool; LANES] {
    let bits = m.move_mask();
    [0, 1, 2, 3].map(|i| bits & (1 << i) != 0)
}

/// −x, flipping the sign bit as scalar negation does (wide's `-x` is `0 − x`, which
/// loses the sign of −0).
pub(crate) fn neg(x: V) -> V {
    x ^ V::splat(-0.0)
}

/// x².
pub(crate) fn p2(x: V) -> V {
    x * x
}

/// x³ with the rounding of `f64::powi(x, 3)`: x · (x · x).
pub(crate) fn p3(x: V) -> V {
    x * (x * x)
}

/// MATLAB's `sign` per lane: 1, −1, or 0 (for ±0 and NaN).
pub(crate) fn sign(a: V) -> V {
    let z = V::ZERO;
    a.cmp_gt(z)
        .blend(V::ONE, a.cmp_lt(z).blend(V::splat(-1.0), z))
}

/// MSS's rudder servo per lane (see `common::rudder_servo`): the command saturated at
/// `max`, the rate of the unit-gain lag saturated at `rate_max`.
pub(crate) fn rudder_servo(delta_c: V, delta: V, max: f64, rate_max: f64) -> V {
    let delta_c = delta_c
        .abs()
        .cmp_ge(V::splat(max))
        .blend(sign(delta_c) * max, delta_c);
    let delta_dot = delta_c - delta;
    delta_dot
        .abs()
        .cmp_ge(V::splat(rate_max))
        .blend(sign(delta_dot) * rate_max, delta_dot)
}

/// A mask of the lanes that are NaN or infinite.
pub(crate) fn non_finite(x: V) -> V {
    !x.is_finite()
}

/// `f` applied lane by lane.
pub(crate) fn map(x: V, f: impl Fn(f64) -> f64) -> V {
    V::new(x.to_array().map(f))
}

/// The transcendental functions of the models, per lane.
pub(crate) trait Trig {
    /// (sin x, cos x).
    fn sin_cos(x: V) -> (V, V);
    /// sin x.
    fn sin(x: V) -> V;
    /// cos x.
    fn cos(x: V) -> V;
    /// atan x.
    fn atan(x: V) -> V;
}

/// std's functions lane by lane: bitwise the scalar models' values.
pub(crate) struct Exact;

impl Trig for Exact {
    fn sin_cos(x: V) -> (V, V) {
        let a = x.to_array();
        let s = a.map(f64::sin_cos);
        (V::new(s.map(|s| s.0)), V::new(s.map(|s| s.1)))
    }
    fn sin(x: V) -> V {
        map(x, f64::sin)
    }
    fn cos(x: V) -> V {
        map(x, f64::cos)
    }
    fn atan(x: V) -> V {
        map(x, f64::atan)
    }
}

/// SIMD polynomial approximations (wide's, after Agner Fog's vector class library):
/// a few units in the last place from std's, all lanes at once.
pub(crate) struct Simd;

impl Trig for Simd {
    fn sin_cos(x: V) -> (V, V) {
        x.sin_cos()
    }
    fn sin(x: V) -> V {
        x.sin()
    }
    fn cos(x: V) -> V {
        x.cos()
    }
    fn atan(x: V) -> V {
        x.atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_match_the_scalar_operations_bit_for_bit() {
        let xs = [-0.0, 0.0, 1.5, -2.25, 1e-300, -7.3, 0.7, f64::NAN];
        for w in xs.chunks(4) {
            let x = V::new([w[0], w[1], w[2], w[3]]);
            for (i, &s) in w.iter().enumerate() {
                assert_eq!(neg(x).to_array()[i].to_bits(), (-s).to_bits());
                assert_eq!(p3(x).to_array()[i].to_bits(), s.powi(3).to_bits());
                assert_eq!(p2(x).to_array()[i].to_bits(), s.powi(2).to_bits());
                assert_eq!(
                    sign(x).to_array()[i].to_bits(),
                    crate::common::sign(s).to_bits()
                );
                let r = rudder_servo(x, V::splat(0.1), 0.5, 0.2).to_array()[i];
                let want = crate::common::rudder_servo(s, 0.1, 0.5, 0.2);
                assert!(r.to_bits() == want.to_bits() || (r.is_nan() && want.is_nan()));
            }
        }
    }

    #[test]
    fn masks_round_trip() {
        let b = [true, false, false, true];
        assert_eq!(lanes(mask(b)), b);
        assert_eq!(
            lanes(non_finite(V::new([1.0, f64::NAN, f64::INFINITY, 0.0]))),
            [false, true, true, false]
        );
    }
}
