//! `evaluate_batch` against `evaluate` run episode after episode on one environment:
//! every result bit for bit (trajectories, metrics, termination), episodes of different
//! lengths and ends, and the same first error.

use helmsman_env::{
    BatchEnv, EnvError, EvalResult, EvalScenario, PathFollowingEnv, Policy, ResidualBase,
    StartPose, StepInfo, evaluate, evaluate_batch,
};
use helmsman_vessel::Current;

use crate::batch::config;

/// A heading-hold law with an integral of the cross-track error (a state, cleared at
/// reset). What it does is chosen at its first action from where the episode starts:
/// heading east, it leaves the rudder amidships and the vessel gets lost; from north
/// −7 m it answers NaN after 5 s, from north −9 m two components after 5 s.
struct Holding {
    sign: f64,
    sum: f64,
    mode: Option<Mode>,
}

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Hold,
    Lost,
    Nan,
    Wide,
}

impl Holding {
    fn new(sign: f64) -> Self {
        Self {
            sign,
            sum: 0.0,
            mode: None,
        }
    }
}

impl Policy<StepInfo> for Holding {
    fn act(&mut self, _: &[f64], info: &StepInfo) -> Vec<f64> {
        let north = info.pose.north;
        let mode = *self.mode.get_or_insert(if info.pose.psi > 1.0 {
            Mode::Lost
        } else if north == -7.0 {
            Mode::Nan
        } else if north == -9.0 {
            Mode::Wide
        } else {
            Mode::Hold
        });
        self.sum += info.path.eps[1];
        let a = (self.sign * (-2.0 * info.heading_error - 40.0 * info.velocity.r)
            - 1e-4 * self.sum)
            .clamp(-1.0, 1.0);
        match mode {
            Mode::Lost => vec![0.0],
            Mode::Nan if info.time > 5.0 => vec![f64::NAN],
            Mode::Wide if info.time > 5.0 => vec![a, 0.0],
            _ => vec![a],
        }
    }

    fn reset(&mut self) {
        self.sum = 0.0;
        self.mode = None;
    }
}

fn scenario(north: f64, east: f64, psi: f64, time_limit: f64, speed: f64) -> EvalScenario {
    EvalScenario {
        start: StartPose { north, east, psi },
        current: Current {
            speed,
            direction: 0.7,
        },
        time_limit,
        ..EvalScenario::default()
    }
}

/// Debug text: equal for equal bits (f64's shortest round-trip form, −0 kept).
fn text<T: std::fmt::Debug>(t: &T) -> String {
    format!("{t:?}")
}

/// An environment of model `kind` on the short legs; with `residual`, acting as a
/// correction of half the rudder limit on a [`Holding`] base of its own.
fn env(kind: usize, residual: bool) -> PathFollowingEnv {
    let env = PathFollowingEnv::new(config(kind, false, 10)).unwrap();
    if !residual {
        return env;
    }
    let base = Holding::new(env.rudder_sign());
    env.with_residual_base(ResidualBase::new(Box::new(base), 0.5).unwrap())
}

/// The batch's results (in scenario order) or its error, on `lanes` sub-environments.
fn batched(
    kind: usize,
    residual: bool,
    lanes: usize,
    scenarios: &[EvalScenario],
) -> Result<Vec<EvalResult>, EnvError> {
    let envs = (0..lanes).map(|_| env(kind, residual)).collect();
    let mut batch = BatchEnv::from_envs(envs).unwrap();
    let sign = batch.envs()[0].rudder_sign();
    let mut policies: Vec<Holding> = (0..lanes).map(|_| Holding::new(sign)).collect();
    let mut out: Vec<Option<EvalResult>> = vec![None; scenarios.len()];
    evaluate_batch(&mut batch, &mut policies, scenarios, |k, r| {
        assert!(out[k].replace(r).is_none(), "episode {k} reported twice");
    })?;
    Ok(out
        .into_iter()
        .map(|r| r.expect("every episode reported"))
        .collect())
}

/// `evaluate` episode after episode on one environment and one policy.
fn alone(
    kind: usize,
    residual: bool,
    scenarios: &[EvalScenario],
) -> Result<Vec<EvalResult>, EnvError> {
    let mut env = env(kind, residual);
    let mut policy = Holding::new(env.rudder_sign());
    scenarios
        .iter()
        .map(|s| evaluate(&mut env, &mut policy, s))
        .collect()
}

#[test]
fn batched_evaluations_equal_lone_ones_bit_for_bit() {
    let scenarios = [
        scenario(0.0, 0.0, 0.0, 200.0, 0.0),
        scenario(60.0, 150.0, 1.5, 200.0, 0.5),
        scenario(10.0, -40.0, 0.3, 20.0, 1.0),
        scenario(0.0, 80.0, -0.4, 200.0, 0.9),
        scenario(30.0, 20.0, 0.1, 45.0, 0.2),
        scenario(0.0, -120.0, 0.8, 200.0, 1.4),
        scenario(-20.0, 5.0, 0.0, 7.0, 0.0),
        scenario(90.0, 100.0, 1.2, 200.0, 0.0),
        scenario(5.0, 60.0, -0.2, 90.0, 0.6),
    ];
    for (kind, residual) in [(0, false), (2, false), (1, true)] {
        let want = alone(kind, residual, &scenarios).unwrap();
        let ends: Vec<_> = want.iter().map(|r| r.termination.clone()).collect();
        let steps: std::collections::BTreeSet<_> = want.iter().map(|r| r.metrics.steps).collect();
        assert!(
            want.iter().any(|r| r.metrics.reached_end),
            "model {kind} (residual {residual}): {ends:?}"
        );
        assert!(
            want.iter().any(|r| !r.metrics.reached_end
                && r.metrics.duration < 20.0 - 1e-9
                && r.metrics.steps < 20),
            "model {kind} (residual {residual}): no episode lost early: {ends:?}"
        );
        assert!(
            steps.len() >= 4,
            "model {kind} (residual {residual}): lengths {steps:?}"
        );
        // Fewer lanes than episodes (lanes start new episodes), as many, and more.
        for lanes in [1, 3, 9, 12] {
            let got = batched(kind, residual, lanes, &scenarios).unwrap();
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(
                    text(g),
                    text(w),
                    "model {kind} (residual {residual}), {lanes} lanes, episode {k}"
                );
            }
        }
    }
}

#[test]
fn a_batch_fails_with_the_first_error_of_the_lone_runs() {
    let ok = scenario(0.0, 0.0, 0.0, 60.0, 0.3);
    let nan = scenario(-7.0, 10.0, 0.0, 60.0, 0.3);
    let wide = scenario(-9.0, 10.0, 0.0, 60.0, 0.3);
    let invalid = scenario(0.0, 0.0, 0.0, -1.0, 0.3);
    for set in [
        vec![ok, ok, nan, ok, wide, invalid],
        vec![ok, wide, ok, nan, ok],
        vec![ok, ok, ok, invalid, nan],
        vec![invalid],
    ] {
        let want = alone(0, false, &set).expect_err("a lone run fails");
        for lanes in [1, 2, 4] {
            let got = batched(0, false, lanes, &set).expect_err("the batch fails");
            assert_eq!(text(&got), text(&want), "{lanes} lanes");
        }
    }
    let mut batch = BatchEnv::new(config(0, false, 10), 2).unwrap();
    let mut one = vec![Holding::new(1.0)];
    assert!(evaluate_batch(&mut batch, &mut one, &[ok], |_, _| {}).is_err());
    assert!(
        evaluate_batch(
            &mut batch,
            &mut [Holding::new(1.0), Holding::new(1.0)],
            &[],
            |_, _| { panic!("no episode") }
        )
        .is_ok()
    );
}
