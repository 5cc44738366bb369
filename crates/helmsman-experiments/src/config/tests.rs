use super::*;

fn shipped(name: &str) -> ExperimentConfig {
    ExperimentConfig::from_file(&crate::workspace::resolve(Path::new(&format!(
        "configs/experiments/{name}.toml"
    ))))
    .expect("shipped config parses")
}

#[test]
fn reference_los_rows_need_their_own_name_and_an_existing_tuning() {
    for name in ["straight-line", "curved"] {
        let cfg = shipped(name);
        // The tuned LOS, ILOS and ALOS rows, each of the law its name says, for every
        // vessel.
        let laws: Vec<&str> = cfg
            .evaluate
            .reference_los
            .iter()
            .map(|r| r.name.split(' ').next().unwrap_or(""))
            .collect();
        assert_eq!(laws, ["LOS", "ILOS", "ALOS"], "{name}");
        for (r, law) in cfg.evaluate.reference_los.iter().zip(laws) {
            let tuned = crate::baselines::los_config(&r.file).expect("tuned file reads");
            for v in crate::vessels::ALL {
                let t = crate::baselines::vessel_tuning(&tuned, v);
                let got = crate::tuning::law_title(t.guidance);
                assert_eq!(got, law, "{name}: {r:?}, {v:?}");
            }
        }
    }
    let mut cfg = shipped("straight-line");
    cfg.evaluate.reference_los[0].name = "LOS".into();
    assert!(cfg.validate().is_err());
    cfg.evaluate.reference_los[0].name = " ".into();
    assert!(cfg.validate().is_err());
    let text = "[evaluate]\nreference_los = [{ name = \"x\", file = \"a.toml\", k = 1 }]\n";
    assert!(
        toml::from_str::<ExperimentConfig>(text).is_err(),
        "unknown key accepted"
    );
}

#[test]
fn the_suite_has_at_least_one_start_and_quick_uses_its_own_count() {
    let mut cfg = shipped("straight-line");
    assert_eq!(
        (cfg.evaluate.suite_starts, cfg.quick.suite_starts),
        (100, 3)
    );
    assert_eq!(cfg.evaluate.suite_seed, EvalConfig::default().suite_seed);
    let mut quick = cfg.clone();
    quick.make_quick();
    assert_eq!(quick.evaluate.suite_starts, 3);
    cfg.evaluate.suite_starts = 0;
    let e = cfg.validate().expect_err("no starts").to_string();
    assert!(e.contains("evaluate.suite_starts"), "{e}");
    let e = toml::from_str::<ExperimentConfig>("[quick]\nsuite_starts = 0\n")
        .expect("parses")
        .validate()
        .expect_err("no quick starts")
        .to_string();
    assert!(e.contains("quick.suite_starts"), "{e}");
}

#[test]
fn a_vessel_can_have_its_own_budget() {
    let text = "[train]\nepisodes = 60\nsteps_per_episode = 1000\n\n[train.by_vessel.tanker]\nepisodes = 30\nsteps_per_episode = 3000\n";
    let mut cfg: ExperimentConfig = toml::from_str(text).expect("parses");
    cfg.validate().expect("valid");
    let tanker = cfg.train.budget_for(VesselKind::Tanker);
    assert_eq!((tanker.episodes, tanker.steps_per_episode), (30, 3000));
    assert_eq!(tanker.checkpoint_every, cfg.train.checkpoint_every);
    let mariner = cfg.train.budget_for(VesselKind::Mariner);
    assert_eq!((mariner.episodes, mariner.steps_per_episode), (60, 1000));
    assert_eq!(
        cfg.train.budget_text(),
        "60 episodes × 1000 steps (tanker: 30 episodes × 3000 steps)"
    );
    let mut quick = cfg.clone();
    quick.make_quick();
    assert_eq!(
        quick.train.budget_for(VesselKind::Tanker).steps_per_episode,
        quick.quick.steps_per_episode
    );
    cfg.train.by_vessel[0].1.checkpoint_every = Some(0);
    let e = cfg.validate().expect_err("zero").to_string();
    assert!(e.contains("tanker.checkpoint_every"), "{e}");
    let trawler = "[train.by_vessel.trawler]\nepisodes = 3\n";
    let e = toml::from_str::<ExperimentConfig>(trawler)
        .expect_err("unknown vessel")
        .to_string();
    assert!(e.contains("trawler"), "{e}");
    let typo = "[train.by_vessel.tanker]\nsteps = 3000\n";
    assert!(toml::from_str::<ExperimentConfig>(typo).is_err());
}

#[test]
fn a_residual_authority_outside_its_range_is_refused_when_the_config_is_read() {
    for v in ["0.0", "-0.5", "2.5", "nan"] {
        let e = toml::from_str::<ExperimentConfig>(&format!("[train.residual]\nauthority = {v}\n"))
            .expect("parses")
            .validate()
            .expect_err(v)
            .to_string();
        assert!(e.contains("train.residual.authority"), "{v}: {e}");
    }
    let ok =
        toml::from_str::<ExperimentConfig>("[train.residual]\nauthority = 2.0\n").expect("parses");
    ok.validate().expect("2 rudder limits is allowed");
    assert!(toml::from_str::<ExperimentConfig>("[train.residual]\nauthorty = 1\n").is_err());
}

#[test]
fn random_search_settings_outside_their_range_are_refused_by_name() {
    for (key, v) in [
        ("generations", "0"),
        ("validate_every", "0"),
        ("directions", "0"),
        ("directions", "5000"),
        ("top", "0"),
        ("top", "17"),
        ("episodes", "0"),
        ("noise", "0.0"),
        ("noise", "nan"),
        ("step_size", "-0.01"),
        ("validation_episodes", "0"),
        ("validation_episodes", "1001"),
    ] {
        let text = format!("[train]\nlearner = \"ars\"\n[train.ars]\n{key} = {v}\n");
        let e = toml::from_str::<ExperimentConfig>(&text)
            .expect("parses")
            .validate()
            .expect_err(&text)
            .to_string();
        assert!(e.contains(&format!("train.ars.{key}")), "{text}: {e}");
    }
    let cfg: ExperimentConfig =
        toml::from_str("[train]\nlearner = \"ars\"\n[train.ars]\ngenerations = 3\n")
            .expect("parses");
    cfg.validate().expect("valid");
    assert_eq!(cfg.train.learner.row_prefix(), "ARS");
    assert_eq!(
        cfg.train.ars.directions, 16,
        "the other settings keep their defaults"
    );
    assert!(
        cfg.train
            .budget_text()
            .starts_with("3 generations of random search")
    );
    assert!(toml::from_str::<ExperimentConfig>("[train]\nlearner = \"sac\"\n").is_err());
    assert!(toml::from_str::<ExperimentConfig>("[train.ars]\ngeneration = 3\n").is_err());
}

#[test]
fn a_negative_random_current_is_refused_when_the_config_is_read() {
    for v in ["-1.0", "1e300", "nan"] {
        let e = toml::from_str::<ExperimentConfig>(&format!(
            "[train]\nrandom_current_max_speed = {v}\n"
        ))
        .expect("parses")
        .validate()
        .expect_err(v)
        .to_string();
        assert!(e.contains("train.random_current_max_speed"), "{v}: {e}");
    }
}

#[test]
fn a_random_current_band_outside_0_to_its_largest_speed_is_refused_when_read() {
    for (lo, hi) in [
        ("-0.1", "1.0"),
        ("1.5", "1.0"),
        ("nan", "1.0"),
        ("inf", "1.0"),
    ] {
        let e = toml::from_str::<ExperimentConfig>(&format!(
            "[train]\nrandom_current_min_speed = {lo}\nrandom_current_max_speed = {hi}\n"
        ))
        .expect("parses")
        .validate()
        .expect_err(lo)
        .to_string();
        assert!(e.contains("train.random_current_min_speed"), "{lo}: {e}");
        assert!(e.to_lowercase().contains(lo), "{lo}: names the value: {e}");
    }
    // A band of one speed is a band.
    toml::from_str::<ExperimentConfig>(
        "[train]\nrandom_current_min_speed = 0.7\nrandom_current_max_speed = 0.7\n",
    )
    .expect("parses")
    .validate()
    .expect("a band of one speed");
}

#[test]
fn every_shipped_agent_file_parses_and_the_residual_variants_differ_where_they_say() {
    let dir = crate::workspace::resolve(Path::new("configs/agents"));
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("configs/agents") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            crate::plan::load_agent(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert!(n >= 6, "{n} agent files");
    let load =
        |f: &str| crate::plan::load_agent(&crate::workspace::resolve(Path::new(f))).expect("agent");
    let demos = load("configs/agents/td3-bc-demos.toml");
    let light = load("configs/agents/td3-bc-demos-light.toml");
    assert_eq!((demos.bc_floor, light.bc_floor), (0.04, 0.01));
    assert_eq!(
        helmsman_ddpg::DdpgConfig {
            bc_floor: demos.bc_floor,
            ..light
        },
        demos
    );
    let free = load("configs/agents/td3-residual.toml");
    assert!(free.bc_weight == 0.0 && free.actor_preactivation_l2 == 0.0 && free.td3.is_some());
}

#[test]
fn a_random_search_ssec_out_of_range_is_refused_by_its_full_name() {
    for (key, v) in [("k_i", "-0.01"), ("limit", "nan"), ("rate_band", "-1.0")] {
        let text = format!("[train]\nlearner = \"ars\"\n[train.ars.ssec]\n{key} = {v}\n");
        let e = toml::from_str::<ExperimentConfig>(&text)
            .expect("parses")
            .validate()
            .expect_err(&text)
            .to_string();
        assert!(e.contains(&format!("train.ars.ssec.{key}")), "{text}: {e}");
    }
    let text = "[train]\nlearner = \"ars\"\n[train.ars.ssec]\nk_i = 0.02\n";
    let cfg: ExperimentConfig = toml::from_str(text).expect("parses");
    cfg.validate().expect("valid");
    let ssec = cfg.train.ars.ssec.expect("set");
    assert_eq!(ssec.k_i, 0.02);
    assert_eq!(
        ssec.limit,
        helmsman_env::SsecConfig::default().limit,
        "the other keys keep their defaults"
    );
    assert!(ExperimentConfig::default().train.ars.ssec.is_none());
    assert!(toml::from_str::<ExperimentConfig>("[train.ars.ssec]\ngain = 0.01\n").is_err());
}

#[test]
fn every_shipped_experiment_parses_and_the_tanker_trains_in_long_episodes() {
    for name in [
        "straight-line",
        "curved",
        "population-check",
        "population-check-single",
        "straight-line-residual",
    ] {
        let cfg = shipped(name);
        if cfg.vessels.contains(&VesselKind::Tanker) {
            let b = cfg.train.budget_for(VesselKind::Tanker);
            assert_eq!(b.steps_per_episode, 3000, "{name}");
        }
        assert_eq!(
            cfg.train.budget_for(VesselKind::Mariner).steps_per_episode,
            1000,
            "{name}"
        );
        crate::plan::load_agent(&crate::workspace::resolve(&cfg.train.agent))
            .unwrap_or_else(|e| panic!("{name}: agent file: {e}"));
    }
    let residual = shipped("straight-line-residual")
        .train
        .residual
        .expect("base");
    assert_eq!(
        residual.los,
        PathBuf::from("configs/los-tuned-straight.toml")
    );
    assert!(shipped("straight-line").train.residual.is_none());
}

#[test]
fn the_random_current_band_reaches_the_training_environment() {
    let mut cfg = shipped("straight-line");
    let variant = cfg.train.variants[0].clone();
    let band = |cfg: &ExperimentConfig, current| {
        let env =
            crate::plan::training_env(cfg, VesselKind::Container, &variant, current).expect("env");
        (env.current.mode, env.current.speed_range)
    };
    use helmsman_env::CurrentMode;
    assert_eq!(
        band(&cfg, TrainCurrent::Random),
        (CurrentMode::Random, [0.0, 1.0]),
        "the default band"
    );
    cfg.train.random_current_min_speed = 0.5;
    cfg.train.random_current_max_speed = 0.8;
    assert_eq!(
        band(&cfg, TrainCurrent::Random),
        (CurrentMode::Random, [0.5, 0.8])
    );
    assert_eq!(
        band(&cfg, TrainCurrent::None).1,
        helmsman_env::CurrentConfig::default().speed_range,
        "a no-current training ignores the band"
    );
    assert_ne!(band(&cfg, TrainCurrent::None).0, CurrentMode::Random);
}
