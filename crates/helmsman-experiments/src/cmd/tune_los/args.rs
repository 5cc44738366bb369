//! The arguments of `helmsman tune-los` and its help text (the default grids are the
//! constants of [`crate::tuning`], printed from them).

use anyhow::{Context, Result, bail};
use helmsman_env::VesselKind;
use helmsman_los::{GuidanceKind, MAX_LAMBDA, MAX_LOOKAHEAD_LPP};
use std::path::PathBuf;

use crate::tuning::{
    DEFAULT_ADAPTATION_RATIOS, DEFAULT_KAPPAS, DEFAULT_LAMBDAS, DEFAULT_LOOKAHEADS,
    DEFAULT_SIDESLIP, Grid, law_name, parse_law,
};

/// A comma-separated list of numbers as an option takes it (`0.05,0.1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Numbers(pub Vec<f64>);

impl std::fmt::Display for Numbers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v: Vec<String> = self.0.iter().map(f64::to_string).collect();
        f.write_str(&v.join(","))
    }
}

/// A comma-separated list of distinct laws as `--guidance` takes it (`los,alos`).
#[derive(Debug, Clone, PartialEq)]
pub struct Laws(pub Vec<GuidanceKind>);

impl std::fmt::Display for Laws {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v: Vec<&str> = self.0.iter().map(|&k| law_name(k)).collect();
        f.write_str(&v.join(","))
    }
}

/// A comma-separated list of distinct booleans as `--compensate-sideslip` takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Bools(pub Vec<bool>);

impl std::fmt::Display for Bools {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v: Vec<String> = self.0.iter().map(bool::to_string).collect();
        f.write_str(&v.join(","))
    }
}

/// A clap value parser of a list of numbers in `(0, max]` for `option`.
fn numbers(
    option: &'static str,
    max: f64,
    unit: &'static str,
) -> impl Fn(&str) -> std::result::Result<Numbers, String> + Clone {
    move |s| {
        parse_list(option, s, max, unit)
            .map(Numbers)
            .map_err(|e| e.to_string())
    }
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Grids LOS, ILOS and ALOS on a study's selection episodes (per cell, the fitting
distribution's spawns and currents that tune the study's own baselines and choose among
its arms; never the benchmark path) and writes per law and vessel the tuning with the
best mean selection return over the vessel's cells; the thesis's start on the benchmark
path is scored for reference only. Writes OUT/tune-los.csv (one
row per grid point and benchmark condition), OUT/tune-los.md (the grids, the choices,
the shipped configs/los.toml tuning and each law's wall time) and OUT/<law>-tuned.toml
(the choices, layout of configs/los.toml).";

/// The arguments of `helmsman tune-los` as the command line gives them (the default
/// grids are the constants of [`crate::tuning`]); [`TuneLosArgs::checked`] makes them
/// the `Args` of the search.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct TuneLosArgs {
    /// The study whose cells and selection episodes the grids are scored on: a shipped
    /// study's name (configs/studies/NAME.toml) or a study file.
    #[arg(long, value_name = "NAME|FILE", default_value = "straight-line")]
    pub study: String,
    /// The study at its `--quick` size (its quick vessels, starts and episode length).
    #[arg(long)]
    pub quick: bool,
    /// A vessel to tune, mariner | container | tanker; repeatable [default: the
    /// study's].
    #[arg(long = "vessel", value_name = "NAME", value_parser = super::super::vessel)]
    pub vessels: Vec<VesselKind>,
    /// Laws to grid, from los,ilos,alos.
    #[arg(long = "guidance", value_name = "LAWS",
          default_value_t = Laws(vec![GuidanceKind::Los, GuidanceKind::Ilos, GuidanceKind::Alos]),
          value_parser = |s: &str| parse_laws(s).map(Laws).map_err(|e| e.to_string()))]
    pub laws: Laws,
    /// Heading poles λ, rad/s (each in (0, 10]).
    #[arg(long = "lambda", value_name = "L,...",
          default_value_t = Numbers(DEFAULT_LAMBDAS.to_vec()),
          value_parser = numbers("--lambda", MAX_LAMBDA, "rad/s"))]
    pub lambdas: Numbers,
    /// Lookaheads Δ in ship lengths L_pp, not metres (each in (0, 100]).
    #[arg(long = "lookahead-lpp", value_name = "D,...",
          default_value_t = Numbers(DEFAULT_LOOKAHEADS.to_vec()),
          value_parser = numbers("--lookahead-lpp", MAX_LOOKAHEAD_LPP, "L_pp"))]
    pub lookaheads: Numbers,
    /// ILOS integral gains κ, m/s (each in (0, 1000]).
    #[arg(long = "kappa", value_name = "K,...",
          default_value_t = Numbers(DEFAULT_KAPPAS.to_vec()),
          value_parser = numbers("--kappa", MAX_GAIN, "m/s"))]
    pub kappas: Numbers,
    /// ALOS adaptation gain γ = R·U/(4Δ²), U the cruise speed (R = 1 damps the
    /// linearised loop critically); a ratio, no unit (each in (0, 1000]).
    #[arg(long = "adaptation-ratio", value_name = "R,...",
          default_value_t = Numbers(DEFAULT_ADAPTATION_RATIOS.to_vec()),
          value_parser = numbers("--adaptation-ratio", MAX_GAIN, "(ratio)"))]
    pub ratios: Numbers,
    /// ILOS and ALOS also subtract the measured sideslip (true) or not, as MSS's laws
    /// (false).
    #[arg(long = "compensate-sideslip", value_name = "B,...",
          default_value_t = Bools(DEFAULT_SIDESLIP.to_vec()),
          value_parser = |s: &str| parse_bools(s).map(Bools).map_err(|e| e.to_string()))]
    pub sideslip: Bools,
    /// Output folder: tune-los.csv, tune-los.md and `<law>-tuned.toml` are written into
    /// it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

impl TuneLosArgs {
    /// The arguments of the search, the output folder checked.
    ///
    /// # Errors
    /// An `--out` that is empty or an existing file.
    pub fn checked(self) -> Result<Args> {
        crate::cmd::output_folder(&self.out)?;
        Ok(Args {
            study: self.study,
            quick: self.quick,
            vessels: self.vessels,
            laws: self.laws.0,
            lambdas: self.lambdas.0,
            lookaheads: self.lookaheads.0,
            kappas: self.kappas.0,
            ratios: self.ratios.0,
            sideslip: self.sideslip.0,
            out: self.out,
        })
    }
}

/// The checked arguments of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct Args {
    /// The study: a shipped study's name or a study file.
    pub study: String,
    /// The study at its `--quick` size.
    pub quick: bool,
    /// Vessels (empty: the study's).
    pub vessels: Vec<VesselKind>,
    /// Laws to grid, in order.
    pub laws: Vec<GuidanceKind>,
    /// Heading poles λ, rad/s.
    pub lambdas: Vec<f64>,
    /// Lookaheads Δ / L_pp.
    pub lookaheads: Vec<f64>,
    /// ILOS κ, m/s.
    pub kappas: Vec<f64>,
    /// ALOS ratios R.
    pub ratios: Vec<f64>,
    /// ILOS's and ALOS's sideslip compensation values.
    pub sideslip: Vec<bool>,
    /// Output folder.
    pub out: PathBuf,
}

impl Args {
    /// The study's plan (nothing is written: the grids only read its cells and
    /// episodes).
    ///
    /// # Errors
    /// An unreadable or invalid study.
    pub fn plan(&self) -> crate::Result<crate::study::plan::Plan> {
        let file = if crate::study::shipped_names().contains(&self.study) {
            crate::study::shipped(&self.study)
        } else {
            PathBuf::from(&self.study)
        };
        let resolved = crate::study::file::load(&crate::workspace::resolve(&file))?;
        let opts = crate::study::plan::PlanOptions {
            quick: self.quick,
            ..crate::study::plan::PlanOptions::default()
        };
        crate::study::plan::plan(&resolved, &opts)
    }

    /// The grid of one law.
    pub fn grid(&self, law: GuidanceKind) -> Grid<'_> {
        Grid {
            guidance: law,
            lambdas: &self.lambdas,
            lookaheads: &self.lookaheads,
            gains: match law {
                GuidanceKind::Los => &[],
                GuidanceKind::Ilos => &self.kappas,
                GuidanceKind::Alos => &self.ratios,
            },
            sideslip: &self.sideslip,
        }
    }
}

/// Largest `--kappa`, m/s, and `--adaptation-ratio` accepted: far beyond any damping a
/// tuning would choose, but bounded so that a typo cannot overflow the guidance state.
const MAX_GAIN: f64 = 1000.0;

/// Parses a comma-separated list of numbers in `(0, max]`; `unit` names their unit in
/// the error.
pub fn parse_list(name: &str, s: &str, max: f64, unit: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            let t = t.trim();
            let x: f64 = t
                .parse()
                .with_context(|| format!("{name}: `{t}` is not a number"))?;
            if !(x.is_finite() && x > 0.0 && x <= max) {
                bail!("{name}: `{t}` is outside the allowed range (0, {max}] {unit}");
            }
            Ok(x)
        })
        .collect()
}

/// Parses a comma-separated list of distinct booleans (`--compensate-sideslip`).
pub fn parse_bools(s: &str) -> Result<Vec<bool>> {
    let mut out = Vec::new();
    for t in s.split(',').map(str::trim) {
        let b = match t {
            "false" => false,
            "true" => true,
            _ => bail!("--compensate-sideslip: `{t}` is neither false nor true"),
        };
        if out.contains(&b) {
            bail!("--compensate-sideslip: `{t}` is listed twice");
        }
        out.push(b);
    }
    Ok(out)
}

/// Parses a comma-separated list of distinct laws.
pub fn parse_laws(s: &str) -> Result<Vec<GuidanceKind>> {
    let mut out = Vec::new();
    for t in s.split(',').map(str::trim) {
        let Some(k) = parse_law(t) else {
            bail!("--guidance: `{t}` is none of los, ilos, alos");
        };
        if out.contains(&k) {
            bail!("--guidance: `{}` is listed twice", law_name(k));
        }
        out.push(k);
    }
    Ok(out)
}

impl Args {
    /// The command line that repeats this search, every grid given explicitly.
    #[must_use]
    pub fn command_line(&self) -> String {
        let mut words = vec![
            "helmsman tune-los".to_owned(),
            format!("--study {}", self.study),
        ];
        if self.quick {
            words.push("--quick".to_owned());
        }
        words.extend(
            self.vessels
                .iter()
                .map(|v| format!("--vessel {}", v.name())),
        );
        words.push(format!("--guidance {}", Laws(self.laws.clone())));
        words.push(format!("--lambda {}", Numbers(self.lambdas.clone())));
        words.push(format!(
            "--lookahead-lpp {}",
            Numbers(self.lookaheads.clone())
        ));
        words.push(format!("--kappa {}", Numbers(self.kappas.clone())));
        words.push(format!(
            "--adaptation-ratio {}",
            Numbers(self.ratios.clone())
        ));
        words.push(format!(
            "--compensate-sideslip {}",
            Bools(self.sideslip.clone())
        ));
        words.push(format!("--out {}", self.out.display()));
        words.join(" ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Result<Args> {
        let words: Vec<&str> = s.split_whitespace().collect();
        match crate::cmd::parse("tune-los", words)? {
            Some(crate::cmd::Command::TuneLos(a)) => a.checked(),
            _ => anyhow::bail!("not tune-los arguments"),
        }
    }

    /// The long help of `helmsman tune-los`.
    fn help() -> String {
        use clap::CommandFactory as _;
        let mut cli = crate::cmd::Cli::command();
        cli.build();
        cli.find_subcommand_mut("tune-los")
            .expect("tune-los")
            .render_long_help()
            .to_string()
    }

    #[test]
    fn lists_are_parsed_and_bad_values_refused() {
        let list = |s: &str| parse_list("--x", s, 10.0, "rad/s");
        assert_eq!(list("0.1, 2,3.5").unwrap(), vec![0.1, 2.0, 3.5]);
        assert!(list("0.1,-2").is_err());
        assert!(list("0.1,nan").is_err());
        assert!(list("a").is_err());
        assert!(list("").is_err());
        assert!(list("0").is_err());
        let e = list("0.1,1e300").unwrap_err().to_string();
        assert_eq!(e, "--x: `1e300` is outside the allowed range (0, 10] rad/s");
    }

    #[test]
    fn laws_are_parsed_in_order_and_repeats_refused() {
        assert_eq!(
            parse_laws("alos, los").unwrap(),
            vec![GuidanceKind::Alos, GuidanceKind::Los]
        );
        let e = parse_laws("ilos,ilos").unwrap_err().to_string();
        assert!(e.contains("`ilos` is listed twice"), "{e}");
        assert!(parse_laws("pid").is_err());
        assert!(parse_laws("").is_err());
    }

    #[test]
    fn defaults_and_overrides_reach_the_grids() {
        let a = args("--out x").unwrap();
        assert_eq!(a.laws.len(), 3);
        assert_eq!(a.grid(GuidanceKind::Ilos).gains, DEFAULT_KAPPAS);
        assert_eq!(a.grid(GuidanceKind::Alos).gains, DEFAULT_ADAPTATION_RATIOS);
        assert!(a.grid(GuidanceKind::Los).gains.is_empty());
        let a =
            args("--guidance ilos --kappa 3 --adaptation-ratio 2,8 --lambda 0.1 --out x").unwrap();
        assert_eq!(a.laws, vec![GuidanceKind::Ilos]);
        assert_eq!((a.kappas, a.ratios), (vec![3.0], vec![2.0, 8.0]));
        assert_eq!(a.lambdas, vec![0.1]);
        assert_eq!(a.lookaheads, DEFAULT_LOOKAHEADS);
        assert!(args("--kappa 1").is_err(), "--out is required");
        assert!(args("--kappa -1 --out x").is_err());
        assert!(crate::cmd::parse("tune-los", ["--help"]).unwrap().is_none());
        assert!(help().contains("[default: 0.5,1,2,4,8]"), "{}", help());
        assert!(help().contains("ship lengths L_pp"), "{}", help());
        // The ranges the help states are the ones the parsers apply.
        for (range, max) in [
            ("(0, 10])", MAX_LAMBDA),
            ("(0, 100])", MAX_LOOKAHEAD_LPP),
            ("(0, 1000])", MAX_GAIN),
        ] {
            assert!(help().contains(range), "{range}: {}", help());
            assert!(range.contains(&format!("{max}]")), "{range} is not {max}");
        }
        assert_eq!(a.sideslip, DEFAULT_SIDESLIP);
        let a = args("--compensate-sideslip true --out x").unwrap();
        assert_eq!(a.grid(GuidanceKind::Alos).sideslip, [true]);
        assert!(args("--compensate-sideslip yes --out x").is_err());
        assert!(args("--compensate-sideslip true,true --out x").is_err());
    }

    /// The repeated command line parses back to the same arguments.
    #[test]
    fn the_command_line_repeats_the_search() {
        let a = args("--vessel tanker --guidance alos --lambda 0.1,0.2 --out x").unwrap();
        let line = a.command_line();
        let rest = line.strip_prefix("helmsman tune-los ").expect(&line);
        assert_eq!(args(rest).unwrap(), a);
    }
}
