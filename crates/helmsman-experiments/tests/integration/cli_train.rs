//! `helmsman train` and `helmsman evaluate` through the built binary: the run store's
//! reuse rules, its lock and its refusal of damaged records and checkpoint sidecars.

use helmsman_env::EnvConfig;
use helmsman_experiments::run_store::{
    BEST_DIR, BEST_SCORE_FILE, ENV_FILE, GUIDE_LOS_FILE, LOCK_FILE, METRICS_FILE, RESIDUAL_FILE,
    RunDir, TRANSFER_SOURCE_FILE, VALIDATION_FILE,
};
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
    env_of(dir, 50)
}

/// The shipped minimal environment with episodes of `steps` steps, as a file in `dir`.
fn env_of(dir: &Path, steps: usize) -> PathBuf {
    let shipped =
        helmsman_experiments::workspace::resolve(Path::new("configs/envs/straight-minimal.toml"));
    let mut env = EnvConfig::from_file(&shipped).expect("shipped env");
    env.max_steps = steps;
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
    assert!(run.is_finished() && run.has_checkpoint().expect("readable"));
    assert!(run.file(ENV_FILE).is_file() && run.file(METRICS_FILE).is_file());
    let before = crate::files::contents(&out);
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
    crate::files::assert_same_files(&before, &crate::files::contents(&out), "a refused resume");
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
    // The lock is the folder's, not the file's: with `lock` deleted, still one writer.
    std::fs::remove_file(run.file(LOCK_FILE)).expect("the lock file exists");
    let third = train(&env, run.path(), &[]);
    let err = String::from_utf8_lossy(&third.stderr);
    assert!(!third.status.success(), "a second writer got in: {err}");
    assert!(err.contains("is being written by another process"), "{err}");
    assert!(
        !run.file(ENV_FILE).exists(),
        "the second writer wrote a record"
    );
    drop(held);
    let _ = std::fs::remove_dir_all(&dir);
}

fn evaluate(run: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("evaluate")
        .arg("--policy")
        .arg(run)
        .args(["--time-limit", "20"])
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs")
}

/// Runs `damage` on the run folder, checks that `command` then fails with a message
/// containing every one of `expect`, and restores the file `file`.
fn refused_after(
    file: &Path,
    damage: impl FnOnce(&Path),
    command: impl FnOnce() -> Output,
    expect: &[&str],
) {
    let good = std::fs::read(file).expect("read");
    damage(file);
    let out = command();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "accepted a damaged {}: {err}",
        file.display()
    );
    for e in expect {
        assert!(err.contains(e), "{}: no `{e}` in: {err}", file.display());
    }
    std::fs::write(file, good).expect("restore");
}

#[test]
fn damaged_sidecars_and_records_are_refused_naming_the_file() {
    let dir = temp("damaged");
    let env = short_env(&dir);
    let out = dir.join("run");
    let first = train(&env, &out, &[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let run = RunDir::new(&out);
    let ckpt = run.checkpoint_dir().join("checkpoint.toml");
    let best = run.file(BEST_DIR).join("checkpoint.toml");
    let score = run.file(BEST_SCORE_FILE);
    let resume = || train(&env, &out, &["--episodes", "2"]);
    // An edited counter: refused by the sidecar's digest.
    refused_after(
        &ckpt,
        |f| {
            let t = std::fs::read_to_string(f).expect("read");
            let edited = t.replacen("episode = 1", "episode = 0", 1);
            assert_ne!(edited, t);
            std::fs::write(f, edited).expect("edit");
        },
        resume,
        &["checkpoint/checkpoint.toml", "digest mismatch"],
    );
    // A lost sidecar beside its tensors: not a fresh start.
    refused_after(
        &ckpt,
        |f| std::fs::remove_file(f).expect("rm"),
        resume,
        &["checkpoint/checkpoint.toml is missing"],
    );
    // A garbled best score: not "no best agent yet".
    refused_after(
        &score,
        |f| std::fs::write(f, "episode = 1\nscore = ").expect("w"),
        resume,
        &[BEST_SCORE_FILE],
    );
    // A training log emptied, or with a row garbled, is not rebuilt from the checkpoint.
    let log = run.file(METRICS_FILE);
    refused_after(
        &log,
        |f| {
            let t = std::fs::read_to_string(f).expect("read");
            let header = t.lines().next().expect("header");
            std::fs::write(f, format!("{header}\n")).expect("empty");
        },
        resume,
        &[METRICS_FILE, "shorter than recorded"],
    );
    refused_after(
        &log,
        |f| {
            let t = std::fs::read_to_string(f).expect("read");
            std::fs::write(f, t.replacen("\n0,", "\nx,", 1)).expect("garble");
        },
        resume,
        &[METRICS_FILE, "its contents changed", "checkpoint/"],
    );
    // A lost best/ sidecar: evaluate does not fall back to final/.
    let eval_out = dir.join("eval");
    refused_after(
        &best,
        |f| std::fs::remove_file(f).expect("rm"),
        || evaluate(&out, &eval_out),
        &["best/checkpoint.toml", "it is missing"],
    );
    assert!(
        !eval_out.join("metrics.toml").exists(),
        "evaluated another agent"
    );
    // Restored, everything is accepted again.
    let ok = evaluate(&out, &eval_out);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let again = resume();
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    // Not a terminal: the note is a plain line on stderr, not dropped with the bar.
    assert!(err.contains("resuming from episode 1"), "{err}");
    assert_eq!(run.returns().expect("log").len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every record of a finished run is checked against the digests saved with its final
/// agent by every reader: `helmsman evaluate` refuses a record file edited, deleted or
/// added since, naming it, and evaluates nothing.
#[test]
fn evaluate_refuses_every_record_edited_deleted_or_added_since_the_run_finished() {
    let dir = temp("records");
    let env = short_env(&dir);
    let agent = small_agent(&dir);
    let agent_arg = agent.to_str().expect("utf-8 path");
    let base = "configs/los-tuned-straight.toml";
    let out = dir.join("run");
    let opts = ["--agent", agent_arg, "--guided", "--residual", base];
    let first = train(&env, &out, &opts);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let eval_out = dir.join("eval");
    let eval = || evaluate(&out, &eval_out);
    let best_sidecar = format!("{BEST_DIR}/checkpoint.toml");
    for name in [
        ENV_FILE,
        GUIDE_LOS_FILE,
        RESIDUAL_FILE,
        METRICS_FILE,
        VALIDATION_FILE,
        BEST_SCORE_FILE,
        &best_sidecar,
    ] {
        let file = out.join(name);
        assert!(file.is_file(), "{name} was not written");
        // A comment line appended: harmless to a parser, refused by the digest.
        refused_after(
            &file,
            |f| {
                let mut t = std::fs::read(f).expect("read");
                t.extend_from_slice(b"# edited\n");
                std::fs::write(f, t).expect("edit");
            },
            eval,
            &[name, "its contents changed", "since the run saved final/"],
        );
        refused_after(
            &file,
            |f| std::fs::remove_file(f).expect("rm"),
            eval,
            &[name, "it is missing"],
        );
    }
    for name in [TRANSFER_SOURCE_FILE, "ars-policy.toml"] {
        let file = out.join(name);
        std::fs::write(&file, "x = 1\n").expect("add");
        let added = eval();
        let err = String::from_utf8_lossy(&added.stderr);
        assert!(!added.status.success(), "accepted an added {name}: {err}");
        assert!(err.contains(name) && err.contains("it was added"), "{err}");
        std::fs::remove_file(&file).expect("rm");
    }
    assert!(
        !eval_out.join("metrics.toml").exists(),
        "evaluated a run whose records changed"
    );
    let ok = eval();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small agent (fast updates) for the signal test.
fn small_agent(dir: &Path) -> PathBuf {
    agent_of(dir, 32, 20_000, 32, 100)
}

/// An agent file in `dir` with hidden layers of `width`, and the replay and batch sizes.
fn agent_of(dir: &Path, width: usize, capacity: usize, batch: usize, min_replay: usize) -> PathBuf {
    let p = dir.join("agent.toml");
    std::fs::write(
        &p,
        format!(
            "actor_hidden = [{width}, {width}]\ncritic_hidden = [{width}, {width}]\nreplay_capacity = {capacity}\nbatch_size = {batch}\nmin_replay = {min_replay}\n"
        ),
    )
    .expect("agent file");
    p
}

/// Data rows of a run's `training.csv` (0 while it does not exist).
fn logged_episodes(run: &Path) -> usize {
    std::fs::read_to_string(run.join(METRICS_FILE))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn sigint_checkpoints_at_an_episode_boundary_and_the_resume_is_bitwise_identical() {
    let dir = temp("sigint");
    let env = short_env(&dir);
    let agent = small_agent(&dir);
    let agent_arg = agent.to_str().expect("utf-8 path");
    let args = [
        "--agent",
        agent_arg,
        "--episodes",
        "60",
        "--checkpoint-every",
        "5",
    ];
    let whole = dir.join("whole");
    let w = train(&env, &whole, &args);
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));

    let cut = dir.join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("train")
        .arg("--env")
        .arg(&env)
        .args(args)
        .arg("--out")
        .arg(&cut)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    // Once two episodes are logged the handler is installed; then interrupt.
    while logged_episodes(&cut) < 2 && child.try_wait().expect("wait").is_none() {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let out = child.wait_with_output().expect("exits");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted after episode"), "{err}");
    let run = RunDir::new(&cut);
    assert!(!run.is_finished(), "an interrupted run has no final agent");
    let k = helmsman_ddpg::checkpoint::saved_trainer(&run.checkpoint_dir())
        .expect("a resumable checkpoint")
        .expect("with its counters")
        .episode;
    assert!((2..60).contains(&k), "stopped at episode {k}");
    assert_eq!(
        logged_episodes(&cut),
        k as usize,
        "every finished episode is logged"
    );

    let again = train(&env, &cut, &args);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    assert!(err.contains(&format!("resuming from episode {k}")), "{err}");
    for f in [METRICS_FILE, "validation.csv", BEST_SCORE_FILE] {
        let a = std::fs::read_to_string(whole.join(f)).expect("uninterrupted record");
        let b = std::fs::read_to_string(cut.join(f)).expect("resumed record");
        assert_eq!(a, b, "{f} differs after the interrupted run resumed");
    }
    let tensors = |d: &Path| {
        std::fs::read_dir(d)
            .expect("agent folder")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("tensors-"))
            .collect::<Vec<_>>()
    };
    for agent in ["final", BEST_DIR] {
        let names = tensors(&whole.join(agent));
        assert_eq!(names.len(), 1);
        assert_eq!(
            names,
            tensors(&cut.join(agent)),
            "{agent}/ differs (hash of its tensors)"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_options_and_outputs_are_named_once() {
    let dir = temp("options");
    let env = short_env(&dir);
    let nan = train(&env, &dir.join("run"), &["--episodes", "NaN"]);
    let err = String::from_utf8_lossy(&nan.stderr);
    assert!(!nan.status.success(), "{err}");
    assert_eq!(err.matches("--episodes").count(), 1, "{err}");
    assert!(err.contains("`NaN`"), "{err}");
    let file = dir.join("a-file");
    std::fs::write(&file, "not a folder").expect("file");
    for out in [train(&env, &file, &[]), evaluate(&dir.join("run"), &file)] {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{err}");
        assert!(
            err.contains(&format!("--out {}: an existing file", file.display())),
            "{err}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(&file).expect("kept"),
        "not a folder"
    );
    // A config error names the file and its cause once each.
    let bad = dir.join("bad-env.toml");
    std::fs::write(&bad, "max_steps = 0\n").expect("bad env");
    let refused = train(&bad, &dir.join("run"), &[]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{err}");
    assert_eq!(err.matches("max_steps = 0").count(), 1, "{err}");
    assert_eq!(err.matches("bad-env.toml").count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_kill_at_every_file_system_step_resumes_bitwise() {
    use crate::files::{assert_same_files, contents};
    use helmsman_ddpg::checkpoint::crash::{CRASH_ENV, CRASH_EXIT_STATUS};
    let dir = temp("crash");
    let env = env_of(&dir, 20);
    let agent = agent_of(&dir, 16, 1000, 8, 16);
    let agent_arg = agent.to_str().expect("utf-8 path");
    let args = [
        "--agent",
        agent_arg,
        "--guided",
        "--episodes",
        "3",
        "--checkpoint-every",
        "1",
    ];
    let whole = dir.join("whole");
    let w = train(&env, &whole, &args);
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    let expected = contents(&whole);

    let cut = dir.join("cut");
    let mut crashes = 0;
    for n in 1..1000 {
        let _ = std::fs::remove_dir_all(&cut);
        let crashed = Command::new(env!("CARGO_BIN_EXE_helmsman"))
            .arg("train")
            .arg("--env")
            .arg(&env)
            .args(args)
            .arg("--out")
            .arg(&cut)
            .env(CRASH_ENV, n.to_string())
            .output()
            .expect("the binary runs");
        if crashed.status.success() {
            break;
        }
        assert_eq!(
            crashed.status.code(),
            Some(CRASH_EXIT_STATUS),
            "crash point {n}: {}",
            String::from_utf8_lossy(&crashed.stderr)
        );
        crashes += 1;
        let resumed = train(&env, &cut, &args);
        assert!(
            resumed.status.success(),
            "resume after a kill at crash point {n}: {}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_same_files(&expected, &contents(&cut), &format!("a kill at point {n}"));
    }
    // Three episodes with a checkpoint each, validation, best and final agents: dozens
    // of steps. Far fewer means the crash points are not where the writes are.
    eprintln!("killed and resumed at each of {crashes} crash points");
    assert!(crashes >= 30, "only {crashes} crash points");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `helmsman train --residual FILE --authority K` trains a correction to that LOS: the
/// run records the base's tuning and authority, refuses a resume with another authority,
/// and is evaluated on its base. Bad authorities are refused before any folder exists.
#[test]
fn residual_training_records_its_base_and_refuses_another() {
    let dir = temp("residual");
    let env = short_env(&dir);
    let agent = small_agent(&dir);
    let base = "configs/los-tuned-straight.toml";
    let out = dir.join("run");
    let agent_arg = agent.to_str().expect("utf-8 path");
    let opts = ["--agent", agent_arg, "--guided", "--residual", base];
    let first = train(&env, &out, &[&opts[..], &["--authority", "0.25"]].concat());
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let rec = RunDir::new(&out)
        .recorded_residual()
        .expect("readable")
        .expect("a residual record");
    assert_eq!(rec.authority, 0.25);
    let tuning = helmsman_experiments::baselines::los_tuning(
        &helmsman_experiments::workspace::resolve(Path::new(base)),
        helmsman_env::VesselKind::Mariner,
    )
    .expect("shipped tuning");
    assert_eq!(rec.base, tuning);
    let before = crate::files::contents(&out);
    let other = train(&env, &out, &[&opts[..], &["--authority", "0.5"]].concat());
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(
        !other.status.success(),
        "resumed with another authority: {err}"
    );
    assert!(err.contains("authority"), "{err}");
    crate::files::assert_same_files(&before, &crate::files::contents(&out), "a refused resume");
    let eval = evaluate(&out, &dir.join("eval"));
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    for (extra, says) in [
        (
            &["--residual", base, "--authority", "3"][..],
            "--authority 3: outside",
        ),
        (
            &["--residual", base, "--authority", "0"][..],
            "--authority 0: outside",
        ),
        // clap's refusal: the option it needs, named.
        (&["--authority", "0.5"][..], "--residual <LOS_FILE>"),
    ] {
        let fresh = dir.join("refused");
        let out = train(&env, &fresh, extra);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(says),
            "{extra:?}: {err}"
        );
        assert!(!fresh.exists(), "{extra:?} created the run folder");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An unfinished run that lost the checkpoint it trained past (deleted, or replaced by
/// a file) is refused naming the folder and what to do, and every file is
/// byte-identical afterwards: never a fresh start over its logs and best agent.
#[test]
fn an_unfinished_run_without_its_checkpoint_is_no_fresh_start() {
    use crate::files::{assert_same_files, contents};
    let dir = temp("lost-checkpoint");
    let env = short_env(&dir);
    let out = dir.join("run");
    let first = train(&env, &out, &["--episodes", "2"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    // As a kill after the second checkpoint leaves it, with that checkpoint then lost.
    let run = RunDir::new(&out);
    std::fs::remove_dir_all(run.file(helmsman_experiments::run_store::FINAL_DIR)).expect("final");
    let _ = std::fs::remove_file(run.file(helmsman_experiments::run_store::DONE_MARKER));
    std::fs::remove_dir_all(run.checkpoint_dir()).expect("rm checkpoint");
    let refused = |what: &str| {
        let before = contents(&out);
        let again = train(&env, &out, &["--episodes", "3"]);
        let err = String::from_utf8_lossy(&again.stderr);
        assert!(!again.status.success(), "{what}: a fresh start: {err}");
        assert!(
            err.contains(&out.display().to_string())
                && err.contains("--retrain")
                && err.contains("checkpoint"),
            "{what}: {err}"
        );
        assert_same_files(&before, &contents(&out), what);
        err.into_owned()
    };
    let err = refused("a deleted checkpoint");
    assert!(
        err.contains("records 2 checkpoints") && err.contains("no loadable checkpoint/"),
        "{err}"
    );
    std::fs::write(run.checkpoint_dir(), "not a folder").expect("a file");
    let err = refused("a checkpoint replaced by a file");
    assert!(err.contains("is not a folder"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A training whose agent would exceed the memory limit is refused naming the figure
/// and the limit's variable before its first record is written (nothing allocated).
#[test]
fn a_training_above_the_memory_limit_is_refused_before_anything_is_written() {
    let dir = temp("memory");
    let env = short_env(&dir);
    let out = dir.join("run");
    let refused = Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("train")
        .arg("--env")
        .arg(&env)
        .args(["--episodes", "1"])
        .arg("--out")
        .arg(&out)
        .env(helmsman_env::memory::MEMORY_LIMIT_ENV, "1M")
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{err}");
    assert!(
        err.contains("a DDPG agent (replay_capacity = ")
            && err.contains("above the memory limit of 1.0 MiB")
            && err.contains(helmsman_env::memory::MEMORY_LIMIT_ENV),
        "{err}"
    );
    let run = RunDir::new(&out);
    assert!(!run.file(ENV_FILE).exists() && !run.file(METRICS_FILE).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Under an address-space limit (`ulimit -v`, a batch job's cap) too small for the
/// agent, the training is refused before it builds the agent, naming the figures and
/// the limit, instead of ending in an abort inside libtorch. The limit, 800 000 KiB,
/// holds the binary with libtorch loaded (about 500 MB mapped) but not the agent's
/// 10 000 000-transition replay buffer (about 570 MiB).
#[cfg(target_os = "linux")]
#[test]
fn a_training_beyond_the_address_space_limit_is_refused_naming_it() {
    let dir = temp("address-space");
    let env = short_env(&dir);
    let shipped =
        helmsman_experiments::workspace::resolve(Path::new("configs/agents/ddpg-thesis.toml"));
    let agent_text = std::fs::read_to_string(shipped).expect("shipped agent");
    assert!(agent_text.contains("replay_capacity = 1000000\n"));
    let agent = dir.join("agent.toml");
    let big = agent_text.replace(
        "replay_capacity = 1000000\n",
        "replay_capacity = 10000000\n",
    );
    std::fs::write(&agent, big).expect("agent file");
    let out = dir.join("run");
    let refused = Command::new("sh")
        .args(["-c", "ulimit -v 800000 && exec \"$0\" \"$@\""])
        .arg(env!("CARGO_BIN_EXE_helmsman"))
        .arg("train")
        .arg("--env")
        .arg(&env)
        .arg("--agent")
        .arg(&agent)
        .args(["--episodes", "1"])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{err}");
    assert!(
        err.contains("replay_capacity = 10000000")
            && err.contains("under its address-space limit (ulimit -v)"),
        "{err}"
    );
    let run = RunDir::new(&out);
    assert!(!run.file(ENV_FILE).exists() && !run.file(METRICS_FILE).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every way `helmsman train` reuses a run folder (a finished run continued with a
/// raised budget, a resume, a guided run resumed unguided, a finished run without its
/// checkpoint) runs the one agreement check before it writes anything: a changed record
/// is refused naming the setting, and every file is byte-identical afterwards.
#[test]
fn every_way_a_run_is_reused_is_checked_before_anything_is_written() {
    use crate::files::{assert_same_files, contents};
    let dir = temp("agreement");
    let env = short_env(&dir);
    let out = dir.join("run");
    let first = train(&env, &out, &[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let guided_out = dir.join("guided");
    let guided = train(&env, &guided_out, &["--guided"]);
    assert!(
        guided.status.success(),
        "{}",
        String::from_utf8_lossy(&guided.stderr)
    );
    // One reward setting changed in the environment file.
    let mut changed = EnvConfig::from_file(&env).expect("env");
    changed.reward.sigma = 25.0;
    let changed_env = dir.join("changed.toml");
    std::fs::write(&changed_env, changed.to_toml_string().expect("toml")).expect("write");
    let refused = |env_file: &Path, run: &Path, extra: &[&str], says: &str| {
        let before = contents(run);
        let again = train(env_file, run, extra);
        let err = String::from_utf8_lossy(&again.stderr);
        assert!(!again.status.success(), "{extra:?} accepted: {err}");
        assert!(err.contains(says), "{extra:?}: no `{says}` in: {err}");
        assert_same_files(&before, &contents(run), &format!("refused {extra:?}"));
    };
    // A finished run continued with a raised budget under a changed environment.
    refused(
        &changed_env,
        &out,
        &["--episodes", "2"],
        "reward.sigma: trained with 10",
    );
    // The same at the same budget (a reuse), and a resume asking for a guide.
    refused(&changed_env, &out, &[], "reward.sigma");
    refused(
        &env,
        &out,
        &["--episodes", "2", "--guided"],
        "no record of its LOS guide",
    );
    // A guided run continued without its guide.
    refused(
        &env,
        &guided_out,
        &["--episodes", "2"],
        "requested unguided",
    );
    // A finished run whose checkpoint was lost is no fresh start.
    std::fs::remove_dir_all(RunDir::new(&out).checkpoint_dir()).expect("rm checkpoint");
    refused(
        &env,
        &out,
        &["--episodes", "2"],
        "no checkpoint/ to continue from",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The whole matrix of `helmsman train`'s reuse paths (the same budget: a reuse; a
/// raised budget: a continuation from the checkpoint) × every kind of changed record
/// (environment, agent, seed, vessel, current, guide, end-to-end vs residual, residual
/// base, residual authority), for an end-to-end run and a residual one: each refused,
/// naming the setting with both values, every file byte-identical afterwards.
#[test]
fn every_changed_record_is_refused_on_every_reuse_path() {
    use crate::files::{assert_same_files, contents};
    let dir = temp("matrix");
    let env = short_env(&dir);
    let resolve = |p: &str| helmsman_experiments::workspace::resolve(Path::new(p));
    let los = resolve("configs/los.toml");
    let los_text = std::fs::read_to_string(&los).expect("los.toml");
    assert!(los_text.contains("\nlambda = 0.2\n"));
    let other_los = dir.join("los-other.toml");
    std::fs::write(
        &other_los,
        los_text.replace("\nlambda = 0.2\n", "\nlambda = 0.02\n"),
    )
    .expect("tuning");
    let agent_text =
        std::fs::read_to_string(resolve("configs/agents/ddpg-thesis.toml")).expect("agent");
    assert!(agent_text.contains("\ngamma = 0.99\n"));
    let other_agent = dir.join("agent-other.toml");
    std::fs::write(
        &other_agent,
        agent_text.replace("\ngamma = 0.99\n", "\ngamma = 0.95\n"),
    )
    .expect("agent");
    let mut changed = EnvConfig::from_file(&env).expect("env");
    changed.reward.sigma = 25.0;
    let other_env = dir.join("env-other.toml");
    std::fs::write(&other_env, changed.to_toml_string().expect("toml")).expect("env");

    let s = |p: &Path| p.display().to_string();
    let (los, other_los, other_agent) = (s(&los), s(&other_los), s(&other_agent));
    let plain = dir.join("plain");
    let residual = dir.join("residual");
    for (run, extra) in [
        (&plain, vec![]),
        (&residual, vec!["--residual", los.as_str()]),
    ] {
        let o = train(&env, run, &extra);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // (run, environment file, arguments, what the refusal must name)
    let cases: Vec<(&Path, &Path, Vec<&str>, &str)> = vec![
        (&plain, &other_env, vec![], "reward.sigma: trained with 10"),
        (
            &plain,
            &env,
            vec!["--agent", &other_agent],
            "`gamma = 0.99`, requested `gamma = 0.95`",
        ),
        (
            &plain,
            &env,
            vec!["--seed", "2"],
            "`seed = 1`, requested `seed = 2`",
        ),
        (
            &plain,
            &env,
            vec!["--vessel", "tanker"],
            "vessel: trained with \"mariner\", requested \"tanker\"",
        ),
        (
            &plain,
            &env,
            vec!["--random-current", "0.5"],
            "current.mode: trained with \"none\", requested \"random\"",
        ),
        (&plain, &env, vec!["--guided"], "no record of its LOS guide"),
        (
            &plain,
            &env,
            vec!["--residual", &los],
            "trained end to end (no residual.toml), requested as a residual",
        ),
        (
            &residual,
            &env,
            vec![],
            "trained as a residual correction (authority 0.5), requested end to end",
        ),
        (
            &residual,
            &env,
            vec!["--residual", &other_los],
            "on LOS λ = 0.2, Δ = 2.5 L_pp (Los), requested authority 0.5 on λ = 0.02",
        ),
        (
            &residual,
            &env,
            vec!["--residual", &los, "--authority", "0.7"],
            "authority 0.5 on LOS λ = 0.2, Δ = 2.5 L_pp (Los), requested authority 0.7",
        ),
        (
            &residual,
            &other_env,
            vec!["--residual", &los],
            "reward.sigma: trained with 10",
        ),
        (
            &residual,
            &env,
            vec!["--residual", &los, "--seed", "2"],
            "`seed = 1`, requested `seed = 2`",
        ),
    ];
    for (run, env_file, args, says) in &cases {
        // The budget of the first training (a reuse), then a raised one (a continuation).
        for budget in ["1", "2"] {
            let mut all: Vec<&str> = vec!["--episodes", budget];
            all.extend(args.iter().copied());
            let before = contents(run);
            let again = Command::new(env!("CARGO_BIN_EXE_helmsman"))
                .arg("train")
                .arg("--env")
                .arg(env_file)
                .args(["--checkpoint-every", "1"])
                .arg("--out")
                .arg(run)
                .args(&all)
                .output()
                .expect("the binary runs");
            let err = String::from_utf8_lossy(&again.stderr);
            let what = format!("{} {all:?}", run.display());
            assert_eq!(again.status.code(), Some(1), "{what} accepted: {err}");
            assert!(err.contains(says), "{what}: no `{says}` in: {err}");
            assert_same_files(&before, &contents(run), &format!("refused {what}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
