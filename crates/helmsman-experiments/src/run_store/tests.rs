//! Tests of the run store: records, reuse rules, markers.

use super::*;
use crate::baselines::los_tuning;
use crate::workspace::LOS_CONFIG;
use helmsman_ddpg::{DdpgAgent, DdpgConfig};
use std::path::Path;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn validation_log_keeps_earlier_rows_and_replaces_rerun_ones() {
    let run = RunDir::new(temp("val"));
    run.create().expect("dir");
    run.append_validation(10, 1.5, 9.0).expect("write");
    run.append_validation(20, -2.0, 9.0).expect("write");
    run.append_validation(30, 7.0, 9.0).expect("write");
    // resumed from episode 20: its checkpoint is validated again
    run.append_validation(20, 4.0, 9.0).expect("write");
    let text = std::fs::read_to_string(run.file(VALIDATION_FILE)).expect("read");
    assert_eq!(text, "episode,score,los_score\n10,1.5,9\n20,4,9\n");
    assert_eq!(run.validation_los_score(), Some(9.0));
    let _ = std::fs::remove_dir_all(run.path());
}

/// The records a test run is asked to agree with.
struct Ask {
    agent: DdpgConfig,
    env: EnvConfig,
    guide: Option<LosVesselConfig>,
    transfer: Option<RunDir>,
    residual: Option<ResidualRecord>,
}

impl Ask {
    fn expected(&self) -> Expected<'_> {
        Expected {
            agent: &self.agent,
            env: &self.env,
            guide: self.guide.as_ref(),
            transfer_from: self.transfer.as_ref(),
            residual: self.residual.as_ref(),
        }
    }
}

/// The message of a refused reuse.
fn refused(run: &RunDir, ask: &Ask) -> String {
    check_reusable([(run, ask.expected())], false)
        .expect_err("the run must not be reused")
        .to_string()
}

fn reusable(run: &RunDir, ask: &Ask) {
    check_reusable([(run, ask.expected())], false).expect("the run is reused");
}

/// Saves the run's checkpoint again (the agent it holds, or a tiny one, episode 0) with
/// the digests of the records as they are now: the run as if trained with them.
fn resave(run: &RunDir) {
    let (agent, state) = match DdpgAgent::load_checkpoint(
        &run.checkpoint_dir(),
        &helmsman_ddpg::LoadOptions::default(),
    ) {
        Ok((a, s)) => (a, s.unwrap_or_default()),
        Err(_) => (tiny_agent(), helmsman_rl::TrainerState::default()),
    };
    run.save_checkpoint(&agent, &state, "test").expect("save");
}

/// The agent of the test runs: 2 observations, one action.
fn tiny_agent() -> DdpgAgent {
    let space = helmsman_env::BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    DdpgAgent::new(tiny_config(), 2, &space).expect("agent")
}

/// A tiny agent configuration.
fn tiny_config() -> DdpgConfig {
    DdpgConfig {
        actor_hidden: [4, 3],
        critic_hidden: [4, 3],
        replay_capacity: 64,
        ..DdpgConfig::default()
    }
}

#[test]
fn runs_of_another_agent_configuration_or_environment_are_not_reused() {
    let dir = temp("reuse");
    let space = helmsman_env::BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let plain = DdpgConfig {
        actor_hidden: [4, 3],
        critic_hidden: [4, 3],
        replay_capacity: 64,
        ..DdpgConfig::default()
    };
    let run = RunDir::new(dir.join("run"));
    let agent = DdpgAgent::new(plain.clone(), 2, &space).expect("agent");
    run.save_checkpoint(&agent, &helmsman_rl::TrainerState::default(), "test")
        .expect("save");
    let ask = |agent: DdpgConfig| Ask {
        agent,
        env: EnvConfig::default(),
        guide: None,
        transfer: None,
        residual: None,
    };
    // A checkpoint without the environment record it should have been written with
    // (runs from before the record was kept) is not reused; a fresh run is.
    let e = refused(&run, &ask(plain.clone()));
    assert!(e.contains("no record of its environment"), "{e}");
    reusable(&RunDir::new(dir.join("never-trained")), &ask(plain.clone()));
    run.write_env(&EnvConfig::default()).expect("env record");
    // Written after the checkpoint, the record fails its digest, naming the file.
    let e = check_reusable([(&run, ask(plain.clone()).expected())], false)
        .expect_err("a record added since the checkpoint")
        .to_string();
    assert!(
        e.contains(ENV_FILE) && e.contains("it was added since the run saved checkpoint/"),
        "{e}"
    );
    resave(&run);
    reusable(&run, &ask(plain.clone()));
    let td3 = ask(DdpgConfig {
        td3: Some(helmsman_ddpg::Td3Config::default()),
        ..plain.clone()
    });
    let e = refused(&run, &td3);
    assert!(
        e.contains("--retrain") && e.contains("run") && e.contains("td3."),
        "{e}"
    );
    check_reusable([(&run, td3.expected())], true).expect("retrain starts afresh");
    // A run records its environment when it starts; another one is not reused.
    let mut longer = ask(plain.clone());
    longer.env.max_steps = 3000;
    let e = refused(&run, &longer);
    assert!(
        e.contains("max_steps: trained with 1000, requested 3000"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run folder `dir/run` with a checkpoint of a tiny agent (2 observations, one
/// action) and the default environment recorded; its agent config and action space.
fn checkpointed_run(dir: &Path) -> (RunDir, DdpgConfig, helmsman_env::BoxSpace) {
    let space = helmsman_env::BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let agent = DdpgConfig {
        actor_hidden: [4, 3],
        critic_hidden: [4, 3],
        replay_capacity: 64,
        ..DdpgConfig::default()
    };
    let run = RunDir::new(dir.join("run"));
    run.create().expect("dir");
    run.write_env(&EnvConfig::default()).expect("env record");
    let a = DdpgAgent::new(agent.clone(), 2, &space).expect("agent");
    run.save_checkpoint(&a, &helmsman_rl::TrainerState::default(), "test")
        .expect("save");
    (run, agent, space)
}

#[test]
fn guided_and_transferred_runs_are_held_to_their_records() {
    let dir = temp("reuse-guide");
    let (run, plain, space) = checkpointed_run(&dir);
    // A guided run is held to the guide it recorded, and one without a record (from
    // before the record was kept) is not reused.
    let shipped = los_tuning(Path::new(LOS_CONFIG), VesselKind::Mariner).expect("shipped");
    let tuned_file = Path::new("configs/los-tuned-straight.toml");
    let tuned = los_tuning(tuned_file, VesselKind::Mariner).expect("tuned file");
    let guided = |g: LosVesselConfig| Ask {
        agent: plain.clone(),
        env: EnvConfig::default(),
        guide: Some(g),
        transfer: None,
        residual: None,
    };
    let e = refused(&run, &guided(shipped));
    assert!(e.contains("no record of its LOS guide"), "{e}");
    run.write_guide(Path::new(LOS_CONFIG), VesselKind::Mariner, &shipped)
        .expect("record");
    resave(&run);
    reusable(&run, &guided(shipped));
    let e = refused(&run, &guided(tuned));
    assert!(
        e.contains("guided by LOS λ = 0.2") && e.contains("λ = 0.15"),
        "{e}"
    );
    run.write_guide(tuned_file, VesselKind::Mariner, &tuned)
        .expect("record");
    assert_eq!(run.recorded_guide().expect("read"), Some(tuned));
    // Rewritten after the checkpoint, the record fails its digest, naming the file.
    let e = check_reusable([(&run, guided(tuned).expected())], false)
        .expect_err("a record changed since the checkpoint")
        .to_string();
    assert!(
        e.contains(GUIDE_LOS_FILE) && e.contains("its contents changed"),
        "{e}"
    );
    resave(&run);
    reusable(&run, &guided(tuned));
    assert!(check_reusable([(&run, guided(shipped).expected())], false).is_err());
    // A guided run is not continued unguided (its folder would say guided).
    let unguided = Ask {
        guide: None,
        ..guided(tuned)
    };
    let e = refused(&run, &unguided);
    assert!(e.contains("requested unguided"), "{e}");
    std::fs::remove_file(run.file(GUIDE_LOS_FILE)).expect("rm");
    let e = check_reusable([(&run, unguided.expected())], false)
        .expect_err("a record deleted since the checkpoint")
        .to_string();
    assert!(
        e.contains(GUIDE_LOS_FILE) && e.contains("it is missing"),
        "{e}"
    );
    resave(&run);
    reusable(&run, &unguided);

    // A transferred run records the agent it started from; once that source is
    // trained again, the run is not reused.
    let src = RunDir::new(dir.join("source"));
    let save_source = |seed: u64| {
        DdpgAgent::new(
            DdpgConfig {
                seed,
                ..plain.clone()
            },
            2,
            &space,
        )
        .expect("agent")
        .save_checkpoint(&src.file(BEST_DIR), false, None)
        .expect("save source");
    };
    save_source(1);
    let transferred = Ask {
        agent: plain.clone(),
        env: EnvConfig::default(),
        guide: None,
        transfer: Some(src.clone()),
        residual: None,
    };
    let e = refused(&run, &transferred);
    assert!(
        e.contains("no record of the agent it was transferred from"),
        "{e}"
    );
    run.write_transfer_source(&src).expect("record");
    resave(&run);
    reusable(&run, &transferred);
    // A transferred run is not continued as one trained from scratch.
    let e = refused(&run, &unguided);
    assert!(e.contains("requested from scratch"), "{e}");
    save_source(2);
    let e = refused(&run, &transferred);
    assert!(e.contains("has since been trained again"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A finished run whose `checkpoint/` was deleted, or replaced by a file, is no fresh
/// start (which would overwrite its logs and agents).
#[test]
fn a_finished_run_without_its_checkpoint_is_refused() {
    let dir = temp("reuse-no-checkpoint");
    let (run, agent, space) = checkpointed_run(&dir);
    let a = DdpgAgent::new(agent.clone(), 2, &space).expect("agent");
    run.save_final(&a, &helmsman_rl::TrainerState::default(), 1)
        .expect("save final");
    let ask = Ask {
        agent,
        env: EnvConfig::default(),
        guide: None,
        transfer: None,
        residual: None,
    };
    reusable(&run, &ask);
    std::fs::remove_dir_all(run.checkpoint_dir()).expect("rm checkpoint");
    let e = refused(&run, &ask);
    assert!(e.contains("no checkpoint/ to continue from"), "{e}");
    std::fs::write(run.checkpoint_dir(), "not a folder").expect("a file");
    let e = check_reusable([(&run, ask.expected())], false)
        .expect_err("a file for checkpoint/")
        .to_string();
    assert!(
        e.contains("checkpoint") && e.contains("is not a folder"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// An unfinished run without a loadable checkpoint whose records show that a
/// checkpoint completed is no fresh start; one killed before its first checkpoint, or
/// during its writes, is (and starting again clears what that checkpoint wrote).
#[test]
fn an_unfinished_run_that_lost_a_completed_checkpoint_is_refused() {
    let dir = temp("reuse-lost-checkpoint");
    let run = RunDir::new(dir.join("run"));
    run.create().expect("dir");
    let ask = Ask {
        agent: tiny_config(),
        env: EnvConfig::default(),
        guide: None,
        transfer: None,
        residual: None,
    };
    let log = |rows: u64| {
        let mut t = format!("{}\n", EpisodeMetrics::CSV_HEADER);
        for e in 0..rows {
            t += &e.to_string();
            t += ",10,-1\n";
        }
        std::fs::write(run.file(METRICS_FILE), t).expect("log");
    };
    // Killed before the first checkpoint (episode 2): it starts again.
    log(2);
    reusable(&run, &ask);
    // Killed during the first checkpoint's writes: validated, best agent saved.
    run.append_validation(2, -5.0, -3.0).expect("validation");
    run.save_best(
        &tiny_agent(),
        &helmsman_rl::TrainerState::default(),
        BestScore {
            episode: 2,
            score: -5.0,
        },
        1,
    )
    .expect("best");
    reusable(&run, &ask);
    // Trained past that checkpoint: it completed, and was lost since.
    log(3);
    let e = refused(&run, &ask);
    assert!(
        e.contains(&run.path().display().to_string())
            && e.contains(METRICS_FILE)
            && e.contains("after the checkpoint of episode 2")
            && e.contains("no loadable checkpoint/")
            && e.contains("--retrain"),
        "{e}"
    );
    log(2);
    run.append_validation(4, -4.0, -3.0)
        .expect("second checkpoint");
    let e = refused(&run, &ask);
    assert!(e.contains("records 2 checkpoints"), "{e}");
    // A best agent of another checkpoint than the one validated.
    std::fs::write(
        run.file(VALIDATION_FILE),
        "episode,score,los_score\n4,-4,-3\n",
    )
    .expect("w");
    let e = refused(&run, &ask);
    assert!(e.contains("best agent of episode 2"), "{e}");
    // A best agent without a validation log.
    std::fs::remove_file(run.file(VALIDATION_FILE)).expect("rm");
    let e = refused(&run, &ask);
    assert!(
        e.contains("best agent") && e.contains("no checkpoint in validation.csv"),
        "{e}"
    );
    // An emptied checkpoint folder is none.
    std::fs::create_dir_all(run.checkpoint_dir()).expect("empty checkpoint/");
    assert!(!run.has_checkpoint().expect("readable"));
    let _ = refused(&run, &ask);
    // Allowed to start again, the run clears the first checkpoint's writes.
    run.clear_first_checkpoint().expect("clear");
    assert!(
        !run.file(BEST_DIR).exists()
            && !run.file(BEST_SCORE_FILE).exists()
            && !run.file(VALIDATION_FILE).exists()
            && run.file(METRICS_FILE).is_file()
    );
    reusable(&run, &ask);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn residual_runs_are_held_to_their_base_and_authority() {
    let dir = temp("reuse-residual");
    let (run, agent, _) = checkpointed_run(&dir);
    let tuned_file = Path::new("configs/los-tuned-straight.toml");
    let tuned = los_tuning(tuned_file, VesselKind::Mariner).expect("tuned file");
    let shipped = los_tuning(Path::new(LOS_CONFIG), VesselKind::Mariner).expect("shipped");
    let ask = |residual: Option<ResidualRecord>| Ask {
        agent: agent.clone(),
        env: EnvConfig::default(),
        guide: None,
        transfer: None,
        residual,
    };
    let on = |base: LosVesselConfig, authority: f64| Some(ResidualRecord { authority, base });
    // An end-to-end run is not continued as a residual one.
    reusable(&run, &ask(None));
    let e = refused(&run, &ask(on(tuned, 0.5)));
    assert!(e.contains("trained end to end"), "{e}");
    // A residual run is held to its base and authority, and not continued end to end.
    let rec = on(tuned, 0.5).expect("record");
    run.write_residual(tuned_file, VesselKind::Mariner, &rec)
        .expect("record");
    assert_eq!(run.recorded_residual().expect("read"), Some(rec));
    resave(&run);
    reusable(&run, &ask(on(tuned, 0.5)));
    let e = refused(&run, &ask(None));
    assert!(e.contains("requested end to end"), "{e}");
    let e = refused(&run, &ask(on(tuned, 0.25)));
    assert!(
        e.contains("authority 0.5") && e.contains("authority 0.25"),
        "{e}"
    );
    let e = refused(&run, &ask(on(shipped, 0.5)));
    assert!(e.contains("λ = 0.15") && e.contains("λ = 0.2"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resume_refuses_another_learner_but_not_another_thread_count() {
    let base = DdpgConfig::default();
    let same = DdpgConfig {
        threads: 2,
        device: helmsman_ddpg::DeviceRequest::Cuda,
        ..base.clone()
    };
    assert_eq!(learner_config_difference(&base, &same), None);
    let lr = DdpgConfig {
        actor_lr: 3e-4,
        ..base.clone()
    };
    let d = learner_config_difference(&base, &lr).expect("differs");
    assert!(
        d.contains("actor_lr = 0.0001") && d.contains("actor_lr = 0.0003"),
        "{d}"
    );
    let td3 = DdpgConfig {
        td3: Some(helmsman_ddpg::Td3Config::default()),
        ..base.clone()
    };
    let d = learner_config_difference(&base, &td3).expect("differs");
    assert!(d.contains("requested `td3."), "{d}");
}

#[test]
fn a_run_counts_as_finished_only_once_its_final_agent_is_written() {
    let run = RunDir::new(temp("finished"));
    std::fs::create_dir_all(run.file(FINAL_DIR)).expect("dir");
    assert!(run.finished_env().is_err(), "nothing recorded");
    // Recorded at the start of training: still running or interrupted.
    let env = EnvConfig {
        max_steps: 321,
        ..EnvConfig::default()
    };
    run.write_env(&env).expect("w");
    let e = run.finished_env().expect_err("not finished").to_string();
    assert!(e.contains("not a finished training run"), "{e}");
    run.save_final(&tiny_agent(), &helmsman_rl::TrainerState::default(), 1)
        .expect("final");
    assert_eq!(run.finished_env().expect("finished").max_steps, 321);
    // Edited since, or emptied, the record is refused naming it, never read with defaults.
    for edited in ["max_steps = 322\n", ""] {
        std::fs::write(run.file(ENV_FILE), edited).expect("edit");
        let e = run.finished_env().expect_err("edited").to_string();
        assert!(
            e.contains(ENV_FILE)
                && e.contains("its contents changed")
                && e.contains("since the run saved final/"),
            "{e}"
        );
    }
    // A final agent saved without the records' digests (an earlier version) is refused.
    run.write_env(&env).expect("w");
    tiny_agent()
        .save_checkpoint(&run.file(FINAL_DIR), false, None)
        .expect("final without records");
    let e = run.finished_env().expect_err("no records").to_string();
    assert!(e.contains("records no digest"), "{e}");
    let _ = std::fs::remove_dir_all(run.path());
}

#[test]
fn best_agent_is_preferred_and_its_score_read_back() {
    let run = RunDir::new(temp("best"));
    std::fs::create_dir_all(run.file(BEST_DIR)).expect("dir");
    // Without a sidecar in best/, the final agent is the selected one.
    assert_eq!(
        run.selected_agent_dir().expect("final"),
        run.file(FINAL_DIR)
    );
    std::fs::write(run.file(BEST_DIR).join(SIDECAR_FILE), "").expect("w");
    assert_eq!(run.selected_agent_dir().expect("best"), run.file(BEST_DIR));
    assert_eq!(run.best_score().expect("none"), None);
    std::fs::write(
        run.file(BEST_SCORE_FILE),
        "# c\nepisode = 30\nscore = -12.5\n",
    )
    .expect("w");
    let best = BestScore {
        episode: 30,
        score: -12.5,
    };
    assert_eq!(run.best_score().expect("read"), Some(best));
    run.write_best_score(
        BestScore {
            episode: 40,
            score: 3.25,
        },
        10,
    )
    .expect("w");
    assert_eq!(
        run.best_score().expect("read"),
        Some(BestScore {
            episode: 40,
            score: 3.25
        })
    );
    // A damaged record is an error, never "no best agent yet".
    for garbled in [
        "episode = 40\nscore = \"high\"\n",
        "episode = 40\nscore = nan\n",
        "episode = 40\n",
        "episode = 40\nscore = 3.25\nscore = 4.0\n",
        "",
    ] {
        std::fs::write(run.file(BEST_SCORE_FILE), garbled).expect("w");
        let e = run.best_score().expect_err(garbled);
        assert!(
            format!("{e:#}").contains(BEST_SCORE_FILE),
            "{garbled:?}: {e:#}"
        );
    }
    // The record without best/'s agent: no silent fallback to final/.
    std::fs::remove_file(run.file(BEST_DIR).join(SIDECAR_FILE)).expect("rm");
    let e = run
        .selected_agent_dir()
        .expect_err("best/ lost")
        .to_string();
    assert!(e.contains(BEST_SCORE_FILE), "{e}");
    // best/ with its tensors but no sidecar: an error naming the sidecar.
    std::fs::write(run.file(BEST_DIR).join("tensors-00.bin"), "x").expect("w");
    std::fs::remove_file(run.file(BEST_SCORE_FILE)).expect("rm");
    let e = anyhow::Error::from(run.selected_agent_dir().expect_err("sidecar lost"));
    assert!(
        format!("{e:#}").contains("best/checkpoint.toml is missing"),
        "{e:#}"
    );
    let _ = std::fs::remove_dir_all(run.path());
}

#[test]
fn a_resume_compares_against_the_best_agent_that_best_holds() {
    let run = RunDir::new(temp("best-resume"));
    let space = helmsman_env::BoxSpace {
        low: vec![-1.0],
        high: vec![1.0],
    };
    let cfg = DdpgConfig {
        actor_hidden: [4, 4],
        critic_hidden: [4, 4],
        replay_capacity: 64,
        ..DdpgConfig::default()
    };
    assert_eq!(run.best_for_resume(0).expect("nothing yet"), None);
    let at_20 = helmsman_rl::TrainerState {
        episode: 20,
        ..helmsman_rl::TrainerState::default()
    };
    DdpgAgent::new(cfg, 2, &space)
        .expect("agent")
        .save_checkpoint(&run.file(BEST_DIR), false, Some(&at_20))
        .expect("save");
    let record = |episode| {
        run.write_best_score(
            BestScore {
                episode,
                score: -7.0,
            },
            10,
        )
        .expect("w");
    };
    record(20);
    assert_eq!(run.best_for_resume(20).expect("agrees"), Some(-7.0));
    // An older record beside a newer best/: fine only when best/ was saved after the
    // checkpoint (a kill between the two writes).
    record(10);
    assert_eq!(run.best_for_resume(15).expect("kill window"), Some(-7.0));
    let e = run.best_for_resume(20).expect_err("disagrees").to_string();
    assert!(e.contains("episode 10") && e.contains("episode 20"), "{e}");
    std::fs::remove_file(run.file(BEST_SCORE_FILE)).expect("rm");
    assert_eq!(run.best_for_resume(15).expect("kill window"), None);
    let e = run
        .best_for_resume(30)
        .expect_err("record lost")
        .to_string();
    assert!(e.contains("no best agent"), "{e}");
    let _ = std::fs::remove_dir_all(run.path());
}

#[test]
fn metrics_rows_after_the_checkpoint_are_dropped() {
    let run = RunDir::new(temp("metrics"));
    run.create().expect("dir");
    let p = run.file(METRICS_FILE);
    std::fs::write(
        &p,
        format!("{}\n0,1,5\n1,2,6\n2,3,7\n", EpisodeMetrics::CSV_HEADER),
    )
    .expect("write");
    drop(run.open_metrics(2).expect("open"));
    let text = std::fs::read_to_string(&p).expect("read");
    assert_eq!(text.lines().count(), 3);
    assert!(!text.contains("2,3,7"));
    assert_eq!(run.returns().expect("returns"), vec![5.0, 6.0]);
    let _ = std::fs::remove_dir_all(run.path());
}

#[test]
fn done_marker_records_the_budget() {
    let run = RunDir::new(temp("done"));
    run.create().expect("dir");
    assert!(!run.is_done(1) && run.done_len().is_none());
    run.mark_done(5).expect("mark");
    assert!(run.is_done(5) && run.is_done(3) && !run.is_done(6));
    assert_eq!(run.done_len(), Some(Some(5)));
    // Finished, the marker may not claim more than the final agent was trained for.
    run.save_final(&tiny_agent(), &helmsman_rl::TrainerState::default(), 5)
        .expect("final");
    run.verify_finished().expect("as trained");
    run.mark_done(6).expect("mark");
    let e = run.verify_finished().expect_err("raised").to_string();
    assert!(
        e.contains(DONE_MARKER)
            && e.contains("budget of 6 episodes")
            && e.contains("trained for 5"),
        "{e}"
    );
    std::fs::write(run.file(DONE_MARKER), "finished\n").expect("w");
    let e = run.verify_finished().expect_err("no budget").to_string();
    assert!(e.contains("records no episode budget"), "{e}");
    // The marker is covered by final/'s digest: a smaller budget, or any other edit,
    // is refused naming it; a marker not yet written (a kill after final/) is not.
    for edited in [
        "finished\nlen = 3\n",
        "finished\nlen = 5\nlen = 9\n",
        "len = 5\n",
    ] {
        std::fs::write(run.file(DONE_MARKER), edited).expect("w");
        let e = run.verify_finished().expect_err(edited).to_string();
        assert!(
            e.contains(&run.file(DONE_MARKER).display().to_string())
                && e.contains("its contents changed")
                && e.contains("since the run saved final/"),
            "{edited:?}: {e}"
        );
    }
    std::fs::remove_file(run.file(DONE_MARKER)).expect("rm");
    run.verify_finished().expect("no marker yet");
    run.mark_done(5).expect("mark");
    run.verify_finished().expect("as trained");
    let _ = std::fs::remove_dir_all(run.path());
}

#[test]
fn a_second_writer_is_refused_at_once_and_named_the_holder() {
    let run = RunDir::new(temp("lock"));
    let held = run.lock().expect("first writer");
    let e = run.lock().expect_err("second writer").to_string();
    assert!(
        e.contains(&format!("PID {}", std::process::id())) && e.contains("another process"),
        "{e}"
    );
    drop(held);
    drop(
        run.lock()
            .expect("free again once the first writer is gone"),
    );
    let _ = std::fs::remove_dir_all(run.path());
}

/// The lock is the operating system's, on the folder: a deleted or replaced `lock` file
/// lets no second writer in.
#[test]
fn deleting_the_lock_file_lets_no_second_writer_in() {
    let run = RunDir::new(temp("lock-deleted"));
    let held = run.lock().expect("first writer");
    std::fs::remove_file(run.file(LOCK_FILE)).expect("the lock file exists");
    let e = run.lock().expect_err("second writer, lock file deleted");
    assert!(matches!(e, Error::Locked { .. }), "{e}");
    std::fs::write(run.file(LOCK_FILE), "1\n").expect("a forged lock file");
    assert!(matches!(run.lock(), Err(Error::Locked { .. })));
    drop(held);
    drop(run.lock().expect("free once the first writer is gone"));
    let _ = std::fs::remove_dir_all(run.path());
}

/// A residual run hands on its base alone when no checkpoint scored above the base on
/// the validation episodes, its best agent when one did; an end-to-end run always hands
/// on its agent, whatever LOS scored.
#[test]
fn a_residual_run_selects_its_base_unless_a_checkpoint_beat_it() {
    let dir = temp("selection");
    let (run, agent, space) = checkpointed_run(&dir);
    DdpgAgent::new(agent, 2, &space)
        .expect("agent")
        .save_checkpoint(&run.file(BEST_DIR), false, None)
        .expect("best");
    let best = |score| {
        run.write_best_score(BestScore { episode: 10, score }, 10)
            .expect("score")
    };
    let _ = std::fs::remove_file(run.file(VALIDATION_FILE));
    run.append_validation(10, 600.0, 603.0).expect("log");
    best(600.0);
    // End to end: the agent, though LOS scored more.
    assert_eq!(
        run.selection().expect("selection"),
        Selection::Agent(run.file(BEST_DIR))
    );
    let cfg = crate::config::ResidualConfig::default();
    let rec = ResidualRecord {
        authority: cfg.authority,
        base: los_tuning(&cfg.los, VesselKind::Mariner).expect("tuning"),
    };
    run.write_residual(&cfg.los, VesselKind::Mariner, &rec)
        .expect("write");
    let base = |best| Selection::Base {
        base_score: 603.0,
        best,
    };
    assert_eq!(
        run.selection().expect("selection"),
        base(Some(BestScore {
            episode: 10,
            score: 600.0
        }))
    );
    best(603.0); // a tie keeps the base
    assert!(matches!(run.selection(), Ok(Selection::Base { .. })));
    best(603.5);
    assert_eq!(
        run.selection().expect("selection"),
        Selection::Agent(run.file(BEST_DIR))
    );
    // Without the base's score the best agent is not handed on unchecked.
    std::fs::remove_file(run.file(VALIDATION_FILE)).expect("remove");
    let e = run.selection().expect_err("no base score").to_string();
    assert!(
        e.contains("validation.csv") && e.contains("base score"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
