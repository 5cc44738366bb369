//! The suite's scoring in lockstep against the same episodes one after the other.

use helmsman_env::{EvalResult, PathConfig, StartPose};
use helmsman_los::GuidanceKind;
use std::path::Path;

use super::{Controller, Episode, LANES, cell_episodes, classical, run_on_lanes};
use crate::baselines::{los_config, vessel_tuning};
use crate::study::plan::{self, Plan, PlanOptions, RowKind};
use crate::study::{file, shipped};
use crate::workspace::{LOS_CONFIG, resolve};

/// Debug text: equal for equal bits (f64's shortest round-trip form, −0 kept).
fn text<T: std::fmt::Debug>(t: &T) -> String {
    format!("{t:?}")
}

/// The quick straight-line study's plan.
fn quick_plan() -> Plan {
    let r = file::load(&resolve(&shipped("straight-line"))).expect("study");
    let opts = PlanOptions {
        quick: true,
        ..PlanOptions::default()
    };
    plan::plan(&r, &opts).expect("plans")
}

/// Every baseline row's autopilot in cell `ci`, and the shipped tuning with ILOS and
/// ALOS guidance (autopilots with states).
fn controllers(plan: &Plan, ci: usize) -> Vec<helmsman_los::LosAutopilot> {
    let cell = &plan.cells[ci];
    let shipped = vessel_tuning(
        &los_config(Path::new(LOS_CONFIG)).expect("los"),
        cell.vessel,
    );
    let mut tunings: Vec<_> = plan
        .rows
        .iter()
        .filter_map(|r| match &r.kind {
            RowKind::Fixed(cfg) => Some(Plan::fixed_tuning(cfg, cell)),
            _ => None,
        })
        .collect();
    for guidance in [GuidanceKind::Ilos, GuidanceKind::Alos] {
        tunings.push(helmsman_los::LosVesselConfig {
            guidance,
            ..shipped
        });
    }
    tunings
        .iter()
        .map(|t| classical(cell, t, Path::new("(test)")).expect("autopilot"))
        .collect()
}

#[test]
fn lockstep_scoring_has_the_bits_of_one_episode_after_the_other() {
    let plan = quick_plan();
    // A short path whose end some starts reach early, others not within the limit.
    let short = PathConfig {
        waypoints: vec![[0.0, 0.0], [400.0, 0.0], [700.0, 300.0]],
        ..PathConfig::default()
    };
    let mut checked = 0;
    for ci in [0, plan.cells.len() - 1] {
        let cell = &plan.cells[ci];
        let eps = cell_episodes(&plan, cell).expect("episodes");
        let near = |north, east, psi| Episode {
            start: StartPose { north, east, psi },
            current: cell.current,
        };
        let on_short = vec![
            near(350.0, 20.0, 0.0),
            near(0.0, -60.0, 0.3),
            near(600.0, 150.0, 0.8),
            near(100.0, 400.0, 2.5),
            near(650.0, 260.0, 0.75),
            near(-300.0, 0.0, 0.0),
            near(200.0, -30.0, -0.2),
        ];
        let report = &eps.report[..eps.report.len().min(5)];
        let selection = &eps.selection[..eps.selection.len().min(4)];
        let groups: [(&PathConfig, &[Episode]); 3] = [
            (&short, &on_short),
            (&cell.path, report),
            (&cell.fitting.path, selection),
        ];
        let limit = 150.0;
        for ap in controllers(&plan, ci) {
            let c = Controller::Classical(ap);
            let keep = |r: EvalResult| r;
            let alone = run_on_lanes(&plan, cell, &c, limit, &groups, 1, keep).expect("alone");
            let ends: Vec<_> = alone[0].iter().map(|r| r.metrics.steps).collect();
            assert!(
                alone[0]
                    .iter()
                    .any(|r| r.metrics.reached_end && r.metrics.steps < 100),
                "{}: an episode ends early on the short path: {ends:?}",
                cell.title
            );
            let lengths: std::collections::BTreeSet<_> = ends.iter().collect();
            assert!(lengths.len() >= 3, "{}: lengths {ends:?}", cell.title);
            for lanes in [3, LANES] {
                let got =
                    run_on_lanes(&plan, cell, &c, limit, &groups, lanes, keep).expect("lanes");
                assert_eq!(got.len(), alone.len());
                for (g, (got, want)) in got.iter().zip(&alone).enumerate() {
                    assert_eq!(got.len(), want.len());
                    for (k, (a, b)) in got.iter().zip(want).enumerate() {
                        assert_eq!(
                            text(a),
                            text(b),
                            "{}, {lanes} lanes, group {g}, episode {k}",
                            cell.title
                        );
                    }
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} controllers");
}
