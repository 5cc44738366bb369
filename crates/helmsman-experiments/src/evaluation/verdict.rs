//! Paired comparison of two controllers over the same starts (and training seeds), and the
//! suite's verdict: **win**, **tie** or **loss**.
//!
//! The score difference of start `i` under training seed `s` is `d[s][i]` (learned minus
//! baseline, both on the same start). The estimand is the mean difference over the
//! population of starts *and* of training seeds, so the interval has to cover both: with
//! the additive two-way model `d = μ + a_s + b_i + e_si` (seed effect, start effect,
//! residual), the variance of the grand mean is `σ_a²/S + σ_b²/N + σ_e²/(SN)`, estimated
//! without bias from the two-way mean squares as `(MS_seed + MS_start − MS_res)/(SN)`, with
//! Satterthwaite's degrees of freedom for Student's t. With one seed this is exactly the
//! paired t interval over the starts.

use std::fmt;

/// The verdict of a paired comparison at 95 %.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The 95 % interval of the mean difference lies above zero.
    Win,
    /// The interval contains zero.
    Tie,
    /// The interval lies below zero.
    Loss,
}

impl Verdict {
    /// The verdict for an interval `[low, high]` of the mean difference.
    #[must_use]
    pub fn from_interval(low: f64, high: f64) -> Self {
        if low > 0.0 {
            Self::Win
        } else if high < 0.0 {
            Self::Loss
        } else {
            Self::Tie
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Win => "win",
            Self::Tie => "tie",
            Self::Loss => "loss",
        })
    }
}

/// Mean of a sample with its two-sided 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Number of values the mean is over.
    pub n: usize,
    /// The mean.
    pub mean: f64,
    /// Lower end of the 95 % interval.
    pub low: f64,
    /// Upper end of the 95 % interval.
    pub high: f64,
}

impl Interval {
    /// The verdict this interval of a difference gives.
    #[must_use]
    pub fn verdict(&self) -> Verdict {
        Verdict::from_interval(self.low, self.high)
    }
}

/// The 95 % interval of the mean of `rows[s][i]` (seed `s`, start `i`), covering the
/// spread over seeds and over starts (see the module docs).
///
/// `None` when there are no values, the rows differ in length or a value is not finite.
/// A single value, or values without any spread, give a zero-width interval.
#[must_use]
pub fn mean_interval(rows: &[Vec<f64>]) -> Option<Interval> {
    let s = rows.len();
    let n = rows.first()?.len();
    if n == 0
        || rows
            .iter()
            .any(|r| r.len() != n || r.iter().any(|v| !v.is_finite()))
    {
        return None;
    }
    let total = (s * n) as f64;
    let grand = rows.iter().flatten().sum::<f64>() / total;
    let seed_means: Vec<f64> = rows
        .iter()
        .map(|r| r.iter().sum::<f64>() / n as f64)
        .collect();
    let start_means: Vec<f64> = (0..n)
        .map(|i| rows.iter().map(|r| r[i]).sum::<f64>() / s as f64)
        .collect();
    let ss = |means: &[f64], weight: usize| -> f64 {
        weight as f64 * means.iter().map(|m| (m - grand).powi(2)).sum::<f64>()
    };
    let (var, df) = if s == 1 {
        one_way(&rows[0], grand)
    } else if n == 1 {
        one_way(&seed_means, grand)
    } else {
        let ms_seed = ss(&seed_means, n) / (s - 1) as f64;
        let ms_start = ss(&start_means, s) / (n - 1) as f64;
        let ss_res: f64 = rows
            .iter()
            .enumerate()
            .flat_map(|(a, r)| {
                let (seed_means, start_means) = (&seed_means, &start_means);
                r.iter()
                    .enumerate()
                    .map(move |(i, v)| (v - seed_means[a] - start_means[i] + grand).powi(2))
            })
            .sum();
        let df_res = ((s - 1) * (n - 1)) as f64;
        let ms_res = ss_res / df_res;
        two_way(ms_seed, ms_start, ms_res, s, n)
    };
    let half = if var > 0.0 && df > 0.0 {
        student_t_quantile(0.975, df) * var.sqrt()
    } else {
        0.0
    };
    Some(Interval {
        n: s * n,
        mean: grand,
        low: grand - half,
        high: grand + half,
    })
}

/// Variance of the mean of one sample and its degrees of freedom.
fn one_way(values: &[f64], mean: f64) -> (f64, f64) {
    let k = values.len();
    if k < 2 {
        return (0.0, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
    (var / k as f64, (k - 1) as f64)
}

/// Variance of the grand mean from the two-way mean squares, and Satterthwaite's
/// degrees of freedom. A negative combination (sampling noise) falls back to the
/// residual term alone, which is never smaller than zero.
fn two_way(ms_seed: f64, ms_start: f64, ms_res: f64, s: usize, n: usize) -> (f64, f64) {
    let (sf, nf) = (s as f64, n as f64);
    let combo = ms_seed + ms_start - ms_res;
    if combo <= 0.0 {
        return (ms_res / (sf * nf), ((s - 1) * (n - 1)) as f64);
    }
    let df = combo.powi(2)
        / (ms_seed.powi(2) / (sf - 1.0)
            + ms_start.powi(2) / (nf - 1.0)
            + ms_res.powi(2) / ((sf - 1.0) * (nf - 1.0)));
    (combo / (sf * nf), df)
}

/// The `p` quantile of Student's t with `df` (> 0, may be fractional) degrees of freedom,
/// for `p` in (0.5, 1); by bisection on [`student_t_cdf`].
#[must_use]
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while student_t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Student's t distribution function at `t` with `df` degrees of freedom, through the
/// regularised incomplete beta function: `P(T ≤ t) = 1 − I_x(df/2, 1/2)/2` for `t ≥ 0`,
/// `x = df/(df + t²)`.
#[must_use]
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    let x = df / (df + t * t);
    let tail = 0.5 * regularized_beta(x, 0.5 * df, 0.5);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The regularised incomplete beta function `I_x(a, b)` by its continued fraction
/// (modified Lentz), using the symmetry `I_x(a, b) = 1 − I_{1−x}(b, a)` where the fraction
/// converges slowly.
fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

/// Continued fraction of the incomplete beta function (modified Lentz's method).
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=500 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        for num in [
            m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
            -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)),
        ] {
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; about 15 significant digits).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1−x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (k, c) in C.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    // scipy 1.x: `stats.t.ppf(0.975, df)` and `stats.t.cdf(1.3, df)`.
    const T975: [(f64, f64); 8] = [
        (1.0, 12.706_204_736_174_694),
        (2.0, 4.302_652_729_749_462),
        (3.0, 3.182_446_305_283_707_8),
        (4.5, 2.658_912_347_204_403_4),
        (9.0, 2.262_157_162_798_205),
        (29.0, 2.045_229_642_132_703),
        (99.0, 1.984_216_951_586_417_4),
        (1000.0, 1.962_339_080_826_408_3),
    ];
    const CDF13: [(f64, f64); 4] = [
        (1.0, 0.791_285_599_839_847_3),
        (2.0, 0.838_376_484_091_979_8),
        (4.5, 0.871_901_956_027_983),
        (99.0, 0.901_690_215_178_288_3),
    ];

    #[test]
    fn student_t_matches_scipy() {
        for (df, q) in T975 {
            let got = student_t_quantile(0.975, df);
            assert!((got - q).abs() < 1e-10 * q, "df {df}: {got} vs {q}");
        }
        for (df, p) in CDF13 {
            let got = student_t_cdf(1.3, df);
            assert!((got - p).abs() < 1e-12, "df {df}: {got} vs {p}");
            assert!((student_t_cdf(-1.3, df) - (1.0 - p)).abs() < 1e-12);
        }
    }

    #[test]
    fn one_seed_is_the_paired_t_interval() {
        // Hand: mean 2, sample sd 1 (values 1, 2, 3), se = 1/√3, t(0.975, 2) = 4.3027.
        let iv = mean_interval(&[vec![1.0, 2.0, 3.0]]).unwrap();
        let half = 4.302_652_729_749_462 / 3f64.sqrt();
        assert!((iv.mean - 2.0).abs() < 1e-15);
        assert!((iv.low - (2.0 - half)).abs() < 1e-9);
        assert!((iv.high - (2.0 + half)).abs() < 1e-9);
        assert_eq!(iv.verdict(), Verdict::Tie);
    }

    #[test]
    fn verdicts_of_constructed_cases() {
        let win: Vec<Vec<f64>> = (0..3)
            .map(|s| {
                (0..100)
                    .map(|i| 5.0 + f64::from(s) + f64::from(i % 7) * 0.3)
                    .collect()
            })
            .collect();
        assert_eq!(mean_interval(&win).unwrap().verdict(), Verdict::Win);
        let loss: Vec<Vec<f64>> = win.iter().map(|r| r.iter().map(|v| -v).collect()).collect();
        assert_eq!(mean_interval(&loss).unwrap().verdict(), Verdict::Loss);
        // Symmetric around zero: a tie.
        let tie: Vec<Vec<f64>> = (0..3)
            .map(|_| {
                (0..100)
                    .map(|i| if i % 2 == 0 { 4.0 } else { -4.0 })
                    .collect()
            })
            .collect();
        assert_eq!(mean_interval(&tie).unwrap().verdict(), Verdict::Tie);
    }

    #[test]
    fn seed_spread_widens_the_interval() {
        // The same start pattern, seeds offset by ±3: the seeds' spread must make the
        // interval wider than the starts' spread alone would.
        let pattern: Vec<f64> = (0..50).map(|i| 1.0 + f64::from(i % 5) * 0.1).collect();
        let one = mean_interval(std::slice::from_ref(&pattern)).unwrap();
        let seeds: Vec<Vec<f64>> = [-3.0, 0.0, 3.0]
            .iter()
            .map(|o| pattern.iter().map(|v| v + o).collect())
            .collect();
        let three = mean_interval(&seeds).unwrap();
        assert!((three.mean - one.mean).abs() < 1e-12);
        assert!(three.high - three.low > 10.0 * (one.high - one.low));
        assert_eq!(three.verdict(), Verdict::Tie);
    }

    #[test]
    fn bad_input_gives_none() {
        assert!(mean_interval(&[]).is_none());
        assert!(mean_interval(&[vec![]]).is_none());
        assert!(mean_interval(&[vec![1.0], vec![1.0, 2.0]]).is_none());
        assert!(mean_interval(&[vec![1.0, f64::NAN]]).is_none());
        let single = mean_interval(&[vec![2.5]]).unwrap();
        assert_eq!((single.low, single.high), (2.5, 2.5));
    }

    /// Deterministic normal draws (xorshift64* + Box-Muller), for the coverage check.
    struct Normal(u64);
    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn draw(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    #[test]
    fn two_way_interval_covers_the_true_mean_95_percent() {
        // d = μ + a_s + b_i + e_si with σ_a = 2, σ_b = 1, σ_e = 0.5: the interval of the
        // mean over seeds and starts must hold μ in about 95 % of replicates.
        let mut rng = Normal(0x9E37_79B9_7F4A_7C15);
        let (s, n, reps, mu) = (5, 40, 2000, 1.5);
        let mut covered = 0;
        for _ in 0..reps {
            let a: Vec<f64> = (0..s).map(|_| 2.0 * rng.draw()).collect();
            let b: Vec<f64> = (0..n).map(|_| rng.draw()).collect();
            let rows: Vec<Vec<f64>> = a
                .iter()
                .map(|ai| b.iter().map(|bi| mu + ai + bi + 0.5 * rng.draw()).collect())
                .collect();
            let iv = mean_interval(&rows).unwrap();
            covered += usize::from(iv.low <= mu && mu <= iv.high);
        }
        let share = covered as f64 / f64::from(reps);
        assert!((0.93..=0.975).contains(&share), "coverage {share}");
    }
}
