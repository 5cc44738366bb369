//! The grids of `helmsman tune-los` and the choice among their points. Nothing here
//! simulates: `helmsman tune-los` ([`crate::cmd::tune_los`]) scores the points.
//!
//! A grid is the product λ × (sideslip compensation) × (law gain) × Δ, in that order (Δ
//! varies fastest). Plain LOS has neither (it always subtracts the measured sideslip);
//! ILOS and ALOS grid whether they subtract it as well (`compensate_sideslip`; MSS's
//! laws do not), ILOS its integral gain κ (m/s) and ALOS the ratio R of its
//! adaptation gain to the critically damped one, γ = R · U/(4Δ²) (U the vessel's cruise
//! speed, Δ the lookahead in metres), because the critical γ falls with Δ² and an
//! absolute grid would be overdamped at one end of the Δ range and oscillatory at the
//! other.
//!
//! ```
//! use helmsman_experiments::tuning::Grid;
//! use helmsman_los::GuidanceKind;
//! let grid = Grid {
//!     guidance: GuidanceKind::Ilos,
//!     lambdas: &[0.1],
//!     lookaheads: &[2.0, 3.0],
//!     gains: &[1.0, 2.0],
//!     sideslip: &[false, true],
//! };
//! assert_eq!(grid.points().len(), 8);
//! ```

use helmsman_los::{GuidanceKind, LosVesselConfig};

/// Default grid of the closed-loop heading pole λ, rad/s.
pub const DEFAULT_LAMBDAS: [f64; 5] = [0.05, 0.1, 0.15, 0.2, 0.3];
/// Default grid of the lookahead distance Δ in ship lengths L_pp.
pub const DEFAULT_LOOKAHEADS: [f64; 6] = [1.5, 2.0, 2.5, 3.0, 4.0, 6.0];
/// Default grid of the ILOS integral gain κ, m/s. The linearised cross-track loop
/// `ÿ_e + (U/Δ) ẏ_e + (Uκ/Δ²) y_e = 0` has damping ratio ζ = √(U/(4κ)) at every Δ: at
/// a cruise speed U ≈ 8 m/s these are ζ ≈ 2, 1.4, 1 (the crate default κ = 2), 0.7 and
/// 0.5. The grid stops at ζ = 2: overdamped, the loop's slow time constant is about
/// Δ/κ (650 s for the Mariner at Δ = 2 L_pp and κ = 0.5), and smaller gains leave the
/// integral too slow to act within a 1000 s episode, the law plain LOS in all but name.
pub const DEFAULT_KAPPAS: [f64; 5] = [0.5, 1.0, 2.0, 4.0, 8.0];
/// Default grid of the ALOS adaptation ratio R (γ = R · U/(4Δ²)). The linearised loop
/// `ÿ_e + (U/Δ) ẏ_e + Uγ y_e = 0` has ζ = 1/√R: 2, 1, 0.5 and 0.25; it stops at ζ = 2
/// for ILOS's reason (slow time constant about 4Δ/(R U), 670 s for the Mariner at
/// Δ = 2 L_pp and R = 0.25).
pub const DEFAULT_ADAPTATION_RATIOS: [f64; 4] = [0.25, 1.0, 4.0, 16.0];
/// Default grid of ILOS's and ALOS's sideslip compensation: MSS's laws (false) and the
/// measured sideslip subtracted as plain LOS does (true).
pub const DEFAULT_SIDESLIP: [bool; 2] = [false, true];

/// The law's name in files and on the command line: `los`, `ilos`, `alos`.
#[must_use]
pub fn law_name(kind: GuidanceKind) -> &'static str {
    match kind {
        GuidanceKind::Los => "los",
        GuidanceKind::Ilos => "ilos",
        GuidanceKind::Alos => "alos",
    }
}

/// The law's title in tables and row names: `LOS`, `ILOS`, `ALOS`.
#[must_use]
pub fn law_title(kind: GuidanceKind) -> &'static str {
    match kind {
        GuidanceKind::Los => "LOS",
        GuidanceKind::Ilos => "ILOS",
        GuidanceKind::Alos => "ALOS",
    }
}

/// The law of a name ([`law_name`]); `None` for any other.
#[must_use]
pub fn parse_law(name: &str) -> Option<GuidanceKind> {
    [GuidanceKind::Los, GuidanceKind::Ilos, GuidanceKind::Alos]
        .into_iter()
        .find(|&k| law_name(k) == name)
}

/// What a vessel brings to the ALOS gain: its length and cruise speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselScale {
    /// Length between perpendiculars L_pp, m.
    pub length: f64,
    /// Cruise speed U, m/s.
    pub cruise_speed: f64,
}

/// The ALOS adaptation gain γ = R · U/(4Δ²), rad/(m·s), for ratio `ratio` at lookahead
/// `lookahead_lpp` · L_pp.
#[must_use]
pub fn adaptation_gain(ratio: f64, scale: VesselScale, lookahead_lpp: f64) -> f64 {
    let delta = lookahead_lpp * scale.length;
    ratio * scale.cruise_speed / (4.0 * delta * delta)
}

/// One point of a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Guidance law.
    pub guidance: GuidanceKind,
    /// Heading pole λ, rad/s.
    pub lambda: f64,
    /// Lookahead Δ / L_pp.
    pub lookahead_lpp: f64,
    /// The law's gain as gridded: ILOS κ (m/s), ALOS the ratio R; `None` for LOS.
    pub gain: Option<f64>,
    /// ILOS and ALOS subtract the measured sideslip as well (false for LOS, which always
    /// does).
    pub compensate_sideslip: bool,
}

impl Tuning {
    /// The vessel's tuning at this point: `base` with the law, λ, Δ, the law's gain
    /// (ILOS `kappa`, ALOS `adaptation_gain` from R) and, for ILOS and ALOS,
    /// `compensate_sideslip` replaced.
    #[must_use]
    pub fn config(&self, base: &LosVesselConfig, scale: VesselScale) -> LosVesselConfig {
        let mut c = LosVesselConfig {
            guidance: self.guidance,
            lambda: self.lambda,
            lookahead_lpp: self.lookahead_lpp,
            ..*base
        };
        if self.guidance != GuidanceKind::Los {
            c.compensate_sideslip = self.compensate_sideslip;
        }
        match (self.guidance, self.gain) {
            (GuidanceKind::Ilos, Some(kappa)) => c.kappa = kappa,
            (GuidanceKind::Alos, Some(r)) => {
                c.adaptation_gain = adaptation_gain(r, scale, self.lookahead_lpp);
            }
            _ => {}
        }
        c
    }
}

/// The grid of one law.
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    /// The law.
    pub guidance: GuidanceKind,
    /// Heading poles λ, rad/s.
    pub lambdas: &'a [f64],
    /// Lookaheads Δ / L_pp.
    pub lookaheads: &'a [f64],
    /// The law's gains: ILOS κ (m/s), ALOS R; ignored for LOS.
    pub gains: &'a [f64],
    /// ILOS's and ALOS's sideslip compensation; ignored for LOS.
    pub sideslip: &'a [bool],
}

impl Grid<'_> {
    /// The (sideslip, gain) values of the law: one `(false, None)` for LOS, which has
    /// neither.
    fn law_values(&self) -> Vec<(bool, Option<f64>)> {
        match self.guidance {
            GuidanceKind::Los => vec![(false, None)],
            GuidanceKind::Ilos | GuidanceKind::Alos => self
                .sideslip
                .iter()
                .flat_map(|&b| self.gains.iter().map(move |&g| (b, Some(g))))
                .collect(),
        }
    }

    /// Every point, λ outermost, then the sideslip compensation, then the gain, then Δ.
    #[must_use]
    pub fn points(&self) -> Vec<Tuning> {
        let law = self.law_values();
        let mut out = Vec::with_capacity(self.lambdas.len() * law.len() * self.lookaheads.len());
        for &lambda in self.lambdas {
            for &(compensate_sideslip, gain) in &law {
                out.extend(self.lookaheads.iter().map(|&lookahead_lpp| Tuning {
                    guidance: self.guidance,
                    lambda,
                    lookahead_lpp,
                    gain,
                    compensate_sideslip,
                }));
            }
        }
        out
    }
}

/// One grid point's scores in one cell of a study (a vessel in one current).
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Where in the grid.
    pub at: Tuning,
    /// Mean return over the cell's selection episodes (the fitting distribution).
    pub validation: f64,
    /// Cumulative Gaussian reward on the benchmark path, one per benchmark start scored
    /// (the thesis's; reference only).
    pub benchmark: Vec<f64>,
}

/// The index of the point with the best mean selection return over `sweeps` (one per
/// cell of a vessel, each scoring the same grid in the same order): the choice of a
/// user who sees only the fitting distribution. The first of equals; points with a
/// non-finite mean are never chosen. `None` without sweeps, for an empty grid, or when
/// the sweeps differ in length or in their points.
#[must_use]
pub fn best_over_currents(sweeps: &[&[GridPoint]]) -> Option<usize> {
    let first = sweeps.first()?;
    let same = sweeps
        .iter()
        .all(|s| s.len() == first.len() && s.iter().zip(first.iter()).all(|(p, q)| p.at == q.at));
    if !same {
        return None;
    }
    let mean = |i: usize| sweeps.iter().map(|s| s[i].validation).sum::<f64>() / sweeps.len() as f64;
    (0..first.len())
        .map(|i| (i, mean(i)))
        .filter(|(_, m)| m.is_finite())
        .fold(None, |best: Option<(usize, f64)>, (i, m)| match best {
            Some((_, b)) if b >= m => best,
            _ => Some((i, m)),
        })
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(lambda: f64, validation: f64) -> GridPoint {
        GridPoint {
            at: Tuning {
                guidance: GuidanceKind::Los,
                lambda,
                lookahead_lpp: 2.0,
                gain: None,
                compensate_sideslip: false,
            },
            validation,
            benchmark: vec![-validation],
        }
    }

    #[test]
    fn points_run_lambda_then_sideslip_then_gain_then_lookahead() {
        let grid = Grid {
            guidance: GuidanceKind::Alos,
            lambdas: &[0.1, 0.2],
            lookaheads: &[2.0, 3.0, 4.0],
            gains: &[1.0, 4.0],
            sideslip: &[false, true],
        };
        let p = grid.points();
        assert_eq!(p.len(), 24);
        let at = |i: usize| {
            let t = p[i];
            (t.lambda, t.compensate_sideslip, t.gain, t.lookahead_lpp)
        };
        assert_eq!(at(0), (0.1, false, Some(1.0), 2.0));
        assert_eq!(at(2), (0.1, false, Some(1.0), 4.0));
        assert_eq!(at(3), (0.1, false, Some(4.0), 2.0));
        assert_eq!(at(6), (0.1, true, Some(1.0), 2.0));
        assert_eq!(at(12), (0.2, false, Some(1.0), 2.0));
        assert_eq!(at(23), (0.2, true, Some(4.0), 4.0));
        assert!(p.iter().all(|t| t.guidance == GuidanceKind::Alos));
        // Plain LOS ignores the gains and the sideslip list: one point per (λ, Δ).
        let los = Grid {
            guidance: GuidanceKind::Los,
            ..grid
        };
        let p = los.points();
        assert_eq!(p.len(), 6);
        assert!(p.iter().all(|t| t.gain.is_none() && !t.compensate_sideslip));
        // An empty gain list leaves an ILOS grid empty.
        let ilos = Grid {
            guidance: GuidanceKind::Ilos,
            gains: &[],
            ..grid
        };
        assert!(ilos.points().is_empty());
    }

    /// γ = R U/(4Δ²): R = 4, U = 8 m/s, Δ = 2.5 · 160 m = 400 m give 32/640000 = 5e-5.
    #[test]
    fn adaptation_gain_scales_the_critical_gain() {
        let s = VesselScale {
            length: 160.0,
            cruise_speed: 8.0,
        };
        assert!((adaptation_gain(4.0, s, 2.5) - 5e-5).abs() < 1e-18);
        assert!((adaptation_gain(1.0, s, 5.0) - 3.125e-6).abs() < 1e-18);
    }

    #[test]
    fn a_point_replaces_law_pole_lookahead_and_gain_only() {
        let s = VesselScale {
            length: 160.0,
            cruise_speed: 8.0,
        };
        let base = LosVesselConfig::mariner();
        let t = Tuning {
            guidance: GuidanceKind::Alos,
            lambda: 0.05,
            lookahead_lpp: 2.5,
            gain: Some(4.0),
            compensate_sideslip: true,
        };
        let c = t.config(&base, s);
        assert_eq!(
            (c.guidance, c.lambda, c.lookahead_lpp),
            (GuidanceKind::Alos, 0.05, 2.5)
        );
        assert!((c.adaptation_gain - 5e-5).abs() < 1e-18);
        assert_eq!(c.kappa, base.kappa);
        assert!(c.compensate_sideslip && !base.compensate_sideslip);
        let back = LosVesselConfig {
            guidance: base.guidance,
            lambda: base.lambda,
            lookahead_lpp: base.lookahead_lpp,
            adaptation_gain: base.adaptation_gain,
            compensate_sideslip: base.compensate_sideslip,
            ..c
        };
        assert_eq!(back, base);
        let ilos = Tuning {
            guidance: GuidanceKind::Ilos,
            gain: Some(0.5),
            ..t
        }
        .config(&base, s);
        assert_eq!(
            (ilos.kappa, ilos.adaptation_gain),
            (0.5, base.adaptation_gain)
        );
    }

    #[test]
    fn the_choice_is_the_best_mean_over_currents_first_of_equals() {
        // Means over the two currents: (3+5)/2 = 4, (7+3)/2 = 5, (6+4)/2 = 5, (9-9)/2 = 0.
        let none = [pt(0.1, 3.0), pt(0.2, 7.0), pt(0.3, 6.0), pt(0.4, 9.0)];
        let random = [pt(0.1, 5.0), pt(0.2, 3.0), pt(0.3, 4.0), pt(0.4, -9.0)];
        assert_eq!(best_over_currents(&[&none, &random]), Some(1));
        // Alone, each current picks its own best.
        assert_eq!(best_over_currents(&[&none]), Some(3));
        assert_eq!(best_over_currents(&[&random]), Some(0));
        // A NaN is never chosen; nothing, or grids that do not match, choose nothing.
        let nan = [pt(0.1, f64::NAN), pt(0.2, 1.0)];
        assert_eq!(best_over_currents(&[&nan]), Some(1));
        assert_eq!(best_over_currents(&[]), None);
        assert_eq!(best_over_currents(&[&[]]), None);
        assert_eq!(best_over_currents(&[&none, &random[..3]]), None);
        let other = [pt(0.1, 3.0), pt(0.25, 7.0), pt(0.3, 6.0), pt(0.4, 9.0)];
        assert_eq!(best_over_currents(&[&none, &other]), None);
    }

    #[test]
    fn law_names_round_trip() {
        for k in [GuidanceKind::Los, GuidanceKind::Ilos, GuidanceKind::Alos] {
            assert_eq!(parse_law(law_name(k)), Some(k));
            assert_eq!(law_title(k).to_lowercase(), law_name(k));
        }
        assert_eq!(parse_law("pid"), None);
    }
}
