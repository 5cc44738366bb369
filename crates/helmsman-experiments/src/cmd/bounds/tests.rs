//! The table of bounds walked: every option of every row refuses a value outside the
//! bound, naming the option and the range, before any work; the config key of the row
//! refuses the same value and accepts one inside.

use super::*;
use helmsman_env::{EnvConfig, EvalScenario};
use std::ffi::OsString;

/// A value just outside `b` and one inside it.
fn outside_and_inside(b: &Bound) -> (f64, f64) {
    let outside = if b.hi.is_finite() {
        b.hi * 1.5 + 1.0
    } else if b.lo_open {
        b.lo
    } else {
        b.lo - 1.0
    };
    let inside = if b.hi.is_finite() { b.hi } else { b.lo + 1.0 };
    (outside, inside)
}

/// Whether a study whose one arm sets `arm.<key>` to `v` is valid.
fn study_accepts(key: &str, v: f64) -> bool {
    let setting = match key {
        "authority" => format!("authority = {v:?}"),
        k => {
            let k = k.strip_prefix("learner.").expect("a learner key");
            format!("learner = {{ kind = \"ddpg\", {k} = {} }}", v as i64)
        }
    };
    let text = format!("question = \"q\"\n[[arms]]\nname = \"a\"\n{setting}\n");
    match toml::from_str::<crate::study::file::Study>(&text) {
        Ok(s) => s.validate().is_ok(),
        Err(_) => false, // a negative count does not parse as one
    }
}

/// Whether the config key `key` accepts `v`.
fn config_accepts(key: &str, v: f64) -> Option<bool> {
    let env = |f: &dyn Fn(&mut EnvConfig)| {
        let mut c = EnvConfig::default();
        f(&mut c);
        c.validate().is_ok()
    };
    Some(match key {
        "current.speed" => {
            let scenario = EvalScenario {
                current: helmsman_vessel::Current {
                    speed: v,
                    direction: 0.0,
                },
                ..EvalScenario::default()
            };
            let in_env = env(&|c| c.current.speed = v);
            assert_eq!(in_env, scenario.validate().is_ok(), "{key} = {v}");
            in_env
        }
        "scenario.time_limit" => EvalScenario {
            time_limit: v,
            ..EvalScenario::default()
        }
        .validate()
        .is_ok(),
        "path.scale" => env(&|c| c.path.scale = v),
        "path.acceptance_radius" => env(&|c| c.path.acceptance_radius = Some(v)),
        k if k.starts_with("arm.") => study_accepts(&k["arm.".len()..], v),
        _ => return None,
    })
}

/// Runs `sub --option value` with the other arguments it needs, writing into `out`.
fn run_option(option: &str, value: &str, out: &std::path::Path) -> anyhow::Result<()> {
    let (sub, opt) = option.split_once(' ').expect("`subcommand --option`");
    let o = out.display().to_string();
    let words: Vec<String> = match sub {
        "maneuver" => vec![
            "step", "--vessel", "mariner", "--rudder", "5", opt, value, "--out",
        ]
        .into_iter()
        .map(String::from)
        .chain([o.clone()])
        .collect(),
        "evaluate" => ["--los", "--vessel", "mariner", opt, value, "--out", &o]
            .map(String::from)
            .to_vec(),
        "train" => [
            "--env",
            "configs/envs/straight-minimal.toml",
            opt,
            value,
            "--out",
            &o,
        ]
        .map(String::from)
        .to_vec(),
        other => panic!("no command for `{other}`"),
    };
    let args: Vec<OsString> = words.into_iter().map(OsString::from).collect();
    match sub {
        "maneuver" => crate::cmd::maneuver::run_from(args),
        "evaluate" => crate::cmd::evaluate::run_from(args),
        _ => crate::cmd::train::run_from(args),
    }
}

#[test]
fn every_option_of_the_table_meets_its_config_keys_bound() {
    let out = std::env::temp_dir().join(format!("helmsman-bounds-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut walked = 0;
    for b in TABLE {
        let (outside, inside) = outside_and_inside(b);
        assert!(!b.contains(outside) && b.contains(inside), "{b:?}");
        assert!(!b.contains(f64::NAN) && !b.contains(f64::INFINITY), "{b:?}");
        if let Some(ok) = config_accepts(b.key, outside) {
            assert!(!ok, "{} accepts {outside}, outside {}", b.key, b.allowed);
            assert_eq!(
                config_accepts(b.key, inside),
                Some(true),
                "{} = {inside}",
                b.key
            );
        }
        for option in b.options {
            let value = if b.allowed.contains("episode") {
                format!("{}", outside as i64)
            } else {
                format!("{outside}")
            };
            let e = format!("{:#}", run_option(option, &value, &out).expect_err(option));
            let name = option.split_once(' ').map_or(*option, |(_, o)| o);
            assert!(
                e.contains(&format!("{name} {value}")) && e.contains(b.allowed),
                "{option} {value}: {e}"
            );
            assert!(!out.exists(), "{option} {value} wrote {}", out.display());
            walked += 1;
        }
    }
    assert!(walked >= 9, "{walked} options walked");
}

/// The case: a current of 10⁶ m/s is refused up front, no partial trajectory.
#[test]
fn maneuver_refuses_a_current_beyond_the_bound_before_simulating() {
    let out = std::env::temp_dir().join(format!("helmsman-bounds-m-{}", std::process::id()));
    let e = format!(
        "{:#}",
        run_option("maneuver --current-speed", "1e6", &out).expect_err("1e6 m/s")
    );
    assert!(
        e.contains("--current-speed 1000000: outside the allowed range 0 to 10 m/s"),
        "{e}"
    );
    assert!(!out.exists());
}
