//! `helmsman train` through the built binary: the run store's reuse rules and its lock.

use helmsman_env::EnvConfig;
use helmsman_experiments::run_store::{ENV_FILE, LOCK_FILE, METRICS_FILE, RunDir};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A short-episode environment file (50 steps of the shipped minimal environment).
fn short_env(dir: &Path) -> PathBuf {
    let shipped =
        helmsman_experiments::workspace::resolve(Path::new("configs/envs/straight-minimal.toml"));
    let mut env = EnvConfig::from_file(&shipped).expect("shipped env");
    env.max_steps = 50;
    let p = dir.join("short.toml");
    std::fs::write(&p, env.to_toml_string().expect("toml")).expect("env file");
    p
}

fn train(env: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("train")
        .arg("--env")
        .arg(env)
        .args(["--episodes", "1", "--checkpoint-every", "1"])
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("the binary runs")
}

/// Every file of a folder (recursively, the lock file aside) with a hash of its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n != LOCK_FILE) {
                let bytes = std::fs::read(&p).expect("read");
                let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
                    (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3)
                });
                out.push((p, hash));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_refused_resume_changes_nothing() {
    let dir = temp("refused");
    let env = short_env(&dir);
    let out = dir.join("run");
    let first = train(&env, &out, &[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let run = RunDir::new(&out);
    assert!(run.is_finished() && run.has_checkpoint());
    assert!(run.file(ENV_FILE).is_file() && run.file(METRICS_FILE).is_file());
    let before = snapshot(&out);
    // The same folder, another vessel: the recorded environment disagrees.
    let again = train(&env, &out, &["--vessel", "tanker"]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        !again.status.success(),
        "resumed another vessel's run: {err}"
    );
    assert!(
        err.contains("cannot resume") && err.contains("vessel: trained with \"mariner\""),
        "{err}"
    );
    assert_eq!(snapshot(&out), before, "a refused resume rewrote the run");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_writer_fails_at_once_naming_the_holder() {
    let dir = temp("lock");
    let env = short_env(&dir);
    let run = RunDir::new(dir.join("run"));
    let held = run.lock().expect("this test holds the lock");
    let second = train(&env, run.path(), &[]);
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(!second.status.success(), "{err}");
    assert!(
        err.contains(&format!("PID {}", std::process::id())),
        "{err}"
    );
    assert!(
        !run.file(ENV_FILE).exists(),
        "the refused writer wrote a record"
    );
    drop(held);
    let _ = std::fs::remove_dir_all(&dir);
}
