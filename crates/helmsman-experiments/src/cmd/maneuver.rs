//! `helmsman maneuver`: standard vessel maneuvers (rudder step, zig-zag, turning circle)
//! written to CSV, with an SVG plot (trajectory, heading, rudder) next to it.

use std::ffi::OsString;

use super::number;
use std::path::PathBuf;

use anyhow::{Context, bail};
use helmsman_env::VesselKind;
use helmsman_vessel::maneuver::{self, ManeuverOptions, Trajectory};
use helmsman_vessel::{Container, Current, Integrator, Mariner, Tanker, VesselError, VesselModel};

use crate::plot::{Figure, Panel, Series};

const USAGE: &str = "\
usage: helmsman maneuver step|zigzag|turning-circle --vessel mariner|tanker|container
         --rudder DEG [--heading DEG] [--duration S] [--dt S] [--integrator rk4|euler]
         [--sample S] [--current-speed M_S --current-dir DEG] [--depth M] [--shaft-rpm RPM]
         --out FILE.csv

Simulates a standard maneuver from the vessel's cruise state (the Mariner at its nominal
7.7175 m/s; the tanker and the container ship at the surge equilibrium of 80 rpm, the
tanker in 200 m of water) and writes one row every --sample seconds: t, the raw state in
MSS order and units (radians, shaft in rpm), and U. A plot goes to FILE.svg.

options:
  --vessel NAME          mariner | tanker | container
  --rudder DEG           value given to the model's rudder-command input, degrees (as in
                         MSS: a positive command turns the Mariner and the container ship
                         to starboard, the tanker to port)
  --heading DEG          zig-zag switching heading deviation, degrees (default: |rudder|)
  --duration S           simulated time, s (default 600; turning-circle 1500)
  --dt S                 integration step, s (default 0.1)
  --integrator NAME      rk4 | euler (default rk4)
  --sample S             output interval, s, a multiple of dt (default 1)
  --current-speed M_S    ocean current speed, 0 to 10 m/s (default 0)
  --current-dir DEG      direction the current flows towards, degrees clockwise from
                         north (default 0)
  --depth M              tanker only: water depth, m (>= 18.5; default 200)
  --shaft-rpm RPM        tanker/container: shaft speed of the cruise state and of the
                         shaft command, rpm (default 80)
  --out FILE.csv         output CSV (required; the plot goes beside it as FILE.svg, so
                         the CSV may not end in .svg)

If the vessel state diverges (the container ship capsizes at high shaft speeds with a
large rudder), the rows up to the last finite state are written and the command fails,
naming the time and the roll angle.";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Step,
    ZigZag,
    TurningCircle,
}

#[derive(Debug)]
struct Args {
    kind: Kind,
    vessel: VesselKind,
    rudder_deg: f64,
    heading_deg: Option<f64>,
    duration: Option<f64>,
    dt: f64,
    integrator: Integrator,
    sample: f64,
    current_speed: Option<f64>,
    current_dir_deg: Option<f64>,
    depth: Option<f64>,
    shaft_rpm: Option<f64>,
    out: PathBuf,
}

/// Parses the arguments; `Ok(None)` when help was asked for.
fn parse(args: Vec<OsString>) -> anyhow::Result<Option<Args>> {
    use lexopt::prelude::*;
    let mut parser = lexopt::Parser::from_args(args);
    let mut kind = None;
    let mut vessel = None;
    let mut rudder_deg = None;
    let mut a = Args {
        kind: Kind::Step,
        vessel: VesselKind::Mariner,
        rudder_deg: 0.0,
        heading_deg: None,
        duration: None,
        dt: 0.1,
        integrator: Integrator::Rk4,
        sample: 1.0,
        current_speed: None,
        current_dir_deg: None,
        depth: None,
        shaft_rpm: None,
        out: PathBuf::new(),
    };
    let mut out = None;
    while let Some(arg) = parser.next()? {
        match arg {
            Short('h') | Long("help") => return Ok(None),
            Value(v) if kind.is_none() => {
                kind = Some(match v.to_str() {
                    Some("step") => Kind::Step,
                    Some("zigzag" | "zig-zag") => Kind::ZigZag,
                    Some("turning-circle") => Kind::TurningCircle,
                    _ => bail!(
                        "unknown maneuver `{}` (expected step, zigzag or turning-circle)",
                        v.to_string_lossy()
                    ),
                });
            }
            Long("vessel") => vessel = Some(crate::vessels::parse(&parser.value()?.string()?)?),
            Long("rudder") => rudder_deg = Some(number(&mut parser, "--rudder")?),
            Long("heading") => a.heading_deg = Some(number(&mut parser, "--heading")?),
            Long("duration") => a.duration = Some(number(&mut parser, "--duration")?),
            Long("dt") => a.dt = number(&mut parser, "--dt")?,
            Long("integrator") => {
                a.integrator = parser.value()?.string()?.parse().context("--integrator")?;
            }
            Long("sample") => a.sample = number(&mut parser, "--sample")?,
            Long("current-speed") => {
                let b = &super::bounds::CURRENT_SPEED;
                a.current_speed = Some(super::bounds::bounded(&mut parser, "--current-speed", b)?);
            }
            Long("current-dir") => {
                a.current_dir_deg = Some(number(&mut parser, "--current-dir")?);
            }
            Long("depth") => a.depth = Some(number(&mut parser, "--depth")?),
            Long("shaft-rpm") => a.shaft_rpm = Some(number(&mut parser, "--shaft-rpm")?),
            Long("out") => out = Some(PathBuf::from(parser.value()?)),
            _ => return Err(arg.unexpected().into()),
        }
    }
    a.kind = kind.context("missing maneuver: step, zigzag or turning-circle")?;
    a.vessel = vessel.context("missing --vessel mariner|tanker|container")?;
    a.rudder_deg = rudder_deg.context("missing --rudder DEG")?;
    a.out = out.context("missing --out FILE.csv")?;
    super::output_file(&a.out)?;
    if a.out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        bail!(
            "--out {}: the CSV cannot have the plot's extension .svg (the plot is written \
             beside the CSV, as FILE.svg); name the CSV e.g. {}",
            a.out.display(),
            a.out.with_extension("csv").display()
        );
    }
    if a.heading_deg.is_some() && a.kind != Kind::ZigZag {
        bail!("--heading is only used by zigzag");
    }
    if a.current_dir_deg.is_some() && a.current_speed.is_none() {
        bail!("--current-dir needs --current-speed");
    }
    Ok(Some(a))
}

fn build_model(a: &Args) -> anyhow::Result<Box<dyn VesselModel>> {
    Ok(match a.vessel {
        VesselKind::Mariner => {
            if a.depth.is_some() {
                bail!("--depth applies to the tanker only");
            }
            if a.shaft_rpm.is_some() {
                bail!(
                    "the Mariner model has no shaft (--shaft-rpm applies to tanker and container)"
                );
            }
            Box::new(Mariner::new())
        }
        VesselKind::Tanker => Box::new(Tanker::with_cruise(
            a.shaft_rpm.unwrap_or(Tanker::NOMINAL_RPM),
            a.depth.unwrap_or(Tanker::NOMINAL_DEPTH),
        )?),
        VesselKind::Container => {
            if a.depth.is_some() {
                bail!("--depth applies to the tanker only");
            }
            Box::new(Container::with_cruise(
                a.shaft_rpm.unwrap_or(Container::NOMINAL_RPM),
            )?)
        }
    })
}

/// Runs the subcommand with its arguments (after the subcommand name).
///
/// When the vessel state diverges (e.g. the container ship capsizes), the trajectory up
/// to the last finite state is written as usual and the command then fails, naming the
/// time and the roll angle.
pub fn run(args: Vec<OsString>) -> anyhow::Result<()> {
    let parsed = parse(args)
        .context("invalid arguments (run `helmsman maneuver --help` for the options)")?;
    let Some(a) = parsed else {
        println!("{USAGE}");
        return Ok(());
    };
    let model = build_model(&a)?;
    let m = model.as_ref();
    let default_duration = if a.kind == Kind::TurningCircle {
        1500.0
    } else {
        600.0
    };
    let opts = ManeuverOptions {
        duration: a.duration.unwrap_or(default_duration),
        dt: a.dt,
        integrator: a.integrator,
        sample: a.sample,
        current: Current::from_degrees(
            a.current_speed.unwrap_or(0.0),
            a.current_dir_deg.unwrap_or(0.0),
        ),
        initial_state: None,
        input: None,
    };
    let svg = a.out.with_extension("svg");
    match simulate(m, &a, &opts) {
        Ok((trajectory, summary)) => {
            write_outputs(m, &trajectory, &summary, &a.out, &svg)?;
            println!("{summary}");
            println!("wrote {} and {}", a.out.display(), svg.display());
            Ok(())
        }
        Err(VesselError::Diverged(d)) => {
            write_outputs(m, &d.trajectory, &d.to_string(), &a.out, &svg)?;
            let note = format!(
                "the trajectory up to t = {:.1} s is in {} and {}",
                d.time,
                a.out.display(),
                svg.display()
            );
            Err(anyhow::Error::new(VesselError::Diverged(d)).context(note))
        }
        Err(e) => Err(e.into()),
    }
}

/// Runs the maneuver; returns its trajectory and a one-line summary.
fn simulate(
    m: &dyn VesselModel,
    a: &Args,
    opts: &ManeuverOptions,
) -> Result<(Trajectory, String), VesselError> {
    let rudder = a.rudder_deg.to_radians();
    Ok(match a.kind {
        Kind::Step => {
            let tr = maneuver::rudder_step(m, rudder, opts)?;
            let s = tr.records.last().map_or_else(String::new, |r| {
                let nu = m.velocity(&r.x);
                format!(
                    "rudder step {:+} deg: after {} s U = {:.3} m/s, r = {:+.4} deg/s, psi = {:+.2} deg",
                    a.rudder_deg,
                    r.t,
                    r.speed,
                    nu.r.to_degrees(),
                    m.pose(&r.x).psi.to_degrees()
                )
            });
            (tr, s)
        }
        Kind::ZigZag => {
            let h = a.heading_deg.unwrap_or(a.rudder_deg.abs());
            let z = maneuver::zigzag(m, rudder, h.to_radians(), opts)?;
            let ov: Vec<String> = z
                .overshoots
                .iter()
                .map(|o| format!("{:.2}", o.to_degrees()))
                .collect();
            let s = format!(
                "zig-zag {}/{}: turn sign {:+}, {} reversals, overshoots [{}] deg",
                a.rudder_deg,
                h,
                z.turn_sign,
                z.switch_times.len(),
                ov.join(", ")
            );
            (z.trajectory, s)
        }
        Kind::TurningCircle => {
            let tc = maneuver::turning_circle(m, rudder, opts)?;
            let f = |v: Option<f64>| v.map_or("not reached".to_owned(), |d| format!("{d:.1} m"));
            let s = format!(
                "turning circle {:+} deg: advance {}, transfer {}, tactical diameter {}, \
                 final radius {:.1} m",
                a.rudder_deg,
                f(tc.advance),
                f(tc.transfer),
                f(tc.tactical_diameter),
                tc.final_radius
            );
            (tc.trajectory, s)
        }
    })
}

/// Writes the trajectory CSV to `out` and its plot to `svg`, each atomically (temporary
/// file, fsync, rename).
fn write_outputs(
    m: &dyn VesselModel,
    trajectory: &Trajectory,
    caption: &str,
    out: &std::path::Path,
    svg: &std::path::Path,
) -> anyhow::Result<()> {
    let mut csv = Vec::new();
    trajectory
        .write_csv(&mut csv)
        .with_context(|| format!("writing {}", out.display()))?;
    // Through a temporary file and a rename: a failed rerun keeps the previous CSV.
    let text = String::from_utf8(csv).context("the trajectory CSV is not UTF-8")?;
    crate::report::write_text(out, &text)?;
    plot(m, trajectory, caption, svg)
}

fn plot(
    m: &dyn VesselModel,
    tr: &Trajectory,
    caption: &str,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let col = |n: &str| tr.column(n).unwrap_or_default();
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let t = col("t");
    let rudder_cmd: Vec<f64> = if m.name() == "mariner" {
        // MSS's Mariner negates its input: the rudder follows -ui.
        col("delta_c")
            .into_iter()
            .map(|c| -c.to_degrees())
            .collect()
    } else {
        deg(col("delta_c"))
    };
    let cmd_label = if m.name() == "mariner" {
        "command (-ui)"
    } else {
        "command"
    };
    let fig = Figure::new(vec![
        Panel::new("Trajectory", "east [m]", "north [m]")
            .equal_aspect()
            .with(Series::line(m.name(), &col("y"), &col("x"))),
        Panel::new("Heading", "time [s]", "psi [deg]").with(Series::line(
            "psi",
            &t,
            &deg(col("psi")),
        )),
        Panel::new("Rudder", "time [s]", "angle [deg]")
            .with(Series::line("delta", &t, &deg(col("delta"))))
            .with(Series::dashed(cmd_label, &t, &rudder_cmd)),
    ])
    .columns(3)
    .caption(caption);
    fig.write_svg(path)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<OsString> {
        s.split_whitespace().map(OsString::from).collect()
    }

    #[test]
    fn parses_the_documented_interface() {
        let a = parse(args(
            "zigzag --vessel tanker --rudder 10 --heading 5 --duration 100 --dt 0.05 \
             --integrator euler --sample 0.5 --current-speed 0.5 --current-dir 90 --depth 30 \
             --shaft-rpm 70 --out x.csv",
        ))
        .unwrap()
        .unwrap();
        assert_eq!(a.kind, Kind::ZigZag);
        assert_eq!(a.vessel, VesselKind::Tanker);
        assert_eq!(
            (a.rudder_deg, a.heading_deg, a.duration),
            (10.0, Some(5.0), Some(100.0))
        );
        assert_eq!(
            (a.dt, a.integrator, a.sample),
            (0.05, Integrator::Euler, 0.5)
        );
        assert_eq!(
            (a.current_speed, a.current_dir_deg),
            (Some(0.5), Some(90.0))
        );
        assert_eq!((a.depth, a.shaft_rpm), (Some(30.0), Some(70.0)));
        assert!(parse(args("step --vessel mariner --rudder 5")).is_err()); // no --out
        assert!(
            parse(args(
                "step --vessel mariner --rudder 5 --heading 3 --out a.csv"
            ))
            .is_err()
        );
        assert!(parse(args("spin --vessel mariner --rudder 5 --out a.csv")).is_err());
        assert!(parse(args("step --vessel mariner --rudder x --out a.csv")).is_err());
        assert!(parse(args("--help")).unwrap().is_none());
        let m = parse(args(
            "step --vessel mariner --rudder 5 --shaft-rpm 70 --out a.csv",
        ))
        .unwrap()
        .unwrap();
        assert!(build_model(&m).is_err());
    }

    #[test]
    fn writes_csv_and_svg() {
        let dir = std::env::temp_dir().join(format!("helmsman-maneuver-{}", std::process::id()));
        let out = dir.join("zz.csv");
        let cmd = format!(
            "zigzag --vessel container --rudder 10 --duration 60 --sample 2 --out {}",
            out.display()
        );
        run(args(&cmd)).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t,u,v,r,x,y,psi,p,phi,delta,n,U");
        assert_eq!(lines.len(), 1 + 31); // t = 0, 2, ..., 60
        assert!(lines[1].starts_with("0,8.37667"));
        let svg = std::fs::read_to_string(out.with_extension("svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("Trajectory"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_csv_may_not_take_the_plots_name_and_unstable_steps_are_refused() {
        let e = parse(args("step --vessel mariner --rudder 5 --out run.SVG"))
            .expect_err("svg")
            .to_string();
        assert!(e.contains("--out run.SVG") && e.contains("run.csv"), "{e}");
        let dir = std::env::temp_dir().join(format!("helmsman-maneuver-dt-{}", std::process::id()));
        let out = dir.join("step.csv");
        for bad in [
            "--dt 1000",
            "--dt 2",
            "--duration 1e9",
            "--duration 1e7 --sample 1",
        ] {
            let cmd = format!(
                "step --vessel mariner --rudder 5 {bad} --out {}",
                out.display()
            );
            let e = format!("{:#}", run(args(&cmd)).expect_err(bad));
            assert!(e.contains("maneuver"), "{bad}: {e}");
            assert!(!out.exists(), "{bad}: wrote a CSV");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_capsize_names_time_and_roll_and_keeps_the_trajectory_so_far() {
        let dir = std::env::temp_dir().join(format!("helmsman-capsize-{}", std::process::id()));
        let out = dir.join("capsize.csv");
        let cmd = format!(
            "turning-circle --vessel container --rudder 10 --shaft-rpm 160 --duration 1500 --out {}",
            out.display()
        );
        let e = format!("{:#}", run(args(&cmd)).expect_err("capsizes"));
        assert!(
            e.contains("diverged at t = ") && e.contains("capsized: roll"),
            "{e}"
        );
        assert!(e.contains(&out.display().to_string()), "{e}");
        let text = std::fs::read_to_string(&out).expect("trajectory so far");
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
            .collect();
        let last = rows.last().expect("rows");
        assert!(rows.len() > 2 && last[0] < 1500.0, "{} rows", rows.len());
        assert!(last.iter().all(|v| v.is_finite()));
        // Column 8 is phi (t,u,v,r,x,y,psi,p,phi,...): the last row is the capsized state.
        assert!(last[8].abs() > helmsman_vessel::CAPSIZE_ROLL, "{last:?}");
        assert!(out.with_extension("svg").is_file());
        std::fs::remove_dir_all(&dir).ok();
    }
}
