use super::*;
use std::path::Path;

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
        let text = format!("{key} = {v}\n");
        let e = toml::from_str::<ArsTraining>(&text)
            .expect("parses")
            .validate_as("arm.learner")
            .expect_err(&text)
            .to_string();
        assert!(e.contains(&format!("arm.learner.{key}")), "{text}: {e}");
    }
    let a: ArsTraining = toml::from_str("generations = 3\n").expect("parses");
    a.validate_as("arm.learner").expect("valid");
    assert_eq!(a.directions, 16, "the other settings keep their defaults");
    assert!(toml::from_str::<ArsTraining>("generation = 3\n").is_err());
}

#[test]
fn a_random_search_ssec_out_of_range_is_refused_by_its_full_name() {
    for (key, v) in [("k_i", "-0.01"), ("limit", "nan"), ("rate_band", "-1.0")] {
        let text = format!("[ssec]\n{key} = {v}\n");
        let e = toml::from_str::<ArsTraining>(&text)
            .expect("parses")
            .validate_as("arm.learner")
            .expect_err(&text)
            .to_string();
        assert!(
            e.contains(&format!("arm.learner.ssec.{key}")),
            "{text}: {e}"
        );
    }
    let a: ArsTraining = toml::from_str("[ssec]\nk_i = 0.02\n").expect("parses");
    a.validate_as("arm.learner").expect("valid");
    let ssec = a.ssec.expect("set");
    assert_eq!(ssec.k_i, 0.02);
    assert_eq!(
        ssec.limit,
        helmsman_env::SsecConfig::default().limit,
        "the other keys keep their defaults"
    );
    assert!(ArsTraining::default().ssec.is_none());
    assert!(toml::from_str::<ArsTraining>("[ssec]\ngain = 0.01\n").is_err());
}

#[test]
fn every_shipped_agent_file_parses_and_the_residual_variants_differ_where_they_say() {
    let dir = crate::workspace::resolve(Path::new("configs/agents"));
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("configs/agents") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            crate::spec::load_agent(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert!(n >= 6, "{n} agent files");
    let load =
        |f: &str| crate::spec::load_agent(&crate::workspace::resolve(Path::new(f))).expect("agent");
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
