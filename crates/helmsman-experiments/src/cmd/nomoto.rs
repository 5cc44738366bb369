//! `helmsman nomoto`: first-order Nomoto identification from a rudder step (thesis
//! §3.1.1, Fig. 18). Prints K and T, writes the response and the fit to CSV and SVG.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use helmsman_los::IdentificationConfig;

use crate::plot::{Figure, Panel, Series};

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Simulates a rudder step from the vessel's cruise state (RK4), fits the first-order Nomoto
model r(t) = e^(-t/T) r(0) + (1 - e^(-t/T)) K delta over the whole window by least
squares, and prints

  K = <value> 1/s
  T = <value> s

(K per radian of rudder). Writes OUT/nomoto_<vessel>.csv (t [s], r [rad/s], r_fit
[rad/s]) and OUT/nomoto_<vessel>.svg (response vs fit, Fig. 18 of the thesis).";

/// The arguments of `helmsman nomoto`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct NomotoArgs {
    /// The vessel: mariner | tanker | container.
    #[arg(long, value_name = "NAME", value_parser = super::vessel)]
    pub vessel: helmsman_env::VesselKind,
    /// Rudder command of the step, degrees (deg; as in MSS a positive command turns the
    /// tanker to port, so its K is negative).
    #[arg(long, value_name = "DEG", default_value_t = 5.0, value_parser = super::number)]
    pub rudder: f64,
    /// Simulated and fitted window, s.
    #[arg(long, value_name = "S", default_value_t = 5000.0, value_parser = super::number)]
    pub duration: f64,
    /// RK4 step and sampling interval, s.
    #[arg(long, value_name = "S", default_value_t = 0.1, value_parser = super::number)]
    pub dt: f64,
    /// Output folder: `nomoto_<vessel>.csv` and `nomoto_<vessel>.svg` are written into
    /// it.
    #[arg(long, value_name = "DIR", default_value = "results/nomoto")]
    pub out: PathBuf,
}

impl NomotoArgs {
    /// The identification settings of the options, checked.
    ///
    /// # Errors
    /// An `--out` that is a file, or settings outside their bounds.
    pub fn settings(&self) -> anyhow::Result<IdentificationConfig> {
        super::output_folder(&self.out)?;
        let settings = IdentificationConfig {
            rudder: self.rudder.to_radians(),
            duration: self.duration,
            dt: self.dt,
        };
        settings.validate().context(
            "invalid identification settings (run `helmsman nomoto --help` for the options)",
        )?;
        Ok(settings)
    }
}

/// Runs `helmsman nomoto`.
///
/// # Errors
/// Settings outside their bounds, a failed fit, or an unwritable output.
pub fn run(a: NomotoArgs) -> anyhow::Result<()> {
    let settings = a.settings()?;
    let args = Args {
        vessel: a.vessel,
        settings,
        out: a.out,
    };
    let ship = helmsman_env::vessel_model(args.vessel);
    let id = crate::baselines::identification::identify(ship.as_ref(), &args.settings)
        .with_context(|| format!("identifying the {}", args.vessel.name()))?;
    let fit = id.fit;
    let time = &id.response.time;
    let r = &id.response.yaw_rate;
    let r_fit = fit.evaluate(time);

    // The step the fit divides by is the one the model applied (saturated at its limit).
    // Degrees rounded to 1e-9, so that a radian round trip prints as typed (60, not 59.99…).
    let deg = |rad: f64| (rad.to_degrees() * 1e9).round() / 1e9;
    let (asked, applied) = (deg(args.settings.rudder), deg(id.response.rudder));
    let step = if (asked - applied).abs() > 1e-9 {
        format!("{asked} deg commanded, saturated by the model at {applied} deg")
    } else {
        format!("{applied} deg")
    };
    println!(
        "{}: rudder step {step} from the cruise state, window {} s, dt {} s",
        ship.name(),
        args.settings.duration,
        args.settings.dt
    );
    println!("K = {:.4} 1/s", fit.model.k);
    println!("T = {:.4} s", fit.model.t);
    println!(
        "rms residual = {:.3e} rad/s ({:.2} % of max |r|), {} samples, {} LM iterations",
        fit.rms_residual,
        100.0 * fit.relative_residual,
        time.len(),
        fit.iterations
    );

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let csv_path = args.out.join(format!("nomoto_{}.csv", ship.name()));
    let mut csv = String::from("t,r,r_fit\n");
    for ((t, r), f) in time.iter().zip(r).zip(&r_fit) {
        let _ = writeln!(csv, "{t},{r:e},{f:e}");
    }
    // Through a temporary file and a rename: a failed rerun keeps the previous CSV.
    crate::report::write_text(&csv_path, &csv)?;

    let svg_path = csv_path.with_extension("svg");
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    Figure::new(vec![
        Panel::new(
            &format!(
                "{}: yaw rate after a {}° rudder step",
                ship.name(),
                args.settings.rudder.to_degrees()
            ),
            "time [s]",
            "yaw rate r [deg/s]",
        )
        .with(Series::line("vessel", time, &deg(r)))
        .with(Series::dashed(
            &format!(
                "Nomoto K = {:.4} 1/s, T = {:.2} s",
                fit.model.k, fit.model.t
            ),
            time,
            &deg(&r_fit),
        )),
    ])
    .write_svg(&svg_path)
    .with_context(|| format!("writing {}", svg_path.display()))?;
    println!("wrote {} and {}", csv_path.display(), svg_path.display());
    Ok(())
}

/// The checked arguments.
struct Args {
    vessel: helmsman_env::VesselKind,
    settings: IdentificationConfig,
    out: PathBuf,
}

super::run_from!("nomoto", Nomoto);

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(v: &[&str]) -> anyhow::Result<NomotoArgs> {
        match super::super::parse("nomoto", v)? {
            Some(super::super::Command::Nomoto(a)) => {
                a.settings()?;
                Ok(a)
            }
            _ => anyhow::bail!("not nomoto arguments"),
        }
    }

    #[test]
    fn parses_options() {
        let a = parse(&["--vessel", "tanker", "--rudder", "10", "--duration", "300"]).unwrap();
        assert_eq!(a.vessel, helmsman_env::VesselKind::Tanker);
        let s = a.settings().unwrap();
        assert!((s.rudder - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.duration, 300.0);
        assert_eq!(a.out, PathBuf::from("results/nomoto"));
        let d = parse(&["--vessel", "mariner", "--rudder", "-5"]).unwrap();
        assert_eq!((d.rudder, d.duration, d.dt), (-5.0, 5000.0, 0.1));
        assert!(run_from(["--help"]).is_ok());
        assert!(parse(&[]).is_err());
        assert!(parse(&["--vessel", "mariner", "--rudder", "0"]).is_err());
        assert!(parse(&["--vessel", "mariner", "--bogus"]).is_err());
        assert!(parse(&["--vessel", "ferry"]).is_err());
        // Windows too long or steps too fine to allocate, and unstable steps.
        for bad in [["--duration", "1e9"], ["--dt", "1e-6"], ["--dt", "5"]] {
            let mut v = vec!["--vessel", "mariner"];
            v.extend(bad);
            let e = format!("{:#}", parse(&v).expect_err(bad[1]));
            assert!(e.contains("identification."), "{bad:?}: {e}");
        }
    }
}
