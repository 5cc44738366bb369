//! Closed-loop LOS runs of the three vessels: start 500 m to starboard of a northbound
//! straight line, heading along it, no current. Prints the time to within 10 m of the
//! line (and staying there), the overshoot and the final error.
//!
//! ```text
//! cargo run -p helmsman-los --example closed_loop --release
//! cargo run -p helmsman-los --example closed_loop --release -- --lambda 0.05 --lookahead 2.5 --feedforward full --csv out
//! ```
//! Options override the shipped tuning (`LosConfig::default()`) for all vessels. `--path table2` or
//! `--path table3` follows the thesis's benchmark paths instead (Table 2 waypoints,
//! Table 3 spline; doubled for the tanker), starting on the path (plus `--offset` to
//! starboard) with the path heading, and adds mean and max |y_e| to the table;
//! `--integral` turns on integral action (PID); `--guidance los|ilos|alos` picks the law;
//! `--acceptance A` switches Table 2 waypoints within A·L_pp of the segment's end;
//! `--dt S` sets the control interval (default 0.1 s; RK4 steps stay 0.1 s).

#[path = "../tests/integration/harness.rs"]
mod harness;

use harness::{ClosedLoopOptions, autopilot, convergence, simulate};
use helmsman_los::{GuidanceKind, LosConfig, YawRateFeedforward};
use helmsman_path::{PathTracker, ProjectionOptions, SplinePath, Tracker, WaypointPath};
use helmsman_vessel::{Container, Mariner, Tanker, VesselModel};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut lambda = None;
    let mut lookahead = None;
    let mut feedforward = None;
    let mut csv_dir = None;
    let mut offset = 500.0;
    let mut duration = 3000.0;
    let mut only = None;
    let mut path_kind = String::from("line");
    let mut offset_given = false;
    let mut acceptance_lpp: Option<f64> = None;
    let mut integral = None;
    let mut guidance = None;
    let mut dt = 0.1;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--lambda" => lambda = Some(val()?.parse::<f64>()?),
            "--lookahead" => lookahead = Some(val()?.parse::<f64>()?),
            "--feedforward" => {
                feedforward = Some(match val()?.as_str() {
                    "none" => YawRateFeedforward::None,
                    "path-rate" => YawRateFeedforward::PathRate,
                    "full" => YawRateFeedforward::Full,
                    o => return Err(format!("unknown feed-forward {o}").into()),
                })
            }
            "--offset" => {
                offset = val()?.parse()?;
                offset_given = true;
            }
            "--path" => path_kind = val()?,
            "--acceptance" => acceptance_lpp = Some(val()?.parse()?),
            "--integral" => integral = Some(true),
            "--dt" => dt = val()?.parse()?,
            "--guidance" => {
                guidance = Some(match val()?.as_str() {
                    "los" => GuidanceKind::Los,
                    "ilos" => GuidanceKind::Ilos,
                    "alos" => GuidanceKind::Alos,
                    o => return Err(format!("unknown guidance {o}").into()),
                })
            }
            "--duration" => duration = val()?.parse()?,
            "--vessel" => only = Some(val()?),
            "--csv" => csv_dir = Some(std::path::PathBuf::from(val()?)),
            o => return Err(format!("unknown option {o}").into()),
        }
    }
    // The shipped tunings (equal to the repository's `configs/los.toml`, a unit test checks).
    let config = LosConfig::default();
    let models: [Box<dyn VesselModel>; 3] = [
        Box::new(Mariner::new()),
        Box::new(Tanker::new()),
        Box::new(Container::new()),
    ];
    if path_kind != "line" && !offset_given {
        offset = 0.0;
    }
    println!(
        "| vessel | λ (rad/s) | Δ/L_pp | feed-forward | K (1/s) | T (s) | first < 10 m (s) | stays < 10 m from (s) | overshoot (m) | max after (m) | final (m) | mean abs y_e (m) | max abs y_e after 600 s (m) | end (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for m in &models {
        if only.as_deref().is_some_and(|o| o != m.name()) {
            continue;
        }
        let mut c = *config.vessel(m.name())?;
        if let Some(l) = lambda {
            c.lambda = l;
        }
        if let Some(l) = lookahead {
            c.lookahead_lpp = l;
        }
        if let Some(f) = feedforward {
            c.feedforward = f;
        }
        if let Some(i) = integral {
            c.integral = i;
        }
        if let Some(g) = guidance {
            c.guidance = g;
        }
        let mut ap = autopilot(m.as_ref(), &c)?;
        let scale = if m.name() == "tanker" { 2.0 } else { 1.0 };
        let mut tracker = match path_kind.as_str() {
            "line" => PathTracker::waypoint(
                WaypointPath::new(vec![[-1000.0, 0.0], [100_000.0, 0.0]])?,
                None,
            )?,
            "table2" => PathTracker::waypoint(
                WaypointPath::thesis_table2().scaled(scale)?,
                acceptance_lpp.map(|a| a * m.length()),
            )?,
            "table3" => PathTracker::projection(
                SplinePath::thesis_table3(scale)?,
                ProjectionOptions::default(),
            )?,
            o => return Err(format!("unknown path {o}").into()),
        };
        let (p0, gamma0) = if path_kind == "line" {
            ([0.0, 0.0], 0.0)
        } else {
            let pt = tracker.path().eval(tracker.path().range().0);
            (pt.position, pt.gamma_p())
        };
        let mut x = m.cruise_state();
        let mut pose = m.pose(&x);
        pose.north = p0[0] - offset * gamma0.sin();
        pose.east = p0[1] + offset * gamma0.cos();
        pose.psi = gamma0;
        let nu = m.velocity(&x);
        m.set_pose_velocity(&mut x, pose, nu);
        let opts = ClosedLoopOptions {
            duration,
            dt,
            substeps: (dt / 0.1).round().max(1.0) as usize,
            ..Default::default()
        };
        let run = simulate(m.as_ref(), &x, &mut tracker, &mut ap, &opts)?;
        let cv = convergence(&run, 10.0).ok_or("empty run")?;
        let f = |o: Option<f64>| o.map_or("never".to_string(), |v| format!("{v:.0}"));
        let mean_abs = run.iter().map(|s| s.y_e.abs()).sum::<f64>() / run.len() as f64;
        let max_late = run
            .iter()
            .filter(|s| s.t >= 600.0)
            .map(|s| s.y_e.abs())
            .fold(0.0, f64::max);
        println!(
            "| {} | {} | {} | {:?} | {:.4} | {:.2} | {} | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.2} | {:.0} |",
            m.name(),
            c.lambda,
            c.lookahead_lpp,
            c.feedforward,
            ap.autopilot().nomoto().k,
            ap.autopilot().nomoto().t,
            f(cv.first_within),
            f(cv.settled),
            cv.overshoot,
            cv.max_after_settled,
            cv.final_abs,
            mean_abs,
            max_late,
            run.last().map_or(0.0, |s| s.t)
        );
        if let Some(dir) = &csv_dir {
            std::fs::create_dir_all(dir)?;
            let mut w = std::io::BufWriter::new(std::fs::File::create(
                dir.join(format!("{}.csv", m.name())),
            )?);
            writeln!(w, "t,north,east,psi,r,rudder,rudder_command,y_e,psi_d")?;
            for s in &run {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{}",
                    s.t, s.north, s.east, s.psi, s.r, s.rudder, s.rudder_command, s.y_e, s.psi_d
                )?;
            }
        }
    }
    Ok(())
}
