//! `helmsman fidelity` stopped by Ctrl-C: exit 130, the finished benchmark runs kept, and
//! the same command resumes to the files of an uninterrupted run.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use std::process::{Command, Stdio};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-fid-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp");
    dir
}

/// The project's variant alone (12 benchmark runs), one thread.
fn command(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_helmsman"));
    c.args(["fidelity", "--only", "project", "--threads", "1", "--out"])
        .arg(out);
    c
}

#[test]
fn an_interrupted_fidelity_search_keeps_its_runs_and_resumes_to_the_same_result() {
    let dir = temp("resume");
    let whole = dir.join("whole");
    let o = command(&whole).output().expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Stopped once its first run is done.
    let out = dir.join("resumed");
    let mut child = command(&out)
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawns");
    let mut err = BufReader::new(child.stderr.take().expect("stderr"));
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        assert!(
            err.read_line(&mut line).expect("reads") > 0,
            "ended early: {seen}"
        );
        seen.push_str(&line);
        if line.contains("1/12 benchmark runs") {
            break;
        }
    }
    let killed = Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .expect("kill");
    assert!(killed.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut err, &mut rest).expect("reads");
    let status = child.wait().expect("ends");
    assert_eq!(status.code(), Some(130), "{seen}{rest}");
    assert!(
        rest.contains("finished benchmark run(s) kept in")
            && rest.contains("run the same command again to resume"),
        "{rest}"
    );
    assert!(!out.exists(), "no result folder before every run is done");
    let partial = dir.join(".resumed.helmsman-partial");
    assert!(partial.join("fidelity-runs.csv").is_file());

    let again = command(&out).output().expect("runs");
    let text = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{text}");
    assert!(
        text.contains("kept by an interrupted run are reused"),
        "{text}"
    );
    crate::files::assert_same_files(
        &crate::files::contents(&whole),
        &crate::files::contents(&out),
        "a resume",
    );
    assert!(
        !partial.exists(),
        "the kept runs go once the result is written"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
