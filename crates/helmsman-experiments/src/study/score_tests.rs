//! The suite's scoring in lockstep against the same episodes one after the other.

use helmsman_env::{EvalResult, PathConfig, StartPose};
use helmsman_los::GuidanceKind;
use std::path::Path;

use super::{Controller, Episode, LANES, Set, cell_episodes, classical, run_on_lanes, score};
use crate::baselines::{los_config, vessel_tuning};
use crate::evaluation::suite::RunScore;
use crate::study::evaluate::baseline;
use crate::study::plan::{self, Plan, PlanOptions, RowKind};
use crate::study::tune::CellTuning;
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

/// The shipped straight-line results' scores of `row` on `set` in `cell`, by episode.
fn shipped_scores(cell: &str, row: &str, set: &str) -> Vec<[f64; 5]> {
    let csv = std::fs::read_to_string(resolve(Path::new("docs/results/straight-line/runs.csv")))
        .expect("shipped runs");
    csv.lines()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[0] == cell && f[1] == row && f[4] == set)
        .enumerate()
        .map(|(k, f)| {
            assert_eq!(f[5], k.to_string(), "episodes in order");
            std::array::from_fn(|i| f[6 + i].parse().expect("number"))
        })
        .collect()
}

/// The baselines' scores, run in lockstep on the first report and selection episodes of
/// two cells of the straight-line study, are the shipped ones bit for bit (those were
/// scored one episode after the other): the fixed LOS and the tuned ILOS and ALOS, with
/// the tunings the shipped study found.
#[test]
fn lockstep_scores_are_the_shipped_one_by_one_scores() {
    let r = file::load(&resolve(&shipped("straight-line"))).expect("study");
    let plan = plan::plan(&r, &PlanOptions::default()).expect("plans");
    let mut compared = 0;
    for slug in ["mariner-0ms", "container-0p9ms"] {
        let cell = plan.cells.iter().find(|c| c.slug == slug).expect("cell");
        let record = resolve(Path::new(&format!(
            "docs/results/straight-line/tuning/{slug}.toml"
        )));
        let tuning: CellTuning =
            toml::from_str(&std::fs::read_to_string(record).expect("tuning")).expect("parses");
        let eps = cell_episodes(&plan, cell).expect("episodes");
        for name in ["LOS", "ILOS (tuned)", "ALOS (tuned)"] {
            let row = plan.rows.iter().find(|r| r.name == name).expect("row");
            let ap = baseline(row, cell, &tuning)
                .expect("builds")
                .expect("a baseline");
            let c = Controller::Classical(ap);
            for (set, episodes) in [(Set::Report, &eps.report), (Set::Selection, &eps.selection)] {
                let want = shipped_scores(slug, name, set.name());
                let got = score(&plan, cell, &c, set, &episodes[..3]).expect("scores");
                for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                    let RunScore {
                        reward,
                        mean_abs_ye,
                        rudder_travel,
                        hard_over_fraction,
                        final_abs_ye,
                    } = *g;
                    let g = [
                        reward,
                        mean_abs_ye,
                        rudder_travel,
                        hard_over_fraction,
                        final_abs_ye,
                    ];
                    assert_eq!(
                        g.map(f64::to_bits),
                        w.map(f64::to_bits),
                        "{slug}, {name}, {} episode {k}: {g:?} against {w:?}",
                        set.name()
                    );
                    compared += 1;
                }
            }
        }
    }
    assert_eq!(compared, 2 * 3 * 2 * 3);
}
