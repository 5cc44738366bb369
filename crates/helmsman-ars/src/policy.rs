//! The searched policy: a linear map of the observation through `tanh`.

use helmsman_env::Policy;
use serde::{Deserialize, Serialize};

use crate::ArsError;

/// `a = tanh(W·[x; 1])`: one row of `obs_dim` weights and a bias per action component,
/// row-major in `params`. Its actions lie in (−1, 1), the environments' normalised range.
///
/// ```
/// use helmsman_ars::LinearPolicy;
/// use helmsman_env::Policy;
/// // a = tanh(0.5·x₀ − 1·x₁ + 0.1)
/// let mut p = LinearPolicy::new(2, 1, vec![0.5, -1.0, 0.1])?;
/// let a = p.act(&[1.0, 0.2], &());
/// assert!((a[0] - (0.5f64 - 0.2 + 0.1).tanh()).abs() < 1e-15);
/// # Ok::<(), helmsman_ars::ArsError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearPolicy {
    obs_dim: usize,
    action_dim: usize,
    params: Vec<f64>,
}

impl LinearPolicy {
    /// The policy of `params` (`action_dim` rows of `obs_dim + 1`).
    ///
    /// # Errors
    /// [`ArsError::State`] for a parameter count that does not fit the dimensions, a zero
    /// dimension or a non-finite parameter.
    pub fn new(obs_dim: usize, action_dim: usize, params: Vec<f64>) -> Result<Self, ArsError> {
        let want = Self::param_count(obs_dim, action_dim);
        let reason = if obs_dim == 0 || action_dim == 0 {
            Some("observation and action widths must be at least 1".to_owned())
        } else if params.len() != want {
            Some(format!(
                "{} parameters for {obs_dim} observations and {action_dim} actions, which need {want}",
                params.len()
            ))
        } else {
            params
                .iter()
                .position(|p| !p.is_finite())
                .map(|i| format!("parameter {i} is {}", params[i]))
        };
        match reason {
            Some(reason) => Err(ArsError::State { reason }),
            None => Ok(Self {
                obs_dim,
                action_dim,
                params,
            }),
        }
    }

    /// The zero policy (every action 0), where a search starts; for a residual
    /// environment, its base controller alone.
    #[must_use]
    pub fn zeros(obs_dim: usize, action_dim: usize) -> Self {
        Self {
            obs_dim,
            action_dim,
            params: vec![0.0; Self::param_count(obs_dim, action_dim)],
        }
    }

    /// Parameters of a policy of these widths: `action_dim · (obs_dim + 1)`.
    #[must_use]
    pub fn param_count(obs_dim: usize, action_dim: usize) -> usize {
        action_dim * (obs_dim + 1)
    }

    /// The parameters, row-major.
    #[must_use]
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Observation width.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    #[must_use]
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// The action for `obs`. An observation of another width than the policy's gives NaN
    /// actions, which the environments refuse with an error instead of acting on them.
    #[must_use]
    pub fn action(&self, obs: &[f64]) -> Vec<f64> {
        if obs.len() != self.obs_dim {
            return vec![f64::NAN; self.action_dim];
        }
        self.params
            .chunks_exact(self.obs_dim + 1)
            .map(|row| {
                let (w, bias) = row.split_at(self.obs_dim);
                let z: f64 = w.iter().zip(obs).map(|(w, x)| w * x).sum::<f64>() + bias[0];
                z.tanh()
            })
            .collect()
    }
}

impl<I> Policy<I> for LinearPolicy {
    fn act(&mut self, observation: &[f64], _info: &I) -> Vec<f64> {
        self.action(observation)
    }
}
