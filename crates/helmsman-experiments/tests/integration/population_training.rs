//! Runs trained as one population by `train_all`: each run keeps its own folder and
//! records, members with the same seed stay identical, and a population continued from
//! its members' checkpoints (a raised budget) equals one trained straight through.

use helmsman_experiments::run_store::{FINAL_DIR, METRICS_FILE, RunDir};
use helmsman_experiments::spec::TrainSpec;
use helmsman_experiments::study::{file, plan};
use helmsman_experiments::training::{Schedule, train_all};
use std::path::Path;

/// The quick thesis-DDPG study's first Mariner run (end to end, minimal observation),
/// on small networks, as `name` under `root` with `seed`, trained for `episodes`.
fn spec(root: &Path, name: &str, seed: u64, episodes: u64) -> TrainSpec {
    let resolved = file::load(&helmsman_experiments::workspace::resolve(
        &helmsman_experiments::study::shipped("thesis-ddpg"),
    ))
    .expect("shipped study");
    let opts = plan::PlanOptions {
        quick: true,
        out: Some(root.to_path_buf()),
        ..plan::PlanOptions::default()
    };
    let p = plan::plan(&resolved, &opts).expect("plans");
    let mut s = p
        .jobs
        .into_iter()
        .find(|j| p.cells[j.cell].vessel == helmsman_env::VesselKind::Mariner)
        .expect("a Mariner run")
        .spec;
    assert!(s.ars.is_none() && s.residual.is_none() && s.guide.is_none());
    s.name = name.to_owned();
    s.dir = RunDir::new(root.join(name));
    s.seed = seed;
    s.agent.seed = seed;
    s.agent.actor_hidden = [16, 16];
    s.agent.critic_hidden = [16, 16];
    s.episodes = episodes;
    s.checkpoint_every = 1;
    s
}

fn metrics(root: &Path, name: &str) -> String {
    std::fs::read_to_string(root.join(name).join(METRICS_FILE)).expect("training.csv")
}

/// The final agent's tensors file, byte for byte.
fn final_tensors(root: &Path, name: &str) -> Vec<u8> {
    let dir = root.join(name).join(FINAL_DIR);
    let file = std::fs::read_dir(&dir)
        .expect("final/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("tensors-"))
        })
        .unwrap_or_else(|| panic!("no tensors file in {}", dir.display()));
    std::fs::read(file).expect("tensors")
}

#[test]
fn a_population_keeps_runs_apart_and_resumes_exactly() {
    let root = std::env::temp_dir().join(format!("helmsman-pop-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let schedule = Schedule {
        parallel: 1,
        population: 8,
    };
    // Three members: two with seed 1, one with seed 2.
    let specs = [
        spec(&root, "a", 1, 3),
        spec(&root, "a-twin", 1, 3),
        spec(&root, "b", 2, 3),
    ];
    train_all(&specs, schedule, false).expect("population trains");
    for name in ["a", "a-twin", "b"] {
        let run = RunDir::new(root.join(name));
        assert!(run.is_done(3), "{name} is not marked done");
        assert!(run.file("best").is_dir() && run.file("checkpoint").is_dir());
        assert_eq!(
            metrics(&root, name).lines().count(),
            4,
            "{name}: header + 3 episodes"
        );
    }
    assert_eq!(metrics(&root, "a"), metrics(&root, "a-twin"));
    assert_eq!(final_tensors(&root, "a"), final_tensors(&root, "a-twin"));
    assert_ne!(
        metrics(&root, "a"),
        metrics(&root, "b"),
        "seeds 1 and 2 trained alike"
    );
    // The same three members trained for 2 episodes, then continued to 3 from their
    // checkpoints, end where the straight 3-episode population ended.
    let split = root.join("split");
    let short = [
        spec(&split, "a", 1, 2),
        spec(&split, "a-twin", 1, 2),
        spec(&split, "b", 2, 2),
    ];
    train_all(&short, schedule, false).expect("first part");
    let long = [
        spec(&split, "a", 1, 3),
        spec(&split, "a-twin", 1, 3),
        spec(&split, "b", 2, 3),
    ];
    train_all(&long, schedule, false).expect("continued");
    for name in ["a", "b"] {
        assert_eq!(
            metrics(&split, name),
            metrics(&root, name),
            "{name} records"
        );
        assert_eq!(
            final_tensors(&split, name),
            final_tensors(&root, name),
            "{name} agent"
        );
    }
    // Finished runs are reused: nothing is rewritten.
    let before = std::fs::metadata(root.join("a").join(METRICS_FILE))
        .and_then(|m| m.modified())
        .expect("mtime");
    train_all(&specs, schedule, false).expect("reuse");
    let after = std::fs::metadata(root.join("a").join(METRICS_FILE))
        .and_then(|m| m.modified())
        .expect("mtime");
    assert_eq!(before, after);
    let _ = std::fs::remove_dir_all(&root);
}

/// Set by [`a_kill_at_every_step_of_a_population_resumes_bitwise`] for its child
/// process: the folder [`population_crash_child`] trains into.
const CHILD_ROOT: &str = "HELMSMAN_TEST_POPULATION_ROOT";

/// Two members (seeds 1 and 2), two episodes of 30 steps, a checkpoint after each.
fn crash_specs(root: &Path) -> [TrainSpec; 2] {
    [spec(root, "a", 1, 2), spec(root, "b", 2, 2)].map(|mut s| {
        s.env.max_steps = 30;
        s.agent.min_replay = 16;
        s.agent.batch_size = 8;
        s
    })
}

const CRASH_SCHEDULE: Schedule = Schedule {
    parallel: 1,
    population: 2,
};

#[test]
#[ignore = "the child process of a_kill_at_every_step_of_a_population_resumes_bitwise"]
fn population_crash_child() {
    let root = std::env::var_os(CHILD_ROOT).expect("started by the crash test");
    train_all(&crash_specs(Path::new(&root)), CRASH_SCHEDULE, false).expect("trains");
}

#[test]
fn a_kill_at_every_step_of_a_population_resumes_bitwise() {
    use crate::files::{assert_same_files, contents};
    use helmsman_ddpg::checkpoint::crash::{CRASH_ENV, CRASH_EXIT_STATUS};
    let root = std::env::temp_dir().join(format!("helmsman-pop-crash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let whole = root.join("whole");
    train_all(&crash_specs(&whole), CRASH_SCHEDULE, false).expect("uninterrupted");
    let expected = contents(&whole);
    let cut = root.join("cut");
    let mut crashes = 0;
    for n in 1..1000 {
        let _ = std::fs::remove_dir_all(&cut);
        let child = std::process::Command::new(std::env::current_exe().expect("test binary"))
            .args(["--exact", "population_training::population_crash_child"])
            .args(["--ignored", "--test-threads=1", "--quiet"])
            .env(CRASH_ENV, n.to_string())
            .env(CHILD_ROOT, &cut)
            .output()
            .expect("the test binary runs");
        if child.status.success() {
            break;
        }
        assert_eq!(
            child.status.code(),
            Some(CRASH_EXIT_STATUS),
            "crash point {n}: {}",
            String::from_utf8_lossy(&child.stdout)
        );
        crashes += 1;
        train_all(&crash_specs(&cut), CRASH_SCHEDULE, false)
            .unwrap_or_else(|e| panic!("resume after a kill at crash point {n}: {e}"));
        assert_same_files(&expected, &contents(&cut), &format!("a kill at point {n}"));
    }
    eprintln!("killed and resumed at each of {crashes} crash points");
    assert!(crashes >= 30, "only {crashes} crash points");
    let _ = std::fs::remove_dir_all(&root);
}
