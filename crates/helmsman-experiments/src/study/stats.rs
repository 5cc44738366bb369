//! The verdict's statistics: the stratified-bootstrap interval of a mean paired
//! difference and the probability of improvement.
//!
//! The differences `d[s][i]` (learned seed `s` minus the baseline, both from start `i`)
//! are grouped in strata, one per training seed. A bootstrap replicate resamples each
//! stratum's values with replacement (as many as it holds) and takes the mean over all
//! of them; the 95 % interval is the 2.5th and 97.5th percentile of the replicates' means
//! (the percentile interval, as rliable's `StratifiedBootstrap` gives for the mean over
//! the flattened scores).
//!
//! ```
//! use helmsman_experiments::study::stats::{bootstrap_interval, probability_of_improvement};
//! let d = vec![vec![1.0, 2.0, 3.0], vec![2.0, 3.0, 4.0]];
//! let ci = bootstrap_interval(&d, 2000, 7).expect("values");
//! assert!((ci.mean - 2.5).abs() < 1e-12 && ci.low < 2.5 && ci.high > 2.5);
//! assert_eq!(probability_of_improvement(&d), Some(1.0));
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub use crate::evaluation::verdict::Interval;

/// The mean of `strata` (all values together) with its 95 % percentile interval from
/// `resamples` stratified bootstrap replicates drawn from `seed`.
///
/// `None` when there is no value, a stratum is empty or a value is not finite.
#[must_use]
pub fn bootstrap_interval(strata: &[Vec<f64>], resamples: usize, seed: u64) -> Option<Interval> {
    let n: usize = strata.iter().map(Vec::len).sum();
    if n == 0 || strata.iter().any(Vec::is_empty) || strata.iter().flatten().any(|v| !v.is_finite())
    {
        return None;
    }
    let mean = strata.iter().flatten().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples.max(1))
        .map(|_| {
            let total: f64 = strata
                .iter()
                .map(|s| {
                    (0..s.len())
                        .map(|_| s[rng.random_range(0..s.len())])
                        .sum::<f64>()
                })
                .sum();
            total / n as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    Some(Interval {
        n,
        mean,
        low: percentile(&means, 2.5),
        high: percentile(&means, 97.5),
    })
}

/// The `q`-th percentile (0 ..= 100) of sorted values, linearly interpolated between
/// the closest ranks (numpy's default).
#[must_use]
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q / 100.0 * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let w = pos - lo as f64;
    sorted[lo] * (1.0 - w) + sorted[hi.min(sorted.len() - 1)] * w
}

/// The share of paired differences above zero, ties counting half; `None` without
/// values or with a non-finite one.
#[must_use]
pub fn probability_of_improvement(strata: &[Vec<f64>]) -> Option<f64> {
    let all: Vec<f64> = strata.iter().flatten().copied().collect();
    if all.is_empty() || all.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let wins: f64 = all
        .iter()
        .map(|&d| match d.partial_cmp(&0.0) {
            Some(std::cmp::Ordering::Greater) => 1.0,
            Some(std::cmp::Ordering::Equal) => 0.5,
            _ => 0.0,
        })
        .sum();
    Some(wins / all.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_interpolates_as_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        // numpy.percentile([1, 2, 3, 4], 25) = 1.75; 97.5 -> 3.925.
        assert!((percentile(&v, 25.0) - 1.75).abs() < 1e-12);
        assert!((percentile(&v, 97.5) - 3.925).abs() < 1e-12);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 100.0), 4.0);
    }

    #[test]
    fn a_constant_difference_has_a_zero_width_interval() {
        let d = vec![vec![3.0; 5], vec![3.0; 7]];
        let ci = bootstrap_interval(&d, 500, 1).expect("values");
        assert_eq!((ci.low, ci.mean, ci.high), (3.0, 3.0, 3.0));
        assert_eq!(ci.n, 12);
    }

    #[test]
    fn strata_keep_their_own_values() {
        // Each stratum resampled within itself: a replicate's mean can never leave
        // [mean of the lows, mean of the highs] = [(0·2 + 10·2)/4, same] when each
        // stratum is constant, whatever the other stratum holds.
        let d = vec![vec![0.0, 0.0], vec![10.0, 10.0]];
        let ci = bootstrap_interval(&d, 1000, 3).expect("values");
        assert_eq!((ci.low, ci.high), (5.0, 5.0));
    }

    #[test]
    fn the_interval_matches_the_normal_approximation_for_many_starts() {
        // 400 values 0, 1, 0, 1, …: mean 0.5, sd 0.5; se = 0.5/20 = 0.025, so the
        // interval is about 0.5 ± 1.96 · 0.025 = [0.451, 0.549].
        let d = vec![(0..400).map(|i| f64::from(i % 2)).collect::<Vec<_>>()];
        let ci = bootstrap_interval(&d, 20_000, 11).expect("values");
        assert!((ci.low - 0.451).abs() < 0.006, "{ci:?}");
        assert!((ci.high - 0.549).abs() < 0.006, "{ci:?}");
    }

    #[test]
    fn intervals_agree_with_rliable_on_the_same_numbers() {
        #[derive(serde::Deserialize)]
        struct Case {
            name: String,
            mean: f64,
            low: f64,
            high: f64,
            values: Vec<Vec<f64>>,
        }
        #[derive(serde::Deserialize)]
        struct Cases {
            case: Vec<Case>,
        }
        // tests/data/rliable_reference.py made this file with rliable's StratifiedBootstrap.
        let cases: Cases =
            toml::from_str(include_str!("../../tests/data/rliable_reference.toml")).expect("toml");
        assert_eq!(cases.case.len(), 4);
        for c in cases.case {
            let ci = bootstrap_interval(&c.values, 50_000, 5).expect("values");
            assert!(
                (ci.mean - c.mean).abs() < 1e-9,
                "{}: {} vs {}",
                c.name,
                ci.mean,
                c.mean
            );
            // Two Monte Carlo estimates of the same percentiles (50 000 replicates each):
            // they agree to about 1 % of the half-width; 4 % leaves room for both draws.
            let tol = 0.04 * (c.high - c.low) / 2.0;
            assert!(
                (ci.low - c.low).abs() < tol,
                "{}: low {} vs {}",
                c.name,
                ci.low,
                c.low
            );
            assert!(
                (ci.high - c.high).abs() < tol,
                "{}: high {} vs {}",
                c.name,
                ci.high,
                c.high
            );
        }
    }

    #[test]
    fn bad_inputs_give_none() {
        assert!(bootstrap_interval(&[], 10, 0).is_none());
        assert!(bootstrap_interval(&[vec![]], 10, 0).is_none());
        assert!(bootstrap_interval(&[vec![f64::NAN]], 10, 0).is_none());
        assert!(probability_of_improvement(&[vec![f64::INFINITY]]).is_none());
        assert_eq!(
            probability_of_improvement(&[vec![1.0, 0.0, -1.0, 2.0]]),
            Some(0.625)
        );
    }
}
