//! The study files: resolution, refusals naming their key, digests, and the plans of the
//! shipped studies.

use super::file::{self, Learner, Observation, ResidualBase};
use super::plan::{self, PlanOptions, RowKind};
use crate::workspace::resolve;
use std::path::{Path, PathBuf};

/// Writes study files into a fresh temporary folder; returns the folder.
fn files(name: &str, contents: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    for (f, text) in contents {
        std::fs::write(dir.join(f), text).expect("write study");
    }
    dir
}

/// Loading the study `text` is refused with a message (with its cause) naming `key`.
fn assert_refused_naming(name: &str, text: &str, key: &str) {
    let dir = files(name, &[("s.toml", text)]);
    let e = file::load(&dir.join("s.toml")).expect_err(text);
    let msg = format!(
        "{e}: {}",
        std::error::Error::source(&e)
            .map(ToString::to_string)
            .unwrap_or_default()
    );
    assert!(msg.contains(key), "{text}: {msg}");
}

const MINIMAL: &str = "question = \"q?\"\n[[arms]]\nname = \"a\"\n";

#[test]
fn a_minimal_study_takes_every_default_from_the_types() {
    let dir = files("minimal", &[("s.toml", MINIMAL)]);
    let r = file::load(&dir.join("s.toml")).expect("loads");
    let s = &r.study;
    assert_eq!(s.vessels.len(), 3);
    assert_eq!(s.currents.len(), 2);
    assert_eq!(s.currents[1].fit.max_speed, 1.0);
    assert_eq!(s.starts.report, 100);
    assert_eq!(s.arms[0].settings.seeds, vec![1, 2, 3, 4, 5]);
    assert!(matches!(s.arms[0].settings.learner, Learner::Ars(_)));
    // The normalised text states every default, and reads back as the same study.
    let back: file::Study = toml::from_str(&r.text).expect("resolved text parses");
    assert_eq!(&back, s);
    assert_eq!(r.digest, file::digest(&r.text));
}

#[test]
fn arms_override_the_shared_arm_settings_and_extends_merges_tables() {
    let base = "question = \"base?\"\nthreads = 1\n[arm]\nresidual = \"tuned\"\nseeds = [7]\n\
                learner = { kind = \"ars\", generations = 9 }\n\
                [[arms]]\nname = \"x\"\n";
    let over = "extends = \"base.toml\"\nquestion = \"over?\"\n[starts]\nreport = 50\n\
                [[arms]]\nname = \"y\"\nobservation = \"extended\"\n\
                learner = { kind = \"ars\", directions = 4, top = 2 }\n\
                [[arms]]\nname = \"z\"\nlearner = { kind = \"ddpg\", episodes = 3 }\n";
    let dir = files("extends", &[("base.toml", base), ("over.toml", over)]);
    let r = file::load(&dir.join("over.toml")).expect("loads");
    let s = &r.study;
    assert_eq!(
        (s.question.as_str(), s.threads, s.starts.report),
        ("over?", 1, 50)
    );
    assert_eq!(
        s.starts.selection, 32,
        "a table key not restated keeps its default"
    );
    let names: Vec<&str> = s.arms.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["y", "z"], "arrays are replaced whole");
    let y = &s.arms[0].settings;
    assert_eq!(
        (y.residual, y.observation, y.seeds.clone()),
        (ResidualBase::Tuned, Observation::Extended, vec![7])
    );
    match &y.learner {
        Learner::Ars(a) => assert_eq!(
            (a.generations, a.directions),
            (9, 4),
            "learner tables merge"
        ),
        other => panic!("{other:?}"),
    }
    match &s.arms[1].settings.learner {
        Learner::Ddpg(d) => assert_eq!(d.episodes, 3, "another kind replaces the base learner"),
        other => panic!("{other:?}"),
    }
}

/// The error chain of loading a study, as text.
fn refusal(name: &str, text: &str) -> String {
    let dir = files(name, &[("s.toml", text)]);
    let e = file::load(&dir.join("s.toml")).expect_err("refused");
    crate::chain::describe(&e)
}

#[test]
fn unknown_keys_and_foreign_learner_settings_are_refused_by_name() {
    let e = refusal("unknown", &format!("{MINIMAL}threads_per_training = 1\n"));
    assert!(e.contains("threads_per_training"), "{e}");
    let e = refusal(
        "arm-key",
        "question = \"q\"\n[[arms]]\nname = \"a\"\nguided = true\n",
    );
    assert!(e.contains("guided"), "{e}");
    // `agent` belongs to DDPG, not to random search.
    let e = refusal(
        "foreign",
        "question = \"q\"\n[[arms]]\nname = \"a\"\nlearner = { kind = \"ars\", agent = \"x.toml\" }\n",
    );
    assert!(e.contains("agent"), "{e}");
    let e = refusal(
        "kind",
        "question = \"q\"\n[[arms]]\nname = \"a\"\nlearner = { kind = \"ppo\" }\n",
    );
    assert!(e.contains("ppo"), "{e}");
}

#[test]
fn values_out_of_range_are_refused_naming_the_key() {
    for (text, key) in [
        (format!("{MINIMAL}[starts]\nreport = 0\n"), "starts.report"),
        (format!("{MINIMAL}[verdict]\nmin_gain = 2.0\n"), "verdict.min_gain"),
        (format!("{MINIMAL}[fitting]\nepisode_steps = 0\n"), "fitting.episode_steps"),
        (format!("{MINIMAL}[baselines]\ntuned = [\"pid\"]\n"), "baselines.tuned"),
        (format!("{MINIMAL}threads = 0\n"), "threads"),
        (
            "question = \"q\"\ncurrents = [{ speed = 0.9, direction_deg = 0.0, fit = { min_speed = 2.0, max_speed = 1.0 } }]\n[[arms]]\nname = \"a\"\n".to_owned(),
            "currents[0].fit.min_speed",
        ),
        ("question = \"q\"\n[[arms]]\nname = \"a\"\nauthority = 3.0\n".to_owned(), "arms[0].authority"),
        (
            "question = \"q\"\n[[arms]]\nname = \"a\"\nlearner = { kind = \"ars\", top = 99 }\n".to_owned(),
            "arms[0].learner.top",
        ),
        ("question = \"q\"\n[[arms]]\nname = \"a b\"\n".to_owned(), "arms[0].name"),
        ("question = \"q\"\n[[arms]]\nname = \"a\"\n[[arms]]\nname = \"a\"\n".to_owned(), "arms[1].name"),
        ("question = \"\"\n[[arms]]\nname = \"a\"\n".to_owned(), "question"),
        ("question = \"q\"\n".to_owned(), "arms"),
        (
            "question = \"q\"\n[baselines]\ntuned = []\n[[arms]]\nname = \"a\"\nresidual = \"tuned\"\n".to_owned(),
            "baselines.tuned",
        ),
    ] {
        let e = refusal("range", &text);
        assert!(e.contains(key), "expected {key} in: {e}");
    }
}

#[test]
fn any_change_to_a_study_changes_its_digest_and_its_report_set() {
    let dir = files(
        "digest",
        &[
            ("a.toml", MINIMAL),
            (
                "b.toml",
                "question = \"q?\"\n[[arms]]\nname = \"a\"\nseeds = [1, 2]\n",
            ),
            // The same study written differently: same digest.
            (
                "c.toml",
                "question   =   \"q?\" # a comment\n\n[[arms]]\nname = 'a'\n",
            ),
        ],
    );
    let [a, b, c] =
        ["a", "b", "c"].map(|n| file::load(&dir.join(format!("{n}.toml"))).expect("loads"));
    assert_ne!(a.digest, b.digest);
    assert_eq!(a.digest, c.digest);
    let opts = PlanOptions::default();
    let (pa, pb) = (
        plan::plan(&a, &opts).expect("plan"),
        plan::plan(&b, &opts).expect("plan"),
    );
    assert_ne!(pa.sets.report_seed, pb.sets.report_seed);
    assert_eq!(pa.sets.selection_seed, pb.sets.selection_seed);
    // Report seeds stay clear of the selection and validation seeds.
    let starts = 1u64 << 16;
    for p in [&pa, &pb] {
        let r = p.sets.report_seed;
        assert!(r >= plan::REPORT_SEED_BASE && r.checked_add(starts).is_some());
        assert!(r > plan::SELECTION_SEED + starts);
    }
}

#[test]
fn a_report_seed_that_reaches_into_the_selection_episodes_is_refused() {
    let dir = files("report-seed", &[("s.toml", MINIMAL)]);
    let r = file::load(&dir.join("s.toml")).expect("loads");
    let clash = PlanOptions {
        report_seed: Some(plan::SELECTION_SEED - 10),
        ..PlanOptions::default()
    };
    let e = plan::plan(&r, &clash).expect_err("overlaps the selection seeds");
    assert!(e.to_string().contains("--report-seed"), "{e}");
    let fine = PlanOptions {
        report_seed: Some(123_456_789),
        ..PlanOptions::default()
    };
    assert_eq!(
        plan::plan(&r, &fine).expect("plan").sets.report_seed,
        123_456_789
    );
}

#[test]
fn every_shipped_study_loads_and_plans_with_typed_rows() {
    let names = super::benchmark_names();
    assert_eq!(
        names,
        ["curved", "straight-line"],
        "the benchmark questions"
    );
    let figures: Vec<String> = super::shipped_names()
        .into_iter()
        .filter(|n| !names.contains(n))
        .collect();
    assert_eq!(
        figures,
        ["convergence", "rudder-penalty", "thesis-ddpg", "training"]
    );
    // The thesis's own method: end to end, its agent file, normal and guided
    // exploration, on the straight-line study's cells, baselines and start sets.
    let thesis = file::load(&resolve(&super::shipped("thesis-ddpg"))).expect("loads");
    let base = file::load(&resolve(&super::shipped("straight-line"))).expect("loads");
    let p = plan::plan(&thesis, &PlanOptions::default()).expect("plans");
    assert_eq!(p.cells.len(), 6);
    assert_eq!(thesis.study.baselines, base.study.baselines);
    assert_eq!(thesis.study.starts, base.study.starts);
    assert_eq!(p.jobs.len(), 2 * 5 * 6, "2 arms × 5 seeds × 6 cells");
    for j in &p.jobs {
        assert!(j.spec.residual.is_none() && j.spec.ars.is_none());
        assert_eq!(j.spec.episodes, 300);
        assert_eq!(j.spec.agent.actor_hidden, [400, 300]);
        assert_eq!(
            j.spec.guide.is_some(),
            p.arms[j.arm].name.ends_with("-guided")
        );
    }
    for name in names {
        let r = file::load(&resolve(&super::shipped(&name))).expect("shipped study loads");
        for quick in [false, true] {
            let p = plan::plan(
                &r,
                &PlanOptions {
                    quick,
                    ..PlanOptions::default()
                },
            )
            .expect("plans");
            assert!(
                p.rows.iter().any(|r| matches!(r.kind, RowKind::Tuned(_))),
                "{name}"
            );
            let learned = p.rows.iter().filter(|r| !r.is_baseline()).count();
            assert_eq!(learned, p.arms.len(), "{name}: one learned row per arm");
            let seeds: usize = p.arms.iter().map(|a| a.seeds.len()).sum();
            assert_eq!(
                p.jobs.len(),
                seeds * p.cells.len(),
                "{name}: a run per cell × arm × seed"
            );
            if !quick {
                assert!(
                    p.arms.iter().all(|a| a.seeds.len() >= 5),
                    "{name}: ≥ 5 seeds per arm"
                );
                assert!(p.sets.report >= 100, "{name}: ≥ 100 report starts");
                assert_eq!(p.cells.len(), 6, "{name}: 3 vessels × 2 currents");
            }
        }
    }
}

/// The figure studies train the recipes of thesis §4.1.1–4.1.3, as the experiment files
/// they replace did (checked run by run against those files' plans when they were
/// removed): TD3 of `td3-bc-demos.toml` with LOS-guided exploration blended at
/// p = ω = 1 decaying over 40 % of the episodes, the environment file's path and reward
/// but for each arm's own term, weight or observation, and a row per arm.
#[test]
fn the_figure_studies_train_the_thesis_recipes() {
    use helmsman_env::{ObservationLayout, RewardKind};
    let agent = crate::spec::load_agent(&resolve(Path::new("configs/agents/td3-bc-demos.toml")))
        .expect("agent");
    let env = crate::spec::load_env(&resolve(Path::new("configs/envs/straight-minimal.toml")))
        .expect("env");
    // Per arm: name, guided, reward term, rudder-rate weight, observation, SSEC.
    type Recipe = (&'static str, bool, RewardKind, f64, ObservationLayout, bool);
    // Per study: name, figure, vessels, episodes, steps, arms.
    type Case = (
        &'static str,
        file::FigureKind,
        usize,
        u64,
        usize,
        Vec<Recipe>,
    );
    let cases: [Case; 3] = [
        (
            "training",
            file::FigureKind::TrainingCurves,
            3,
            30,
            3000,
            vec![
                (
                    "normal",
                    false,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
                (
                    "guided",
                    true,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
            ],
        ),
        (
            "rudder-penalty",
            file::FigureKind::Rudder,
            2,
            50,
            1000,
            vec![
                (
                    "with-penalty",
                    true,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
                (
                    "without-penalty",
                    true,
                    RewardKind::Gaussian,
                    0.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
            ],
        ),
        (
            "convergence",
            file::FigureKind::CrossTrack,
            1,
            60,
            1000,
            vec![
                (
                    "boundary",
                    true,
                    RewardKind::Boundary,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
                (
                    "gaussian",
                    true,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    false,
                ),
                (
                    "gaussian-ssec",
                    true,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightMinimal,
                    true,
                ),
                (
                    "gaussian-extended",
                    true,
                    RewardKind::Gaussian,
                    20.0,
                    ObservationLayout::StraightExtended,
                    false,
                ),
            ],
        ),
    ];
    for (name, figure, vessels, episodes, steps, arms) in cases {
        let r = file::load(&resolve(&super::shipped(name))).expect("study");
        let p = plan::plan(&r, &PlanOptions::default()).expect("plans");
        assert_eq!(p.figures, [figure], "{name}");
        assert_eq!(p.cells.len(), vessels, "{name}: one cell per vessel, 0 m/s");
        assert!(
            p.rows.iter().all(|r| !matches!(r.kind, RowKind::Tuned(_))),
            "{name}"
        );
        assert_eq!(
            p.arms.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(),
            arms.iter().map(|a| a.0).collect::<Vec<_>>(),
            "{name}"
        );
        for j in &p.jobs {
            let (arm, guided, reward, weight, layout, ssec) = arms[j.arm];
            let cell = &p.cells[j.cell];
            let want_env = {
                let mut e = env.clone();
                e.vessel = cell.vessel;
                e.max_steps = steps;
                e.observation.normalize = true;
                e.observation.layout = layout;
                e.reward.kind = reward;
                e.reward.rudder_rate_weight = weight;
                e
            };
            let s = &j.spec;
            assert_eq!(s.env, want_env, "{name}/{arm}");
            assert_eq!(
                s.agent,
                helmsman_ddpg::DdpgConfig {
                    seed: j.seed,
                    threads: 1,
                    ..agent.clone()
                }
            );
            assert_eq!(
                (s.episodes, s.checkpoint_every, s.seed),
                (episodes, 10, j.seed),
                "{name}/{arm}"
            );
            assert!(s.ars.is_none() && s.residual.is_none() && s.init_from.is_none());
            let g = s.guide.as_ref();
            assert_eq!(g.is_some(), guided, "{name}/{arm}");
            if let Some(g) = g {
                assert_eq!(
                    (g.probability, g.weight, g.decay_fraction, g.noise),
                    (1.0, 1.0, 0.4, false)
                );
                assert_eq!(g.vessels, [cell.vessel]);
            }
            assert_eq!(p.arms[j.arm].ssec, ssec, "{name}/{arm}");
            assert_eq!(s.name, format!("{}-{arm}-s{}", cell.slug, j.seed));
        }
    }
}

#[test]
fn a_figure_study_refuses_bad_figure_settings_naming_the_key() {
    for (text, key) in [
        (
            "figures = [\"training-curves\"]\n[[arms]]\nname = \"a\"\n",
            "figures",
        ),
        (
            "figures = [\"bar-chart\"]\n[[arms]]\nname = \"a\"\n",
            "bar-chart",
        ),
        (
            "[[arms]]\nname = \"a\"\nrudder_rate_weight = -1.0\n",
            "arms[0].rudder_rate_weight",
        ),
        (
            "[[arms]]\nname = \"a\"\nlearner = { kind = \"ddpg\", guide = { weight = 1.5 } }\n",
            "arms[0].learner.guide.weight",
        ),
        (
            "[[arms]]\nname = \"a\"\nlearner = { kind = \"ddpg\", guide = { blend = 1 } }\n",
            "blend",
        ),
    ] {
        assert_refused_naming(
            "figure-refusals",
            &format!("question = \"q?\"\n{text}"),
            key,
        );
    }
}

#[test]
fn held_out_paths_are_the_benchmark_path_with_bounded_seeded_offsets() {
    for (study, table) in [
        ("straight-line", &helmsman_path::THESIS_TABLE2[..]),
        ("curved", &helmsman_path::THESIS_TABLE3_WAYPOINTS[..]),
    ] {
        let r = file::load(&resolve(&super::shipped(study))).expect("study");
        let p = plan::plan(&r, &PlanOptions::default()).expect("plans");
        let d = r.study.held_out.waypoint_offset;
        assert_eq!(d, 1000.0, "the default");
        for cell in &p.cells {
            assert_eq!(cell.held_out.len(), 5, "{study}: the default count");
            let scale = cell.path.scale;
            for (k, h) in cell.held_out.iter().enumerate() {
                // The benchmark path's kind, scale, knots and circle of acceptance.
                assert_eq!(h.shape, cell.path.shape);
                assert_eq!((h.builtin, h.scale), (None, scale));
                assert_eq!(h.acceptance_radius, cell.path.acceptance_radius);
                let knots =
                    (study == "curved").then(|| helmsman_path::THESIS_TABLE3_KNOTS.to_vec());
                assert_eq!(h.knots, knots);
                assert_eq!(h.waypoints[0], table[0], "the first waypoint stays");
                for (w, b) in h.waypoints.iter().zip(table).skip(1) {
                    for i in 0..2 {
                        assert!((w[i] - b[i]).abs() <= d, "{study} path {k}: {w:?} vs {b:?}");
                    }
                    assert_ne!(w, b, "moved");
                }
                // It is a path the environment builds.
                helmsman_env::PathFollowingEnv::new(helmsman_env::EnvConfig {
                    path: h.clone(),
                    ..cell.fitting.clone()
                })
                .expect("a valid path");
            }
            // Drawn from HELD_OUT_SEED + k: the same shapes in every cell, and no two alike.
            assert_eq!(cell.held_out[1].waypoints, p.cells[0].held_out[1].waypoints);
            assert_ne!(cell.held_out[0].waypoints, cell.held_out[1].waypoints);
        }
    }
    // --quick keeps one path; `paths = 0` draws none; bounds are refused naming the key.
    let r = file::load(&resolve(&super::shipped("straight-line"))).expect("study");
    let q = plan::plan(
        &r,
        &PlanOptions {
            quick: true,
            ..PlanOptions::default()
        },
    )
    .expect("plans");
    assert!(q.cells.iter().all(|c| c.held_out.len() == 1));
    for (text, key) in [
        ("[held_out]\npaths = 101\n", "held_out.paths"),
        ("[held_out]\nstarts = 0\n", "held_out.starts"),
        (
            "[held_out]\nwaypoint_offset = 0.0\n",
            "held_out.waypoint_offset",
        ),
        (
            "[held_out]\nwaypoint_offset = nan\n",
            "held_out.waypoint_offset",
        ),
    ] {
        assert_refused_naming("held-out", &format!("{MINIMAL}{text}"), key);
    }
    let dir = files(
        "held-out-none",
        &[("s.toml", &format!("{MINIMAL}[held_out]\npaths = 0\n"))],
    );
    let r = file::load(&dir.join("s.toml")).expect("loads");
    let p = plan::plan(&r, &PlanOptions::default()).expect("plans");
    assert!(p.cells.iter().all(|c| c.held_out.is_empty()));
}

#[test]
fn a_report_seed_reaching_into_the_held_out_starts_is_refused() {
    let r = file::load(&resolve(&super::shipped("straight-line"))).expect("study");
    let bad = PlanOptions {
        report_seed: Some(plan::HELD_OUT_SEED + 3 * 65_536),
        ..PlanOptions::default()
    };
    let e = plan::plan(&r, &bad).expect_err("clashes with held-out starts");
    assert!(format!("{e}").contains("--report-seed"), "{e}");
}

#[test]
fn a_shipped_study_states_no_default() {
    // Every key a shipped study writes differs from the default of its field (a study
    // that extends another is compared with its base).
    for name in super::shipped_names() {
        let path = resolve(&super::shipped(&name));
        let text = std::fs::read_to_string(&path).expect("read");
        let own: toml::Table = toml::from_str(&text).expect("toml");
        let base = match own.get("extends").and_then(|v| v.as_str()) {
            Some(b) => {
                file::load(&path.parent().unwrap_or(Path::new(".")).join(b))
                    .expect("base")
                    .study
            }
            None => file::Study::default(),
        };
        let base = toml::Value::try_from(&base).expect("base as toml");
        for (key, value) in &own {
            if key == "extends" || key == "arms" {
                continue;
            }
            let default = base.get(key);
            if let (toml::Value::Table(t), Some(toml::Value::Table(d))) = (value, default) {
                for (k, v) in t {
                    // A learner table states its kind; it is compared as a whole elsewhere.
                    if k != "learner" {
                        assert_ne!(Some(v), d.get(k), "{name}: {key}.{k} restates its default");
                    }
                }
            } else {
                assert_ne!(Some(value), default, "{name}: {key} restates its default");
            }
        }
    }
}

#[test]
fn each_shipped_result_is_its_shipped_studys_and_the_docs_quote_it() {
    let results = resolve(Path::new("docs/results"));
    let docs = std::fs::read_to_string(resolve(Path::new("docs/experiments.md"))).expect("docs");
    let mut seen = 0;
    for name in super::shipped_names() {
        let dir = results.join(&name);
        if !dir.join("verdict.csv").is_file() {
            continue;
        }
        seen += 1;
        let r = file::load(&resolve(&super::shipped(&name))).expect("study");
        let reported = super::report::verify(&dir)
            .unwrap_or_else(|e| panic!("docs/results/{name} is no whole report: {e}"));
        assert_eq!(
            reported, r.digest,
            "docs/results/{name}'s manifest names its study"
        );
        let resolved = std::fs::read_to_string(dir.join("study.resolved.toml")).expect("resolved");
        assert!(
            resolved.contains(&format!("digest = \"fnv1a64:{}\"", r.digest)),
            "docs/results/{name} was made by another version of configs/studies/{name}.toml; rerun it"
        );
        assert!(
            resolved.ends_with(&r.text),
            "{name}: the shipped resolved study is the study's"
        );
        let csv = std::fs::read_to_string(dir.join("verdict.csv")).expect("csv");
        let cells: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert!(
            cells.iter().all(|f| f[1] == r.digest),
            "{name}: verdict.csv's digest column"
        );
        // The docs open with the generated sentence of each shipped verdict.
        let md = std::fs::read_to_string(dir.join("verdict.md")).expect("md");
        let sentence = md
            .lines()
            .find(|l| l.starts_with("Yes:") || l.starts_with("No:") || l.starts_with("In part:"));
        let sentence = sentence.expect("verdict.md has its sentence");
        assert!(
            docs.contains(sentence),
            "docs/experiments.md does not quote {name}'s sentence"
        );
        let wins = cells.iter().filter(|f| f[11] == "win").count();
        assert!(
            sentence.contains(&format!("wins {wins} of {}", cells.len())),
            "{name}: {sentence}"
        );
    }
    let _ = seen; // a study may not have shipped results yet
}

/// One whole study per results folder, by the operating system's lock: a second whole
/// study and the jobs of an array are refused beside it, writing nothing; the jobs of
/// an array share the folder with each other.
#[test]
fn a_study_folder_has_one_whole_study_or_the_jobs_of_one_array() {
    use crate::lock::Mode;
    let dir = files("lock", &[("s.toml", MINIMAL)]);
    let r = file::load(&dir.join("s.toml")).expect("loads");
    let opts = PlanOptions {
        quick: true,
        out: Some(dir.join("results")),
        ..PlanOptions::default()
    };
    let p = plan::plan(&r, &opts).expect("plan");
    let whole = super::hold(&p, Mode::Exclusive).expect("the first study");
    let refused = |e: anyhow::Error| {
        matches!(
            e.downcast_ref::<crate::Error>(),
            Some(crate::Error::Locked { run, .. }) if run == &p.out
        )
    };
    assert!(refused(super::run(&p, false).expect_err("a second study")));
    let tune = super::jobs::list(&p)
        .iter()
        .position(|j| matches!(j.kind, super::jobs::JobKind::Tune(_)))
        .expect("a tuning job");
    assert!(refused(
        super::execute::run_job(&p, tune).expect_err("a job beside a whole study")
    ));
    let entries = std::fs::read_dir(&p.out).expect("results").count();
    assert_eq!(entries, 0, "nothing written beside the first study");
    drop(whole);
    let a = super::hold(&p, Mode::Shared).expect("a job");
    let b = super::hold(&p, Mode::Shared).expect("a second job of the array");
    assert!(
        super::hold(&p, Mode::Exclusive).is_err(),
        "a whole study beside jobs"
    );
    drop((a, b));
    assert!(super::hold(&p, Mode::Exclusive).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}
