//! The tanker on the thesis's Table 2 waypoint path, as the straight-line experiment
//! runs it (start at the NED origin heading north, 355 m off and 126° off the first
//! leg; circle of acceptance 2 L_pp; 1 s control interval; 3000 s).

use crate::harness::{ClosedLoopOptions, ClosedLoopSample, autopilot, hard_over_share, simulate};
use crate::vessels::identified;
use helmsman_los::{LosConfig, LosVesselConfig};
use helmsman_path::{PathTracker, WaypointPath};
use helmsman_vessel::{Current, Tanker, VesselModel};

fn config(file: &str) -> LosVesselConfig {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(file);
    LosConfig::load(&p).unwrap().tanker
}

/// One Table 2 run of the tanker under `cfg`, stepping the cascade every second.
pub fn table2_run(cfg: &LosVesselConfig, current: Current) -> Vec<ClosedLoopSample> {
    let m = Tanker::new();
    let mut cfg = *cfg;
    cfg.nomoto = Some(identified(m.name()).fit.model);
    let mut ap = autopilot(&m, &cfg).unwrap();
    let mut x = m.cruise_state();
    let nu = m.velocity(&x);
    let mut pose = m.pose(&x);
    (pose.north, pose.east, pose.psi) = (0.0, 0.0, 0.0);
    m.set_pose_velocity(&mut x, pose, nu);
    let mut tracker =
        PathTracker::waypoint(WaypointPath::thesis_table2(), Some(2.0 * m.length())).unwrap();
    let opts = ClosedLoopOptions {
        dt: 1.0,
        substeps: 10,
        duration: 3000.0,
        current,
        measured_sideslip: true,
    };
    simulate(&m, &x, &mut tracker, &mut ap, &opts).unwrap()
}

fn mean_abs(run: &[ClosedLoopSample]) -> f64 {
    run.iter().map(|s| s.y_e.abs()).sum::<f64>() / run.len() as f64
}

#[test]
fn tanker_table2_hard_over_share() {
    let lim = Tanker::new().rudder_limit();
    for file in ["los.toml", "los-tuned-straight.toml"] {
        for current in [Current::NONE, Current::from_degrees(0.9, 45.0)] {
            let r = table2_run(&config(file), current);
            eprintln!(
                "{file} current {:.1}: hard over {:.0} %, mean |y_e| {:.0} m, {} s",
                current.speed,
                100.0 * hard_over_share(&r, lim),
                mean_abs(&r),
                r.last().unwrap().t
            );
        }
    }
}
