//! A hand-written line-of-sight law (lookahead 300 m, PD on the heading error) steering
//! each vessel along the thesis's Table 2 benchmark path, in still water and in a 0.9 m/s
//! current towards north-east, scored by the evaluation harness on identical episodes.
//!
//! ```text
//! cargo run -p helmsman-env --example los_episode --release
//! ```
//! The gains suit the Mariner; the tanker and the container ship, whose rudders are
//! limited to 10°, follow less well: the tuned autopilot is `helmsman-los`.

use helmsman_env::{
    EnvConfig, EvalScenario, FnPolicy, PathConfig, PathFollowingEnv, StepInfo, VesselKind, evaluate,
};

fn main() -> Result<(), helmsman_env::EnvError> {
    println!("vessel     current   mean |y_e| (m)  Gaussian reward  time (s)  reached the end");
    for vessel in [
        VesselKind::Mariner,
        VesselKind::Tanker,
        VesselKind::Container,
    ] {
        let config = EnvConfig {
            vessel,
            path: PathConfig::table2(1.0),
            ..EnvConfig::default()
        };
        let mut env = PathFollowingEnv::new(config)?;
        for speed in [0.0, 0.9] {
            let mut los = FnPolicy(|_obs: &[f64], i: &StepInfo| {
                let psi_d = i.path.gamma_p + (-i.path.eps[1] / 300.0).atan();
                let e = helmsman_frames::wrap_to_pi(i.pose.psi - psi_d);
                vec![i.action_for_starboard_rudder(-1.4 * e - 28.0 * i.velocity.r)]
            });
            let scenario = EvalScenario::with_current(speed, std::f64::consts::FRAC_PI_4);
            let m = evaluate(&mut env, &mut los, &scenario)?.metrics;
            println!(
                "{:<10} {speed:>4.1} m/s {:>16.1} {:>16.0} {:>9.0}  {}",
                env.vessel().name(),
                m.mean_abs_cross_track,
                m.cumulative_gaussian_reward,
                m.duration,
                m.reached_end
            );
        }
    }
    Ok(())
}
