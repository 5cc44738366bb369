//! The search itself, ask/tell: [`Ars::ask`] draws a generation's directions and
//! episode seeds, the caller scores its candidates however it likes (in threads, in
//! other processes), and [`Ars::tell`] applies the update.

use helmsman_rl::rng::RngState;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::{ArsConfig, ArsError, LinearPolicy};

/// One generation's perturbations and the episodes every candidate meets.
#[derive(Debug, Clone, PartialEq)]
pub struct Generation {
    /// Index of the generation (0 for the first).
    pub index: u64,
    /// The parameters θ the directions perturb.
    pub center: Vec<f64>,
    /// Directions δ_k ~ N(0, I), one per row.
    pub directions: Vec<Vec<f64>>,
    /// Exploration noise ν.
    pub noise: f64,
    /// Seeds of the episodes every candidate is scored on.
    pub episode_seeds: Vec<u64>,
}

impl Generation {
    /// The parameters of candidate `k` on side `sign` (+1 or −1): θ + sign·ν·δ_k.
    #[must_use]
    pub fn candidate(&self, k: usize, sign: f64) -> Vec<f64> {
        self.center
            .iter()
            .zip(&self.directions[k])
            .map(|(t, d)| t + sign * self.noise * d)
            .collect()
    }
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// The generation it applied.
    pub generation: u64,
    /// Mean return of all 2N candidates.
    pub mean_return: f64,
    /// Highest candidate return.
    pub best_return: f64,
    /// σ_R, the standard deviation of the kept directions' 2b returns (0: no step taken,
    /// the returns did not tell the directions apart).
    pub return_spread: f64,
    /// Euclidean length of the parameter step.
    pub step_norm: f64,
}

/// Everything a search needs to continue exactly where it stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArsState {
    /// Current parameters θ.
    pub params: Vec<f64>,
    /// Generations completed.
    pub generation: u64,
    /// The generator's state.
    pub rng: RngState,
}

/// Augmented random search of a [`LinearPolicy`].
///
/// ```
/// use helmsman_ars::{Ars, ArsConfig};
/// // Maximise −(θ₀ − 1)² − (θ₁ + 2)², a stand-in for an episode return.
/// let cfg = ArsConfig { directions: 8, top: 4, noise: 0.1, step_size: 0.05, ..ArsConfig::default() };
/// let mut ars = Ars::new(cfg, 1, 1)?;
/// let score = |p: &[f64]| -(p[0] - 1.0).powi(2) - (p[1] + 2.0).powi(2);
/// for _ in 0..200 {
///     let g = ars.ask();
///     let r: Vec<(f64, f64)> = (0..g.directions.len())
///         .map(|k| (score(&g.candidate(k, 1.0)), score(&g.candidate(k, -1.0))))
///         .collect();
///     ars.tell(&g, &r)?;
/// }
/// let p = ars.policy().params().to_vec();
/// assert!((p[0] - 1.0).abs() < 0.05 && (p[1] + 2.0).abs() < 0.05, "{p:?}");
/// # Ok::<(), helmsman_ars::ArsError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Ars {
    config: ArsConfig,
    policy: LinearPolicy,
    generation: u64,
    rng: ChaCha8Rng,
}

impl Ars {
    /// A search from the zero policy of these widths.
    ///
    /// # Errors
    /// [`ArsError::Config`] for a setting out of range, [`ArsError::State`] for a zero
    /// width.
    pub fn new(config: ArsConfig, obs_dim: usize, action_dim: usize) -> Result<Self, ArsError> {
        config.validate()?;
        let zeros = vec![0.0; LinearPolicy::param_count(obs_dim, action_dim)];
        let policy = LinearPolicy::new(obs_dim, action_dim, zeros)?;
        let rng = ChaCha8Rng::seed_from_u64(config.seed);
        Ok(Self {
            config,
            policy,
            generation: 0,
            rng,
        })
    }

    /// A search continued from `state`, which [`Ars::state`] saved.
    ///
    /// # Errors
    /// As [`Ars::new`], and [`ArsError::State`] for parameters that do not fit the widths.
    pub fn resume(
        config: ArsConfig,
        obs_dim: usize,
        action_dim: usize,
        state: &ArsState,
    ) -> Result<Self, ArsError> {
        config.validate()?;
        let policy = LinearPolicy::new(obs_dim, action_dim, state.params.clone())?;
        Ok(Self {
            config,
            policy,
            generation: state.generation,
            rng: state.rng.to_rng(),
        })
    }

    /// The state to resume from.
    #[must_use]
    pub fn state(&self) -> ArsState {
        ArsState {
            params: self.policy.params().to_vec(),
            generation: self.generation,
            rng: RngState::of(&self.rng),
        }
    }

    /// The current policy θ.
    #[must_use]
    pub fn policy(&self) -> &LinearPolicy {
        &self.policy
    }

    /// Generations completed.
    #[must_use]
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The settings.
    #[must_use]
    pub fn config(&self) -> &ArsConfig {
        &self.config
    }

    /// Draws the next generation: N directions, then the episode seeds. Asking again
    /// before [`Ars::tell`] draws another generation of the same index (the first is
    /// abandoned).
    pub fn ask(&mut self) -> Generation {
        let n = self.policy.params().len();
        let directions = (0..self.config.directions)
            .map(|_| (0..n).map(|_| self.rng.sample(StandardNormal)).collect())
            .collect();
        let episode_seeds = (0..self.config.episodes)
            .map(|_| self.rng.random::<u64>())
            .collect();
        Generation {
            index: self.generation,
            center: self.policy.params().to_vec(),
            directions,
            noise: self.config.noise,
            episode_seeds,
        }
    }

    /// Applies generation `g`'s update from `returns[k] = (r₊, r₋)`, the mean returns of
    /// its candidates k on side + and −.
    ///
    /// # Errors
    /// [`ArsError::Generation`] for another generation than the current one,
    /// [`ArsError::Returns`] for a wrong count or a non-finite return; the search is
    /// then unchanged.
    pub fn tell(&mut self, g: &Generation, returns: &[(f64, f64)]) -> Result<Update, ArsError> {
        if g.index != self.generation || g.center != self.policy.params() {
            return Err(ArsError::Generation {
                expected: self.generation,
                got: g.index,
            });
        }
        check_returns(g, returns)?;
        let (kept, spread) = kept_directions(returns, self.config.top);
        let mut params = self.policy.params().to_vec();
        let mut step_sq = 0.0;
        if spread > 0.0 {
            let scale = self.config.step_size / (kept.len() as f64 * spread);
            let mut step = vec![0.0; params.len()];
            for &k in &kept {
                let diff = returns[k].0 - returns[k].1;
                for (s, d) in step.iter_mut().zip(&g.directions[k]) {
                    *s += scale * diff * d;
                }
            }
            for (p, s) in params.iter_mut().zip(&step) {
                *p += s;
                step_sq += s * s;
            }
        }
        let (obs, act) = (self.policy.obs_dim(), self.policy.action_dim());
        // Finite returns and directions give finite parameters; `new` checks it anyway.
        self.policy = LinearPolicy::new(obs, act, params)?;
        self.generation += 1;
        let all = returns.iter().flat_map(|&(a, b)| [a, b]);
        Ok(Update {
            generation: g.index,
            mean_return: all.clone().sum::<f64>() / (2 * returns.len()) as f64,
            best_return: all.fold(f64::NEG_INFINITY, f64::max),
            return_spread: spread,
            step_norm: step_sq.sqrt(),
        })
    }
}

fn check_returns(g: &Generation, returns: &[(f64, f64)]) -> Result<(), ArsError> {
    let bad = |reason: String| {
        Err(ArsError::Returns {
            generation: g.index,
            reason,
        })
    };
    if returns.len() != g.directions.len() {
        return bad(format!(
            "{} pairs for {} directions",
            returns.len(),
            g.directions.len()
        ));
    }
    if let Some(k) = returns
        .iter()
        .position(|(a, b)| !(a.is_finite() && b.is_finite()))
    {
        return bad(format!("direction {k} returned {:?}", returns[k]));
    }
    Ok(())
}

/// The `top` directions with the highest max(r₊, r₋) (ties to the lower index), and the
/// population standard deviation of their 2·top returns.
fn kept_directions(returns: &[(f64, f64)], top: usize) -> (Vec<usize>, f64) {
    let mut order: Vec<usize> = (0..returns.len()).collect();
    let best = |k: usize| returns[k].0.max(returns[k].1);
    order.sort_by(|&a, &b| best(b).total_cmp(&best(a)).then(a.cmp(&b)));
    order.truncate(top.min(returns.len()));
    let vals: Vec<f64> = order
        .iter()
        .flat_map(|&k| [returns[k].0, returns[k].1])
        .collect();
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / vals.len() as f64;
    (order, var.sqrt())
}
