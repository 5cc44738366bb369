//! Scoring policies on episodes: one episode's return, the mean over seeds, and a whole
//! generation's candidates spread over several environments, one thread each.

use helmsman_env::{Env, Policy};

use crate::{ArsError, Generation, LinearPolicy};

/// The return (sum of rewards) of one episode of `policy` in `env` from `seed`, run until
/// it terminates or is truncated.
///
/// # Errors
/// [`ArsError::Episode`] when a reset or a step fails (a NaN action among them).
pub fn episode_return<E: Env>(
    env: &mut E,
    policy: &mut dyn Policy<E::Info>,
    seed: u64,
) -> Result<f64, ArsError> {
    let fail = |source| ArsError::Episode { seed, source };
    policy.reset();
    let (mut obs, mut info) = env.reset(seed).map_err(fail)?;
    let mut total = 0.0;
    loop {
        let action = policy.act(&obs, &info);
        let s = env.step(&action).map_err(fail)?;
        total += s.reward;
        if s.terminated || s.truncated {
            return Ok(total);
        }
        obs = s.observation;
        info = s.info;
    }
}

/// The mean return of `policy` over the episodes of `seeds` (0 for no seeds).
///
/// # Errors
/// As [`episode_return`].
pub fn mean_return<E: Env>(
    env: &mut E,
    policy: &mut dyn Policy<E::Info>,
    seeds: &[u64],
) -> Result<f64, ArsError> {
    if seeds.is_empty() {
        return Ok(0.0);
    }
    let mut sum = 0.0;
    for &s in seeds {
        sum += episode_return(env, policy, s)?;
    }
    Ok(sum / seeds.len() as f64)
}

/// The returns `(r₊, r₋)` of every direction of `g`, each candidate scored by
/// [`mean_return`] on the generation's episode seeds. The directions are shared out over
/// `envs` in contiguous blocks, one thread per environment; the result does not depend on
/// how many environments there are (each episode starts from its seed).
///
/// # Errors
/// The first failed episode, in direction order.
pub fn score_generation<E>(
    envs: &mut [E],
    g: &Generation,
    obs_dim: usize,
    action_dim: usize,
) -> Result<Vec<(f64, f64)>, ArsError>
where
    E: Env + Send,
{
    let n = g.directions.len();
    let workers = envs.len().clamp(1, n.max(1));
    let per = n.div_ceil(workers);
    let score_block = |env: &mut E, ks: std::ops::Range<usize>| {
        ks.map(|k| {
            let mut side = |sign| {
                let mut p = LinearPolicy::new(obs_dim, action_dim, g.candidate(k, sign))?;
                mean_return(env, &mut p, &g.episode_seeds)
            };
            Ok((side(1.0)?, side(-1.0)?))
        })
        .collect::<Result<Vec<_>, ArsError>>()
    };
    std::thread::scope(|s| {
        let handles: Vec<_> = envs
            .iter_mut()
            .take(workers)
            .enumerate()
            .map(|(w, env)| {
                let ks = (w * per).min(n)..((w + 1) * per).min(n);
                let score_block = &score_block;
                s.spawn(move || score_block(env, ks))
            })
            .collect();
        let mut out = Vec::with_capacity(n);
        for h in handles {
            match h.join() {
                Ok(block) => out.extend(block?),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        Ok(out)
    })
}
