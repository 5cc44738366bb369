//! Runs trained by random search (`learner = "ars"`): the run folder's records, the
//! policy handed on, an exact continuation of a raised budget, and the refusal to resume
//! a run with other settings.

use helmsman_experiments::config::{ArsTraining, ResidualConfig};
use helmsman_experiments::run_store::{ENV_FILE, RESIDUAL_FILE, RunDir};
use helmsman_experiments::spec::TrainSpec;
use helmsman_experiments::study::{file, plan};
use helmsman_experiments::training::{ars, load_policy};
use std::path::Path;

/// The quick straight-line study's first run as a random-search run of `generations`
/// under `root/name`, on 40-step episodes.
fn spec(root: &Path, name: &str, generations: usize) -> TrainSpec {
    let resolved = file::load(&helmsman_experiments::workspace::resolve(
        &helmsman_experiments::study::shipped("straight-line"),
    ))
    .expect("shipped study");
    let opts = plan::PlanOptions {
        quick: true,
        out: Some(root.to_path_buf()),
        ..plan::PlanOptions::default()
    };
    let p = plan::plan(&resolved, &opts).expect("plans");
    let mut s = p.jobs.into_iter().next().expect("a run").spec;
    s.ars = Some(ArsTraining {
        generations,
        validate_every: 1,
        directions: 3,
        top: 2,
        episodes: 1,
        noise: 0.05,
        step_size: 0.02,
        ..ArsTraining::default()
    });
    s.episodes = generations as u64;
    s.name = name.to_owned();
    s.dir = RunDir::new(root.join(name));
    s.env.max_steps = 40;
    // Residual on the shipped LOS, so that the run records its base.
    s.residual = Some(ResidualConfig::default());
    s
}

/// Asserts that training `spec` is refused because its run folder holds a run with other
/// settings, the refusal naming the setting that differs with both values (`says`).
fn assert_not_resumed(spec: &TrainSpec, says: &str) {
    let err = ars::train_all([spec], 1, false).expect_err("refused");
    let text = format!("{err:#}");
    assert!(text.contains("other settings"), "{text}");
    assert!(text.contains(says), "no `{says}` in: {text}");
}

fn read(root: &Path, name: &str, file: &str) -> String {
    std::fs::read_to_string(root.join(name).join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn a_search_run_records_hands_on_and_continues_exactly() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    // Straight through for 4 generations, and 2 then raised to 4.
    let whole = spec(&root, "whole", 4);
    assert_eq!(whole.episodes, 4, "the budget is counted in generations");
    ars::train_all([&whole], 2, false).expect("train");
    let part = spec(&root, "part", 2);
    ars::train_all([&part], 1, false).expect("train");
    assert!(part.dir.is_done(2));
    let part = spec(&root, "part", 4);
    ars::train_all([&part], 3, false).expect("continue");
    assert!(part.dir.is_done(4));
    // The same search, whatever the threads and the interruption.
    for file in [ars::STATE_FILE, ars::LOG_FILE, ars::POLICY_FILE] {
        assert_eq!(
            read(&root, "whole", file),
            read(&root, "part", file),
            "{file}"
        );
    }
    // One validation before the first generation and one after each.
    let log = read(&root, "whole", ars::LOG_FILE);
    assert_eq!(log.lines().count(), 1 + 5, "{log}");
    // What is handed on is the best validated policy if it beat the base, else the base.
    let scores: Vec<f64> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).expect("score").parse().expect("number"))
        .collect();
    let h = ars::load(&whole.dir, 6)
        .expect("policy")
        .expect("a search run");
    let best = scores[1..]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if best > scores[0] {
        assert_eq!(h.score, best);
        assert!(h.generation >= 1);
    } else {
        assert_eq!(h.generation, 0);
        assert!(h.policy.params().iter().all(|&p| p == 0.0));
    }
    assert_eq!(h.base_score, scores[0]);
    // The evaluation loads it like any learned run; a wrong width is refused.
    assert!(load_policy(&whole.dir, 6).is_ok());
    assert!(ars::load(&whole.dir, 8).is_err());
    assert!(ars::is_search_run(&whole.dir));
    // `helmsman evaluate --policy` finds the run's environment and residual base.
    assert_eq!(
        whole.dir.recorded_env().expect("env.toml"),
        Some(whole.env.clone())
    );
    let rec = whole
        .dir
        .recorded_residual()
        .expect("residual.toml")
        .expect("a base");
    assert_eq!(rec.authority, 0.5);
    let out = root.join("eval");
    let ran = std::process::Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("evaluate")
        .arg("--policy")
        .arg(whole.dir.path())
        .args(["--time-limit", "20"])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the binary runs");
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    assert!(out.join("metrics.toml").is_file());
    // What evaluate reads beside the policy is held to the digested ars-run.toml.
    let run_dir = whole.dir.path();
    let refused = |name: &str, says: &str| {
        let e = format!("{:#}", ars::verify_finished(&whole.dir).expect_err(name));
        assert!(e.contains(name) && e.contains(says), "{name}: {e}");
    };
    let env_text = read(&root, "whole", ENV_FILE);
    let mut other = whole.env.clone();
    other.max_steps = 41;
    std::fs::write(
        run_dir.join(ENV_FILE),
        other.to_toml_string().expect("toml"),
    )
    .expect("w");
    refused(ENV_FILE, "differs from the environment");
    let ran = std::process::Command::new(env!("CARGO_BIN_EXE_helmsman"))
        .arg("evaluate")
        .arg("--policy")
        .arg(run_dir)
        .arg("--out")
        .arg(root.join("eval-refused"))
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&ran.stderr);
    assert!(!ran.status.success() && err.contains(ENV_FILE), "{err}");
    std::fs::write(run_dir.join(ENV_FILE), env_text).expect("restore");
    let res_text = read(&root, "whole", RESIDUAL_FILE);
    let edited = res_text.replacen("authority = 0.5", "authority = 0.25", 1);
    assert_ne!(edited, res_text);
    std::fs::write(run_dir.join(RESIDUAL_FILE), edited).expect("w");
    refused(RESIDUAL_FILE, "authority 0.25");
    std::fs::remove_file(run_dir.join(RESIDUAL_FILE)).expect("rm");
    refused(RESIDUAL_FILE, "it is missing");
    std::fs::write(run_dir.join(RESIDUAL_FILE), res_text).expect("restore");
    ars::verify_finished(&whole.dir).expect("restored");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_search_run_with_other_settings_is_not_resumed() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-refuse-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let first = spec(&root, "run", 1);
    ars::train_all([&first], 1, false).expect("train");
    // Finished, it is not reused with other settings either.
    let mut same_budget = spec(&root, "run", 1);
    same_budget.ars.as_mut().expect("ars").noise = 0.1;
    let says = "search.noise: searched with 0.05, requested 0.1";
    assert_not_resumed(&same_budget, says);
    let mut other = spec(&root, "run", 2);
    other.ars.as_mut().expect("ars").noise = 0.1;
    assert_not_resumed(&other, says);
    // --retrain starts it again.
    ars::train_all([&other], 1, true).expect("retrain");
    assert!(other.dir.is_done(2));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_search_with_ssec_records_it_searches_with_the_integrator_and_is_not_resumed_without() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-ssec-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let plain = spec(&root, "plain", 2);
    let mut with = spec(&root, "with", 2);
    // Integrating everywhere, so that the short episodes' errors reach ê.
    with.ars.as_mut().expect("ars").ssec = Some(helmsman_env::SsecConfig {
        k_i: 0.05,
        band: f64::INFINITY,
        rate_band: f64::INFINITY,
        ..helmsman_env::SsecConfig::default()
    });
    ars::train_all([&plain, &with], 1, false).expect("train");
    let record = read(&root, "with", ars::RUN_FILE);
    assert!(
        record.contains("[ssec]") && record.contains("k_i = 0.05"),
        "{record}"
    );
    assert!(!read(&root, "plain", ars::RUN_FILE).contains("ssec"));
    // The zero correction ignores its observation, so both start from the base's score;
    // after a generation the corrections see y_e + ê in one run and y_e in the other.
    let log = |name| {
        read(&root, name, ars::LOG_FILE)
            .lines()
            .skip(1)
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    let (p, w) = (log("plain"), log("with"));
    assert_eq!(p.len(), 3);
    assert_eq!(p[0], w[0], "the base alone");
    assert_ne!(p[1..], w[1..], "the integrator changed what was searched");
    // Resuming it without SSEC is refused.
    assert_not_resumed(
        &spec(&root, "with", 3),
        "ssec.k_i: searched with 0.05, requested absent",
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_search_validates_on_as_many_episodes_as_it_is_told_and_records_the_count() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-val-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let ten = spec(&root, "ten", 1);
    let mut one = spec(&root, "one", 1);
    one.ars.as_mut().expect("ars").validation_episodes = 1;
    let mut twenty = spec(&root, "twenty", 1);
    twenty.ars.as_mut().expect("ars").validation_episodes = 20;
    ars::train_all([&ten, &one, &twenty], 1, false).expect("train");
    assert!(!read(&root, "ten", ars::RUN_FILE).contains("validation_episodes"));
    assert!(read(&root, "one", ars::RUN_FILE).contains("validation_episodes = 1"));
    // The base's score (generation 0) is the mean over the episodes validated: the first
    // ten of twenty are the default's, so the twenty-episode mean lies elsewhere, and
    // one episode alone too.
    let base = |name| -> f64 {
        let log = read(&root, name, ars::LOG_FILE);
        let line = log.lines().nth(1).expect("generation 0");
        assert!(line.starts_with("0,"), "{line}");
        line[2..].parse().expect("a number")
    };
    let (b10, b1, b20) = (base("ten"), base("one"), base("twenty"));
    assert_ne!(b10, b1);
    assert_ne!(b10, b20);
    // Resuming with another count is refused.
    let mut again = spec(&root, "one", 2);
    again.ars.as_mut().expect("ars").validation_episodes = 2;
    assert_not_resumed(&again, "validation_episodes: searched with 1, requested 2");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_budget_between_validations_continues_like_one_trained_straight_through() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-between-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let every = |mut s: TrainSpec| {
        s.ars.as_mut().expect("ars").validate_every = 2;
        s
    };
    let whole = every(spec(&root, "whole", 4));
    ars::train_all([&whole], 2, false).expect("train");
    // 3 generations end between validations; the final parameters are validated for the
    // hand-over only, so the continuation to 4 sees the straight run's state.
    let part = every(spec(&root, "part", 3));
    ars::train_all([&part], 2, false).expect("train");
    assert_eq!(read(&root, "part", ars::LOG_FILE).lines().count(), 1 + 2);
    let part = every(spec(&root, "part", 4));
    ars::train_all([&part], 2, false).expect("continue");
    for file in [ars::STATE_FILE, ars::LOG_FILE, ars::POLICY_FILE] {
        assert_eq!(
            read(&root, "whole", file),
            read(&root, "part", file),
            "{file}"
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_edited_or_damaged_search_record_is_refused_not_used() {
    let root = std::env::temp_dir().join(format!("helmsman-ars-damage-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let run = spec(&root, "run", 1);
    ars::train_all([&run], 1, false).expect("train");
    let policy = root.join("run").join(ars::POLICY_FILE);
    let good = std::fs::read_to_string(&policy).expect("policy");
    assert!(good.starts_with("digest = \"fnv1a64:"), "{good}");
    // A parameter added by hand: the digest no longer matches.
    let edited = good.replacen("params = [", "params = [1.0, ", 1);
    assert_ne!(edited, good);
    for (damaged, why) in [
        (edited.as_str(), "fails its digest"),
        (&good[good.find('\n').expect("line") + 1..], "digest line"),
        (&good[..good.len() / 2], "fails its digest"),
    ] {
        std::fs::write(&policy, damaged).expect("damage");
        let e = format!("{:#}", ars::load(&run.dir, 6).expect_err("damaged policy"));
        assert!(e.contains(why), "{why}: {e}");
        assert!(load_policy(&run.dir, 6).is_err());
    }
    std::fs::write(&policy, &good).expect("restore");
    assert!(ars::load(&run.dir, 6).is_ok());
    // A damaged state is not resumed from when the budget is raised.
    let state = root.join("run").join(ars::STATE_FILE);
    let text = std::fs::read_to_string(&state).expect("state");
    std::fs::write(&state, text.replacen("generation = 1", "generation = 0", 1)).expect("damage");
    let more = spec(&root, "run", 2);
    let e = format!(
        "{:#}",
        ars::train_all([&more], 1, false).expect_err("damaged state")
    );
    assert!(e.contains("fails its digest"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}
