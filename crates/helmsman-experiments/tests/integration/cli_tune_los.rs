//! `helmsman tune-los` stopped by Ctrl-C between sweeps: exit 130, the finished sweeps
//! kept, and the same command resumes to the result of an uninterrupted run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-tune-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp");
    dir
}

/// `tune-los` of the quick straight-line study's Mariner cells, two laws.
fn command(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_helmsman"));
    c.args(["tune-los", "--study", "straight-line", "--quick"])
        .args(["--vessel", "mariner", "--guidance", "los,ilos"])
        .args([
            "--lambda",
            "0.1,0.2",
            "--lookahead-lpp",
            "2.5",
            "--kappa",
            "0.1",
        ])
        .args(["--compensate-sideslip", "false"])
        .arg("--out")
        .arg(out);
    c
}

/// `tune-los.csv` without its first line (which names the command and its folder).
fn body(out: &Path) -> String {
    let csv = std::fs::read_to_string(out.join("tune-los.csv")).expect("tune-los.csv");
    csv.split_once('\n').expect("a head line").1.to_owned()
}

#[test]
fn an_interrupted_tuning_keeps_its_sweeps_and_resumes_to_the_same_result() {
    let dir = temp("resume");
    let whole = dir.join("whole");
    let o = command(&whole).output().expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Stopped once the first of its sweeps (two laws × the Mariner's cells) is kept.
    let out = dir.join("resumed");
    let partial = dir.join(".resumed.helmsman-partial");
    let mut child = command(&out)
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawns");
    let started = Instant::now();
    while std::fs::read_dir(&partial).map_or(0, |d| d.count()) == 0 {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no sweep kept"
        );
        assert!(
            child.try_wait().expect("wait").is_none(),
            "ended before a sweep was kept"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The shell's own `kill` (no procps needed).
    let killed = Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .expect("kill");
    assert!(killed.success());
    let stopped = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(130), "{err}");
    assert!(
        err.contains("finished sweep(s) kept in") && err.contains("run the same command again"),
        "{err}"
    );
    assert!(!out.exists(), "no result folder before every sweep is done");

    let again = command(&out).output().expect("runs");
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    assert!(err.contains("kept from an interrupted run"), "{err}");
    assert_eq!(body(&out), body(&whole), "resumed = uninterrupted");
    assert!(
        !partial.exists(),
        "the kept sweeps go once the result is written"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
