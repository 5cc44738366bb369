//! The tuned files of `helmsman tune-los`: one per law, in the layout of
//! `configs/los.toml`, each vessel's table with the chosen tuning and, as comments, the
//! shipped values and the scores. A file is read back before it is handed out, so it
//! says exactly the tuning that was scored.

use helmsman_env::VesselKind;
use helmsman_los::{GuidanceKind, LosConfig, LosVesselConfig};
use std::fmt::Write as _;
use std::path::PathBuf;

use super::grid::{Tuning, VesselScale, law_name, law_title};
use crate::baselines::vessel_tuning;
use crate::error::{Error, Result};

/// The tuning chosen for one vessel, with the scores that go into its comments.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The vessel.
    pub vessel: VesselKind,
    /// Its length and cruise speed (for the ALOS gain's comment).
    pub scale: VesselScale,
    /// The grid point.
    pub at: Tuning,
    /// The tuning written: the base tuning at the point, with the base's own Nomoto
    /// setting (not the model identified for the sweep).
    pub config: LosVesselConfig,
    /// Mean selection return per cell of the vessel, with the cell's current
    /// (`0.9 m/s`).
    pub validation: Vec<(String, f64)>,
    /// Benchmark score from the thesis's start per cell current speed (m/s), reference
    /// only.
    pub benchmark: Vec<(f64, f64)>,
}

/// A float as TOML reads it back exactly (`2.0`, `1.5e-5`).
fn float(x: f64) -> String {
    format!("{x:?}")
}

/// The scores comment of a vessel's table.
fn scores(c: &Chosen) -> String {
    let v: Vec<String> = c
        .validation
        .iter()
        .map(|(current, r)| format!("{r:.0} ({current})"))
        .collect();
    let b: Vec<String> = c
        .benchmark
        .iter()
        .map(|(s, r)| format!("{r:.0} at {s} m/s"))
        .collect();
    format!(
        "# Selection return (the choice): {}; benchmark path (reference only): {}.\n",
        v.join(", "),
        b.join(", ")
    )
}

/// The law's own keys of a vessel's table.
fn law_keys(c: &Chosen, s: &mut String) {
    let t = &c.config;
    match t.guidance {
        GuidanceKind::Los => {}
        GuidanceKind::Ilos => {
            let _ = writeln!(
                s,
                "# ILOS integral gain κ, m/s.\nkappa = {}",
                float(t.kappa)
            );
        }
        GuidanceKind::Alos => {
            let _ = writeln!(
                s,
                "# ALOS adaptation gain γ = R U/(4Δ²), rad/(m s): R = {}, U = {:.2} m/s \
                 (cruise), Δ = {:.0} m.\nadaptation_gain = {}\n\
                 # ALOS projection bound |β̂| ≤ this, rad.\ncrab_limit = {}",
                c.at.gain.unwrap_or(f64::NAN),
                c.scale.cruise_speed,
                t.lookahead_lpp * c.scale.length,
                float(t.adaptation_gain),
                float(t.crab_limit)
            );
        }
    }
    if t.guidance != GuidanceKind::Los {
        let _ = writeln!(
            s,
            "# Measured sideslip subtracted as well (false: MSS's law).\n\
             compensate_sideslip = {}",
            t.compensate_sideslip
        );
    }
}

/// One vessel's table.
fn table(c: &Chosen, shipped: &LosVesselConfig, s: &mut String) -> Result<()> {
    let t = &c.config;
    let ff = toml::Value::try_from(t.feedforward).map_err(|source| Error::TomlWrite {
        what: "yaw-rate feed-forward",
        source,
    })?;
    let _ = writeln!(
        s,
        "\n[{}]\n# Closed-loop heading pole −λ, rad/s (configs/los.toml: {}).\nlambda = {}\n\
         # Lookahead Δ / L_pp (configs/los.toml: {}).\nlookahead_lpp = {}\n\
         feedforward = {ff}\nintegral = {}\nguidance = \"{}\"",
        c.vessel.name(),
        shipped.lambda,
        float(t.lambda),
        shipped.lookahead_lpp,
        float(t.lookahead_lpp),
        t.integral,
        law_name(t.guidance)
    );
    law_keys(c, s);
    s.push_str(&scores(c));
    Ok(())
}

/// The tuned file of one law: the comment lines `header` (each starting `# `), then
/// one table per chosen vessel. `shipped` gives the values the comments compare with.
///
/// # Errors
/// [`Error::TomlWrite`]; [`Error::Los`] or [`Error::TunedFile`] when the text would
/// not read back as the chosen tunings (a key of the base tuning that the file does
/// not write differs from its default).
pub fn tuned_file(header: &str, shipped: &LosConfig, chosen: &[Chosen]) -> Result<String> {
    let mut s = header.to_owned();
    for c in chosen {
        table(c, &vessel_tuning(shipped, c.vessel), &mut s)?;
    }
    let back = LosConfig::from_toml_str(&s).map_err(|source| Error::Los {
        vessel: "fleet",
        file: PathBuf::from("(tuned file)"),
        source: Box::new(source),
    })?;
    for c in chosen {
        if vessel_tuning(&back, c.vessel) != c.config {
            return Err(Error::TunedFile {
                guidance: law_title(c.config.guidance),
                vessel: c.vessel.name(),
            });
        }
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chosen(vessel: VesselKind, at: Tuning, base: &LosVesselConfig) -> Chosen {
        let scale = VesselScale {
            length: 100.0,
            cruise_speed: 8.0,
        };
        Chosen {
            vessel,
            scale,
            at,
            config: at.config(base, scale),
            validation: vec![("0 m/s".into(), 600.4), ("0.9 m/s".into(), 590.6)],
            benchmark: vec![(0.0, 1454.2), (0.9, 2025.0)],
        }
    }

    #[test]
    fn a_tuned_file_reads_back_as_the_chosen_tunings() {
        let shipped = LosConfig::default();
        let at = Tuning {
            guidance: GuidanceKind::Alos,
            lambda: 0.15,
            lookahead_lpp: 2.0,
            gain: Some(4.0),
            compensate_sideslip: false,
        };
        let m = chosen(VesselKind::Mariner, at, &shipped.mariner);
        // γ = 4 · 8 / (4 · 200²) = 2e-4.
        assert!((m.config.adaptation_gain - 2e-4).abs() < 1e-18);
        let ilos = Tuning {
            guidance: GuidanceKind::Ilos,
            gain: Some(0.5),
            compensate_sideslip: true,
            ..at
        };
        let t = chosen(VesselKind::Tanker, ilos, &shipped.tanker);
        let text = tuned_file("# test\n", &shipped, &[m.clone(), t.clone()]).expect("file");
        let back = LosConfig::from_toml_str(&text).expect("parses");
        assert_eq!(back.mariner, m.config);
        assert_eq!(back.tanker, t.config);
        assert_eq!(back.tanker.kappa, 0.5);
        assert!(back.tanker.compensate_sideslip && !back.mariner.compensate_sideslip);
        assert_eq!(back.container, shipped.container);
        assert!(text.starts_with("# test\n\n[mariner]\n"), "{text}");
        assert!(text.contains("(configs/los.toml: 0.2)"), "{text}");
        assert!(text.contains("600 (0 m/s), 591 (0.9 m/s)"), "{text}");
        assert!(text.contains("1454 at 0 m/s, 2025 at 0.9 m/s"), "{text}");
        assert!(
            text.contains("R = 4, U = 8.00 m/s (cruise), Δ = 200 m"),
            "{text}"
        );
    }

    #[test]
    fn a_key_the_file_does_not_write_is_refused() {
        let shipped = LosConfig::default();
        let mut base = shipped.container;
        base.reference = true;
        let at = Tuning {
            guidance: GuidanceKind::Los,
            lambda: 0.1,
            lookahead_lpp: 2.5,
            gain: None,
            compensate_sideslip: false,
        };
        let c = chosen(VesselKind::Container, at, &base);
        let e = tuned_file("", &shipped, &[c]).expect_err("reference is not written");
        assert!(
            matches!(
                e,
                Error::TunedFile {
                    vessel: "container",
                    guidance: "LOS"
                }
            ),
            "{e:?}"
        );
    }
}
