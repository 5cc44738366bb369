//! `cargo xtask` — Helmsman's workspace automation.
//!
//! This crate deliberately links no libtorch: it must be able to run on a fresh
//! machine *before* libtorch exists, provision it, and only then start the cargo
//! invocations that build `tch`.
//!
//! ```text
//! cargo xtask test                       fmt --check, clippy -D warnings, docs -D warnings, all tests, cargo package, Python tests, Slurm
//! cargo xtask test-python                the Python bindings' tests only (wheel in target/py-venv)
//! cargo xtask test-slurm                 a --quick study on a private single-node Slurm, checked against a local run
//! cargo xtask experiment NAME [ARGS..]   run an experiment (release build)
//! cargo xtask maneuver ARGS..            standard vessel maneuvers (step, zigzag, turning-circle)
//! cargo xtask nomoto ARGS..              Nomoto identification from a step response
//! cargo xtask helmsman ARGS..            any other subcommand of the `helmsman` binary
//! cargo xtask bench [ARGS..]             criterion benchmarks (`cargo bench` with libtorch set)
//! cargo xtask bench population           population update rates, one line per case
//! cargo xtask bench rollouts             batched against lone environment steps, one line per model and N
//! cargo xtask bench scoring              a controller's report starts in lockstep against one by one
//! cargo xtask bench trainers             Helmsman's TD3 against Stable-Baselines3 and a CleanRL-style TD3
//! cargo xtask provision                  provision libtorch only, and print where it is
//! cargo xtask env                        print shell `export` lines for using cargo directly
//! cargo xtask modules                    each crate's module graph, failing on a circle
//! ```

mod libtorch;
mod modules;
mod package;
mod python;
mod slurm;
mod trainers;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const USAGE: &str = "\
usage: cargo xtask <command> [args...]

commands:
  test                      cargo fmt --check, clippy (-D warnings), docs (-D warnings), every test
                            of every crate (READMEs as doctests), the build without libtorch,
                            `cargo package` of the publishable crates, then the Python bindings'
                            pytest suite (wheel built into target/py-venv), then test-slurm
  test -p CRATE [ARGS]      only CRATE's tests (`cargo test -p CRATE ARGS`)
  test-package              only the packaging stage: `cargo package --no-default-features` of the
                            publishable crates together, each verified alone (target/package-verify)
  test-python               only the Python stage: build the `helmsman-marine` wheel, run its pytest suite
  test-slurm                a --quick study submitted to a private single-node Slurm (needs root;
                            slurm-wlm and munge installed with apt-get if absent; else skipped,
                            saying why), checked byte for byte against a local run, one task
                            requeued mid-run, one lost run resubmitted; the last stage of `test`
  experiment NAME [ARGS]    answer the study NAME (configs/studies/: straight-line, curved, all;
                            the figure studies training, rudder-penalty, convergence, thesis-ddpg)
                            in release mode; ARGS go to `helmsman experiment`
  maneuver ARGS             standard maneuvers: step | zigzag | turning-circle (see --help)
  nomoto ARGS               identify a first-order Nomoto model from a rudder step
  train | evaluate | tune-los | verdict | fidelity | study | completions ARGS
                            the other `helmsman` subcommands (`cargo xtask NAME --help`)
  helmsman ARGS             pass ARGS straight to the `helmsman` binary (release mode)
  bench [ARGS]              criterion benchmarks (ARGS go to `cargo bench`)
  bench population          population update rates (P = 1, 4, 12, 24 at 1 and 2 threads), briefly
  bench rollouts            ns per 1 s environment step, batched (N = 1..1024) against alone, per model
  bench scoring             the study's scoring of one controller on 100 report starts, in lockstep
                            against one episode after the other (Mariner, Container; REPS=k, LANES=n)
  bench trainers [OPTIONS]  TD3 training steps/s and return: Helmsman, Stable-Baselines3, CleanRL-style
                            (installs SB3 into target/py-bench-packages; --help for the options)
  provision                 install libtorch if needed and report where it is
  env                       print `export` lines so plain `cargo test` finds libtorch
  modules                   each crate's top-level module graph (who names whom); fails on a circle

Only what trains or loads a DDPG network needs libtorch (`train`, a study with DDPG arms,
`evaluate --policy` of a DDPG run, the DDPG benches, `test`): every `helmsman` command runs
first in a build without it, and one that needs it exits with status 3 before writing
anything; libtorch is then installed (once, into target/libtorch; python3 + pip needed)
and the command runs again in the full build. Set LIBTORCH to use a libtorch of your own.";

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("xtask: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<ExitCode> {
    let mut args = std::env::args().skip(1);
    let Some(cmd) = args.next() else {
        eprintln!("{USAGE}");
        return Ok(ExitCode::from(2));
    };
    let rest: Vec<String> = args.collect();
    let root = workspace_root()?;
    match cmd.as_str() {
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(ExitCode::SUCCESS)
        }
        "provision" => {
            let lt = libtorch::ensure(&root)?;
            println!("libtorch {} ready at {}", lt.version, lt.dir.display());
            Ok(ExitCode::SUCCESS)
        }
        "env" => {
            let lt = libtorch::ensure(&root)?;
            for (k, v) in lt.env() {
                println!("export {k}={}", shell_quote(&v));
            }
            Ok(ExitCode::SUCCESS)
        }
        "test" => test(&root, &rest),
        "modules" => print_modules(&root),
        "bench" if rest.first().is_some_and(|a| a == "population") => {
            bench_population(&root, &rest[1..])
        }
        "bench" if rest.first().is_some_and(|a| a == "rollouts") => {
            bench_rollouts(&root, &rest[1..])
        }
        "bench" if rest.first().is_some_and(|a| a == "scoring") => bench_scoring(&root, &rest[1..]),
        "bench" if rest.first().is_some_and(|a| a == "trainers") => {
            trainers::bench(&root, &rest[1..])
        }
        "test-package" => package::check(&root),
        "test-python" => python::test(&root),
        "test-slurm" => slurm::test(&root),
        "bench" => {
            let lt = libtorch::ensure(&root)?;
            let mut c = cargo(&root, &lt);
            c.arg("bench").args(&rest);
            status(c)
        }
        "experiment" | "maneuver" | "nomoto" | "train" | "evaluate" | "tune-los" | "verdict"
        | "fidelity" | "study" | "completions" => {
            let mut all = vec![cmd.clone()];
            all.extend(rest);
            helmsman(&root, &all)
        }
        "helmsman" => helmsman(&root, &rest),
        other => bail!("unknown command `{other}`\n\n{USAGE}"),
    }
}

/// `cargo xtask modules`: every crate's top-level module graph, one line per module
/// (`crate: module -> named, ...`), and an error naming the first circle found.
fn print_modules(root: &Path) -> Result<ExitCode> {
    let crates = root.join("crates");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&crates)
        .with_context(|| format!("reading {}", crates.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("src").is_dir())
        .collect();
    dirs.sort();
    let mut circles = Vec::new();
    for dir in dirs {
        let name = dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let g = modules::graph(&dir.join("src"))
            .with_context(|| format!("reading the sources of {}", dir.display()))?;
        for (m, named) in &g {
            let named: Vec<&str> = named.iter().map(String::as_str).collect();
            println!("{name}: {m} -> {}", named.join(", "));
        }
        if let Some(c) = modules::circle(&g) {
            circles.push(format!("{name}: {}", c.join(" -> ")));
        }
    }
    if circles.is_empty() {
        println!("no module circles");
        Ok(ExitCode::SUCCESS)
    } else {
        bail!("module circles:\n{}", circles.join("\n"))
    }
}

/// `cargo xtask bench population [ARGS]`: the population cases of the DDPG update bench,
/// briefly (1 s warm-up, 3 s measurement each, unless ARGS say otherwise); the bench
/// prints `population P=<P> threads=<T> agent_updates_per_s=<X>` lines last.
fn bench_population(root: &Path, rest: &[String]) -> Result<ExitCode> {
    let lt = libtorch::ensure(root)?;
    let mut c = cargo(root, &lt);
    c.args([
        "bench",
        "-p",
        "helmsman-ddpg",
        "--bench",
        "update",
        "--",
        "population/",
        "--warm-up-time",
        "1",
        "--measurement-time",
        "3",
    ])
    .args(rest);
    status(c)
}

/// `cargo xtask bench rollouts [ARGS]`: the environment's rollout bench, briefly (0.5 s
/// warm-up, 1 s measurement per criterion case, unless ARGS say otherwise); it prints
/// `rollouts model=<m> n=<N> batched_ns_per_vessel_step=<x> scalar_ns_per_step=<y>`
/// lines last. No libtorch is involved.
fn bench_rollouts(root: &Path, rest: &[String]) -> Result<ExitCode> {
    let mut c = cargo_plain(root);
    c.args([
        "bench",
        "-p",
        "helmsman-env",
        "--bench",
        "rollouts",
        "--",
        "--warm-up-time",
        "0.5",
        "--measurement-time",
        "1",
    ]);
    c.args(rest);
    status(c)
}

/// `cargo xtask bench scoring [ARGS]`: the study's scoring bench, in the build without
/// libtorch; it prints `scoring model=<m> starts=<n> steps=<s> alone_s=<x>
/// lockstep_s=<y> ratio=<x/y>` lines (medians over `REPS` repetitions, default 3).
fn bench_scoring(root: &Path, rest: &[String]) -> Result<ExitCode> {
    let mut c = cargo_plain(root);
    c.args([
        "bench",
        "-p",
        "helmsman-experiments",
        "--no-default-features",
        "--bench",
        "scoring",
    ]);
    c.args(rest);
    status(c)
}

/// The crates of `-p NAME` / `--package NAME` / `--package=NAME` in `args`.
fn packages(args: &[String]) -> Vec<&str> {
    let mut out = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "-p" || a == "--package" {
            out.extend(it.next().map(String::as_str));
        } else if let Some(p) = a
            .strip_prefix("--package=")
            .or_else(|| a.strip_prefix("-p"))
        {
            out.push(p);
        }
    }
    out
}

/// `cargo xtask test -p CRATE [ARGS]`: that crate's tests only (`cargo test -p CRATE
/// ARGS`), with libtorch provisioned only for the crates that link it.
fn test_packages(root: &Path, crates: &[&str], rest: &[String]) -> Result<ExitCode> {
    let torch = crates
        .iter()
        .any(|c| matches!(*c, "helmsman-ddpg" | "helmsman-experiments"));
    let mut c = if torch {
        let lt = libtorch::ensure(root)?;
        cargo(root, &lt)
    } else {
        cargo_plain(root)
    };
    step(&format!("cargo test {}", rest.join(" ")));
    c.arg("test").args(rest);
    status(c)
}

/// `cargo xtask test`: the whole suite, cheapest checks first; with `-p CRATE`, only
/// that crate's tests.
fn test(root: &Path, rest: &[String]) -> Result<ExitCode> {
    let crates = packages(rest);
    if !crates.is_empty() {
        return test_packages(root, &crates, rest);
    }
    step("cargo fmt --all --check");
    let mut c = cargo_plain(root);
    c.args(["fmt", "--all", "--check"]);
    let code = status(c)?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: formatting differs; run `cargo fmt --all` to fix it");
        return Ok(code);
    }

    let lt = libtorch::ensure(root)?;

    step("cargo clippy --workspace --all-targets -- -D warnings");
    let mut c = cargo(root, &lt);
    c.args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]);
    let code = status(c)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    step("cargo doc --workspace --no-deps (RUSTDOCFLAGS=-D warnings)");
    let mut c = cargo(root, &lt);
    c.args(["doc", "--workspace", "--no-deps"])
        .env("RUSTDOCFLAGS", "-D warnings");
    let code = status(c)?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: the docs have warnings (broken intra-doc links fail)");
        return Ok(code);
    }

    // Every crate's lib.rs includes its README as a doctest, so this also runs them.
    step("cargo test --workspace");
    let mut c = cargo(root, &lt);
    c.args(["test", "--workspace"]).args(rest);
    let code = status(c)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    let code = without_libtorch(root)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    let code = package::check(root)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    let code = python::test(root)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    step("cargo xtask test-slurm");
    slurm::test(root)
}

/// The build of `helmsman` without libtorch (`--no-default-features`): its dependency
/// tree holds neither `tch` nor `torch-sys`, it is clippy-clean, and its own tests pass
/// (maneuvers and a shipped study run, DDPG commands are refused). Run without the
/// libtorch environment, as a user without libtorch would.
fn without_libtorch(root: &Path) -> Result<ExitCode> {
    step("the build without libtorch (--no-default-features): cargo tree, clippy, tests");
    let tree = cargo_plain(root)
        .args([
            "tree",
            "--package",
            "helmsman-experiments",
            "--no-default-features",
        ])
        .args([
            "--edges",
            "normal,build",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .output()
        .context("could not run cargo tree")?;
    if !tree.status.success() {
        bail!(
            "cargo tree failed: {}",
            String::from_utf8_lossy(&tree.stderr)
        );
    }
    let listing = String::from_utf8_lossy(&tree.stdout);
    let torch: Vec<&str> = listing
        .lines()
        .filter(|l| l.starts_with("tch ") || l.starts_with("torch-sys "))
        .collect();
    if !torch.is_empty() {
        bail!(
            "the build without the `ddpg` feature still depends on libtorch: {}",
            torch.join(", ")
        );
    }
    let lint = [
        "clippy",
        "--package",
        "helmsman-ddpg",
        "--package",
        "helmsman-experiments",
    ];
    let mut c = cargo_plain(root);
    c.args(lint).args([
        "--no-default-features",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]);
    let code = status(c)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    let mut c = cargo_plain(root);
    c.args([
        "test",
        "--package",
        "helmsman-experiments",
        "--no-default-features",
        "--test",
        "without_ddpg",
    ]);
    status(c)
}

/// The exit status of a `helmsman` built without libtorch for a command that needs it
/// (`helmsman_experiments::training::NEEDS_DDPG_EXIT_STATUS`; nothing was written).
const NEEDS_DDPG: u8 = 3;

/// Runs the `helmsman` binary in release mode. Only a command that trains or loads a
/// DDPG network needs libtorch: `train` gets the full build at once; every other command
/// runs in the build without libtorch first, and when it answers that it needs DDPG
/// (exit status 3, before writing anything), libtorch is provisioned and the command
/// runs again in the full build.
fn helmsman(root: &Path, args: &[String]) -> Result<ExitCode> {
    let run_args = [
        "run",
        "--release",
        "--quiet",
        "--package",
        "helmsman-experiments",
        "--bin",
        "helmsman",
    ];
    if args.first().is_none_or(|a| a != "train") {
        let mut c = cargo_plain(root);
        // helmsman_experiments::training::RERUN_WITH_DDPG: its refusal is a note, since
        // the full build runs next.
        c.env("HELMSMAN_RERUN_WITH_DDPG", "1")
            .args(run_args)
            .args(["--no-default-features", "--"])
            .args(args);
        let code = status(c)?;
        if code != ExitCode::from(NEEDS_DDPG) {
            return Ok(code);
        }
        eprintln!(
            "xtask: this command trains or loads a DDPG network: provisioning libtorch and \
             building helmsman with the `ddpg` feature"
        );
    } else {
        eprintln!("xtask: `train` trains a DDPG network: libtorch is needed");
    }
    let lt = libtorch::ensure(root)?;
    let mut c = cargo(root, &lt);
    c.args(run_args).arg("--").args(args);
    status(c)
}

fn step(what: &str) {
    eprintln!("\n==> {what}");
}

fn cargo_bin() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned())
}

/// A cargo command run in `root`, without the libtorch environment (for what links
/// no libtorch).
fn cargo_plain(root: &Path) -> Command {
    let mut c = Command::new(cargo_bin());
    c.current_dir(root);
    c
}

/// A cargo command with the libtorch environment set the same way every time, so
/// that torch-sys's build script never sees a changed input and never rebuilds.
fn cargo(root: &Path, lt: &libtorch::Libtorch) -> Command {
    let mut c = cargo_plain(root);
    for (k, v) in lt.env() {
        c.env(k, v);
    }
    c
}

fn status(mut c: Command) -> Result<ExitCode> {
    let st = c
        .status()
        .with_context(|| format!("could not start {:?}", c.get_program()))?;
    Ok(match st.code() {
        Some(0) => ExitCode::SUCCESS,
        Some(n) => ExitCode::from(u8::try_from(n).unwrap_or(1)),
        None => ExitCode::FAILURE,
    })
}

fn workspace_root() -> Result<PathBuf> {
    // xtask/Cargo.toml lives one level below the workspace root.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    dir.parent()
        .map(Path::to_path_buf)
        .context("xtask manifest has no parent directory")
}

fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-:+=,".contains(c))
    {
        s.to_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::packages;

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn the_packages_of_a_test_command_are_read_in_every_spelling() {
        assert!(packages(&args(&[])).is_empty());
        assert!(packages(&args(&["--", "--nocapture"])).is_empty());
        assert_eq!(packages(&args(&["-p", "helmsman-los"])), ["helmsman-los"]);
        assert_eq!(
            packages(&args(&["--package", "a", "-pb", "--package=c", "x"])),
            ["a", "b", "c"]
        );
    }
}
