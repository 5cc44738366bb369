use super::*;
use crate::tuning::Grid;

/// The quick straight-line study's plan.
fn quick() -> Plan {
    let resolved = crate::study::file::load(&crate::workspace::resolve(&crate::study::shipped(
        "straight-line",
    )))
    .expect("shipped study parses");
    let opts = crate::study::plan::PlanOptions {
        quick: true,
        ..crate::study::plan::PlanOptions::default()
    };
    crate::study::plan::plan(&resolved, &opts).expect("plans")
}

/// The benchmark score of `tuning` from the thesis's start in `cell`, as the study
/// scores a fixed baseline: an autopilot built (and identified) from the tuning.
fn direct(plan: &Plan, cell: &Cell, tuning: &LosVesselConfig) -> f64 {
    let ap = classical(cell, tuning, Path::new("test")).expect("autopilot");
    let c = Controller::Classical(ap);
    mean_reward(&score(plan, cell, &c, Set::ThesisStart, &[thesis_episode(cell)]).expect("runs"))
}

#[test]
fn the_shipped_point_scores_what_the_study_scores_for_its_los_row() {
    let plan = quick();
    let cell = &plan.cells[0];
    let eps = cell_episodes(&plan, cell).expect("episodes");
    let shipped = los_config(Path::new(LOS_CONFIG)).expect("los.toml");
    let ship = vessel_tuning(&shipped, cell.vessel);
    let base = identified(cell.vessel, &ship).expect("identification");
    assert!(ship.nomoto.is_none() && base.nomoto.is_some());
    let grid = Grid {
        guidance: GuidanceKind::Los,
        lambdas: &[ship.lambda, 0.05],
        lookaheads: &[ship.lookahead_lpp],
        gains: &[],
        sideslip: &[],
    };
    let pts = sweep(&plan, cell, &eps, &base, &grid.points()).expect("sweep runs");
    assert_eq!(pts.len(), 2);
    // The shipped tuning as the study's fixed LOS row runs it (identified anew).
    let c = Controller::Classical(classical(cell, &ship, Path::new("test")).expect("los"));
    let selection = score(&plan, cell, &c, Set::Selection, &eps.selection).expect("runs");
    assert_eq!(pts[0].validation, mean_reward(&selection));
    assert_eq!(pts[0].benchmark, vec![direct(&plan, cell, &ship)]);
    // Returns are bounded by one point per step of the quick episodes, and the tuning
    // matters.
    let steps = plan
        .episodes
        .report_time_limit
        .max(plan.episodes.selection_time_limit);
    for p in &pts {
        assert!(p.validation.is_finite() && p.validation <= steps, "{p:?}");
        assert!((0.0..=steps + 1.0).contains(&p.benchmark[0]), "{p:?}");
    }
    assert_ne!(pts[0].validation, pts[1].validation);
}

/// An ILOS and an ALOS point score what their tuned file, read back and built as the
/// study builds a fixed row, scores; and their states matter (they differ from plain
/// LOS at the same λ and Δ).
#[test]
fn tuned_files_say_what_was_scored() {
    let plan = quick();
    let cell = &plan.cells[0];
    assert_eq!(cell.vessel, VesselKind::Mariner);
    let eps = cell_episodes(&plan, cell).expect("episodes");
    let shipped = LosConfig::default();
    let base = identified(VesselKind::Mariner, &shipped.mariner).expect("identification");
    let scale = vessel_scale(VesselKind::Mariner);
    // The Mariner's cruise speed is about 7.7 m/s (15 knots), L_pp 160.93 m.
    assert!((7.0..8.5).contains(&scale.cruise_speed), "{scale:?}");
    let mut scores = Vec::new();
    for (guidance, gain, compensate_sideslip) in [
        (GuidanceKind::Los, None, false),
        (GuidanceKind::Ilos, Some(4.0), false),
        (GuidanceKind::Alos, Some(16.0), true),
    ] {
        let at = Tuning {
            guidance,
            lambda: 0.15,
            lookahead_lpp: 2.0,
            gain,
            compensate_sideslip,
        };
        let p = sweep(&plan, cell, &eps, &base, &[at])
            .expect("sweep")
            .remove(0);
        let chosen = Chosen {
            vessel: VesselKind::Mariner,
            scale,
            at,
            config: at.config(&shipped.mariner, scale),
            validation: vec![("0 m/s".into(), p.validation)],
            benchmark: vec![(cell.current.speed, p.benchmark[0])],
        };
        let text = tuned_file("# test\n", &shipped, &[chosen]).expect("file");
        let back = LosConfig::from_toml_str(&text).expect("reads back");
        assert_eq!(back.mariner.guidance, guidance);
        assert_eq!(back.mariner.compensate_sideslip, compensate_sideslip);
        assert_eq!(direct(&plan, cell, &back.mariner), p.benchmark[0], "{text}");
        scores.push(p.validation);
    }
    assert_ne!(scores[0], scores[1]);
    assert_ne!(scores[0], scores[2]);
}
