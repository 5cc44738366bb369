//! Residual actions: a correction added to a base controller's action.

use helmsman_env::{
    ConfigError, Env, EnvConfig, EnvError, PathFollowingEnv, Policy, ResidualBase, StepInfo,
};

/// A stateful base: a heading law on the true path errors plus a term that grows with
/// the steps since its last reset, so a base that is not reset changes the episode.
#[derive(Default)]
struct Counting {
    steps: u32,
}

impl Policy<StepInfo> for Counting {
    fn act(&mut self, _obs: &[f64], info: &StepInfo) -> Vec<f64> {
        self.steps += 1;
        let psi_r = (-info.path.eps[1] / 300.0).atan();
        let law = -2.0 * (info.heading_error - psi_r) - 40.0 * info.velocity.r;
        vec![(law + 1e-3 * f64::from(self.steps)).clamp(-1.0, 1.0)]
    }

    fn reset(&mut self) {
        self.steps = 0;
    }
}

/// A base that returns a fixed vector.
struct Fixed(Vec<f64>);

impl Policy<StepInfo> for Fixed {
    fn act(&mut self, _obs: &[f64], _info: &StepInfo) -> Vec<f64> {
        self.0.clone()
    }
}

fn residual_env(base: Box<dyn Policy<StepInfo> + Send + Sync>, authority: f64) -> PathFollowingEnv {
    PathFollowingEnv::new(EnvConfig::default())
        .unwrap()
        .with_residual_base(ResidualBase::new(base, authority).unwrap())
}

/// The rudder commands and rewards of one episode of `steps` steps from `seed`.
fn run(
    env: &mut PathFollowingEnv,
    seed: u64,
    steps: usize,
    act: &mut dyn Policy<StepInfo>,
) -> Vec<(f64, f64)> {
    act.reset();
    let (mut obs, mut info) = env.reset(seed).unwrap();
    let mut out = Vec::new();
    for _ in 0..steps {
        let a = act.act(&obs, &info);
        let s = env.step(&a).unwrap();
        out.push((s.info.rudder_command, s.reward));
        if s.terminated || s.truncated {
            break;
        }
        (obs, info) = (s.observation, s.info);
    }
    out
}

#[test]
fn a_zero_correction_is_the_base_controller_bit_for_bit_in_every_episode() {
    let mut plain = PathFollowingEnv::new(EnvConfig::default()).unwrap();
    let mut residual = residual_env(Box::new(Counting::default()), 0.3);
    for seed in [3, 4] {
        let want = run(&mut plain, seed, 300, &mut Counting::default());
        // Two episodes in a row: the base is reset at every episode start.
        for _ in 0..2 {
            let got = run(&mut residual, seed, 300, &mut Fixed(vec![0.0]));
            assert_eq!(got, want, "seed {seed}");
        }
    }
}

#[test]
fn the_correction_is_scaled_by_the_authority_and_the_sum_clipped_to_the_limit() {
    // base 0.6, κ = 0.5: a = 0.4 → 0.8; a = 1 → 1.1 → 1; a = −1 → 0.1; a = 3 (clipped
    // to 1 first) → 1; a = −3 → 0.1.
    for (a, applied) in [(0.4, 0.8), (1.0, 1.0), (-1.0, 0.1), (3.0, 1.0), (-3.0, 0.1)] {
        let mut env = residual_env(Box::new(Fixed(vec![0.6])), 0.5);
        env.reset(1).unwrap();
        let s = env.step(&[a]).unwrap();
        let want = applied * s.info.rudder_limit;
        assert!(
            (s.info.rudder_command - want).abs() < 1e-12,
            "a = {a}: δ_c = {} rad, want {want}",
            s.info.rudder_command
        );
        assert_eq!(s.info.action_clipped, a.abs() > 1.0, "a = {a}");
    }
}

#[test]
fn an_unusable_base_action_is_an_error_not_a_rudder_command() {
    for (base, got) in [(vec![f64::NAN], 1), (vec![], 0), (vec![0.1, 0.2], 2)] {
        let mut env = residual_env(Box::new(Fixed(base)), 0.5);
        env.reset(1).unwrap();
        match env.step(&[0.0]) {
            Err(EnvError::BaseAction { got: g, .. }) => assert_eq!(g, got),
            other => panic!("want BaseAction, got {other:?}"),
        }
    }
}

#[test]
fn the_authority_must_be_positive_and_at_most_two_rudder_limits() {
    for k in [0.0, -0.1, 2.01, f64::NAN, f64::INFINITY] {
        let e = ResidualBase::new(Box::new(Fixed(vec![0.0])), k).unwrap_err();
        assert!(
            matches!(
                e,
                ConfigError::OutOfRange {
                    field: "residual.authority",
                    ..
                }
            ),
            "{k}: {e}"
        );
    }
    for k in [1e-3, 0.5, 2.0] {
        assert_eq!(
            ResidualBase::new(Box::new(Fixed(vec![0.0])), k)
                .unwrap()
                .authority(),
            k
        );
    }
}
