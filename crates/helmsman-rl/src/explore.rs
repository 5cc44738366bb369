//! Exploration: noise on the policy's action, or guided training by policy blending
//! (thesis eq. 3.21) with a probability that may decay on a schedule.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::RlError;
use crate::noise::{Noise, NoiseConfig, NoiseState};
use crate::rng::{RngState, seeded_rng};

/// A value that changes with a counter `t` (episodes or steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Schedule {
    /// Always `value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// From `start` at `t = 0` linearly to `end` at `t = steps`, then `end`.
    Linear {
        /// Value at `t = 0`.
        start: f64,
        /// Value from `t = steps` on.
        end: f64,
        /// Length of the ramp in counter units.
        steps: u64,
    },
    /// `end + (start − end)·2^{−t/half_life}`.
    Exponential {
        /// Value at `t = 0`.
        start: f64,
        /// Asymptotic value.
        end: f64,
        /// Counter units for the distance to `end` to halve.
        half_life: f64,
    },
}

impl Schedule {
    /// The value at counter `t`.
    #[must_use]
    pub fn value(&self, t: u64) -> f64 {
        match *self {
            Self::Constant { value } => value,
            Self::Linear { start, end, steps } => {
                if steps == 0 || t >= steps {
                    end
                } else {
                    start + (end - start) * (t as f64 / steps as f64)
                }
            }
            Self::Exponential {
                start,
                end,
                half_life,
            } => end + (start - end) * (-(t as f64) / half_life).exp2(),
        }
    }

    fn validate_probability(&self) -> Result<(), RlError> {
        let in01 = |field: &'static str, value: f64| {
            if value.is_finite() && (0.0..=1.0).contains(&value) {
                Ok(())
            } else {
                Err(RlError::OutOfRange {
                    field,
                    value,
                    allowed: "[0, 1]",
                })
            }
        };
        match *self {
            Self::Constant { value } => in01("guide probability value", value),
            Self::Linear { start, end, .. } => {
                in01("guide probability start", start)?;
                in01("guide probability end", end)
            }
            Self::Exponential {
                start,
                end,
                half_life,
            } => {
                in01("guide probability start", start)?;
                in01("guide probability end", end)?;
                if half_life.is_finite() && half_life > 0.0 {
                    Ok(())
                } else {
                    Err(RlError::OutOfRange {
                        field: "guide probability half_life",
                        value: half_life,
                        allowed: "finite and > 0 steps",
                    })
                }
            }
        }
    }
}

/// What the guide probability schedule counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScheduleUnit {
    /// Episodes begun (default).
    #[default]
    Episode,
    /// Exploration steps taken.
    Step,
}

/// Guided training (thesis eq. 3.21): with probability `p` the applied action is
/// `(1 − ω)·π(x) + ω·π_guide(x)` (plus the exploration noise if `noise` is set),
/// otherwise `π(x)` plus noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuideConfig {
    /// Blending factor ω ∈ [0, 1] (weight of the guide).
    pub omega: f64,
    /// Probability `p` of taking the blended action, as a schedule.
    pub probability: Schedule,
    /// What the schedule's counter counts (default: episodes).
    #[serde(default)]
    pub unit: ScheduleUnit,
    /// Also add the exploration noise to blended actions (default false: the blended
    /// action as eq. 3.21 gives it). With ω = 1 and no noise every guided action is a
    /// deterministic function of the state, so the critic sees no action variation
    /// around the guide's actions; the noise supplies it.
    #[serde(default)]
    pub noise: bool,
}

impl GuideConfig {
    /// Checks ω and the schedule.
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`].
    pub fn validate(&self) -> Result<(), RlError> {
        if !(self.omega.is_finite() && (0.0..=1.0).contains(&self.omega)) {
            return Err(RlError::OutOfRange {
                field: "guide omega",
                value: self.omega,
                allowed: "[0, 1]",
            });
        }
        self.probability.validate_probability()
    }
}

/// The blended action `(1 − ω)·policy + ω·guide`, component-wise.
///
/// # Errors
/// [`RlError::Dimension`] if the lengths differ.
pub fn blend(policy: &[f64], guide: &[f64], omega: f64) -> Result<Vec<f64>, RlError> {
    if policy.len() != guide.len() {
        return Err(RlError::Dimension {
            what: "guide action",
            got: guide.len(),
            expected: policy.len(),
        });
    }
    Ok(policy
        .iter()
        .zip(guide)
        .map(|(p, g)| (1.0 - omega) * p + omega * g)
        .collect())
}

/// Where an exploration action came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionSource {
    /// Policy plus noise.
    Noise,
    /// Blend of policy and guide.
    Guided,
}

/// Serialisable state of an [`Exploration`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExplorationState {
    /// Noise process state.
    pub noise: NoiseState,
    /// Guide configuration, if guided training is on.
    pub guide: Option<GuideConfig>,
    /// Generator for the blend-or-noise coin.
    pub rng: RngState,
    /// Episodes begun.
    pub episodes: u64,
    /// Exploration steps taken.
    pub steps: u64,
}

/// Turns the policy's action into the applied exploration action, in *normalised* action
/// units (each component in [−1, 1]): blending with a guide with probability `p`,
/// otherwise adding noise; the result is clipped to [−1, 1].
#[derive(Debug, Clone)]
pub struct Exploration {
    noise: Noise,
    guide: Option<GuideConfig>,
    rng: ChaCha8Rng,
    episodes: u64,
    steps: u64,
}

const COIN_SALT: u64 = 0x434f_494e;

impl Exploration {
    /// Creates the exploration for `dim` action components.
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] for invalid noise or guide parameters.
    pub fn new(
        noise: NoiseConfig,
        guide: Option<GuideConfig>,
        dim: usize,
        seed: u64,
    ) -> Result<Self, RlError> {
        if let Some(g) = &guide {
            g.validate()?;
        }
        Ok(Self {
            noise: Noise::new(noise, dim, seed)?,
            guide,
            rng: seeded_rng(seed, COIN_SALT),
            episodes: 0,
            steps: 0,
        })
    }

    /// Restores from [`Exploration::state`].
    ///
    /// # Errors
    /// [`RlError::OutOfRange`] or [`RlError::Invalid`] for an invalid state.
    pub fn from_state(s: &ExplorationState) -> Result<Self, RlError> {
        if let Some(g) = &s.guide {
            g.validate()?;
        }
        Ok(Self {
            noise: Noise::from_state(&s.noise)?,
            guide: s.guide.clone(),
            rng: s.rng.to_rng(),
            episodes: s.episodes,
            steps: s.steps,
        })
    }

    /// Captures the state.
    #[must_use]
    pub fn state(&self) -> ExplorationState {
        ExplorationState {
            noise: self.noise.state(),
            guide: self.guide.clone(),
            rng: RngState::of(&self.rng),
            episodes: self.episodes,
            steps: self.steps,
        }
    }

    /// Starts an episode: resets the noise process and advances the episode counter.
    pub fn begin_episode(&mut self) {
        self.noise.reset();
        self.episodes += 1;
    }

    /// The current guide probability `p` (0 without a guide).
    #[must_use]
    pub fn guide_probability(&self) -> f64 {
        self.guide.as_ref().map_or(0.0, |g| {
            let t = match g.unit {
                ScheduleUnit::Episode => self.episodes.saturating_sub(1),
                ScheduleUnit::Step => self.steps,
            };
            g.probability.value(t)
        })
    }

    /// Episodes begun.
    #[must_use]
    pub fn episodes(&self) -> u64 {
        self.episodes
    }

    /// The exploration action for normalised policy action `policy` and, if available,
    /// normalised guide action `guide`. The noise process advances every call (so its
    /// sequence does not depend on the coin), the coin is thrown only when a guide is
    /// configured and its action supplied.
    ///
    /// # Errors
    /// [`RlError::Dimension`] for wrong lengths, [`RlError::NonFinite`] for a NaN input.
    pub fn apply(
        &mut self,
        policy: &[f64],
        guide: Option<&[f64]>,
    ) -> Result<(Vec<f64>, ActionSource), RlError> {
        let dim = self.noise.state().value.len();
        if policy.len() != dim {
            return Err(RlError::Dimension {
                what: "policy action",
                got: policy.len(),
                expected: dim,
            });
        }
        for (what, v) in
            std::iter::once(("policy action", policy)).chain(guide.map(|g| ("guide action", g)))
        {
            if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(RlError::NonFinite { what, index, value });
            }
        }
        let p = self.guide_probability();
        self.steps += 1;
        let noise = self.noise.sample().to_vec();
        let (mut action, source) = match (&self.guide, guide) {
            (Some(cfg), Some(g)) => {
                let omega = cfg.omega;
                let coin: f64 = self.rng.random();
                if coin < p {
                    let mut a = blend(policy, g, omega)?;
                    if cfg.noise {
                        a.iter_mut().zip(&noise).for_each(|(a, n)| *a += n);
                    }
                    (a, ActionSource::Guided)
                } else {
                    (
                        policy.iter().zip(&noise).map(|(a, n)| a + n).collect(),
                        ActionSource::Noise,
                    )
                }
            }
            _ => (
                policy.iter().zip(&noise).map(|(a, n)| a + n).collect(),
                ActionSource::Noise,
            ),
        };
        action
            .iter_mut()
            .for_each(|a: &mut f64| *a = a.clamp(-1.0, 1.0));
        Ok((action, source))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blend_is_convex_combination() {
        let b = blend(&[1.0, -0.5], &[-1.0, 0.5], 0.25).unwrap();
        assert_eq!(b, vec![0.5, -0.25]);
        assert_eq!(blend(&[0.3], &[0.9], 0.0).unwrap(), vec![0.3]);
        assert_eq!(blend(&[0.3], &[0.9], 1.0).unwrap(), vec![0.9]);
        assert!(blend(&[0.3], &[0.9, 1.0], 1.0).is_err());
    }

    #[test]
    fn schedules() {
        let l = Schedule::Linear {
            start: 1.0,
            end: 0.2,
            steps: 4,
        };
        assert_eq!(l.value(0), 1.0);
        assert!((l.value(2) - 0.6).abs() < 1e-12);
        assert_eq!(l.value(4), 0.2);
        assert_eq!(l.value(100), 0.2);
        let e = Schedule::Exponential {
            start: 1.0,
            end: 0.0,
            half_life: 10.0,
        };
        assert!((e.value(10) - 0.5).abs() < 1e-12);
        assert!((e.value(30) - 0.125).abs() < 1e-12);
        assert_eq!(Schedule::Constant { value: 0.3 }.value(7), 0.3);
    }

    #[test]
    fn guided_fraction_follows_probability_and_blend_is_exact() {
        let guide = GuideConfig {
            omega: 0.5,
            probability: Schedule::Constant { value: 0.3 },
            unit: ScheduleUnit::Episode,
            noise: false,
        };
        let mut e = Exploration::new(NoiseConfig::None, Some(guide), 1, 5).unwrap();
        e.begin_episode();
        let mut guided = 0;
        for _ in 0..20_000 {
            let (a, src) = e.apply(&[0.2], Some(&[0.6])).unwrap();
            match src {
                ActionSource::Guided => {
                    guided += 1;
                    assert!((a[0] - 0.4).abs() < 1e-15);
                }
                ActionSource::Noise => assert_eq!(a[0], 0.2),
            }
        }
        let frac = f64::from(guided) / 20_000.0;
        assert!((frac - 0.3).abs() < 0.015, "guided fraction {frac}");
        // Without a guide action the learned policy plus noise is used.
        assert_eq!(e.apply(&[0.2], None).unwrap().1, ActionSource::Noise);
    }

    #[test]
    fn decaying_probability_per_episode_and_clipping() {
        let guide = GuideConfig {
            omega: 1.0,
            probability: Schedule::Linear {
                start: 1.0,
                end: 0.0,
                steps: 2,
            },
            unit: ScheduleUnit::Episode,
            noise: false,
        };
        let mut e =
            Exploration::new(NoiseConfig::Gaussian { sigma: 5.0 }, Some(guide), 2, 5).unwrap();
        e.begin_episode();
        assert_eq!(e.guide_probability(), 1.0);
        let (a, src) = e.apply(&[0.0, 0.0], Some(&[0.7, -0.1])).unwrap();
        assert_eq!((a, src), (vec![0.7, -0.1], ActionSource::Guided));
        e.begin_episode();
        assert_eq!(e.guide_probability(), 0.5);
        e.begin_episode();
        assert_eq!(e.guide_probability(), 0.0);
        for _ in 0..100 {
            let (a, src) = e.apply(&[0.0, 0.0], Some(&[0.7, -0.1])).unwrap();
            assert_eq!(src, ActionSource::Noise);
            assert!(a.iter().all(|x| (-1.0..=1.0).contains(x)));
        }
        let mut r = Exploration::from_state(&e.state()).unwrap();
        assert_eq!(
            e.apply(&[0.1, 0.1], None).unwrap(),
            r.apply(&[0.1, 0.1], None).unwrap()
        );
        assert!(e.apply(&[f64::NAN, 0.0], None).is_err());
        assert!(e.apply(&[0.0], None).is_err());
    }

    #[test]
    fn guided_actions_carry_the_noise_when_asked() {
        let mk = |noise| GuideConfig {
            omega: 1.0,
            probability: Schedule::Constant { value: 1.0 },
            unit: ScheduleUnit::Episode,
            noise,
        };
        let cfg = NoiseConfig::Gaussian { sigma: 0.1 };
        let mut plain = Exploration::new(cfg.clone(), Some(mk(false)), 1, 9).unwrap();
        let mut noisy = Exploration::new(cfg.clone(), Some(mk(true)), 1, 9).unwrap();
        // The same seed draws the same noise sequence: the noisy action is the guide's
        // plus exactly the sample a noise-only step would have added.
        let mut reference = Exploration::new(cfg, None, 1, 9).unwrap();
        plain.begin_episode();
        noisy.begin_episode();
        reference.begin_episode();
        let mut spread = 0.0;
        for _ in 0..200 {
            let (a, src) = plain.apply(&[0.0], Some(&[0.3])).unwrap();
            assert_eq!((a[0], src), (0.3, ActionSource::Guided));
            let (b, src) = noisy.apply(&[0.0], Some(&[0.3])).unwrap();
            assert_eq!(src, ActionSource::Guided);
            let (n, _) = reference.apply(&[0.0], None).unwrap();
            assert!((b[0] - (0.3 + n[0]).clamp(-1.0, 1.0)).abs() < 1e-15);
            spread += (b[0] - 0.3).abs();
        }
        assert!(spread / 200.0 > 0.05, "noise actually added: {spread}");
        // Old configurations without the key keep the noise-free blend.
        let old: GuideConfig =
            toml::from_str("omega = 1.0\nprobability = { kind = \"constant\", value = 1.0 }")
                .unwrap();
        assert!(!old.noise);
    }
}
