//! Exploration noise: Ornstein–Uhlenbeck and Gaussian processes, seedable and checkpointable.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::RlError;
use crate::rng::{RngState, seeded_rng};

/// Which noise process to add to the policy's action during exploration.
///
/// Noise is produced in *normalised action units*: a value of 1.0 is half the width of
/// the action box, so the same configuration fits a rudder in radians or a thrust in newtons.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum NoiseConfig {
    /// Ornstein–Uhlenbeck process `dX = θ(μ − X)dt + σ dW`, sampled with its exact
    /// discretisation `X' = μ + (X − μ)e^{−θdt} + σ·sqrt((1 − e^{−2θdt})/(2θ))·N(0, 1)`,
    /// whose stationary variance is `σ²/(2θ)` for every `dt`. Reset to `μ` every episode.
    OrnsteinUhlenbeck {
        /// Mean-reversion rate θ, 1/s (default 0.15, Lillicrap et al.).
        theta: f64,
        /// Diffusion σ, normalised units per sqrt(s) (default 0.2).
        sigma: f64,
        /// Long-run mean μ, normalised units (default 0).
        mu: f64,
        /// Time step dt between samples, s (default 1: one sample per environment step).
        dt: f64,
    },
    /// Independent Gaussian noise `N(0, σ²)` every step.
    Gaussian {
        /// Standard deviation σ, normalised units (default 0.1).
        sigma: f64,
    },
    /// No noise.
    None,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self::OrnsteinUhlenbeck {
            theta: 0.15,
            sigma: 0.2,
            mu: 0.0,
            dt: 1.0,
        }
    }
}

impl NoiseConfig {
    /// Checks that the parameters are finite and in range.
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] naming the bad parameter.
    pub fn validate(&self) -> Result<(), RlError> {
        let bad = |field: &'static str, value: f64, allowed: &'static str| {
            Err(RlError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        match *self {
            Self::OrnsteinUhlenbeck {
                theta,
                sigma,
                mu,
                dt,
            } => {
                if !(theta.is_finite() && theta > 0.0) {
                    return bad("OU theta", theta, "finite and > 0");
                }
                if !(sigma.is_finite() && sigma >= 0.0) {
                    return bad("OU sigma", sigma, "finite and >= 0");
                }
                if !mu.is_finite() {
                    return bad("OU mu", mu, "finite");
                }
                if !(dt.is_finite() && dt > 0.0) {
                    return bad("OU dt", dt, "finite and > 0 s");
                }
                Ok(())
            }
            Self::Gaussian { sigma } => {
                if sigma.is_finite() && sigma >= 0.0 {
                    Ok(())
                } else {
                    bad("Gaussian sigma", sigma, "finite and >= 0")
                }
            }
            Self::None => Ok(()),
        }
    }
}

/// Serialisable state of a [`Noise`] process: enough to continue its sequence exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseState {
    /// The process configuration.
    pub config: NoiseConfig,
    /// Current value of the process, one per action component.
    pub value: Vec<f64>,
    /// State of the process's generator.
    pub rng: RngState,
}

/// A seeded noise process over `dim` independent components.
#[derive(Debug, Clone)]
pub struct Noise {
    config: NoiseConfig,
    value: Vec<f64>,
    rng: ChaCha8Rng,
}

const NOISE_SALT: u64 = 0x004e_4f49_5345;

impl Noise {
    /// Creates the process for `dim` components, seeded from `seed`.
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] for invalid parameters or `dim == 0`.
    pub fn new(config: NoiseConfig, dim: usize, seed: u64) -> Result<Self, RlError> {
        config.validate()?;
        if dim == 0 {
            return Err(RlError::OutOfRange {
                field: "noise dimension",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        let mut n = Self {
            config,
            value: vec![0.0; dim],
            rng: seeded_rng(seed, NOISE_SALT),
        };
        n.reset();
        Ok(n)
    }

    /// Restores a process from [`Noise::state`].
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] for an invalid configuration or empty value.
    pub fn from_state(state: &NoiseState) -> Result<Self, RlError> {
        state.config.validate()?;
        if state.value.is_empty() || state.value.iter().any(|v| !v.is_finite()) {
            return Err(RlError::Invalid {
                field: "noise state value",
                reason: "must be non-empty and finite",
            });
        }
        Ok(Self {
            config: state.config.clone(),
            value: state.value.clone(),
            rng: state.rng.to_rng(),
        })
    }

    /// Captures the state.
    #[must_use]
    pub fn state(&self) -> NoiseState {
        NoiseState {
            config: self.config.clone(),
            value: self.value.clone(),
            rng: RngState::of(&self.rng),
        }
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &NoiseConfig {
        &self.config
    }

    /// Restarts the process (OU: back to μ). Call at the start of every episode.
    pub fn reset(&mut self) {
        let start = match self.config {
            NoiseConfig::OrnsteinUhlenbeck { mu, .. } => mu,
            _ => 0.0,
        };
        self.value.iter_mut().for_each(|v| *v = start);
    }

    /// Advances the process by one step and returns the new value.
    pub fn sample(&mut self) -> &[f64] {
        match self.config {
            NoiseConfig::OrnsteinUhlenbeck {
                theta,
                sigma,
                mu,
                dt,
            } => {
                let decay = (-theta * dt).exp();
                let scale = sigma * ((1.0 - (-2.0 * theta * dt).exp()) / (2.0 * theta)).sqrt();
                for v in &mut self.value {
                    let z: f64 = StandardNormal.sample(&mut self.rng);
                    *v = mu + (*v - mu) * decay + scale * z;
                }
            }
            NoiseConfig::Gaussian { sigma } => {
                for v in &mut self.value {
                    let z: f64 = StandardNormal.sample(&mut self.rng);
                    *v = sigma * z;
                }
            }
            NoiseConfig::None => self.value.iter_mut().for_each(|v| *v = 0.0),
        }
        &self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (m, xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n)
    }

    #[test]
    fn ou_stationary_variance_is_sigma2_over_2theta() {
        let (theta, sigma) = (0.5, 0.3);
        let mut n = Noise::new(
            NoiseConfig::OrnsteinUhlenbeck {
                theta,
                sigma,
                mu: 0.2,
                dt: 0.5,
            },
            1,
            11,
        )
        .unwrap();
        for _ in 0..100 {
            n.sample();
        }
        let xs: Vec<f64> = (0..200_000).map(|_| n.sample()[0]).collect();
        let (m, var) = moments(&xs);
        let expect = sigma * sigma / (2.0 * theta); // 0.09
        assert!((m - 0.2).abs() < 0.01, "mean {m}");
        assert!(
            (var - expect).abs() < 0.05 * expect,
            "variance {var}, expected {expect}"
        );
        // lag-1 autocorrelation e^{-θ dt}
        let c: f64 = xs.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum::<f64>()
            / (xs.len() - 1) as f64
            / var;
        assert!((c - (-0.25f64).exp()).abs() < 0.02, "autocorrelation {c}");
    }

    #[test]
    fn ou_reverts_to_mean() {
        // Without diffusion the process decays exactly as e^{-θ t}.
        let mut n = Noise::new(
            NoiseConfig::OrnsteinUhlenbeck {
                theta: 0.2,
                sigma: 0.0,
                mu: 1.0,
                dt: 1.0,
            },
            2,
            0,
        )
        .unwrap();
        n.value = vec![3.0, -1.0];
        for _ in 0..10 {
            n.sample();
        }
        let d = (-2.0f64).exp();
        assert!((n.value[0] - (1.0 + 2.0 * d)).abs() < 1e-12);
        assert!((n.value[1] - (1.0 - 2.0 * d)).abs() < 1e-12);
        n.reset();
        assert_eq!(n.value, vec![1.0, 1.0]);
    }

    #[test]
    fn gaussian_has_requested_spread_and_state_resumes() {
        let mut n = Noise::new(NoiseConfig::Gaussian { sigma: 0.5 }, 1, 3).unwrap();
        let xs: Vec<f64> = (0..100_000).map(|_| n.sample()[0]).collect();
        let (m, var) = moments(&xs);
        assert!(m.abs() < 0.01 && (var - 0.25).abs() < 0.01, "{m} {var}");
        let mut r = Noise::from_state(&n.state()).unwrap();
        for _ in 0..5 {
            assert_eq!(n.sample().to_vec(), r.sample().to_vec());
        }
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        assert!(
            Noise::new(
                NoiseConfig::OrnsteinUhlenbeck {
                    theta: 0.0,
                    sigma: 0.2,
                    mu: 0.0,
                    dt: 1.0
                },
                1,
                0
            )
            .is_err()
        );
        assert!(Noise::new(NoiseConfig::Gaussian { sigma: f64::NAN }, 1, 0).is_err());
        assert!(Noise::new(NoiseConfig::None, 0, 0).is_err());
    }
}
