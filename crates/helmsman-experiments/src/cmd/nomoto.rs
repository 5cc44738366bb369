//! `helmsman nomoto`: first-order Nomoto identification from a rudder step (thesis
//! §3.1.1, Fig. 18). Prints K and T, writes the response and the fit to CSV and SVG.

use std::ffi::OsString;

use super::number;
use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, bail};
use helmsman_los::IdentificationConfig;

use crate::plot::{Figure, Panel, Series};

const USAGE: &str = "\
usage: helmsman nomoto --vessel mariner|tanker|container [--rudder DEG] [--duration S]
         [--dt S] [--out DIR]

Simulates a rudder step from the vessel's cruise state (RK4), fits the first-order Nomoto
model r(t) = e^(-t/T) r(0) + (1 - e^(-t/T)) K delta over the whole window by least
squares, and prints

  K = <value> 1/s
  T = <value> s

(K per radian of rudder). Writes DIR/nomoto_<vessel>.csv (t [s], r [rad/s], r_fit
[rad/s]) and DIR/nomoto_<vessel>.svg (response vs fit, Fig. 18 of the thesis).

options:
  --vessel NAME    mariner | tanker | container
  --rudder DEG     rudder command of the step, degrees (default 5; as in MSS a positive
                   command turns the tanker to port, so its K is negative)
  --duration S     simulated and fitted window, s (default 5000)
  --dt S           RK4 step and sampling interval, s (default 0.1)
  --out DIR        output directory (default results/nomoto)";

#[derive(Debug)]
struct Args {
    vessel: helmsman_env::VesselKind,
    settings: IdentificationConfig,
    out: PathBuf,
}

/// Parses the arguments; `Ok(None)` when help was asked for.
fn parse(args: Vec<OsString>) -> anyhow::Result<Option<Args>> {
    use lexopt::prelude::*;
    let mut parser = lexopt::Parser::from_args(args);
    let mut vessel = None;
    let mut settings = IdentificationConfig::default();
    let mut out = PathBuf::from("results/nomoto");
    while let Some(arg) = parser.next()? {
        match arg {
            Short('h') | Long("help") => return Ok(None),
            Long("vessel") => vessel = Some(crate::vessels::parse(&parser.value()?.string()?)?),
            Long("rudder") => settings.rudder = number(&mut parser, "--rudder")?.to_radians(),
            Long("duration") => settings.duration = number(&mut parser, "--duration")?,
            Long("dt") => settings.dt = number(&mut parser, "--dt")?,
            Long("out") => out = parser.value()?.into(),
            _ => return Err(arg.unexpected().into()),
        }
    }
    let Some(vessel) = vessel else {
        bail!("--vessel is required\n\n{USAGE}");
    };
    super::output_folder(&out)?;
    settings.validate().context(
        "invalid identification settings (run `helmsman nomoto --help` for the options)",
    )?;
    Ok(Some(Args {
        vessel,
        settings,
        out,
    }))
}

/// Runs the subcommand with its arguments (after the subcommand name).
pub fn run(args: Vec<OsString>) -> anyhow::Result<()> {
    let Some(args) = parse(args)? else {
        println!("{USAGE}");
        return Ok(());
    };
    let ship = helmsman_env::vessel_model(args.vessel);
    let id = crate::baselines::identification::identify(ship.as_ref(), &args.settings)
        .with_context(|| format!("identifying the {}", args.vessel.name()))?;
    let fit = id.fit;
    let time = &id.response.time;
    let r = &id.response.yaw_rate;
    let r_fit = fit.evaluate(time);

    println!(
        "{}: rudder step {} deg from the cruise state, window {} s, dt {} s",
        ship.name(),
        args.settings.rudder.to_degrees(),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn os(v: &[&str]) -> Vec<OsString> {
        v.iter().map(OsString::from).collect()
    }

    #[test]
    fn parses_options() {
        let a = parse(os(&[
            "--vessel",
            "tanker",
            "--rudder",
            "10",
            "--duration",
            "300",
        ]))
        .unwrap()
        .unwrap();
        assert_eq!(a.vessel, helmsman_env::VesselKind::Tanker);
        assert!((a.settings.rudder - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(a.settings.duration, 300.0);
        assert_eq!(a.out, PathBuf::from("results/nomoto"));
        assert!(parse(os(&["--help"])).unwrap().is_none());
        assert!(parse(os(&[])).is_err());
        assert!(parse(os(&["--vessel", "mariner", "--rudder", "0"])).is_err());
        assert!(parse(os(&["--vessel", "mariner", "--bogus"])).is_err());
        assert!(parse(os(&["--vessel", "ferry"])).is_err());
        // Windows too long or steps too fine to allocate, and unstable steps.
        for bad in [["--duration", "1e9"], ["--dt", "1e-6"], ["--dt", "5"]] {
            let mut v = vec!["--vessel", "mariner"];
            v.extend(bad);
            let e = format!("{:#}", parse(os(&v)).expect_err(bad[1]));
            assert!(e.contains("identification."), "{bad:?}: {e}");
        }
    }
}
