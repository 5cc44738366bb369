//! Closest-point projection of a position onto a path by safeguarded Newton iteration
//! on f(ω) = |p − p_d(ω)|² (thesis eqs. 2.48–2.50).
//!
//! Derivatives used (eq. 2.51 of the thesis has a typo; these are derived directly):
//!
//! - f'(ω)  = −2 (p − p_d)·p_d'
//! - f''(ω) = 2 (|p_d'|² − (p − p_d)·p_d'')
//!
//! Safeguards: ω stays in the parameter range; where f'' ≤ 0 (the vessel beyond the
//! local centre of curvature) the step uses the always-positive Gauss–Newton curvature
//! 2|p_d'|² instead; each step is capped to a trust length and halved until f decreases
//! (so a warm-started search only descends into the local minimum and cannot hop to
//! another branch of the path); the iteration count is bounded.

use helmsman_frames::Vec2;
use serde::{Deserialize, Serialize};

use crate::PathError;
use crate::path::{Path, PathPoint};

const MAX_COARSE_SAMPLES: usize = 1_000_000;

/// Tuning of the projection. Defaults are given per field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProjectionOptions {
    /// Maximum Newton iterations per projection. Default 50.
    pub max_iterations: usize,
    /// Convergence tolerance on the step |Δω|, as a fraction of the parameter span
    /// ω_max − ω_min. Default 1e-12.
    pub tolerance: f64,
    /// Number of uniform samples of the whole range for the cold (first) projection,
    /// 2 ..= 1 000 000. Default 512.
    pub coarse_samples: usize,
    /// Largest step per iteration, as a fraction of the parameter span. Default 0.02.
    pub max_step_fraction: f64,
}

impl Default for ProjectionOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-12,
            coarse_samples: 512,
            max_step_fraction: 0.02,
        }
    }
}

impl ProjectionOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] for zero iterations, a sample count outside
    /// 2 ..= 1 000 000, or a
    /// tolerance / step fraction that is not finite and > 0 (step fraction ≤ 1).
    pub fn validate(&self) -> Result<(), PathError> {
        if self.max_iterations == 0 {
            return Err(PathError::InvalidOption {
                name: "max_iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        if !(2..=MAX_COARSE_SAMPLES).contains(&self.coarse_samples) {
            return Err(PathError::InvalidOption {
                name: "coarse_samples",
                value: self.coarse_samples as f64,
                reason: "must be in 2..=1_000_000",
            });
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(PathError::InvalidOption {
                name: "tolerance",
                value: self.tolerance,
                reason: "must be finite and > 0",
            });
        }
        if !(self.max_step_fraction > 0.0 && self.max_step_fraction <= 1.0) {
            return Err(PathError::InvalidOption {
                name: "max_step_fraction",
                value: self.max_step_fraction,
                reason: "must be in (0, 1]",
            });
        }
        Ok(())
    }
}

/// Result of a projection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Projection {
    /// The path at the projected parameter ω*.
    pub point: PathPoint,
    /// Squared distance |p − p_d(ω*)|², m².
    pub distance_squared: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Whether the step tolerance was met (or a range end is the constrained minimum)
    /// before the iteration limit.
    pub converged: bool,
}

fn dist2(p: Vec2, q: Vec2) -> f64 {
    let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
    dx * dx + dy * dy
}

/// Local projection: descends from `omega0` to the nearest local minimum of
/// f(ω) = |p − p_d(ω)|². This is the warm-started step of the tracker.
///
/// # Errors
/// [`PathError::NonFiniteInput`] if `p` or `omega0` is not finite,
/// [`PathError::InvalidOption`] for invalid options,
/// [`PathError::Numerical`] if f overflows.
pub fn project_local<P: Path + ?Sized>(
    path: &P,
    p: Vec2,
    omega0: f64,
    options: &ProjectionOptions,
) -> Result<Projection, PathError> {
    check_point(p)?;
    if !omega0.is_finite() {
        return Err(PathError::NonFiniteInput {
            what: "initial parameter",
            value: [omega0, omega0],
        });
    }
    options.validate()?;
    newton(path, p, omega0, options)
}

/// Global projection: samples the whole range, refines the best few sampled local
/// minima with [`project_local`] and returns the closest. Use it for the first step
/// (cold start) or to re-acquire the path.
///
/// # Errors
/// As [`project_local`].
pub fn project_global<P: Path + ?Sized>(
    path: &P,
    p: Vec2,
    options: &ProjectionOptions,
) -> Result<Projection, PathError> {
    check_point(p)?;
    options.validate()?;
    let (lo, hi) = path.range();
    let n = options.coarse_samples;
    let samples: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let w = if i + 1 == n {
                hi
            } else {
                lo + (hi - lo) * (i as f64) / ((n - 1) as f64)
            };
            (w, dist2(p, path.position(w)))
        })
        .collect();
    // discrete local minima of the sampled distance
    let mut candidates: Vec<(f64, f64)> = (0..n)
        .filter(|&i| {
            let f = samples[i].1;
            (i == 0 || f <= samples[i - 1].1) && (i + 1 == n || f <= samples[i + 1].1)
        })
        .map(|i| samples[i])
        .collect();
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
    candidates.truncate(4);
    let mut best: Option<Projection> = None;
    for (w, _) in candidates {
        let pr = newton(path, p, w, options)?;
        if best.is_none_or(|b| pr.distance_squared < b.distance_squared) {
            best = Some(pr);
        }
    }
    best.ok_or(PathError::Numerical {
        what: "coarse projection",
    })
}

fn check_point(p: Vec2) -> Result<(), PathError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(())
    } else {
        Err(PathError::NonFiniteInput {
            what: "position",
            value: p,
        })
    }
}

fn newton<P: Path + ?Sized>(
    path: &P,
    p: Vec2,
    omega0: f64,
    options: &ProjectionOptions,
) -> Result<Projection, PathError> {
    let (lo, hi) = path.range();
    let span = hi - lo;
    let tol = options.tolerance * span;
    let max_step = options.max_step_fraction * span;
    let mut pt = path.eval(omega0.clamp(lo, hi));
    let mut f = dist2(p, pt.position);
    if !f.is_finite() {
        return Err(PathError::Numerical {
            what: "distance to path",
        });
    }
    let mut converged = false;
    let mut iterations = 0;
    while iterations < options.max_iterations {
        iterations += 1;
        let r = [p[0] - pt.position[0], p[1] - pt.position[1]];
        let s2 = pt.d1[0] * pt.d1[0] + pt.d1[1] * pt.d1[1];
        let g = -2.0 * (r[0] * pt.d1[0] + r[1] * pt.d1[1]);
        let h = 2.0 * (s2 - (r[0] * pt.d2[0] + r[1] * pt.d2[1]));
        let curvature = if h > 0.0 { h } else { 2.0 * s2 };
        if curvature.is_nan() || curvature <= 0.0 {
            // the tangent vanishes here: no direction to descend along
            break;
        }
        let mut step = if g != 0.0 {
            (-g / curvature).clamp(-max_step, max_step)
        } else if h > 0.0 {
            converged = true; // exact stationary point with positive curvature: a minimum
            break;
        } else {
            // stationary but not a minimum (e.g. a local maximum of f): leave it downhill
            let d = 1e-6 * span;
            let fl = dist2(p, path.position((pt.omega - d).max(lo)));
            let fr = dist2(p, path.position((pt.omega + d).min(hi)));
            if fl < fr { -max_step } else { max_step }
        };
        let dist = f.sqrt();
        let noise = 64.0 * f64::EPSILON * (dist + 1.0) * (p[0].abs() + p[1].abs() + dist + 1.0);
        let mut accepted = false;
        while step.abs() > tol {
            let w = (pt.omega + step).clamp(lo, hi);
            if w == pt.omega {
                break; // pinned at a range end: constrained minimum
            }
            let cand = path.eval(w);
            let fc = dist2(p, cand.position);
            // Accept a decrease of f; near the minimum, where f is flat to within its
            // rounding noise (~ε·|r|·|p|), accept a step that reduces |f'| instead, so ω
            // converges to full precision rather than to ~√ε.
            let rc = [p[0] - cand.position[0], p[1] - cand.position[1]];
            let gc = -2.0 * (rc[0] * cand.d1[0] + rc[1] * cand.d1[1]);
            let flat = fc <= f + noise;
            if fc < f || (flat && gc.abs() < g.abs()) {
                let moved = (w - pt.omega).abs();
                pt = cand;
                f = fc;
                accepted = true;
                if moved <= tol {
                    converged = true;
                }
                break;
            }
            step *= 0.5;
        }
        if !accepted || converged {
            // no decrease possible beyond the tolerance: at the minimum to working precision
            converged = true;
            break;
        }
    }
    Ok(Projection {
        point: pt,
        distance_squared: f,
        iterations,
        converged,
    })
}
