//! The `helmsman` binary built without the `ddpg` feature (no libtorch linked): what
//! trains no network runs (an identification, a shipped random-search study end to
//! end, its long phases saying each step in the log), and what would train or load a DDPG network is refused with exit status 3,
//! naming the feature, before anything is written. Compiled only in that build
//! (`cargo test -p helmsman-experiments --no-default-features --test without_ddpg`,
//! which `cargo xtask test` runs).
#![cfg(not(feature = "ddpg"))]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-noddpg-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn helmsman(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn shipped(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn an_identification_runs_without_libtorch() {
    let dir = temp("nomoto");
    let d = dir.to_str().expect("utf-8");
    let out = helmsman(&[
        "nomoto",
        "--vessel",
        "mariner",
        "--rudder",
        "5",
        "--duration",
        "200",
        "--out",
        d,
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("nomoto_mariner.csv")).expect("the CSV");
    assert!(csv.lines().count() > 100, "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_ddpg_training_is_refused_naming_the_feature_and_writes_nothing() {
    let dir = temp("train");
    let run = dir.join("run");
    let env = shipped("configs/envs/straight-minimal.toml");
    let out = helmsman(&[
        "train",
        "--env",
        &env,
        "--out",
        run.to_str().expect("utf-8"),
        "--episodes",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("needs DDPG on libtorch"), "{err}");
    assert!(err.contains("`ddpg`"), "{err}");
    assert!(
        !run.exists(),
        "the refused training wrote {}",
        run.display()
    );
    assert!(err.starts_with("helmsman: error: "), "{err}");
    // Run by a caller that runs it again in the full build (cargo xtask): a note.
    let out = Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .args([
            "train",
            "--env",
            &env,
            "--out",
            run.to_str().expect("utf-8"),
        ])
        .env("HELMSMAN_RERUN_WITH_DDPG", "1")
        .output()
        .expect("the binary runs");
    assert_eq!(out.status.code(), Some(3));
    let note = text(&out.stderr);
    assert!(
        note.starts_with("helmsman: ") && !note.contains("error:"),
        "{note}"
    );
    assert!(!run.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_main_study_runs_quick_without_libtorch() {
    let dir = temp("study");
    let out_dir = dir.join("straight-line-quick");
    let out = helmsman(&[
        "experiment",
        "straight-line",
        "--quick",
        "--out",
        out_dir.to_str().expect("utf-8"),
    ]);
    let log = text(&out.stderr);
    assert!(out.status.success(), "{log}");
    // Without a terminal, the long phases say every step.
    assert!(
        log.contains(": tuning Mariner") && log.contains("los tuned ("),
        "{log}"
    );
    assert!(
        log.contains(": scoring Mariner") && log.contains(" seed 1 scored ("),
        "{log}"
    );
    let verdict = std::fs::read_to_string(out_dir.join("verdict.md")).expect("verdict.md");
    assert!(verdict.contains("wins"), "{verdict}");
    let _ = std::fs::remove_dir_all(&dir);
}
