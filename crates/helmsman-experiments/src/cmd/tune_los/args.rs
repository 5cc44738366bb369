//! The arguments of `helmsman tune-los` and its help text (the default grids are the
//! constants of [`crate::tuning`], printed from them).

use anyhow::{Context, Result, bail};
use helmsman_env::VesselKind;
use helmsman_los::{GuidanceKind, MAX_LAMBDA, MAX_LOOKAHEAD_LPP};
use std::ffi::OsString;
use std::path::PathBuf;

use crate::tuning::{
    DEFAULT_ADAPTATION_RATIOS, DEFAULT_KAPPAS, DEFAULT_LAMBDAS, DEFAULT_LOOKAHEADS,
    DEFAULT_SIDESLIP, Grid, law_name, parse_law,
};
use crate::vessels;

/// A list of numbers as the options take them: `0.05,0.1`.
fn list(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// A list of booleans as the option takes them: `false,true`.
fn bools(v: &[bool]) -> String {
    v.iter().map(bool::to_string).collect::<Vec<_>>().join(",")
}

/// The help text.
pub fn help() -> String {
    format!(
        "usage: helmsman tune-los [--config FILE] [--vessel NAME]... [--guidance LAWS]
    [--lambda L1,L2,...] [--lookahead-lpp D1,D2,...] [--kappa K1,K2,...]
    [--adaptation-ratio R1,R2,...] [--compensate-sideslip B1,B2] --out DIR

Grids LOS, ILOS and ALOS on the fixed validation episodes of the experiment's training
environment (the episodes that select the learned agents; never the benchmark path) and
writes per law the tuning with the best mean validation return over the training
currents; the benchmark path is scored for reference only.

  --config FILE             experiment (default configs/experiments/straight-line.toml)
  --vessel NAME             mariner, container or tanker; repeatable (default: the experiment's)
  --guidance LAWS           laws to grid, from los,ilos,alos (default all three)
  --lambda L,...            heading poles λ, rad/s (default {})
  --lookahead-lpp D,...     lookaheads Δ in ship lengths L_pp (default {})
  --kappa K,...             ILOS integral gains κ, m/s (default {})
  --adaptation-ratio R,...  ALOS adaptation gain γ = R·U/(4Δ²), U the cruise speed
                            (R = 1 damps the linearised loop critically; default {})
  --compensate-sideslip B,...  ILOS and ALOS also subtract the measured sideslip (true)
                            or not, as MSS's laws (false); default {}
  --out DIR                 writes tune-los.csv, tune-los.md and <law>-tuned.toml there",
        list(&DEFAULT_LAMBDAS),
        list(&DEFAULT_LOOKAHEADS),
        list(&DEFAULT_KAPPAS),
        list(&DEFAULT_ADAPTATION_RATIOS),
        bools(&DEFAULT_SIDESLIP)
    )
}

/// Parsed arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct Args {
    /// Experiment config.
    pub config: PathBuf,
    /// Vessels (empty: the experiment's).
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

/// The next option value as a string.
fn value(p: &mut lexopt::Parser) -> Result<String> {
    use lexopt::ValueExt as _;
    Ok(p.value()?.string()?)
}

/// Parses the arguments; `Ok(None)` when help was asked for.
pub fn parse(args: Vec<OsString>) -> Result<Option<Args>> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let mut a = Args {
        config: PathBuf::from("configs/experiments/straight-line.toml"),
        vessels: Vec::new(),
        laws: vec![GuidanceKind::Los, GuidanceKind::Ilos, GuidanceKind::Alos],
        lambdas: DEFAULT_LAMBDAS.to_vec(),
        lookaheads: DEFAULT_LOOKAHEADS.to_vec(),
        kappas: DEFAULT_KAPPAS.to_vec(),
        ratios: DEFAULT_ADAPTATION_RATIOS.to_vec(),
        sideslip: DEFAULT_SIDESLIP.to_vec(),
        out: PathBuf::new(),
    };
    let mut out = None::<PathBuf>;
    while let Some(arg) = p.next()? {
        match arg {
            Long("config") => a.config = PathBuf::from(value(&mut p)?),
            Long("vessel") => a.vessels.push(vessels::parse(&value(&mut p)?)?),
            Long("guidance") => a.laws = parse_laws(&value(&mut p)?)?,
            Long("lambda") => {
                a.lambdas = parse_list("--lambda", &value(&mut p)?, MAX_LAMBDA, "rad/s")?;
            }
            Long("lookahead-lpp") => {
                let v = value(&mut p)?;
                a.lookaheads = parse_list("--lookahead-lpp", &v, MAX_LOOKAHEAD_LPP, "L_pp")?;
            }
            Long("kappa") => a.kappas = parse_list("--kappa", &value(&mut p)?, MAX_GAIN, "m/s")?,
            Long("adaptation-ratio") => {
                let v = value(&mut p)?;
                a.ratios = parse_list("--adaptation-ratio", &v, MAX_GAIN, "(ratio)")?;
            }
            Long("compensate-sideslip") => a.sideslip = parse_bools(&value(&mut p)?)?,
            Long("out") => out = Some(PathBuf::from(value(&mut p)?)),
            Short('h') | Long("help") => return Ok(None),
            other => return Err(other.unexpected().into()),
        }
    }
    let Some(out) = out else {
        bail!("--out is required\n\n{}", help())
    };
    crate::cmd::output_folder(&out)?;
    a.out = out;
    Ok(Some(a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Result<Option<Args>> {
        parse(s.split_whitespace().map(OsString::from).collect())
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
        let a = args("--out x").unwrap().unwrap();
        assert_eq!(a.laws.len(), 3);
        assert_eq!(a.grid(GuidanceKind::Ilos).gains, DEFAULT_KAPPAS);
        assert_eq!(a.grid(GuidanceKind::Alos).gains, DEFAULT_ADAPTATION_RATIOS);
        assert!(a.grid(GuidanceKind::Los).gains.is_empty());
        let a = args("--guidance ilos --kappa 3 --adaptation-ratio 2,8 --lambda 0.1 --out x")
            .unwrap()
            .unwrap();
        assert_eq!(a.laws, vec![GuidanceKind::Ilos]);
        assert_eq!((a.kappas, a.ratios), (vec![3.0], vec![2.0, 8.0]));
        assert_eq!(a.lambdas, vec![0.1]);
        assert_eq!(a.lookaheads, DEFAULT_LOOKAHEADS);
        assert!(args("--kappa 1").is_err(), "--out is required");
        assert!(args("--kappa -1 --out x").is_err());
        assert!(args("--help").unwrap().is_none());
        assert!(help().contains("(default 0.5,1,2,4,8)"), "{}", help());
        assert_eq!(a.sideslip, DEFAULT_SIDESLIP);
        let a = args("--compensate-sideslip true --out x").unwrap().unwrap();
        assert_eq!(a.grid(GuidanceKind::Alos).sideslip, [true]);
        assert!(args("--compensate-sideslip yes --out x").is_err());
        assert!(args("--compensate-sideslip true,true --out x").is_err());
    }
}
