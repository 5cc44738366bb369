//! Observation vectors of thesis §3.2.3 (eqs. 3.17–3.20) as pure functions of physical
//! quantities.
//!
//! All four layouts start with the same components so that a policy trained on straight
//! paths transfers to curved ones by appending input columns (see the crate docs for the
//! table). Angles are wrapped to (−π, π].

use crate::ConfigError;
use helmsman_frames::wrap_to_pi;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The physical quantities an observation is computed from (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Cross-track error y_e in m (positive: vessel to starboard of the path direction).
    pub y_e: f64,
    /// Cross-track error rate ẏ_e in m/s.
    pub y_e_dot: f64,
    /// Heading ψ in rad.
    pub psi: f64,
    /// Path angle γ_p at the projection point, rad.
    pub gamma_p: f64,
    /// Path angle rate γ̇_p in rad/s (0 on straight segments).
    pub gamma_p_dot: f64,
    /// Absolute surge speed u in m/s.
    pub u: f64,
    /// Absolute sway speed v in m/s.
    pub v: f64,
    /// Yaw rate r in rad/s.
    pub r: f64,
    /// Surge acceleration u̇ in m/s².
    pub u_dot: f64,
    /// Sway acceleration v̇ in m/s².
    pub v_dot: f64,
}

/// Path-relative angles derived from [`Kinematics`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathAngles {
    /// Heading error ψ̃ = wrap(ψ − γ_p), rad.
    pub psi_tilde: f64,
    /// Heading error rate r − γ̇_p, rad/s.
    pub psi_tilde_dot: f64,
    /// Course over ground χ = ψ + atan2(v, u), wrapped, rad.
    pub chi: f64,
    /// Course rate χ̇ = r + (u·v̇ − v·u̇)/(u² + v²), rad/s (r when u = v = 0).
    pub chi_dot: f64,
    /// Course error χ̃ = wrap(χ − γ_p), rad.
    pub chi_tilde: f64,
    /// Course error rate χ̇ − γ̇_p, rad/s.
    pub chi_tilde_dot: f64,
}

impl Kinematics {
    /// Computes heading/course errors and their rates.
    #[must_use]
    pub fn angles(&self) -> PathAngles {
        let beta = self.v.atan2(self.u);
        let chi = wrap_to_pi(self.psi + beta);
        let u2 = self.u * self.u + self.v * self.v;
        let beta_dot = if u2 > 0.0 {
            (self.u * self.v_dot - self.v * self.u_dot) / u2
        } else {
            0.0
        };
        let chi_dot = self.r + beta_dot;
        PathAngles {
            psi_tilde: wrap_to_pi(self.psi - self.gamma_p),
            psi_tilde_dot: self.r - self.gamma_p_dot,
            chi,
            chi_dot,
            chi_tilde: wrap_to_pi(chi - self.gamma_p),
            chi_tilde_dot: chi_dot - self.gamma_p_dot,
        }
    }
}

/// Which state vector the environment observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationLayout {
    /// Eq. 3.17, 6 values: `[y_e, ẏ_e, ψ̃, r, u, v]`.
    #[default]
    StraightMinimal,
    /// Eq. 3.18, 8 values: `[y_e, ẏ_e, χ̃, χ̇, ψ̃, r, u, v]`.
    StraightExtended,
    /// Eq. 3.19, 7 values: `[y_e, ẏ_e, ψ̃, r − γ̇_p, u, v, r]`.
    CurvedMinimal,
    /// Eq. 3.20, 9 values: `[y_e, ẏ_e, χ̃, χ̇ − γ̇_p, ψ̃, r − γ̇_p, u, v, r]`.
    CurvedExtended,
}

/// What a component measures; selects its normalisation scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A cross-track distance, m.
    Distance,
    /// A cross-track rate, m/s.
    DistanceRate,
    /// An angle, rad.
    Angle,
    /// An angular rate, rad/s.
    AngleRate,
    /// A body-frame speed, m/s.
    Speed,
}

impl ObservationLayout {
    /// Number of components.
    #[must_use]
    pub fn dim(self) -> usize {
        self.names().len()
    }

    /// Component names, in order.
    #[must_use]
    pub fn names(self) -> &'static [&'static str] {
        match self {
            Self::StraightMinimal => &["y_e", "y_e_dot", "psi_tilde", "r", "u", "v"],
            Self::StraightExtended => &[
                "y_e",
                "y_e_dot",
                "chi_tilde",
                "chi_dot",
                "psi_tilde",
                "r",
                "u",
                "v",
            ],
            Self::CurvedMinimal => &[
                "y_e",
                "y_e_dot",
                "psi_tilde",
                "psi_tilde_dot",
                "u",
                "v",
                "r",
            ],
            Self::CurvedExtended => &[
                "y_e",
                "y_e_dot",
                "chi_tilde",
                "chi_tilde_dot",
                "psi_tilde",
                "psi_tilde_dot",
                "u",
                "v",
                "r",
            ],
        }
    }

    /// Physical kind of each component, in order.
    #[must_use]
    pub fn quantities(self) -> &'static [Quantity] {
        use Quantity::*;
        match self {
            Self::StraightMinimal => &[Distance, DistanceRate, Angle, AngleRate, Speed, Speed],
            Self::StraightExtended => &[
                Distance,
                DistanceRate,
                Angle,
                AngleRate,
                Angle,
                AngleRate,
                Speed,
                Speed,
            ],
            Self::CurvedMinimal => &[
                Distance,
                DistanceRate,
                Angle,
                AngleRate,
                Speed,
                Speed,
                AngleRate,
            ],
            Self::CurvedExtended => &[
                Distance,
                DistanceRate,
                Angle,
                AngleRate,
                Angle,
                AngleRate,
                Speed,
                Speed,
                AngleRate,
            ],
        }
    }

    /// Writes the unnormalised observation into `out` (cleared first). The cross-track
    /// component is `y_e + y_offset` (the steady-state error compensation of eq. 4.3;
    /// pass 0 for the plain observation).
    pub fn write(self, k: &Kinematics, y_offset: f64, out: &mut Vec<f64>) {
        let a = k.angles();
        let y = k.y_e + y_offset;
        out.clear();
        match self {
            Self::StraightMinimal => {
                out.extend_from_slice(&[y, k.y_e_dot, a.psi_tilde, k.r, k.u, k.v]);
            }
            Self::StraightExtended => out.extend_from_slice(&[
                y,
                k.y_e_dot,
                a.chi_tilde,
                a.chi_dot,
                a.psi_tilde,
                k.r,
                k.u,
                k.v,
            ]),
            Self::CurvedMinimal => {
                out.extend_from_slice(&[y, k.y_e_dot, a.psi_tilde, a.psi_tilde_dot, k.u, k.v, k.r])
            }
            Self::CurvedExtended => out.extend_from_slice(&[
                y,
                k.y_e_dot,
                a.chi_tilde,
                a.chi_tilde_dot,
                a.psi_tilde,
                a.psi_tilde_dot,
                k.u,
                k.v,
                k.r,
            ]),
        }
    }
}

/// Normalisation scales: with `normalize = true` each component is divided by the scale
/// of its [`Quantity`] (TOML table `[observation.scales]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObservationScales {
    /// Cross-track distance scale, m (default 100).
    pub distance: f64,
    /// Cross-track rate scale, m/s (default 5).
    pub distance_rate: f64,
    /// Angle scale, rad (default π).
    pub angle: f64,
    /// Angular-rate scale, rad/s (default 0.05).
    pub angle_rate: f64,
    /// Body speed scale, m/s (default 10).
    pub speed: f64,
}

impl Default for ObservationScales {
    fn default() -> Self {
        Self {
            distance: 100.0,
            distance_rate: 5.0,
            angle: PI,
            angle_rate: 0.05,
            speed: 10.0,
        }
    }
}

impl ObservationScales {
    /// The scale of a quantity.
    #[must_use]
    pub fn of(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Distance => self.distance,
            Quantity::DistanceRate => self.distance_rate,
            Quantity::Angle => self.angle,
            Quantity::AngleRate => self.angle_rate,
            Quantity::Speed => self.speed,
        }
    }
}

/// Observation configuration (TOML table `[observation]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObservationConfig {
    /// `"straight-minimal"` (default), `"straight-extended"`, `"curved-minimal"` or
    /// `"curved-extended"`.
    pub layout: ObservationLayout,
    /// Divide each component by its scale (default false: raw SI values).
    pub normalize: bool,
    /// Scales used when `normalize` is true.
    pub scales: ObservationScales,
    /// Saturate the cross-track distance component at ±this, m, before normalising
    /// (default none: unbounded). A learned policy sees nothing beyond the distances it
    /// was trained at (as LOS's atan(y_e/Δ) saturates), so a vessel pushed further off
    /// the path meets a familiar observation instead of an extrapolation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_clip: Option<f64>,
}

impl Default for ObservationConfig {
    fn default() -> Self {
        Self {
            layout: ObservationLayout::StraightMinimal,
            normalize: false,
            scales: ObservationScales::default(),
            distance_clip: None,
        }
    }
}

impl ObservationConfig {
    /// Checks the scales.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the first invalid key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.scales;
        for (field, v) in [
            ("observation.scales.distance", s.distance),
            ("observation.scales.distance_rate", s.distance_rate),
            ("observation.scales.angle", s.angle),
            ("observation.scales.angle_rate", s.angle_rate),
            ("observation.scales.speed", s.speed),
        ] {
            ConfigError::positive(field, v)?;
        }
        if let Some(c) = self.distance_clip {
            ConfigError::positive("observation.distance_clip", c)?;
        }
        Ok(())
    }

    /// Number of components.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// Writes the (optionally normalised) observation into `out`.
    pub fn write(&self, k: &Kinematics, y_offset: f64, out: &mut Vec<f64>) {
        self.layout.write(k, y_offset, out);
        if let Some(c) = self.distance_clip {
            for (x, q) in out.iter_mut().zip(self.layout.quantities()) {
                if *q == Quantity::Distance {
                    *x = x.clamp(-c, c);
                }
            }
        }
        if self.normalize {
            for (x, q) in out.iter_mut().zip(self.layout.quantities()) {
                *x /= self.scales.of(*q);
            }
        }
    }

    /// Convenience wrapper around [`ObservationConfig::write`] returning a new vector.
    #[must_use]
    pub fn observe(&self, k: &Kinematics, y_offset: f64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.dim());
        self.write(k, y_offset, &mut v);
        v
    }

    /// Nominal bounds: angles (in their normalised unit when `normalize`) in [−π, π], the
    /// distance within ±`distance_clip` when set, everything else unbounded (±∞).
    #[must_use]
    pub fn space(&self) -> crate::BoxSpace {
        let mut low = Vec::with_capacity(self.dim());
        let mut high = Vec::with_capacity(self.dim());
        for q in self.layout.quantities() {
            let bound = match (*q, self.distance_clip) {
                (Quantity::Angle, _) => Some((PI, self.scales.angle)),
                (Quantity::Distance, Some(c)) => Some((c, self.scales.distance)),
                _ => None,
            };
            if let Some((b, scale)) = bound {
                let b = if self.normalize { b / scale } else { b };
                low.push(-b);
                high.push(b);
            } else {
                low.push(f64::NEG_INFINITY);
                high.push(f64::INFINITY);
            }
        }
        crate::BoxSpace { low, high }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Kinematics {
        Kinematics {
            y_e: 12.0,
            y_e_dot: -0.5,
            psi: 0.3,
            gamma_p: 0.1,
            gamma_p_dot: 0.002,
            u: 7.0,
            v: 0.4,
            r: 0.01,
            u_dot: -0.02,
            v_dot: 0.03,
        }
    }

    #[test]
    fn layouts_share_prefixes() {
        let k = sample();
        let sm = ObservationLayout::StraightMinimal.dim();
        assert_eq!(sm, 6);
        assert_eq!(ObservationLayout::StraightExtended.dim(), 8);
        assert_eq!(ObservationLayout::CurvedMinimal.dim(), 7);
        assert_eq!(ObservationLayout::CurvedExtended.dim(), 9);
        for l in [
            ObservationLayout::StraightMinimal,
            ObservationLayout::StraightExtended,
            ObservationLayout::CurvedMinimal,
            ObservationLayout::CurvedExtended,
        ] {
            assert_eq!(l.names().len(), l.quantities().len());
        }
        // With γ̇_p = 0 the curved layouts begin with the straight ones.
        let k0 = Kinematics {
            gamma_p_dot: 0.0,
            ..k
        };
        let cfg = |layout| ObservationConfig {
            layout,
            ..ObservationConfig::default()
        };
        let s = cfg(ObservationLayout::StraightMinimal).observe(&k0, 0.0);
        let c = cfg(ObservationLayout::CurvedMinimal).observe(&k0, 0.0);
        assert_eq!(&c[..6], &s[..]);
        assert_eq!(c[6], k0.r);
        let s = cfg(ObservationLayout::StraightExtended).observe(&k0, 0.0);
        let c = cfg(ObservationLayout::CurvedExtended).observe(&k0, 0.0);
        assert_eq!(&c[..8], &s[..]);
    }

    #[test]
    fn hand_values_and_normalisation() {
        let k = sample();
        let beta = (0.4f64).atan2(7.0);
        let beta_dot = (7.0 * 0.03 - 0.4 * -0.02) / (49.0 + 0.16);
        let o = ObservationConfig {
            layout: ObservationLayout::CurvedExtended,
            ..ObservationConfig::default()
        };
        let x = o.observe(&k, 3.0);
        let expect = [
            15.0,
            -0.5,
            0.3 + beta - 0.1,
            0.01 + beta_dot - 0.002,
            0.2,
            0.008,
            7.0,
            0.4,
            0.01,
        ];
        for (a, b) in x.iter().zip(expect) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        let n = ObservationConfig {
            normalize: true,
            ..o
        };
        let xn = n.observe(&k, 3.0);
        assert!((xn[0] - 0.15).abs() < 1e-12);
        assert!((xn[1] + 0.1).abs() < 1e-12);
        assert!((xn[4] - 0.2 / PI).abs() < 1e-12);
        assert!((xn[5] - 0.16).abs() < 1e-12);
        assert!((xn[6] - 0.7).abs() < 1e-12);
        let sp = n.space();
        assert_eq!(sp.dim(), 9);
        assert_eq!(sp.high[4], 1.0);
        assert!(sp.high[0].is_infinite());
    }

    #[test]
    fn distance_clip_saturates_only_the_distance() {
        let far = Kinematics {
            y_e: -4800.0,
            ..sample()
        };
        let o = ObservationConfig {
            normalize: true,
            distance_clip: Some(1000.0),
            ..ObservationConfig::default()
        };
        let x = o.observe(&far, 0.0);
        let free = ObservationConfig {
            distance_clip: None,
            ..o
        }
        .observe(&far, 0.0);
        assert_eq!(x[0], -10.0, "−4800 m seen as −1000 m / 100 m");
        assert_eq!(free[0], -48.0);
        assert_eq!(x[1..], free[1..], "other components untouched");
        // inside the clip nothing changes, SSEC offset included
        let near = o.observe(&sample(), 3.0);
        assert!((near[0] - 0.15).abs() < 1e-12);
        let sp = o.space();
        assert_eq!((sp.low[0], sp.high[0]), (-10.0, 10.0));
        assert!(sp.high[1].is_infinite());
        assert!(
            ObservationConfig {
                distance_clip: Some(0.0),
                ..o
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn wrapping() {
        let k = Kinematics {
            psi: 3.0,
            gamma_p: -3.0,
            u: 1.0,
            ..Kinematics::default()
        };
        let a = k.angles();
        assert!((a.psi_tilde - (6.0 - 2.0 * PI)).abs() < 1e-12);
        let still = Kinematics::default().angles();
        assert_eq!(still.chi_dot, 0.0);
    }
}
