use super::*;

fn shipped(name: &str) -> ExperimentConfig {
    ExperimentConfig::from_file(&crate::workspace::resolve(Path::new(&format!(
        "configs/experiments/{name}.toml"
    ))))
    .expect("shipped config parses")
}

/// The training environment of `c`'s first variant.
fn variant_env(c: &ExperimentConfig) -> helmsman_env::EnvConfig {
    helmsman_env::EnvConfig::from_file(crate::workspace::resolve(&c.train.variants[0].env))
        .expect("env")
}

/// `c` with the output folder and variants of `parent`: what is left to compare when a
/// follow-up experiment is renamed from the one it varies.
fn renamed_as(c: &ExperimentConfig, parent: &ExperimentConfig) -> ExperimentConfig {
    let mut same = c.clone();
    same.output.clone_from(&parent.output);
    same.train.variants.clone_from(&parent.train.variants);
    same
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
                let got = crate::baselines::tuning::law_title(t.guidance);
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
fn every_shipped_experiment_parses_and_the_tanker_trains_in_long_episodes() {
    for name in [
        "straight-line",
        "curved",
        "training",
        "rudder-penalty",
        "convergence",
        "population-check",
        "population-check-single",
        "straight-line-residual",
        "curved-residual",
        "straight-line-residual-5seeds",
        "curved-residual-5seeds",
        "straight-line-residual-corners",
        "straight-line-residual-corners-tanker",
        "straight-line-residual-corners-los",
    ] {
        let cfg = shipped(name);
        let b = cfg.train.budget_for(VesselKind::Tanker);
        if cfg.vessels.contains(&VesselKind::Tanker) {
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
    // The curved runs continue the straight-line ones, so they learn with the same agent.
    let straight = shipped("straight-line");
    assert_eq!(shipped("curved").train.agent, straight.train.agent);
    let agent =
        crate::plan::load_agent(&crate::workspace::resolve(&straight.train.agent)).expect("agent");
    assert!(agent.bc_demonstrations_only && agent.bc_floor == 0.04 && agent.td3.is_some());
    // The residual pair: the curved runs continue the straight-line residual ones, each on
    // its own path's tuned LOS; the end-to-end experiments have no base.
    let (sr, cr) = (
        shipped("straight-line-residual"),
        shipped("curved-residual"),
    );
    let (a, b) = (
        sr.train.residual.expect("base"),
        cr.train.residual.expect("base"),
    );
    assert_eq!(
        a.los,
        std::path::PathBuf::from("configs/los-tuned-straight.toml")
    );
    assert_eq!(
        b.los,
        std::path::PathBuf::from("configs/los-tuned-curved.toml")
    );
    assert_eq!(cr.train.transfer_from, sr.output.clone());
    assert_eq!(cr.train.agent, sr.train.agent);
    assert!(straight.train.residual.is_none() && shipped("curved").train.residual.is_none());
}

#[test]
fn the_thesis_recipe_trains_the_thesis_ddpg_at_the_fig_24_budgets_and_curved_refines_it() {
    let (st, cv) = (
        shipped("straight-line-thesis-ddpg"),
        shipped("curved-thesis-ddpg"),
    );
    let thesis = std::path::PathBuf::from("configs/agents/ddpg-thesis.toml");
    assert_eq!((&st.train.agent, &cv.train.agent), (&thesis, &thesis));
    let agent = crate::plan::load_agent(&crate::workspace::resolve(&thesis)).expect("agent");
    assert!(
        agent.td3.is_none() && agent.bc_weight == 0.0,
        "the thesis's plain DDPG"
    );
    // Thesis §4.1.1: with guided training a good policy after 400 (Mariner), 300
    // (Container) and 800 (Tanker) episodes of 1000 steps.
    let budget = |v| {
        let b = st.train.budget_for(v);
        (b.episodes, b.steps_per_episode)
    };
    assert_eq!(budget(VesselKind::Mariner), (400, 1000));
    assert_eq!(budget(VesselKind::Container), (300, 1000));
    assert_eq!(budget(VesselKind::Tanker), (800, 1000));
    assert_eq!(st.train.guide.vessels, crate::vessels::ALL);
    assert_eq!(cv.train.guide.vessels, st.train.guide.vessels);
    assert!(st.train.residual.is_none() && cv.train.residual.is_none());
    // The curved runs find their straight-line runs by variant name and seed.
    assert_eq!(cv.train.transfer_from, st.output.clone());
    assert_eq!(cv.train.variants[0].name, st.train.variants[0].name);
    assert_eq!(
        (&cv.seeds, &cv.train.currents),
        (&st.seeds, &st.train.currents)
    );
    // The three-seed Mariner file is the same recipe but for its vessels, seeds and folder,
    // so that its seed 1 is the run of the one-seed file.
    let mut m = shipped("straight-line-thesis-ddpg-mariner");
    assert_eq!(
        (m.vessels.as_slice(), m.seeds.as_slice()),
        ([VesselKind::Mariner].as_slice(), [1, 2, 3].as_slice())
    );
    m.vessels.clone_from(&st.vessels);
    m.seeds.clone_from(&st.seeds);
    m.output.clone_from(&st.output);
    assert_eq!(m, st);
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
fn the_random_search_experiments_search_the_cells_they_name() {
    // The straight pair differ only in their base (and names); both search the Container
    // on the corner path in 3000 s episodes.
    let (plain, tuned) = (
        shipped("straight-line-ars-corners-los"),
        shipped("straight-line-ars-corners"),
    );
    for c in [&plain, &tuned, &shipped("curved-ars")] {
        assert_eq!(c.train.learner, Learner::Ars);
        assert_eq!(c.vessels, [VesselKind::Container]);
        assert_eq!(c.seeds, [1, 2, 3, 4, 5]);
        assert_eq!(c.train.steps_per_episode, 3000);
    }
    let base = |c: &ExperimentConfig| c.train.residual.clone().expect("base").los;
    assert_eq!(base(&plain), PathBuf::from("configs/los.toml"));
    assert_eq!(
        base(&tuned),
        PathBuf::from("configs/los-tuned-corners.toml")
    );
    let mut t = tuned.clone();
    t.output.clone_from(&plain.output);
    t.train.residual.clone_from(&plain.train.residual);
    t.train.variants.clone_from(&plain.train.variants);
    assert_eq!(
        t, plain,
        "the straight pair differ in base, names and output only"
    );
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
fn the_random_current_band_reaches_the_training_environment() {
    let mut cfg = shipped("straight-line-ars-container-table2-long");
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

#[test]
fn the_strong_current_searches_differ_from_their_parents_in_the_current_band_only() {
    for (child, parent) in [
        (
            "straight-line-ars-container-table2-strong-current",
            "straight-line-ars-container-table2-long-10seeds",
        ),
        (
            "straight-line-ars-tanker-table2-ssec-strong-current",
            "straight-line-ars-tanker-table2-ssec",
        ),
        (
            "straight-line-ars-container-table2-straight-strong-current",
            "straight-line-ars-container-table2-straight-long",
        ),
    ] {
        let (c, p) = (shipped(child), shipped(parent));
        assert_eq!(
            (
                c.train.random_current_min_speed,
                c.train.random_current_max_speed
            ),
            (0.5, 1.0),
            "{child}"
        );
        assert_eq!(
            p.train.random_current_min_speed, 0.0,
            "{parent}: the default"
        );
        assert_eq!(c.train.variants[0].env, p.train.variants[0].env);
        assert_ne!(c.train.variants[0].name, p.train.variants[0].name);
        assert_ne!(c.output, p.output);
        let mut same = renamed_as(&c, &p);
        same.train.random_current_min_speed = p.train.random_current_min_speed;
        assert_eq!(
            same, p,
            "{child}: differs beyond the current band, output and variant name"
        );
    }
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
fn the_extended_random_search_runs_differ_from_their_minimal_ones_in_the_observation_only() {
    use helmsman_env::{EnvConfig, ObservationLayout};
    let env = |c: &ExperimentConfig| {
        let [v] = c.train.variants.as_slice() else {
            panic!("one variant")
        };
        EnvConfig::from_file(crate::workspace::resolve(&v.env)).expect("env file")
    };
    for (ext, min, layout) in [
        (
            "straight-line-ars-corners-extended",
            "straight-line-ars-corners",
            ObservationLayout::StraightExtended,
        ),
        (
            "straight-line-ars-tanker-corners-extended",
            "straight-line-ars-tanker-corners",
            ObservationLayout::StraightExtended,
        ),
        (
            "curved-ars-extended",
            "curved-ars",
            ObservationLayout::CurvedExtended,
        ),
    ] {
        let (e, m) = (shipped(ext), shipped(min));
        assert_eq!(e.train.learner, Learner::Ars, "{ext}");
        let same = renamed_as(&e, &m);
        assert_eq!(
            same, m,
            "{ext}: differs from {min} beyond output and variant"
        );
        assert!(e.output != m.output && e.train.variants[0].name != m.train.variants[0].name);
        let (mut ee, me) = (env(&e), env(&m));
        assert_eq!(ee.observation.layout, layout, "{ext}");
        ee.observation.layout = me.observation.layout;
        assert_eq!(ee, me, "{ext}: its environment differs beyond the layout");
    }
}

#[test]
fn the_follow_up_random_search_runs_differ_from_their_parents_where_they_say() {
    // (follow-up, parent): each changes what its header says and keeps the rest.
    let zero_only = |c: &ExperimentConfig| {
        assert_eq!(c.evaluate.currents.len(), 1);
        assert_eq!(c.evaluate.currents[0].speed, 0.0);
    };
    let (calm, random) = (
        shipped("straight-line-ars-tanker-no-current"),
        shipped("straight-line-ars-tanker-corners"),
    );
    assert_eq!(calm.train.currents, [TrainCurrent::None]);
    zero_only(&calm);
    assert_eq!(calm.train.variants[0].env, random.train.variants[0].env);
    let mut same = renamed_as(&calm, &random);
    same.train.currents.clone_from(&random.train.currents);
    same.evaluate.currents.clone_from(&random.evaluate.currents);
    assert_eq!(same, random, "the no-current tanker run");

    // Parents that score the 0 m/s cell only, as their no-current runs do.
    for (calm, random) in [
        (
            "straight-line-ars-container-table2-los-no-current",
            "straight-line-ars-container-table2-los",
        ),
        (
            "curved-ars-extended-mariner-no-current",
            "curved-ars-extended-mariner",
        ),
    ] {
        let (c, r) = (shipped(calm), shipped(random));
        assert_eq!(c.train.currents, [TrainCurrent::None], "{calm}");
        zero_only(&c);
        zero_only(&r);
        assert_eq!(c.train.variants[0].env, r.train.variants[0].env, "{calm}");
        assert_ne!(c.output, r.output, "{calm}");
        let mut same = renamed_as(&c, &r);
        same.train.currents.clone_from(&r.train.currents);
        assert_eq!(
            same, r,
            "{calm}: differs beyond currents, output and variant"
        );
    }

    let (finer, coarse) = (
        shipped("straight-line-ars-corners-finer"),
        shipped("straight-line-ars-corners"),
    );
    let (f, c) = (&finer.train.ars, &coarse.train.ars);
    assert!(f.noise < c.noise && f.step_size < c.step_size && f.episodes > c.episodes);
    assert_eq!(finer.evaluate.currents.len(), 1);
    assert_eq!(finer.evaluate.currents[0].speed, 0.9);
    let mut same = renamed_as(&finer, &coarse);
    same.train.ars.clone_from(&coarse.train.ars);
    same.evaluate.currents.clone_from(&coarse.evaluate.currents);
    assert_eq!(same, coarse, "the finer Container search");

    let (mariner, container) = (
        shipped("curved-ars-extended-mariner"),
        shipped("curved-ars-extended"),
    );
    assert_eq!(mariner.vessels, [VesselKind::Mariner]);
    zero_only(&mariner);
    let mut same = mariner.clone();
    same.output.clone_from(&container.output);
    same.vessels.clone_from(&container.vessels);
    same.quick.vessels.clone_from(&container.quick.vessels);
    same.evaluate
        .currents
        .clone_from(&container.evaluate.currents);
    assert_eq!(same, container, "the curved Mariner search");
}

#[test]
fn the_table2_searches_train_on_the_benchmark_path_and_spawn() {
    use helmsman_env::BuiltinPath;
    for (t2, parent, vessel) in [
        (
            "straight-line-ars-tanker-table2",
            "straight-line-ars-tanker-corners",
            VesselKind::Tanker,
        ),
        (
            "straight-line-ars-container-table2",
            "straight-line-ars-corners",
            VesselKind::Container,
        ),
        (
            "straight-line-ars-container-table2-los",
            "straight-line-ars-corners-los",
            VesselKind::Container,
        ),
    ] {
        let (t2, parent) = (shipped(t2), shipped(parent));
        let mut same = renamed_as(&t2, &parent);
        if same.evaluate.currents.len() == 1 {
            // The plain-LOS run scores the 0 m/s cell only.
            assert_eq!(same.evaluate.currents[0].speed, 0.0);
            same.evaluate.currents.clone_from(&parent.evaluate.currents);
        }
        assert_eq!(
            same, parent,
            "{vessel:?}: differs beyond output and variant"
        );
        let e = variant_env(&t2);
        assert_eq!(e.vessel, vessel);
        assert_eq!(e.path.builtin, Some(BuiltinPath::Table2));
        // `builtin` overrides the (default) waypoints, which the benchmark's leaves empty.
        let bench = crate::evaluation::benchmark_path(&t2, vessel);
        let mut path = e.path.clone();
        path.waypoints.clone_from(&bench.waypoints);
        assert_eq!(
            path, bench,
            "{vessel:?}: the training path is the benchmark's"
        );
        assert_eq!(
            e.spawn,
            variant_env(&parent).spawn,
            "spawns as the benchmark's starts"
        );
        assert_eq!(e.max_steps as f64, t2.evaluate.time_limit);
    }
}

#[test]
fn the_longer_searches_are_their_parents_with_more_generations() {
    for (long, short, factor) in [
        (
            "straight-line-ars-container-table2-long",
            "straight-line-ars-container-table2",
            2,
        ),
        (
            "straight-line-ars-container-table2-straight-long",
            "straight-line-ars-container-table2-straight",
            3,
        ),
        (
            "curved-ars-extended-mariner-los-no-current-long",
            "curved-ars-extended-mariner-los-no-current",
            3,
        ),
    ] {
        let (long, short) = (shipped(long), shipped(short));
        assert_eq!(
            long.train.ars.generations,
            factor * short.train.ars.generations
        );
        // The same environment, so the 40-generation runs resume into it exactly.
        assert_eq!(long.train.variants[0].env, short.train.variants[0].env);
        let mut same = renamed_as(&long, &short);
        same.train.ars.generations = short.train.ars.generations;
        assert_eq!(same, short);
    }
}

#[test]
fn the_searches_on_other_bases_differ_from_their_parents_in_the_base_only() {
    for (child, parent, base) in [
        (
            "straight-line-ars-container-table2-straight",
            "straight-line-ars-container-table2",
            "configs/los-tuned-straight.toml",
        ),
        (
            "straight-line-ars-tanker-table2-alos",
            "straight-line-ars-tanker-table2",
            "configs/alos-tuned-straight.toml",
        ),
        (
            "curved-ars-extended-mariner-los-no-current",
            "curved-ars-extended-mariner-no-current",
            "configs/los.toml",
        ),
    ] {
        let (c, p) = (shipped(child), shipped(parent));
        let residual = c.train.residual.clone().expect("a residual run");
        assert_eq!(residual.los, PathBuf::from(base), "{child}: its base");
        assert_ne!(
            Some(&residual.los),
            p.train.residual.as_ref().map(|r| &r.los),
            "{child}: the base is what changes"
        );
        assert_ne!(c.output, p.output, "{child}: its own results folder");
        let mut same = renamed_as(&c, &p);
        same.train.residual.clone_from(&p.train.residual);
        assert_eq!(same, p, "{child}: differs beyond base, output and variant");
        // The same training environment as the parent.
        assert_eq!(c.train.variants[0].env, p.train.variants[0].env);
    }
}

#[test]
fn the_extended_table2_searches_differ_from_their_minimal_ones_in_observation_and_length() {
    use helmsman_env::ObservationLayout;
    for (ext, min, generations) in [
        (
            "straight-line-ars-container-table2-straight-extended",
            "straight-line-ars-container-table2-straight-long",
            80,
        ),
        (
            "straight-line-ars-container-table2-extended",
            "straight-line-ars-container-table2",
            40,
        ),
    ] {
        let (ext, min) = (shipped(ext), shipped(min));
        let (e, m) = (variant_env(&ext), variant_env(&min));
        assert_eq!(e.observation.layout, ObservationLayout::StraightExtended);
        assert_eq!(m.observation.layout, ObservationLayout::StraightMinimal);
        let mut same_env = e.clone();
        same_env.observation.layout = m.observation.layout;
        assert_eq!(same_env, m, "the environments differ in the layout only");
        assert_eq!(ext.train.ars.generations, generations);
        let mut same = renamed_as(&ext, &min);
        same.train.ars.generations = min.train.ars.generations;
        assert_eq!(same, min);
    }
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
fn the_ssec_searches_differ_from_their_parents_in_the_training_ssec_only() {
    for (child, parent) in [
        (
            "straight-line-ars-container-table2-ssec",
            "straight-line-ars-container-table2-long",
        ),
        (
            "straight-line-ars-tanker-table2-ssec",
            "straight-line-ars-tanker-table2",
        ),
    ] {
        let (c, p) = (shipped(child), shipped(parent));
        let ssec = c
            .train
            .ars
            .ssec
            .unwrap_or_else(|| panic!("{child}: trains with SSEC"));
        // The evaluation's SSEC, so the search scores the closed loops of the SSEC rows.
        assert_eq!(ssec.k_i, c.evaluate.ssec_gain, "{child}");
        assert_eq!(ssec.limit, c.evaluate.ssec_limit, "{child}");
        assert_eq!(
            helmsman_env::SsecConfig {
                k_i: ssec.k_i,
                limit: ssec.limit,
                ..helmsman_env::SsecConfig::default()
            },
            ssec,
            "{child}: the evaluation's band and rate band"
        );
        assert!(p.train.ars.ssec.is_none(), "{parent}");
        assert_ne!(c.output, p.output, "{child}: its own results folder");
        assert_eq!(c.train.variants[0].env, p.train.variants[0].env);
        assert_ne!(c.train.variants[0].name, p.train.variants[0].name);
        let mut same = renamed_as(&c, &p);
        same.train.ars.ssec = None;
        assert_eq!(
            same, p,
            "{child}: differs beyond SSEC, output and variant name"
        );
    }
}

#[test]
fn the_ten_seed_container_search_is_the_long_one_with_five_more_seeds() {
    let (ten, five) = (
        shipped("straight-line-ars-container-table2-long-10seeds"),
        shipped("straight-line-ars-container-table2-long"),
    );
    assert_eq!(ten.seeds, (1..=10).collect::<Vec<u64>>());
    assert_eq!(
        ten.seeds[..5],
        five.seeds[..],
        "the first five are the long run's"
    );
    assert_eq!(ten.train.variants[0].env, five.train.variants[0].env);
    assert_ne!(ten.train.variants[0].name, five.train.variants[0].name);
    assert_ne!(ten.output, five.output);
    let mut same = renamed_as(&ten, &five);
    same.seeds.clone_from(&five.seeds);
    assert_eq!(same, five, "differs beyond seeds, output and variant name");
}

#[test]
fn the_container_search_on_fifty_validation_episodes_is_the_long_one_otherwise() {
    let (c, p) = (
        shipped("straight-line-ars-container-table2-val50"),
        shipped("straight-line-ars-container-table2-long"),
    );
    assert_eq!(c.train.ars.validation_episodes, 50);
    assert_eq!(p.train.ars.validation_episodes, 10, "the default");
    assert_eq!(c.train.variants[0].env, p.train.variants[0].env);
    assert_ne!(c.train.variants[0].name, p.train.variants[0].name);
    assert_ne!(c.output, p.output);
    let mut same = renamed_as(&c, &p);
    same.train.ars.validation_episodes = p.train.ars.validation_episodes;
    assert_eq!(
        same, p,
        "differs beyond validation, output and variant name"
    );
}
