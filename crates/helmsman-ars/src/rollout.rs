//! Scoring policies on episodes: one episode's return, the mean over seeds, and a whole
//! generation's candidates spread over several environments, one thread each, or run
//! in lockstep in batches of environments ([`score_generation_lockstep`]).

use helmsman_env::{BatchEnv, Env, Policy};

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
    in_blocks(envs, g.directions.len(), score_block)
}

/// [`score_generation`] with each thread's episodes in lockstep: the directions are
/// shared out over `batches` in contiguous blocks, one thread per batch, and every
/// episode of a block (both signs of each direction, every episode seed) runs in a
/// sub-environment of its batch, a sub-environment taking the next episode when its
/// own ends. The returns, and the error reported, are [`score_generation`]'s bit for
/// bit, whatever the number and size of the batches.
///
/// # Errors
/// The first failed episode, in direction order.
pub fn score_generation_lockstep(
    batches: &mut [BatchEnv],
    g: &Generation,
    obs_dim: usize,
    action_dim: usize,
) -> Result<Vec<(f64, f64)>, ArsError> {
    in_blocks(batches, g.directions.len(), |batch, ks| {
        lockstep_block(batch, g, ks, obs_dim, action_dim)
    })
}

/// The directions `0..n` shared out over `workers` in contiguous blocks, one thread per
/// worker (at most `n` of them), each block scored by `score`; the scores in direction
/// order, or the first block's error in that order. A panicking thread panics here.
fn in_blocks<W, F>(workers: &mut [W], n: usize, score: F) -> Result<Vec<(f64, f64)>, ArsError>
where
    W: Send,
    F: Fn(&mut W, std::ops::Range<usize>) -> Result<Vec<(f64, f64)>, ArsError> + Sync,
{
    let used = workers.len().clamp(1, n.max(1));
    let per = n.div_ceil(used);
    std::thread::scope(|s| {
        let handles: Vec<_> = workers
            .iter_mut()
            .take(used)
            .enumerate()
            .map(|(w, worker)| {
                let ks = (w * per).min(n)..((w + 1) * per).min(n);
                let score = &score;
                s.spawn(move || score(worker, ks))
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

/// One episode of a lockstep block: its candidate and seed.
struct Episode {
    candidate: usize,
    seed: u64,
}

/// A sub-environment's episode in progress: which, its latest observation, its return.
struct Running {
    episode: usize,
    obs: Vec<f64>,
    total: f64,
}

/// The directions `ks` of `g`, all their episodes in lockstep in `batch`.
fn lockstep_block(
    batch: &mut BatchEnv,
    g: &Generation,
    ks: std::ops::Range<usize>,
    obs_dim: usize,
    action_dim: usize,
) -> Result<Vec<(f64, f64)>, ArsError> {
    if action_dim != 1 {
        // The environments take one action component: step them one at a time, so
        // that they report the dimension error as alone.
        return score_generation(&mut batch.envs_mut()[..1], &sub(g, ks), obs_dim, action_dim);
    }
    // Candidates in order: direction k's + then − side.
    let policies: Vec<Result<LinearPolicy, ArsError>> = ks
        .clone()
        .flat_map(|k| [1.0, -1.0].map(|sign| (k, sign)))
        .map(|(k, sign)| LinearPolicy::new(obs_dim, action_dim, g.candidate(k, sign)))
        .collect();
    let seeds = &g.episode_seeds;
    let episodes: Vec<Episode> = (0..policies.len())
        .filter(|&c| policies[c].is_ok())
        .flat_map(|candidate| seeds.iter().map(move |&seed| Episode { candidate, seed }))
        .collect();
    let results = run_lockstep(batch, &policies, &episodes);
    // Assemble in the sequential order: a side's policy, then its episodes by seed.
    let mut returns = results.into_iter();
    let mut side = |p: Result<LinearPolicy, ArsError>| -> Result<f64, ArsError> {
        p?;
        if seeds.is_empty() {
            return Ok(0.0);
        }
        let mut sum = 0.0;
        for _ in seeds {
            sum += returns.next().unwrap_or(Ok(f64::NAN))?;
        }
        Ok(sum / seeds.len() as f64)
    };
    let mut out = Vec::with_capacity(ks.len());
    let mut policies = policies.into_iter();
    while let (Some(plus), Some(minus)) = (policies.next(), policies.next()) {
        out.push((side(plus)?, side(minus)?));
    }
    Ok(out)
}

/// The generation `g` restricted to the directions `ks`.
fn sub(g: &Generation, ks: std::ops::Range<usize>) -> Generation {
    Generation {
        directions: g.directions[ks].to_vec(),
        ..g.clone()
    }
}

/// Runs `episodes` in the sub-environments of `batch`; each episode's return or error,
/// in the order of `episodes`.
fn run_lockstep(
    batch: &mut BatchEnv,
    policies: &[Result<LinearPolicy, ArsError>],
    episodes: &[Episode],
) -> Vec<Result<f64, ArsError>> {
    let slots = batch.len();
    let mut results: Vec<Option<Result<f64, ArsError>>> =
        (0..episodes.len()).map(|_| None).collect();
    let mut running: Vec<Option<Running>> = (0..slots).map(|_| None).collect();
    let mut next = 0;
    let mut actions = vec![0.0; slots];
    let mut which = vec![false; slots];
    loop {
        for (i, slot) in running.iter_mut().enumerate() {
            while slot.is_none() && next < episodes.len() {
                let e = &episodes[next];
                match batch.env_mut(i).reset(e.seed) {
                    Ok((obs, _)) => {
                        *slot = Some(Running {
                            episode: next,
                            obs,
                            total: 0.0,
                        });
                    }
                    Err(source) => {
                        results[next] = Some(Err(ArsError::Episode {
                            seed: e.seed,
                            source,
                        }))
                    }
                }
                next += 1;
            }
        }
        if running.iter().all(Option::is_none) {
            break;
        }
        for (i, slot) in running.iter().enumerate() {
            which[i] = slot.is_some();
            if let Some(r) = slot {
                let p = policies[episodes[r.episode].candidate].as_ref();
                actions[i] = p.map_or(f64::NAN, |p| p.action(&r.obs)[0]);
            }
        }
        // One action and one flag per sub-environment: the lengths always match.
        let Ok(steps) = batch.step(&actions, Some(&which)) else {
            break;
        };
        for (slot, step) in running.iter_mut().zip(steps) {
            let (Some(r), Some(step)) = (slot.as_mut(), step) else {
                continue;
            };
            let e = &episodes[r.episode];
            match step {
                Err(source) => {
                    results[r.episode] = Some(Err(ArsError::Episode {
                        seed: e.seed,
                        source,
                    }));
                    *slot = None;
                }
                Ok(s) => {
                    r.total += s.reward;
                    if s.terminated || s.truncated {
                        results[r.episode] = Some(Ok(r.total));
                        *slot = None;
                    } else {
                        r.obs = s.observation;
                    }
                }
            }
        }
    }
    results
        .into_iter()
        .map(|r| r.unwrap_or(Ok(f64::NAN)))
        .collect()
}
