//! First-order Nomoto model and its identification from a rudder step response
//! (thesis eqs. 3.1–3.3).
//!
//! The model is `T ṙ + r = K δ` (eq. 3.2). After a rudder step to `δ₀` at `t₀` the yaw
//! rate is (eq. 3.3)
//!
//! ```text
//! r(t) = e^{−(t−t₀)/T} r₀ + (1 − e^{−(t−t₀)/T}) K δ₀
//! ```
//!
//! [`fit_step_response`] finds the least-squares `K` and `T` for a recorded response:
//! `r₀` is the first sample, `K` enters linearly and `T` nonlinearly. A variable-projection
//! scan over `log T` (with the optimal `K` in closed form for each `T`) gives a starting
//! point that a Levenberg–Marquardt refinement in `(K, ln T)` then polishes; each
//! Levenberg–Marquardt step is a damped linear least-squares problem solved by QR
//! (`faer`).
//!
//! Units: `δ` in radians, `r` in rad/s, so `K` is in 1/s and `T` in seconds.

use crate::error::{LosError, finite};
use faer::prelude::*;

/// First-order Nomoto model `r/δ (s) = K / (1 + T s)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NomotoModel {
    /// Gain K in 1/s (yaw rate per radian of rudder in steady state). May be negative
    /// when the vessel's rudder sign convention turns it to port for positive δ.
    pub k: f64,
    /// Time constant T in seconds (> 0).
    pub t: f64,
}

impl NomotoModel {
    /// Checks and builds a model: `k` finite and non-zero, `t` finite and positive.
    pub fn new(k: f64, t: f64) -> Result<Self, LosError> {
        let m = Self { k, t };
        m.validate()?;
        Ok(m)
    }

    /// Checks the invariants of [`NomotoModel::new`] (useful after deserialising).
    pub fn validate(&self) -> Result<(), LosError> {
        finite("Nomoto K", self.k)?;
        finite("Nomoto T", self.t)?;
        if self.k == 0.0 {
            return Err(LosError::OutOfRange {
                name: "Nomoto K",
                value: self.k,
                allowed: "finite and non-zero 1/s",
            });
        }
        if self.t <= 0.0 {
            return Err(LosError::OutOfRange {
                name: "Nomoto T",
                value: self.t,
                allowed: "finite and > 0 s",
            });
        }
        Ok(())
    }

    /// Yaw rate `τ` seconds after a rudder step to `delta0` (rad) from yaw rate `r0`
    /// (rad/s), eq. 3.3.
    #[must_use]
    pub fn step_response(&self, r0: f64, delta0: f64, tau: f64) -> f64 {
        let e = (-tau / self.t).exp();
        e * r0 + (1.0 - e) * self.k * delta0
    }

    /// Yaw acceleration `ṙ = (K δ − r) / T` (eq. 3.2).
    #[must_use]
    pub fn yaw_acceleration(&self, r: f64, delta: f64) -> f64 {
        (self.k * delta - r) / self.t
    }
}

/// A recorded rudder step response: yaw rate samples after the rudder was set to
/// `rudder`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepResponse {
    /// Sample times in seconds, strictly increasing; the step is applied at `time[0]`.
    pub time: Vec<f64>,
    /// Yaw rate r in rad/s at each sample.
    pub yaw_rate: Vec<f64>,
    /// Rudder angle of the step δ₀, radians (the commanded angle; when the actuator is
    /// rate limited the actual rudder reaches it a few seconds later).
    pub rudder: f64,
}

/// The result of a Nomoto fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NomotoFit {
    /// The fitted model.
    pub model: NomotoModel,
    /// Initial yaw rate r₀ used by the fit (the first sample), rad/s.
    pub r0: f64,
    /// Rudder step δ₀ used by the fit, radians.
    pub rudder: f64,
    /// Sum of squared residuals Σ (r_fit − r)², (rad/s)².
    pub sum_squared_residual: f64,
    /// Root-mean-square residual, rad/s.
    pub rms_residual: f64,
    /// RMS residual divided by the largest |r| of the data (dimensionless).
    pub relative_residual: f64,
    /// Levenberg–Marquardt iterations used after the initial scan.
    pub iterations: usize,
}

impl NomotoFit {
    /// The fitted response at sample times `time` (`time[0]` is the step instant).
    #[must_use]
    pub fn evaluate(&self, time: &[f64]) -> Vec<f64> {
        let t0 = time.first().copied().unwrap_or(0.0);
        time.iter()
            .map(|&t| self.model.step_response(self.r0, self.rudder, t - t0))
            .collect()
    }
}

/// Fits a first-order Nomoto model to a step response (least squares over the whole
/// window).
///
/// `time` (s, strictly increasing) and `yaw_rate` (rad/s) must have the same length
/// (≥ 3) and finite values; `delta0` (rad) must be finite and non-zero. The first
/// sample fixes `t₀` and `r₀`.
///
/// ```
/// use helmsman_los::nomoto::{fit_step_response, NomotoModel};
/// let truth = NomotoModel::new(0.08, 20.0).unwrap();
/// let time: Vec<f64> = (0..=300).map(|i| i as f64).collect();
/// let r: Vec<f64> = time.iter().map(|&t| truth.step_response(0.0, 0.0873, t)).collect();
/// let fit = fit_step_response(&time, &r, 0.0873).unwrap();
/// assert!((fit.model.k - 0.08).abs() < 1e-8 && (fit.model.t - 20.0).abs() < 1e-6);
/// ```
pub fn fit_step_response(
    time: &[f64],
    yaw_rate: &[f64],
    delta0: f64,
) -> Result<NomotoFit, LosError> {
    let n = time.len();
    if n != yaw_rate.len() {
        return Err(LosError::LengthMismatch {
            time: n,
            yaw_rate: yaw_rate.len(),
        });
    }
    if n < 3 {
        return Err(LosError::TooFewSamples { got: n, needed: 3 });
    }
    finite("rudder step", delta0)?;
    if delta0 == 0.0 {
        return Err(LosError::OutOfRange {
            name: "rudder step",
            value: delta0,
            allowed: "non-zero rad (a zero step carries no information on K)",
        });
    }
    for (&t, &r) in time.iter().zip(yaw_rate) {
        finite("sample time", t)?;
        finite("yaw rate sample", r)?;
    }
    if let Some(i) = time.windows(2).position(|w| w[1] <= w[0]) {
        return Err(LosError::TimeNotIncreasing {
            index: i + 1,
            value: time[i + 1],
        });
    }
    let t0 = time[0];
    let tau: Vec<f64> = time.iter().map(|&t| t - t0).collect();
    let r0 = yaw_rate[0];
    let span = tau[n - 1];
    let dt_min = tau
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let r_max = yaw_rate.iter().fold(0.0_f64, |m, r| m.max(r.abs()));
    if yaw_rate.iter().all(|&r| r == r0) {
        return Err(LosError::NoExcitation { r0 });
    }

    // Admissible range of T: from a tenth of the sampling interval to 100 windows.
    let t_lo = 0.1 * dt_min;
    let t_hi = 100.0 * span;

    // Variable projection: for fixed T the optimal K is linear least squares.
    let ssr_at = |t_c: f64| -> (f64, f64) {
        let (mut num, mut den) = (0.0, 0.0);
        for (&s, &r) in tau.iter().zip(yaw_rate) {
            let e = (-s / t_c).exp();
            let phi = delta0 * (1.0 - e);
            num += phi * (r - r0 * e);
            den += phi * phi;
        }
        let k = if den > 0.0 { num / den } else { 0.0 };
        let ssr = tau
            .iter()
            .zip(yaw_rate)
            .map(|(&s, &r)| {
                let e = (-s / t_c).exp();
                let m = e * r0 + (1.0 - e) * k * delta0;
                (m - r).powi(2)
            })
            .sum();
        (k, ssr)
    };
    let scan = 240;
    let (mut best_t, mut best_k, mut best_ssr) = (t_lo, 0.0, f64::INFINITY);
    for i in 0..=scan {
        let t_c = t_lo * (t_hi / t_lo).powf(i as f64 / scan as f64);
        let (k, ssr) = ssr_at(t_c);
        if ssr < best_ssr {
            (best_t, best_k, best_ssr) = (t_c, k, ssr);
        }
    }

    // Levenberg–Marquardt in p = (K, ln T).
    let residuals = |k: f64, t_c: f64, out: &mut [f64]| -> f64 {
        let mut s = 0.0;
        for ((o, &s_i), &r) in out.iter_mut().zip(&tau).zip(yaw_rate) {
            let e = (-s_i / t_c).exp();
            *o = e * r0 + (1.0 - e) * k * delta0 - r;
            s += *o * *o;
        }
        s
    };
    let mut k = best_k;
    let mut theta = best_t.ln();
    let mut res = vec![0.0; n];
    let mut ssr = residuals(k, theta.exp(), &mut res);
    let mut mu = 1e-3;
    let mut iterations = 0;
    let mut trial = vec![0.0; n];
    for _ in 0..200 {
        iterations += 1;
        let t_c = theta.exp();
        // Jacobian columns: ∂m/∂K and ∂m/∂lnT.
        let jac = Mat::<f64>::from_fn(n, 2, |i, j| {
            let e = (-tau[i] / t_c).exp();
            if j == 0 {
                delta0 * (1.0 - e)
            } else {
                (r0 - k * delta0) * e * tau[i] / t_c
            }
        });
        let d0 = jac.col(0).squared_norm_l2().max(1e-300);
        let d1 = jac.col(1).squared_norm_l2().max(1e-300);
        let mut improved = false;
        for _ in 0..30 {
            // Augmented system [J; sqrt(mu) D] dp = [-res; 0].
            let a = Mat::<f64>::from_fn(n + 2, 2, |i, j| {
                if i < n {
                    jac[(i, j)]
                } else if i - n == j {
                    (mu * if j == 0 { d0 } else { d1 }).sqrt()
                } else {
                    0.0
                }
            });
            let b = Mat::<f64>::from_fn(n + 2, 1, |i, _| if i < n { -res[i] } else { 0.0 });
            let dp = a.qr().solve_lstsq(&b);
            let (dk, dth) = (dp[(0, 0)], dp[(1, 0)].clamp(-2.0, 2.0));
            let k_new = k + dk;
            let th_new = (theta + dth).clamp(t_lo.ln(), t_hi.ln());
            let ssr_new = residuals(k_new, th_new.exp(), &mut trial);
            if ssr_new.is_finite() && ssr_new <= ssr {
                let rel = (ssr - ssr_new) / ssr.max(1e-300);
                k = k_new;
                theta = th_new;
                ssr = ssr_new;
                std::mem::swap(&mut res, &mut trial);
                mu = (mu * 0.3).max(1e-12);
                improved = rel > 1e-14 || (dk.abs() + dth.abs()) > 1e-13;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let t_fit = theta.exp();
    let model = NomotoModel::new(k, t_fit).map_err(|_| LosError::FitFailed { k, t: t_fit, ssr })?;
    if !ssr.is_finite() {
        return Err(LosError::FitFailed { k, t: t_fit, ssr });
    }
    let rms = (ssr / n as f64).sqrt();
    Ok(NomotoFit {
        model,
        r0,
        rudder: delta0,
        sum_squared_residual: ssr,
        rms_residual: rms,
        relative_residual: if r_max > 0.0 { rms / r_max } else { 0.0 },
        iterations,
    })
}

impl StepResponse {
    /// Fits a first-order Nomoto model to this response ([`fit_step_response`]).
    pub fn fit(&self) -> Result<NomotoFit, LosError> {
        fit_step_response(&self.time, &self.yaw_rate, self.rudder)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn synth(k: f64, t: f64, r0: f64, d: f64, dt: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let m = NomotoModel { k, t };
        let time: Vec<f64> = (0..n).map(|i| 10.0 + i as f64 * dt).collect();
        let r = time
            .iter()
            .map(|&s| m.step_response(r0, d, s - 10.0))
            .collect();
        (time, r)
    }

    #[test]
    fn recovers_thesis_models_exactly() {
        for &(k, t) in &[(0.0826, 30.4942), (-0.0676, 98.5742), (0.0846, 19.0006)] {
            let (time, r) = synth(k, t, 0.0, 5f64.to_radians(), 0.5, 1200);
            let fit = fit_step_response(&time, &r, 5f64.to_radians()).unwrap();
            assert!((fit.model.k - k).abs() < 1e-9 * k.abs().max(1.0), "{fit:?}");
            assert!((fit.model.t - t).abs() < 1e-6 * t, "{fit:?}");
            assert!(fit.rms_residual < 1e-12);
        }
    }

    #[test]
    fn nonzero_initial_rate_and_noise() {
        // Deterministic pseudo-noise of ±1 % of the steady-state rate.
        let (k, t, d) = (0.05, 40.0, -0.1);
        let (time, mut r) = synth(k, t, 0.002, d, 1.0, 600);
        let amp = 0.01 * (k * d).abs();
        for (i, v) in r.iter_mut().enumerate().skip(1) {
            *v += amp
                * ((i as f64 * 12.9898).sin() * 43_758.545)
                    .rem_euclid(1.0)
                    .mul_add(2.0, -1.0);
        }
        let fit = fit_step_response(&time, &r, d).unwrap();
        assert!((fit.model.k - k).abs() < 0.01 * k, "{fit:?}");
        assert!((fit.model.t - t).abs() < 0.03 * t, "{fit:?}");
        assert!(fit.rms_residual > 0.0 && fit.rms_residual < amp);
        // The fitted curve starts at the first sample.
        assert!((fit.evaluate(&time)[0] - 0.002).abs() < 1e-15);
    }

    #[test]
    fn bad_input_is_an_error() {
        let t = [0.0, 1.0, 2.0];
        assert!(matches!(
            fit_step_response(&t, &[0.0, 1.0], 0.1),
            Err(LosError::LengthMismatch {
                time: 3,
                yaw_rate: 2
            })
        ));
        assert!(matches!(
            fit_step_response(&t[..2], &[0.0, 1.0], 0.1),
            Err(LosError::TooFewSamples { got: 2, needed: 3 })
        ));
        assert!(matches!(
            fit_step_response(&t, &[0.0, 0.1, 0.2], 0.0),
            Err(LosError::OutOfRange {
                name: "rudder step",
                ..
            })
        ));
        assert!(matches!(
            fit_step_response(&t, &[0.0, f64::NAN, 0.2], 0.1),
            Err(LosError::NonFinite { .. })
        ));
        assert!(matches!(
            fit_step_response(&[0.0, 2.0, 1.0], &[0.0, 0.1, 0.2], 0.1),
            Err(LosError::TimeNotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            fit_step_response(&t, &[0.0, 0.0, 0.0], 0.1),
            Err(LosError::NoExcitation { .. })
        ));
        assert!(NomotoModel::new(0.0, 1.0).is_err());
        assert!(NomotoModel::new(1.0, -1.0).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        #[test]
        fn recovers_random_models(k in 0.005f64..0.5, neg in any::<bool>(), t in 2.0f64..150.0,
                                  d in 0.02f64..0.3) {
            let k = if neg { -k } else { k };
            // Window of at least 4 T, 400 samples.
            let dt = (6.0 * t / 400.0).max(0.1);
            let (time, r) = synth(k, t, 0.0, d, dt, 400);
            let fit = fit_step_response(&time, &r, d).unwrap();
            prop_assert!((fit.model.k - k).abs() < 1e-6 * k.abs(), "{:?}", fit);
            prop_assert!((fit.model.t - t).abs() < 1e-5 * t, "{:?}", fit);
        }
    }
}
