//! Cubic-spline paths through waypoints at given parameter knots.

use helmsman_frames::Vec2;
use serde::{Deserialize, Serialize};

use crate::PathError;
use crate::path::{Path, PathPoint, validate_waypoints};
use crate::waypoint::check_scale;

/// Thesis Table 3 knots ω.
pub const THESIS_TABLE3_KNOTS: [f64; 6] = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0];

/// Thesis Table 3 waypoints [x (north), y (east)] in m.
pub const THESIS_TABLE3_WAYPOINTS: [Vec2; 6] = [
    [0.0, 600.0],
    [-3880.0, -4680.0],
    [-2248.0, -7662.0],
    [-3878.0, -10644.0],
    [-2246.0, -13626.0],
    [0.0, -12000.0],
];

/// An interpolating C² cubic spline p_d(ω) through waypoints p_i at knots ω_i,
/// x_d and y_d splined independently.
///
/// Boundary condition: **not-a-knot** (the third derivative is continuous at the second
/// and the second-to-last knot), the default of scipy's `CubicSpline`; with three
/// waypoints this is the parabola through them and with two the straight line, as in
/// scipy. Results match scipy to ~1e-9 relative (see `tests/data/`).
///
/// Outside `[ω_0, ω_{n−1}]` evaluation clamps ω (no extrapolation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SplinePathRepr", into = "SplinePathRepr")]
pub struct SplinePath {
    knots: Vec<f64>,
    waypoints: Vec<Vec2>,
    /// Per interval and axis: [a, b, c, d] of a + b t + c t² + d t³, t = ω − ω_i.
    coeffs: Vec<[[f64; 4]; 2]>,
    length: f64,
}

#[derive(Serialize, Deserialize)]
struct SplinePathRepr {
    knots: Vec<f64>,
    waypoints: Vec<Vec2>,
}

impl TryFrom<SplinePathRepr> for SplinePath {
    type Error = PathError;
    fn try_from(r: SplinePathRepr) -> Result<Self, PathError> {
        SplinePath::new(r.knots, r.waypoints)
    }
}

impl From<SplinePath> for SplinePathRepr {
    fn from(p: SplinePath) -> Self {
        SplinePathRepr {
            knots: p.knots,
            waypoints: p.waypoints,
        }
    }
}

impl SplinePath {
    /// Builds the not-a-knot spline through `waypoints` (NED, m) at `knots` (ω).
    ///
    /// # Errors
    /// [`PathError::LengthMismatch`], [`PathError::TooFewWaypoints`],
    /// [`PathError::NonFiniteData`], [`PathError::NonIncreasingKnots`],
    /// [`PathError::RepeatedWaypoint`].
    pub fn new(knots: Vec<f64>, waypoints: Vec<Vec2>) -> Result<Self, PathError> {
        if knots.len() != waypoints.len() {
            return Err(PathError::LengthMismatch {
                knots: knots.len(),
                waypoints: waypoints.len(),
            });
        }
        validate_waypoints(&waypoints)?;
        for (i, k) in knots.iter().enumerate() {
            if !k.is_finite() {
                return Err(PathError::NonFiniteData {
                    what: "knot",
                    index: i,
                });
            }
        }
        for i in 1..knots.len() {
            // h must also be a usable positive number (no overflow of the difference).
            let h = knots[i] - knots[i - 1];
            if !(h > 0.0 && h.is_finite()) {
                return Err(PathError::NonIncreasingKnots {
                    index: i,
                    value: knots[i],
                    prev_value: knots[i - 1],
                });
            }
        }
        let xs: Vec<f64> = waypoints.iter().map(|w| w[0]).collect();
        let ys: Vec<f64> = waypoints.iter().map(|w| w[1]).collect();
        let cx = not_a_knot_coefficients(&knots, &xs);
        let cy = not_a_knot_coefficients(&knots, &ys);
        let coeffs: Vec<[[f64; 4]; 2]> = cx.into_iter().zip(cy).map(|(a, b)| [a, b]).collect();
        if coeffs.iter().flatten().flatten().any(|c| !c.is_finite()) {
            return Err(PathError::Numerical {
                what: "spline coefficients",
            });
        }
        let mut path = Self {
            knots,
            waypoints,
            coeffs,
            length: 0.0,
        };
        path.length = path.arc_length_between(0, path.coeffs.len());
        if !path.length.is_finite() {
            return Err(PathError::Numerical {
                what: "path length",
            });
        }
        Ok(path)
    }

    /// The thesis's curved benchmark path (Table 3): knots ω = 0, 1000, …, 5000 through
    /// (0, 600), (−3880, −4680), (−2248, −7662), (−3878, −10644), (−2246, −13626), (0, −12000) m.
    ///
    /// `scale` multiplies the waypoints **and the knots** (the thesis uses 2 for the
    /// tanker), so the geometry grows by `scale` while |p_d'(ω)| — metres per unit ω —
    /// and the path angle as a function of ω/scale stay the same. Use 1 for the
    /// Mariner and the container ship.
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] unless `scale` is finite and > 0.
    pub fn thesis_table3(scale: f64) -> Result<Self, PathError> {
        check_scale(scale)?;
        Self::new(
            THESIS_TABLE3_KNOTS.iter().map(|k| k * scale).collect(),
            THESIS_TABLE3_WAYPOINTS
                .iter()
                .map(|w| [w[0] * scale, w[1] * scale])
                .collect(),
        )
    }

    /// A copy with waypoints and knots multiplied by `factor` (see [`SplinePath::thesis_table3`]).
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] unless `factor` is finite and > 0.
    pub fn scaled(&self, factor: f64) -> Result<Self, PathError> {
        check_scale(factor)?;
        Self::new(
            self.knots.iter().map(|k| k * factor).collect(),
            self.waypoints
                .iter()
                .map(|w| [w[0] * factor, w[1] * factor])
                .collect(),
        )
    }

    /// The knots ω_i.
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The waypoints p_i (NED, m); p_d(ω_i) = p_i.
    #[must_use]
    pub fn waypoints(&self) -> &[Vec2] {
        &self.waypoints
    }

    /// Third derivative p_d'''(ω) (piecewise constant; at a knot the later interval's).
    #[must_use]
    pub fn third_derivative(&self, omega: f64) -> Vec2 {
        let i = self.interval(self.clamp_parameter(omega));
        let c = &self.coeffs[i];
        [6.0 * c[0][3], 6.0 * c[1][3]]
    }

    fn interval(&self, omega: f64) -> usize {
        let n = self.knots[1..].partition_point(|&k| k <= omega);
        n.min(self.coeffs.len() - 1)
    }

    /// Arc length over intervals `from..to`, Gauss–Legendre (5 points) on 8 sub-intervals each.
    fn arc_length_between(&self, from: usize, to: usize) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        const SUB: usize = 8;
        let mut total = 0.0;
        for i in from..to {
            let h = self.knots[i + 1] - self.knots[i];
            let c = &self.coeffs[i];
            let sub = h / SUB as f64;
            for j in 0..SUB {
                let mid = (j as f64 + 0.5) * sub;
                for (x, w) in X.iter().zip(W) {
                    let t = mid + 0.5 * sub * x;
                    let dx = c[0][1] + t * (2.0 * c[0][2] + 3.0 * t * c[0][3]);
                    let dy = c[1][1] + t * (2.0 * c[1][2] + 3.0 * t * c[1][3]);
                    total += 0.5 * sub * w * dx.hypot(dy);
                }
            }
        }
        total
    }
}

/// Per-interval polynomial coefficients of the not-a-knot cubic spline through (t_i, y_i).
///
/// Unknowns are the second derivatives M_i; interior rows are the usual C² conditions
/// h_{i−1} M_{i−1} + 2(h_{i−1}+h_i) M_i + h_i M_{i+1} = 6(δ_i − δ_{i−1}); the not-a-knot
/// rows h_1 M_0 − (h_0+h_1) M_1 + h_0 M_2 = 0 (and its mirror) are used to eliminate M_0 and
/// M_{n−1}, leaving a strictly diagonally dominant tridiagonal system solved by the Thomas
/// algorithm in O(n).
fn not_a_knot_coefficients(t: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut m = vec![0.0; n];
    match n {
        2 => {}
        3 => {
            // single parabola through the three points
            let c = 2.0 * (delta[1] - delta[0]) / (h[0] + h[1]);
            m.fill(c);
        }
        _ => {
            // interior unknowns M_1..M_{n-2}: k = n - 2 equations
            let k = n - 2;
            let mut lower = vec![0.0; k];
            let mut diag = vec![0.0; k];
            let mut upper = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for r in 0..k {
                let i = r + 1;
                lower[r] = h[i - 1];
                diag[r] = 2.0 * (h[i - 1] + h[i]);
                upper[r] = h[i];
                rhs[r] = 6.0 * (delta[i] - delta[i - 1]);
            }
            // M_0 = ((h0+h1) M_1 − h0 M_2) / h1
            let (h0, h1) = (h[0], h[1]);
            diag[0] += h0 * (h0 + h1) / h1;
            upper[0] -= h0 * h0 / h1;
            // M_{n-1} = ((hb+ha) M_{n-2} − hb M_{n-3}) / ha, ha = h[n-3], hb = h[n-2]
            let (ha, hb) = (h[n - 3], h[n - 2]);
            diag[k - 1] += hb * (ha + hb) / ha;
            lower[k - 1] -= hb * hb / ha;
            // Thomas algorithm
            for r in 1..k {
                let w = lower[r] / diag[r - 1];
                diag[r] -= w * upper[r - 1];
                rhs[r] -= w * rhs[r - 1];
            }
            let mut sol = vec![0.0; k];
            sol[k - 1] = rhs[k - 1] / diag[k - 1];
            for r in (0..k - 1).rev() {
                sol[r] = (rhs[r] - upper[r] * sol[r + 1]) / diag[r];
            }
            m[1..n - 1].copy_from_slice(&sol);
            m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
            m[n - 1] = ((ha + hb) * m[n - 2] - hb * m[n - 3]) / ha;
        }
    }
    (0..n - 1)
        .map(|i| {
            [
                y[i],
                delta[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0,
                m[i] / 2.0,
                (m[i + 1] - m[i]) / (6.0 * h[i]),
            ]
        })
        .collect()
}

impl Path for SplinePath {
    fn range(&self) -> (f64, f64) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    fn length(&self) -> f64 {
        self.length
    }

    fn eval(&self, omega: f64) -> PathPoint {
        let omega = self.clamp_parameter(omega);
        let i = self.interval(omega);
        let t = omega - self.knots[i];
        let c = &self.coeffs[i];
        let pos = |a: &[f64; 4]| a[0] + t * (a[1] + t * (a[2] + t * a[3]));
        let d1 = |a: &[f64; 4]| a[1] + t * (2.0 * a[2] + 3.0 * t * a[3]);
        let d2 = |a: &[f64; 4]| 2.0 * a[2] + 6.0 * t * a[3];
        PathPoint {
            omega,
            position: [pos(&c[0]), pos(&c[1])],
            d1: [d1(&c[0]), d1(&c[1])],
            d2: [d2(&c[0]), d2(&c[1])],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn left_right(path: &SplinePath, i: usize, axis: usize) -> ([f64; 4], [f64; 4]) {
        // value and first three derivatives at knot i from the left and from the right
        let h = path.knots[i] - path.knots[i - 1];
        let l = path.coeffs[i - 1][axis];
        let r = path.coeffs[i][axis];
        let left = [
            l[0] + h * (l[1] + h * (l[2] + h * l[3])),
            l[1] + h * (2.0 * l[2] + 3.0 * h * l[3]),
            2.0 * l[2] + 6.0 * h * l[3],
            6.0 * l[3],
        ];
        (left, [r[0], r[1], 2.0 * r[2], 6.0 * r[3]])
    }

    #[test]
    fn table3_is_c2_and_not_a_knot() {
        let p = SplinePath::thesis_table3(1.0).unwrap();
        let n = p.knots.len();
        for axis in 0..2 {
            for i in 1..n - 1 {
                let (l, r) = left_right(&p, i, axis);
                for d in 0..3 {
                    let scale = 1.0 + l[d].abs();
                    assert!(
                        (l[d] - r[d]).abs() < 1e-9 * scale,
                        "knot {i} axis {axis} d{d}: {l:?} {r:?}"
                    );
                }
                if i == 1 || i == n - 2 {
                    // not-a-knot: third derivative continuous at the second and second-to-last knot
                    assert!((l[3] - r[3]).abs() < 1e-12 * (1.0 + l[3].abs()));
                }
            }
        }
        // an interior knot where the third derivative does jump (it is a genuine cubic spline)
        let (l, r) = left_right(&p, 2, 0);
        assert!((l[3] - r[3]).abs() > 1e-9);
    }

    #[test]
    fn two_and_three_points() {
        let line = SplinePath::new(vec![0.0, 2.0], vec![[0.0, 0.0], [4.0, 2.0]]).unwrap();
        let pt = line.eval(1.0);
        assert_eq!(pt.position, [2.0, 1.0]);
        assert_eq!(pt.d2, [0.0, 0.0]);
        // parabola y = x² through (0,0), (1,1), (3,9) in the x component
        let par = SplinePath::new(
            vec![0.0, 1.0, 3.0],
            vec![[0.0, 0.0], [1.0, 1.0], [9.0, 2.0]],
        )
        .unwrap();
        let pt = par.eval(2.0);
        assert!((pt.position[0] - 4.0).abs() < 1e-12);
        assert!((pt.d1[0] - 4.0).abs() < 1e-12);
        assert!((pt.d2[0] - 2.0).abs() < 1e-12);
    }
}
