//! The outputs of `helmsman maneuver` and `helmsman nomoto` (fixed names in `--out`) are written
//! through a temporary file and a rename: a rerun that fails while writing (here at a
//! file-size limit, as a full disk would) keeps the previous good files, byte for byte,
//! and leaves no temporary file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-out-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `helmsman ARGS`, under a file-size limit of `blocks` blocks when given (SIGXFSZ
/// ignored, so that a write past the limit fails with an error instead of a signal).
fn helmsman(args: &[&str], blocks: Option<u32>) -> Output {
    let bin = env!("CARGO_BIN_EXE_helmsman");
    match blocks {
        None => Command::new(bin).args(args).output(),
        Some(b) => Command::new("sh")
            .arg("-c")
            .arg(format!("trap '' XFSZ; ulimit -f {b}; exec \"$0\" \"$@\""))
            .arg(bin)
            .args(args)
            .output(),
    }
    .expect("the binary runs")
}

/// Every file in `dir` with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("dir")
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("read"),
            )
        })
        .collect();
    out.sort();
    out
}

/// Runs `good`, then `rerun` under an 8-block file-size limit: the rerun fails and the
/// folder holds exactly the files `good` wrote.
fn a_failed_rerun_keeps_the_files(dir: &Path, good: &[&str], rerun: &[&str], wrote: &[&str]) {
    let first = helmsman(good, None);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = files(dir);
    let names: Vec<&str> = before.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, wrote);
    let failed = helmsman(rerun, Some(8));
    assert!(
        !failed.status.success(),
        "the rerun fit in the limit: {}",
        String::from_utf8_lossy(&failed.stdout)
    );
    assert!(
        files(dir) == before,
        "a failed rerun changed or left files: {:?}",
        files(dir)
            .iter()
            .map(|(n, b)| (n, b.len()))
            .collect::<Vec<_>>()
    );
}

#[test]
fn a_failed_maneuver_rerun_keeps_the_previous_csv_and_plot() {
    let dir = temp("maneuver");
    let c = dir.to_str().expect("utf-8");
    let args = |rudder| {
        vec![
            "maneuver",
            "step",
            "--vessel",
            "mariner",
            "--rudder",
            rudder,
            "--duration",
            "100",
            "--out",
            c,
        ]
    };
    a_failed_rerun_keeps_the_files(
        &dir,
        &args("5"),
        &args("10"),
        &["step_mariner.csv", "step_mariner.svg"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_nomoto_rerun_keeps_the_previous_csv_and_plot() {
    let dir = temp("nomoto");
    let d = dir.to_str().expect("utf-8");
    let args = |rudder| {
        vec![
            "nomoto",
            "--vessel",
            "mariner",
            "--rudder",
            rudder,
            "--duration",
            "200",
            "--out",
            d,
        ]
    };
    a_failed_rerun_keeps_the_files(
        &dir,
        &args("5"),
        &args("10"),
        &["nomoto_mariner.csv", "nomoto_mariner.svg"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The command line's own rules: clap's usage errors exit 2, `--help` exits 0, a
/// failure 1 with its cause; `completions bash` prints a script naming the subcommands.
#[test]
fn usage_errors_help_failures_and_completions() {
    let bad = helmsman(
        &["maneuver", "spin", "--vessel", "mariner", "--rudder", "5"],
        None,
    );
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("invalid value 'spin'") && err.contains("turning-circle"),
        "{err}"
    );
    let none = helmsman(&[], None);
    assert_eq!(none.status.code(), Some(2));
    let help = helmsman(&["nomoto", "--help"], None);
    assert_eq!(help.status.code(), Some(0));
    let out = String::from_utf8_lossy(&help.stdout);
    assert!(
        out.contains("[default: 5000]") && out.contains("nomoto_<vessel>.csv"),
        "{out}"
    );
    let dir = temp("failure");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").expect("file");
    let f = file.to_str().expect("utf-8");
    let failed = helmsman(&["nomoto", "--vessel", "mariner", "--out", f], None);
    assert_eq!(failed.status.code(), Some(1));
    let err = String::from_utf8_lossy(&failed.stderr);
    assert!(err.starts_with("helmsman: error: --out "), "{err}");
    let bash = helmsman(&["completions", "bash"], None);
    assert_eq!(bash.status.code(), Some(0));
    let script = String::from_utf8_lossy(&bash.stdout);
    for sub in [
        "maneuver",
        "nomoto",
        "experiment",
        "study",
        "train",
        "evaluate",
        "tune-los",
    ] {
        assert!(script.contains(sub), "{sub} missing from the bash script");
    }
    assert!(script.contains("complete -F _helmsman"), "{script}");
    let _ = std::fs::remove_dir_all(&dir);
}
