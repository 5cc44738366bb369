use super::*;
use crate::baselines::{LosPolicy, autopilot, los_autopilot};
use crate::evaluation::{benchmark_path, eval_env, run_eval, scenario};
use crate::plan::training_env;
use crate::tuning::Grid;

fn quick() -> ExperimentConfig {
    let mut cfg = ExperimentConfig::from_file(&resolve(Path::new(
        "configs/experiments/straight-line.toml",
    )))
    .expect("shipped config parses");
    cfg.make_quick();
    cfg
}

/// The benchmark score of `tuning` on the Mariner at 0 m/s as the experiment computes
/// it: an autopilot built (and identified) from the tuning, stepped by `for_env`.
fn direct(cfg: &ExperimentConfig, tuning: &LosVesselConfig) -> f64 {
    let env_cfg = training_env(
        cfg,
        VesselKind::Mariner,
        &cfg.train.variants[0],
        TrainCurrent::None,
    )
    .expect("env");
    let mut env = eval_env(&env_cfg, &benchmark_path(cfg, VesselKind::Mariner)).expect("env");
    let ap = autopilot(VesselKind::Mariner, tuning, Path::new("test")).expect("autopilot");
    let mut pol = LosPolicy::for_env(ap, env_cfg.dt);
    let sc = scenario(cfg, Current::default(), false);
    run_eval(&mut env, &mut pol, &sc)
        .expect("eval")
        .metrics
        .cumulative_gaussian_reward
}

#[test]
fn shipped_point_scores_what_the_experiment_reports_for_los() {
    let cfg = quick();
    let shipped = los_config(Path::new(LOS_CONFIG)).expect("los.toml");
    let ship = vessel_tuning(&shipped, VesselKind::Mariner);
    let base = identified(VesselKind::Mariner, &ship).expect("identification");
    assert!(ship.nomoto.is_none() && base.nomoto.is_some());
    let grid = Grid {
        guidance: GuidanceKind::Los,
        lambdas: &[ship.lambda, 0.05],
        lookaheads: &[ship.lookahead_lpp],
        gains: &[],
        sideslip: &[],
    };
    let still = Current::default();
    let pts = sweep(
        &cfg,
        VesselKind::Mariner,
        TrainCurrent::None,
        &[still],
        &base,
        &grid.points(),
    )
    .expect("sweep runs");
    assert_eq!(pts.len(), 2);
    // The shipped tuning's benchmark score, as the tables compute it (identified anew).
    let env_cfg = training_env(
        &cfg,
        VesselKind::Mariner,
        &cfg.train.variants[0],
        TrainCurrent::None,
    )
    .expect("env");
    let mut env = eval_env(&env_cfg, &benchmark_path(&cfg, VesselKind::Mariner)).expect("env");
    let mut los = LosPolicy::new(los_autopilot(VesselKind::Mariner).expect("los"));
    let table = run_eval(&mut env, &mut los, &scenario(&cfg, still, false)).expect("eval");
    assert_eq!(
        pts[0].benchmark,
        vec![table.metrics.cumulative_gaussian_reward]
    );
    // Returns are bounded by one point per step (quick: 200-step validation episodes,
    // 300 s benchmark), and the tuning matters.
    for p in &pts {
        assert!(p.validation.is_finite() && p.validation <= 200.0, "{p:?}");
        assert!((0.0..=301.0).contains(&p.benchmark[0]), "{p:?}");
    }
    assert_ne!(pts[0].validation, pts[1].validation);
}

/// An ILOS and an ALOS point score what their tuned file, read back and built as the
/// experiment builds a reference row, scores; and their states matter (they differ
/// from plain LOS at the same λ and Δ).
#[test]
fn tuned_files_say_what_was_scored() {
    let cfg = quick();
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
        let p = sweep(
            &cfg,
            VesselKind::Mariner,
            TrainCurrent::None,
            &[Current::default()],
            &base,
            &[at],
        )
        .expect("sweep")
        .remove(0);
        let chosen = Chosen {
            vessel: VesselKind::Mariner,
            scale,
            at,
            config: at.config(&shipped.mariner, scale),
            validation: vec![(TrainCurrent::None, p.validation)],
            benchmark: vec![(0.0, p.benchmark[0])],
        };
        let text = tuned_file("# test\n", &shipped, &[chosen]).expect("file");
        let back = LosConfig::from_toml_str(&text).expect("reads back");
        assert_eq!(back.mariner.guidance, guidance);
        assert_eq!(back.mariner.compensate_sideslip, compensate_sideslip);
        assert_eq!(direct(&cfg, &back.mariner), p.benchmark[0], "{text}");
        scores.push(p.validation);
    }
    assert_ne!(scores[0], scores[1]);
    assert_ne!(scores[0], scores[2]);
}
