//! `cargo xtask bench trainers`: Helmsman's TD3 against Stable-Baselines3's TD3 and a
//! CleanRL-style TD3 on the same task, networks, batch size and schedule.
//!
//! Every trainer trains on `configs/envs/straight-minimal.toml` (the Mariner on the
//! straight line, minimal observation; in Python `helmsman/PathFollowing-v0` made from
//! that file) for the same number of steps with the same seeds, one update per step,
//! one libtorch thread, then runs its greedy actor on the same evaluation episodes. The
//! runners are `crates/helmsman-ddpg/benches/trainers.rs` (Helmsman) and
//! `crates/helmsman-py/benches/td3_sb3.py`, `td3_cleanrl.py` (schedule and arguments in
//! `td3_common.py`). Runs are interleaved (per network and seed, the three trainers one
//! after another) so that a change of load on the machine falls on all of them.
//!
//! The Python side needs:
//! - the venv of the Python tests (`target/py-venv`: numpy, gymnasium) with the
//!   `helmsman-marine` wheel, built here in the release profile;
//! - torch: the pip-installed wheel that provides libtorch (`target/libtorch`, or the
//!   `LIBTORCH` given), put on `PYTHONPATH`. Its CUDA libraries are not installed, so
//!   where `import torch` fails the empty stand-ins of
//!   `crates/helmsman-ddpg/benches/torch_cpu_stubs.sh` are built into
//!   `target/torchstubs` (the CPU path never calls them);
//! - Stable-Baselines3 and torch's pure-Python dependencies, pinned, installed once with
//!   `pip install --no-deps --target target/py-bench-packages` (never into the system).
//!
//! The output ends with one line per trainer and network,
//! `trainer name=<helmsman|sb3|cleanrl> net=<H1-H2> steps_per_s=<x> return=<y>`: the
//! means over the seeds of the training steps per CPU second of the process (after the
//! warm-up, evaluation excluded) and of the greedy evaluation return. Before them come
//! each training's `result` line, the `versions` of everything involved, the
//! `ratio`s of Helmsman's rate to the others' and `summary` lines (wall-clock rate, mean
//! |a| of the greedy actions: 1 is a rudder always hard over).

use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use crate::libtorch::Libtorch;

/// Packages installed into `target/py-bench-packages` (with `--no-deps`; numpy and
/// gymnasium come from the venv, torch from the libtorch wheel).
const BENCH_PACKAGES: &[&str] = &[
    "stable-baselines3==2.9.2",
    "cloudpickle==3.1.2",
    // torch's own pure-Python requirements (the libtorch wheel is installed without them)
    "typing-extensions==4.16.0",
    "filelock==4.7.0",
    "fsspec==2026.9.0",
    "sympy==1.14.0",
    "mpmath==1.3.0",
    "networkx==3.6.1",
    "jinja2==3.1.6",
    "markupsafe==3.0.3",
];

const TRAINERS: &[&str] = &["helmsman", "sb3", "cleanrl"];
const ENV_FILE: &str = "configs/envs/straight-minimal.toml";

/// The options of `cargo xtask bench trainers`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Environment steps per training.
    pub steps: u64,
    /// Seeds, each trained by every trainer.
    pub seeds: Vec<u64>,
    /// Hidden widths of actor and critics, one training per entry.
    pub nets: Vec<[usize; 2]>,
    /// The trainers to run.
    pub trainers: Vec<String>,
    /// Minibatch size.
    pub batch_size: u64,
    /// Steps of random actions before the first update.
    pub learning_starts: u64,
    /// Steps after `learning_starts` left out of the rate.
    pub timing_warmup: u64,
    /// Greedy evaluation episodes per training.
    pub eval_episodes: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            steps: 3000,
            seeds: vec![1, 2, 3],
            nets: vec![[400, 300], [64, 64]],
            trainers: TRAINERS.iter().map(|s| (*s).to_owned()).collect(),
            batch_size: 64,
            learning_starts: 500,
            timing_warmup: 200,
            eval_episodes: 3,
        }
    }
}

/// The usage text of `cargo xtask bench trainers`.
pub const USAGE: &str = "\
usage: cargo xtask bench trainers [--steps N] [--seeds 1,2,3] [--nets 400-300,64-64]
           [--trainers helmsman,sb3,cleanrl] [--batch-size 64] [--learning-starts 500]
           [--timing-warmup 200] [--eval-episodes 3]";

fn number(key: &str, v: &str, lo: u64, hi: u64) -> Result<u64> {
    let n: u64 = v
        .parse()
        .with_context(|| format!("{key} {v:?} is not a whole number"))?;
    if !(lo..=hi).contains(&n) {
        bail!("{key} {n} is out of range [{lo}, {hi}]");
    }
    Ok(n)
}

fn net(v: &str) -> Result<[usize; 2]> {
    let parsed = v.split_once('-').and_then(|(a, b)| {
        let (a, b) = (a.parse::<usize>().ok()?, b.parse::<usize>().ok()?);
        ((1..=4096).contains(&a) && (1..=4096).contains(&b)).then_some([a, b])
    });
    parsed.with_context(|| {
        format!("--nets entry {v:?}: expected two widths H1-H2 from 1 to 4096, e.g. 400-300")
    })
}

/// Parses the options (after `bench trainers`).
pub fn parse(args: &[String]) -> Result<Options> {
    let mut o = Options::default();
    let mut it = args.iter();
    while let Some(key) = it.next() {
        let v = it
            .next()
            .with_context(|| format!("{key} needs a value\n{USAGE}"))?;
        match key.as_str() {
            "--steps" => o.steps = number(key, v, 2, 1_000_000)?,
            "--seeds" => {
                o.seeds = v
                    .split(',')
                    .map(|s| number(key, s, 0, 999_999))
                    .collect::<Result<_>>()?;
            }
            "--nets" => o.nets = v.split(',').map(net).collect::<Result<_>>()?,
            "--trainers" => {
                o.trainers = v.split(',').map(str::to_owned).collect();
                if let Some(bad) = o.trainers.iter().find(|t| !TRAINERS.contains(&t.as_str())) {
                    bail!("--trainers: unknown trainer {bad:?} (known: {TRAINERS:?})");
                }
            }
            "--batch-size" => o.batch_size = number(key, v, 1, 65_536)?,
            "--learning-starts" => o.learning_starts = number(key, v, 1, 1_000_000)?,
            "--timing-warmup" => o.timing_warmup = number(key, v, 0, 1_000_000)?,
            "--eval-episodes" => o.eval_episodes = number(key, v, 1, 1000)?,
            other => bail!("unknown option {other:?}\n{USAGE}"),
        }
    }
    if o.seeds.is_empty() || o.nets.is_empty() || o.trainers.is_empty() {
        bail!("--seeds, --nets and --trainers each need at least one entry");
    }
    if o.learning_starts < o.batch_size {
        bail!(
            "--learning-starts {} is below --batch-size {}: the first update needs a full batch",
            o.learning_starts,
            o.batch_size
        );
    }
    if o.learning_starts + o.timing_warmup >= o.steps {
        bail!(
            "--learning-starts {} + --timing-warmup {} leave no timed steps of --steps {}",
            o.learning_starts,
            o.timing_warmup,
            o.steps
        );
    }
    Ok(o)
}

/// The runner arguments every trainer gets (the schedule of `td3_common.py`).
fn runner_args(o: &Options, env: &Path, net: [usize; 2], seed: u64) -> Vec<String> {
    let mut a: Vec<String> = vec!["--env".into(), env.display().to_string()];
    for (k, v) in [
        ("--net", format!("{}-{}", net[0], net[1])),
        ("--seed", seed.to_string()),
        ("--steps", o.steps.to_string()),
        ("--learning-starts", o.learning_starts.to_string()),
        ("--timing-warmup", o.timing_warmup.to_string()),
        ("--batch-size", o.batch_size.to_string()),
        ("--eval-episodes", o.eval_episodes.to_string()),
        // Shared hyper-parameters, stated here once for all three runners.
        ("--lr", "0.001".into()),
        ("--tau", "0.005".into()),
        ("--gamma", "0.99".into()),
        ("--exploration-noise", "0.1".into()),
        ("--policy-noise", "0.2".into()),
        ("--noise-clip", "0.5".into()),
        ("--policy-delay", "2".into()),
    ] {
        a.push(k.into());
        a.push(v);
    }
    a
}

/// The `key=value` fields of a line that starts with `tag `.
fn fields<'a>(line: &'a str, tag: &str) -> Option<BTreeMap<&'a str, &'a str>> {
    let rest = line.strip_prefix(tag)?.strip_prefix(' ')?;
    Some(
        rest.split_whitespace()
            .filter_map(|kv| kv.split_once('='))
            .collect(),
    )
}

/// One training's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    steps_per_s: f64,
    wall_steps_per_s: f64,
    eval_return: f64,
    eval_abs_action: f64,
}

fn parse_result(line: &str) -> Option<Run> {
    let f = fields(line, "result")?;
    let get = |k: &str| f.get(k)?.parse::<f64>().ok();
    Some(Run {
        steps_per_s: get("steps_per_s")?,
        wall_steps_per_s: get("wall_steps_per_s")?,
        eval_return: get("return")?,
        eval_abs_action: get("eval_abs_action")?,
    })
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// The folder holding torch's Python package: the pip-installed wheel that provides
/// libtorch (its `torch/` folder is `LIBTORCH`).
fn torch_site(lt: &Libtorch) -> Result<PathBuf> {
    if !lt.dir.join("__init__.py").is_file() {
        bail!(
            "the libtorch at {} is not a pip-installed torch wheel (no torch/__init__.py), so \
             Python cannot import it; unset LIBTORCH to let xtask provision the wheel into \
             target/libtorch, or point LIBTORCH at the torch/ folder of a torch {} wheel",
            lt.dir.display(),
            crate::libtorch::TORCH_VERSION
        );
    }
    lt.dir
        .parent()
        .map(Path::to_path_buf)
        .context("the torch folder has no parent")
}

/// `pip install --no-deps --target target/py-bench-packages` of [`BENCH_PACKAGES`], once
/// (a stamp file records what is installed).
fn bench_packages(root: &Path, python: &Path) -> Result<PathBuf> {
    let dir = root.join("target").join("py-bench-packages");
    let stamp = dir.join("helmsman-bench-requirements.txt");
    let wanted = BENCH_PACKAGES.join("\n");
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(dir);
    }
    eprintln!(
        "xtask: installing {} into {} (pip --target, without dependencies; nothing outside target/ \
         is changed)",
        BENCH_PACKAGES.join(" "),
        dir.display()
    );
    if dir.exists() {
        std::fs::remove_dir_all(&dir).with_context(|| format!("clearing {}", dir.display()))?;
    }
    let ok = Command::new(python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-deps",
            "--target",
        ])
        .arg(&dir)
        .args(BENCH_PACKAGES)
        .status()
        .with_context(|| format!("could not start {}", python.display()))?
        .success();
    if !ok {
        bail!(
            "pip could not install {BENCH_PACKAGES:?} into {}",
            dir.display()
        );
    }
    std::fs::write(&stamp, wanted).context("writing the bench packages' stamp")?;
    Ok(dir)
}

/// The environment of the Python runners.
struct PyEnv {
    python: PathBuf,
    vars: Vec<(String, String)>,
}

impl PyEnv {
    fn command(&self, root: &Path) -> Command {
        let mut c = Command::new(&self.python);
        c.current_dir(root);
        for (k, v) in &self.vars {
            c.env(k, v);
        }
        c
    }

    fn imports_torch(&self, root: &Path) -> bool {
        let mut c = self.command(root);
        c.args([
            "-c",
            "import os, sys; sys.setdlopenflags(os.RTLD_LAZY | os.RTLD_GLOBAL); import torch",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
        c.status().is_ok_and(|s| s.success())
    }

    fn set(&mut self, key: &str, value: String) {
        self.vars.retain(|(k, _)| k != key);
        self.vars.push((key.to_owned(), value));
    }
}

fn python_env(root: &Path, lt: &Libtorch) -> Result<PyEnv> {
    let site = torch_site(lt)?;
    eprintln!(
        "\n==> python: the venv target/py-venv (numpy, gymnasium, maturin from PyPI, pinned; \
         created on first use)"
    );
    let python = crate::python::venv(root)?;
    eprintln!("\n==> python: the helmsman-marine wheel (release) into target/py-venv");
    if !crate::python::install_wheel(root, &python, true)? {
        bail!("building or installing the helmsman-marine wheel failed");
    }
    let packages = bench_packages(root, &python)?;
    let mut env = PyEnv {
        python,
        vars: lt.env(),
    };
    env.set(
        "PYTHONPATH",
        format!("{}:{}", packages.display(), site.display()),
    );
    for k in ["OMP_NUM_THREADS", "MKL_NUM_THREADS"] {
        env.set(k, "1".into());
    }
    if !env.imports_torch(root) {
        let stubs = root.join("target").join("torchstubs");
        eprintln!(
            "xtask: `import torch` fails (the wheel's CUDA libraries are not installed); building \
             empty stand-ins for them into {} (the CPU path never calls them)",
            stubs.display()
        );
        let ok = Command::new("bash")
            .current_dir(root)
            .arg(root.join("crates/helmsman-ddpg/benches/torch_cpu_stubs.sh"))
            .arg(&stubs)
            .env("TORCH_LIB", lt.dir.join("lib"))
            .status()
            .context("could not start bash")?
            .success();
        if !ok {
            bail!("building the CUDA stand-ins failed (they need nm and gcc)");
        }
        let ld = env
            .vars
            .iter()
            .find(|(k, _)| k == "LD_LIBRARY_PATH")
            .map(|(_, v)| format!("{}:{v}", stubs.display()))
            .unwrap_or_else(|| stubs.display().to_string());
        env.set("LD_LIBRARY_PATH", ld);
        if !env.imports_torch(root) {
            bail!(
                "`import torch` still fails with PYTHONPATH={}; run it by hand to see why",
                site.display()
            );
        }
    }
    Ok(env)
}

/// Runs one training and returns its result line's figures (its other output passes
/// through; `versions` lines are collected into `versions`).
fn run_one(mut c: Command, versions: &mut BTreeMap<String, String>) -> Result<Run> {
    c.stderr(Stdio::inherit());
    let out = c
        .output()
        .with_context(|| format!("could not start {:?}", c.get_program()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let mut run = None;
    for line in text.lines() {
        println!("{line}");
        if let Some(f) = fields(line, "versions") {
            for (k, v) in f {
                versions.insert(k.to_owned(), v.to_owned());
            }
        }
        run = run.or_else(|| parse_result(line));
    }
    if !out.status.success() {
        bail!("{:?} failed with {}", c.get_program(), out.status);
    }
    run.context("the runner printed no result line")
}

/// `cargo xtask bench trainers [OPTIONS]`.
pub fn bench(root: &Path, rest: &[String]) -> Result<ExitCode> {
    if rest.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return Ok(ExitCode::SUCCESS);
    }
    let o = parse(rest)?;
    let lt = crate::libtorch::ensure(root)?;
    let env_file = root.join(ENV_FILE);
    let needs_python = o.trainers.iter().any(|t| t != "helmsman");
    let py = if needs_python {
        Some(python_env(root, &lt)?)
    } else {
        None
    };
    if o.trainers.iter().any(|t| t == "helmsman") {
        eprintln!("\n==> cargo bench -p helmsman-ddpg --bench trainers --no-run");
        let mut c = crate::cargo(root, &lt);
        c.args([
            "bench",
            "-p",
            "helmsman-ddpg",
            "--bench",
            "trainers",
            "--no-run",
        ]);
        if crate::status(c)? != ExitCode::SUCCESS {
            bail!("building Helmsman's runner failed");
        }
    }
    let mut versions = BTreeMap::new();
    versions.insert("libtorch".to_owned(), lt.version.clone());
    let mut runs: BTreeMap<(String, [usize; 2]), Vec<Run>> = BTreeMap::new();
    eprintln!(
        "\n==> {} trainings of {} steps ({} random, {} more of warm-up before the timing), \
         batch {}, one thread each",
        o.nets.len() * o.seeds.len() * o.trainers.len(),
        o.steps,
        o.learning_starts,
        o.timing_warmup,
        o.batch_size
    );
    for &net in &o.nets {
        for &seed in &o.seeds {
            for trainer in &o.trainers {
                let args = runner_args(&o, &env_file, net, seed);
                let c = if trainer == "helmsman" {
                    let mut c = crate::cargo(root, &lt);
                    c.args([
                        "bench",
                        "--quiet",
                        "-p",
                        "helmsman-ddpg",
                        "--bench",
                        "trainers",
                        "--",
                    ])
                    .args(&args);
                    c
                } else {
                    let py = py.as_ref().context("no Python environment")?;
                    let script = root
                        .join("crates/helmsman-py/benches")
                        .join(format!("td3_{trainer}.py"));
                    let mut c = py.command(root);
                    c.arg(script).args(&args);
                    c
                };
                let run = run_one(c, &mut versions)
                    .with_context(|| format!("trainer {trainer}, net {net:?}, seed {seed}"))?;
                runs.entry((trainer.clone(), net)).or_default().push(run);
            }
        }
    }
    println!(
        "versions {}",
        versions
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let rate = |t: &str, net| {
        runs.get(&(t.to_owned(), net))
            .map(|r| mean(r.iter().map(|x| x.steps_per_s)))
    };
    for &net in &o.nets {
        if let Some(h) = rate("helmsman", net) {
            for other in ["sb3", "cleanrl"] {
                if let Some(r) = rate(other, net) {
                    println!(
                        "ratio net={}-{} helmsman/{other}={:.2}",
                        net[0],
                        net[1],
                        h / r
                    );
                }
            }
        }
    }
    for &net in &o.nets {
        for t in &o.trainers {
            let r = &runs[&(t.clone(), net)];
            println!(
                "summary name={t} net={}-{} seeds={} wall_steps_per_s={:.1} eval_abs_action={:.3}",
                net[0],
                net[1],
                r.len(),
                mean(r.iter().map(|x| x.wall_steps_per_s)),
                mean(r.iter().map(|x| x.eval_abs_action))
            );
        }
    }
    for &net in &o.nets {
        for t in &o.trainers {
            let r = &runs[&(t.clone(), net)];
            println!(
                "trainer name={t} net={}-{} steps_per_s={:.1} return={:.3}",
                net[0],
                net[1],
                mean(r.iter().map(|x| x.steps_per_s)),
                mean(r.iter().map(|x| x.eval_return))
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_owned).collect()
    }

    #[test]
    fn options_parse_and_their_bounds_are_checked() {
        assert_eq!(parse(&[]).unwrap(), Options::default());
        let o = parse(&args(
            "--steps 900 --seeds 4,5 --nets 32-16 --trainers cleanrl",
        ))
        .unwrap();
        assert_eq!(
            (o.steps, o.seeds, o.nets),
            (900, vec![4, 5], vec![[32, 16]])
        );
        assert_eq!(o.trainers, vec!["cleanrl".to_owned()]);
        for bad in [
            "--steps 0",
            "--nets 400x300",
            "--nets 0-3",
            "--trainers rllib",
            "--seeds 1,x",
            "--steps 600",       // 500 random + 200 warm-up leave nothing to time
            "--batch-size 1000", // above the 500 random steps
            "--steps",
            "--unknown 1",
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad} was accepted");
        }
    }

    #[test]
    fn result_lines_are_read_and_others_ignored() {
        let line = "result trainer=sb3 net=64-64 seed=2 steps=3000 timed_steps=2300 cpu_s=4.6 \
                    wall_s=9.2 steps_per_s=500.0 wall_steps_per_s=250.0 return=-12.5 eval_abs_action=0.75";
        assert_eq!(
            parse_result(line),
            Some(Run {
                steps_per_s: 500.0,
                wall_steps_per_s: 250.0,
                eval_return: -12.5,
                eval_abs_action: 0.75,
            })
        );
        assert_eq!(
            parse_result("results trainer=sb3 steps_per_s=1 return=2"),
            None
        );
        assert_eq!(
            parse_result("result trainer=sb3 steps_per_s=x return=2"),
            None
        );
        let v = fields("versions torch=2.15.0 numpy=2.4.6", "versions").unwrap();
        assert_eq!(v.get("torch"), Some(&"2.15.0"));
    }
}
