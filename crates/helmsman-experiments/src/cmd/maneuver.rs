//! `helmsman maneuver`: standard vessel maneuvers (rudder step, zig-zag, turning circle)
//! written to CSV, with an SVG plot (trajectory, heading, rudder) next to it.

use std::path::PathBuf;

use anyhow::{Context, bail};
use helmsman_env::VesselKind;
use helmsman_vessel::maneuver::{self, ManeuverOptions, Trajectory};
use helmsman_vessel::{Container, Current, Integrator, Mariner, Tanker, VesselError, VesselModel};

use crate::plot::{Figure, Panel, Series};

/// The maneuver to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// A rudder step held for the whole duration.
    Step,
    /// A zig-zag: the rudder reverses whenever the heading deviation reaches --heading.
    #[value(alias = "zig-zag")]
    Zigzag,
    /// A turning circle: a rudder step, with advance, transfer and tactical diameter.
    TurningCircle,
}

impl Kind {
    /// The name on the command line (and of the output files).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Step => "step",
            Self::Zigzag => "zigzag",
            Self::TurningCircle => "turning-circle",
        }
    }
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Simulates a standard maneuver from the vessel's cruise state (the Mariner at its nominal
7.7175 m/s; the tanker and the container ship at the surge equilibrium of 80 rpm, the
tanker in 200 m of water) and writes one row every --sample seconds: t, the raw state in
MSS order and units (radians, shaft in rpm), and U, to OUT/<maneuver>_<vessel>.csv (e.g.
zigzag_tanker.csv), and a plot (trajectory, heading, rudder) to OUT/<maneuver>_<vessel>.svg.";

/// The arguments of `helmsman maneuver`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    args_override_self = true,
    after_help = "\
If the vessel state diverges (the container ship capsizes at high shaft speeds with a
large rudder), the rows up to the last finite state are written and the command fails,
naming the time and the roll angle."
)]
pub struct ManeuverArgs {
    /// The maneuver.
    #[arg(value_enum)]
    pub kind: Kind,
    /// The vessel: mariner | tanker | container.
    #[arg(long, value_name = "NAME", value_parser = super::vessel)]
    pub vessel: VesselKind,
    /// Value given to the model's rudder-command input, degrees (deg; as in MSS: a
    /// positive command turns the Mariner and the container ship to starboard, the
    /// tanker to port).
    #[arg(long, value_name = "DEG", value_parser = super::number)]
    pub rudder: f64,
    /// Zig-zag only: switching heading deviation, degrees (deg) [default: |rudder|].
    #[arg(long, value_name = "DEG", value_parser = super::number)]
    pub heading: Option<f64>,
    /// Simulated time, s [default: 600; turning-circle 1500].
    #[arg(long, value_name = "S", value_parser = super::number)]
    pub duration: Option<f64>,
    /// Integration step, s.
    #[arg(long, value_name = "S", default_value_t = 0.1, value_parser = super::number)]
    pub dt: f64,
    /// Integration scheme: rk4 | euler.
    #[arg(long, value_name = "NAME", default_value_t = Integrator::Rk4,
          value_parser = |s: &str| s.parse::<Integrator>().map_err(|e| e.to_string()))]
    pub integrator: Integrator,
    /// Output interval, s, a multiple of --dt.
    #[arg(long, value_name = "S", default_value_t = 1.0, value_parser = super::number)]
    pub sample: f64,
    /// Ocean current speed, m/s (0 to 10) [default: 0].
    #[arg(long, value_name = "M_S",
          value_parser = super::bounds::CURRENT_SPEED.parser("--current-speed"))]
    pub current_speed: Option<f64>,
    /// Direction the current flows towards, degrees (deg) clockwise from north; needs
    /// --current-speed [default: 0].
    #[arg(long, value_name = "DEG", requires = "current_speed", value_parser = super::number)]
    pub current_dir: Option<f64>,
    /// Tanker only: water depth, m (≥ 18.5) [default: 200].
    #[arg(long, value_name = "M", value_parser = super::number)]
    pub depth: Option<f64>,
    /// Tanker and container only (the Mariner has no shaft): shaft speed of the cruise
    /// state and of the shaft command, rpm [default: 80].
    #[arg(long, value_name = "RPM", value_parser = super::number)]
    pub shaft_rpm: Option<f64>,
    /// Output folder: `<maneuver>_<vessel>.csv` and `<maneuver>_<vessel>.svg` are written
    /// into it.
    #[arg(long, value_name = "DIR", default_value = "results/maneuver")]
    pub out: PathBuf,
}

impl ManeuverArgs {
    /// The CSV and the SVG written into `--out`.
    #[must_use]
    pub fn outputs(&self) -> (PathBuf, PathBuf) {
        let stem = format!("{}_{}", self.kind.name(), self.vessel.name());
        (
            self.out.join(format!("{stem}.csv")),
            self.out.join(format!("{stem}.svg")),
        )
    }

    /// The refusals of options that do not apply, before any work.
    fn check(&self) -> anyhow::Result<()> {
        super::output_folder(&self.out)?;
        if self.heading.is_some() && self.kind != Kind::Zigzag {
            bail!("--heading is only used by zigzag");
        }
        Ok(())
    }
}

fn build_model(a: &ManeuverArgs) -> anyhow::Result<Box<dyn VesselModel>> {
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

/// Runs `helmsman maneuver`.
///
/// When the vessel state diverges (e.g. the container ship capsizes), the trajectory up
/// to the last finite state is written as usual and the command then fails, naming the
/// time and the roll angle.
///
/// # Errors
/// Options that do not apply, a refused model or step, a diverged state, or an
/// unwritable output.
pub fn run(a: ManeuverArgs) -> anyhow::Result<()> {
    a.check()?;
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
            a.current_dir.unwrap_or(0.0),
        ),
        initial_state: None,
        input: None,
    };
    let (csv, svg) = a.outputs();
    match simulate(m, &a, &opts) {
        Ok((trajectory, summary)) => {
            write_outputs(m, &trajectory, &summary, &csv, &svg)?;
            println!("{summary}");
            println!("wrote {} and {}", csv.display(), svg.display());
            Ok(())
        }
        Err(VesselError::Diverged(d)) => {
            write_outputs(m, &d.trajectory, &d.to_string(), &csv, &svg)?;
            let note = format!(
                "the trajectory up to t = {:.1} s is in {} and {}",
                d.time,
                csv.display(),
                svg.display()
            );
            Err(anyhow::Error::new(VesselError::Diverged(d)).context(note))
        }
        Err(e) => Err(e.into()),
    }
}

super::run_from!("maneuver", Maneuver);

/// Runs the maneuver; returns its trajectory and a one-line summary.
fn simulate(
    m: &dyn VesselModel,
    a: &ManeuverArgs,
    opts: &ManeuverOptions,
) -> Result<(Trajectory, String), VesselError> {
    let rudder = a.rudder.to_radians();
    Ok(match a.kind {
        Kind::Step => {
            let tr = maneuver::rudder_step(m, rudder, opts)?;
            let s = tr.records.last().map_or_else(String::new, |r| {
                let nu = m.velocity(&r.x);
                format!(
                    "rudder step {:+} deg: after {} s U = {:.3} m/s, r = {:+.4} deg/s, psi = {:+.2} deg",
                    a.rudder,
                    r.t,
                    r.speed,
                    nu.r.to_degrees(),
                    m.pose(&r.x).psi.to_degrees()
                )
            });
            (tr, s)
        }
        Kind::Zigzag => {
            let h = a.heading.unwrap_or(a.rudder.abs());
            let z = maneuver::zigzag(m, rudder, h.to_radians(), opts)?;
            let ov: Vec<String> = z
                .overshoots
                .iter()
                .map(|o| format!("{:.2}", o.to_degrees()))
                .collect();
            let s = format!(
                "zig-zag {}/{}: turn sign {:+}, {} reversals, overshoots [{}] deg",
                a.rudder,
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
                a.rudder,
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

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    /// The arguments of `s`, parsed as the binary parses them.
    fn parse(s: &str) -> anyhow::Result<ManeuverArgs> {
        match super::super::parse("maneuver", words(s))? {
            Some(super::super::Command::Maneuver(a)) => {
                a.check()?;
                Ok(a)
            }
            _ => anyhow::bail!("not maneuver arguments"),
        }
    }

    fn run_words(s: &str) -> anyhow::Result<()> {
        run_from(words(s))
    }

    #[test]
    fn parses_the_documented_interface() {
        let a = parse(
            "zigzag --vessel tanker --rudder 10 --heading 5 --duration 100 --dt 0.05 \
             --integrator euler --sample 0.5 --current-speed 0.5 --current-dir 90 --depth 30 \
             --shaft-rpm 70 --out x",
        )
        .unwrap();
        assert_eq!(a.kind, Kind::Zigzag);
        assert_eq!(a.vessel, VesselKind::Tanker);
        assert_eq!(
            (a.rudder, a.heading, a.duration),
            (10.0, Some(5.0), Some(100.0))
        );
        assert_eq!(
            (a.dt, a.integrator, a.sample),
            (0.05, Integrator::Euler, 0.5)
        );
        assert_eq!((a.current_speed, a.current_dir), (Some(0.5), Some(90.0)));
        assert_eq!((a.depth, a.shaft_rpm), (Some(30.0), Some(70.0)));
        assert_eq!(
            a.outputs(),
            (
                PathBuf::from("x/zigzag_tanker.csv"),
                PathBuf::from("x/zigzag_tanker.svg")
            )
        );
        let d = parse("zig-zag --vessel mariner --rudder -10").unwrap();
        assert_eq!((d.kind, d.rudder), (Kind::Zigzag, -10.0));
        assert_eq!((d.dt, d.integrator, d.sample), (0.1, Integrator::Rk4, 1.0));
        assert_eq!(d.out, PathBuf::from("results/maneuver"));
        assert!(parse("step --vessel mariner").is_err()); // no --rudder
        let e = parse("step --vessel mariner --rudder 5 --heading 3").expect_err("heading");
        assert!(
            e.to_string().contains("--heading is only used by zigzag"),
            "{e}"
        );
        assert!(parse("spin --vessel mariner --rudder 5").is_err());
        let e = parse("step --vessel mariner --rudder x").expect_err("not a number");
        assert!(
            e.to_string().contains("--rudder") && e.to_string().contains("`x`"),
            "{e}"
        );
        let e = parse("step --vessel mariner --rudder 5 --current-dir 90").expect_err("dir");
        assert!(e.to_string().contains("--current-speed"), "{e}");
        assert!(run_words("--help").is_ok());
        let m = parse("step --vessel mariner --rudder 5 --shaft-rpm 70").unwrap();
        assert!(build_model(&m).is_err());
    }

    #[test]
    fn writes_csv_and_svg() {
        let dir = std::env::temp_dir().join(format!("helmsman-maneuver-{}", std::process::id()));
        let cmd = format!(
            "zigzag --vessel container --rudder 10 --duration 60 --sample 2 --out {}",
            dir.display()
        );
        run_words(&cmd).unwrap();
        let text = std::fs::read_to_string(dir.join("zigzag_container.csv")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t,u,v,r,x,y,psi,p,phi,delta,n,U");
        assert_eq!(lines.len(), 1 + 31); // t = 0, 2, ..., 60
        assert!(lines[1].starts_with("0,8.37667"));
        let svg = std::fs::read_to_string(dir.join("zigzag_container.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("Trajectory"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn an_out_that_is_a_file_and_unstable_steps_are_refused() {
        let dir = std::env::temp_dir().join(format!("helmsman-maneuver-dt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("run.csv");
        std::fs::write(&file, "kept").unwrap();
        let e = run_words(&format!(
            "step --vessel mariner --rudder 5 --out {}",
            file.display()
        ))
        .expect_err("a file");
        assert!(
            e.to_string().contains("an existing file, not a folder"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
        let out = dir.join("out");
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
            let e = format!("{:#}", run_words(&cmd).expect_err(bad));
            assert!(e.contains("maneuver"), "{bad}: {e}");
            assert!(!out.exists(), "{bad}: wrote the output folder");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_capsize_names_time_and_roll_and_keeps_the_trajectory_so_far() {
        let dir = std::env::temp_dir().join(format!("helmsman-capsize-{}", std::process::id()));
        let cmd = format!(
            "turning-circle --vessel container --rudder 10 --shaft-rpm 160 --duration 1500 --out {}",
            dir.display()
        );
        let out = dir.join("turning-circle_container.csv");
        let e = format!("{:#}", run_words(&cmd).expect_err("capsizes"));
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
