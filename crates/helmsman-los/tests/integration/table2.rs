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

/// One Table 2 run of the tanker under `cfg`, the cascade called every second
/// (through `command` when it is memoryless and `memoryless` is set).
pub fn table2_run(
    cfg: &LosVesselConfig,
    current: Current,
    memoryless: bool,
) -> Vec<ClosedLoopSample> {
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
        memoryless_command: memoryless,
    };
    simulate(&m, &x, &mut tracker, &mut ap, &opts).unwrap()
}

fn mean_abs(run: &[ClosedLoopSample]) -> f64 {
    run.iter().map(|s| s.y_e.abs()).sum::<f64>() / run.len() as f64
}

/// The shipped tunings leave the PD law's linear range at a few degrees of heading
/// error, (|K| δ_max / T) / λ² (the error at which (T/|K|) λ² ψ̃ reaches δ_max), so it
/// flies every LOS turn hard over; the actuator-aware tuning keeps the rudder off its
/// limit for most of the run, with no larger cross-track error, under both currents.
#[test]
fn actuator_aware_tanker_is_seldom_hard_over() {
    let m = Tanker::new();
    let lim = m.rudder_limit();
    let nomoto = identified(m.name()).fit.model;
    let linear = |c: &LosVesselConfig| {
        let l = c.effective_lambda(nomoto, lim);
        nomoto.k.abs() * lim / nomoto.t / (l * l)
    };
    for file in ["los.toml", "los-tuned-straight.toml"] {
        assert!(linear(&config(file)) < 3f64.to_radians(), "{file}");
    }
    let fixed = config("los-actuator.toml");
    assert!((linear(&fixed) - 0.3).abs() < 1e-12);
    assert!((fixed.effective_lambda(nomoto, lim) - 0.0199).abs() < 1e-3);
    for current in [Current::NONE, Current::from_degrees(0.9, 45.0)] {
        let before = table2_run(&config("los-tuned-straight.toml"), current, true);
        for memoryless in [true, false] {
            let r = table2_run(&fixed, current, memoryless);
            let (share, mean) = (hard_over_share(&r, lim), mean_abs(&r));
            eprintln!(
                "los-actuator.toml, {:.1} m/s, memoryless {memoryless}: hard over {:.0} %, mean |y_e| {mean:.0} m (tuned: {:.0} %, {:.0} m)",
                current.speed,
                100.0 * share,
                100.0 * hard_over_share(&before, lim),
                mean_abs(&before)
            );
            assert!(share < 1.0 / 3.0, "{share}");
            assert!(mean < mean_abs(&before) + 10.0, "{mean}");
        }
    }
}

/// The shipped tunings as the experiments run them (printed for the docs).
#[test]
fn tanker_table2_hard_over_share() {
    let lim = Tanker::new().rudder_limit();
    for file in ["los.toml", "los-tuned-straight.toml"] {
        for current in [Current::NONE, Current::from_degrees(0.9, 45.0)] {
            let r = table2_run(&config(file), current, true);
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
