use super::*;
use crate::evaluation::suite::verdicts;
use crate::evaluation::verdict::{Verdict, mean_interval};
use crate::report::suite::runs_csv;

fn score(reward: f64) -> RunScore {
    RunScore {
        reward,
        mean_abs_ye: 12.5,
        rudder_travel: 0.1 + reward * 1e-3,
        hard_over_fraction: 0.25,
        final_abs_ye: 3.0,
    }
}

fn starts(n: usize, shift: f64) -> Vec<StartPose> {
    (0..n)
        .map(|k| StartPose {
            north: 100.0 * k as f64 + shift,
            east: -0.1 / 3.0 * k as f64,
            psi: 0.7 - 0.3 * k as f64,
        })
        .collect()
}

/// A run of one cell: LOS scores `los`, a second baseline `alt`, and learned row
/// `learned` with one list per seed.
fn run(name: &str, los: &[f64], learned: (&str, &[&[f64]]), shift: f64) -> RunSuite {
    run_of("straight-line", name, los, learned, shift)
}

/// As [`run`], of the experiment `experiment`.
fn run_of(
    experiment: &str,
    name: &str,
    los: &[f64],
    learned: (&str, &[&[f64]]),
    shift: f64,
) -> RunSuite {
    let rows = vec!["LOS".into(), "LOS, tuned \"x\"".into(), learned.0.into()];
    let mut g = SuiteGrid::new(rows, vec!["Mariner 0 m/s".into()]);
    g.set_starts(0, starts(los.len(), shift));
    let seed = |seed, v: &[f64]| SeedRuns {
        seed,
        runs: v.iter().map(|&x| score(x)).collect(),
    };
    g.push_seed(0, 0, seed(None, los));
    g.push_seed(
        1,
        0,
        seed(None, &los.iter().map(|x| x - 1.0).collect::<Vec<_>>()),
    );
    for (s, v) in learned.1.iter().enumerate() {
        g.push_seed(2, 0, seed(Some(s as u64 + 1), v));
    }
    let text = runs_csv(
        &g,
        &format!("# experiment: {experiment}\n# config: x.toml\n"),
    );
    parse_runs(&text, &Path::new("results").join(name).join(RUNS_FILE)).expect("parses")
}

#[test]
fn the_runs_file_reads_back_bit_for_bit() {
    let learned: &[&[f64]] = &[&[0.1 + 0.2, 1e-300, 2.0 / 3.0], &[-5.5, 7.0, 1e17]];
    let r = run("a", &[1.0, 2.0, 3.0], ("DRL a, b", learned), 0.123_456_789);
    assert_eq!(r.name, "a");
    assert_eq!(r.grid.columns, ["straight-line: Mariner 0 m/s"]);
    assert_eq!(r.grid.rows, ["LOS", "LOS, tuned \"x\"", "DRL a, b"]);
    assert_eq!(r.grid.starts(0), starts(3, 0.123_456_789).as_slice());
    let seeds = r.grid.cell(2, 0);
    assert_eq!(seeds.len(), 2);
    assert_eq!(seeds[1].seed, Some(2));
    assert_eq!(seeds[0].runs[0].reward.to_bits(), (0.1_f64 + 0.2).to_bits());
    assert_eq!(seeds[0].runs[2].rudder_travel, 0.1 + 2.0 / 3.0 * 1e-3);
    assert_eq!(seeds[1].runs[2].reward, 1e17);
    assert_eq!(r.grid.cell(0, 0)[0].seed, None);
}

#[test]
fn merged_runs_take_the_best_rows_of_all_and_pair_them() {
    // Run a: LOS 10, 20, 30 and a learned row +1 on each start (two seeds);
    // run b: the same baselines and a learned row +5 / +3 (two seeds).
    let a = run(
        "a",
        &[10.0, 20.0, 30.0],
        ("DRL x", &[&[11.0, 21.0, 31.0], &[11.0, 21.0, 31.0]]),
        0.0,
    );
    let b = run(
        "b",
        &[10.0, 20.0, 30.0],
        ("DRL y", &[&[15.0, 25.0, 35.0], &[13.0, 23.0, 33.0]]),
        0.0,
    );
    let m = merge(&[a, b]).expect("merges");
    assert_eq!(m.grid.rows, ["LOS", "LOS, tuned \"x\"", "DRL x", "DRL y"]);
    assert_eq!(m.source(0, 0), Some(("a", "LOS")));
    assert_eq!(m.source(3, 0), Some(("b", "DRL y")));
    assert_eq!(m.source(3, 1), None);
    let v = verdicts(&m.grid);
    assert_eq!(v.len(), 1);
    assert_eq!(
        (v[0].best_baseline.as_str(), v[0].best_learned.as_str()),
        ("LOS", "DRL y")
    );
    // Differences 5, 5, 5 and 3, 3, 3: the two-way interval of the hand-made rows.
    let want = mean_interval(&[vec![5.0; 3], vec![3.0; 3]]).expect("interval");
    assert_eq!(v[0].diff, want);
    assert!((v[0].diff.mean - 4.0).abs() < 1e-12);
}

#[test]
fn a_learned_name_held_by_two_runs_is_renamed_after_the_second() {
    let a = run("a", &[1.0, 2.0], ("DRL x", &[&[3.0, 4.0]]), 0.0);
    let b = run("b", &[1.0, 2.0], ("DRL x", &[&[5.0, 6.0]]), 0.0);
    let m = merge(&[a, b]).expect("merges");
    assert_eq!(m.grid.rows[3], "DRL x (b)");
    assert_eq!(m.source(2, 0), Some(("a", "DRL x")));
    assert_eq!(m.source(3, 0), Some(("b", "DRL x")));
    assert_eq!(verdicts(&m.grid)[0].best_learned, "DRL x (b)");
    assert_eq!(verdicts(&m.grid)[0].verdict, Verdict::Win);
}

#[test]
fn runs_that_disagree_are_refused() {
    let a = run("a", &[1.0, 2.0], ("DRL x", &[&[3.0, 4.0]]), 0.0);
    let moved = run("b", &[1.0, 2.0], ("DRL y", &[&[3.0, 4.0]]), 1e-9);
    let e = merge(&[a.clone(), moved])
        .expect_err("other starts")
        .to_string();
    assert!(e.contains("starts differ") && e.contains("run `a`"), "{e}");
    let other = run("b", &[1.0, 2.5], ("DRL y", &[&[3.0, 4.0]]), 0.0);
    let e = merge(&[a, other]).expect_err("other baseline").to_string();
    assert!(
        e.contains("baseline `LOS`") && e.contains("scored differently"),
        "{e}"
    );
}

#[test]
fn malformed_runs_files_name_the_line() {
    let p = Path::new("r/suite-runs.csv");
    let head = format!("# experiment: curved\n{RUNS_HEADER}\n");
    let ok = "LOS,Tanker 0 m/s,,0,1,2,3,4,5,6,0.5,7\n";
    assert!(parse_runs(&format!("{head}{ok}"), p).is_ok());
    let cases = [
        (format!("{RUNS_HEADER}\n{ok}"), "no `# experiment"),
        (
            "# experiment: curved\nx,y\n".to_owned(),
            "expected the header",
        ),
        (
            format!("{head}{ok}LOS,Tanker 0 m/s,,0,1,2,3,4,5,6,0.5\n"),
            "line 4: 11 fields",
        ),
        (
            format!("{head}LOS,Tanker 0 m/s,,0,1,2,3,NaN,5,6,0.5,7\n"),
            "line 3: reward `NaN`",
        ),
        (
            format!("{head}LOS,Tanker 0 m/s,,0,1,2,3,4,-5,6,0.5,7\n"),
            "mean_abs_ye_m -5 is negative",
        ),
        (
            format!("{head}LOS,Tanker 0 m/s,,0,1,2,3,4,5,6,1.5,7\n"),
            "not in [0, 1]",
        ),
        (
            format!("{head}LOS,Tanker 0 m/s,x,0,1,2,3,4,5,6,0.5,7\n"),
            "seed `x`",
        ),
        (format!("{head}{ok}{ok}"), "line 4: start 0 given twice"),
        (
            format!("{head}LOS,Tanker 0 m/s,,1,1,2,3,4,5,6,0.5,7\n"),
            "a start is missing",
        ),
        (
            format!("{head}{ok}DRL a,Tanker 0 m/s,1,0,1,2,9,4,5,6,0.5,7\n"),
            "two poses",
        ),
        (
            format!("{head}\"LOS,Tanker 0 m/s,,0,1,2,3,4,5,6,0.5,7\n"),
            "unterminated quote",
        ),
    ];
    for (text, want) in cases {
        let e = parse_runs(&text, p).expect_err(want).to_string();
        assert!(e.contains(want), "{e} (want {want})");
        assert!(e.starts_with("r/suite-runs.csv"), "{e}");
    }
}

#[test]
fn csv_fields_split_with_quotes() {
    assert_eq!(
        split_csv("a,\"b, c\",\"d \"\"e\"\"\",").unwrap(),
        ["a", "b, c", "d \"e\"", ""]
    );
    assert!(split_csv("\"a\"b").is_err());
}

#[test]
fn single_start_scores_are_read_per_cell() {
    let text = "# experiment: curved\n# seeds: [1]\n\
        metric,controller,Mariner 0 m/s,Tanker 0 m/s\n\
        cumulative_gaussian_reward,LOS,1.5,2\n\
        cumulative_gaussian_reward,\"DRL a, b\",3,\n\
        cumulative_gaussian_reward_sd,LOS,,\n";
    let m = parse_single_start(text, Path::new("t.csv")).expect("parses");
    assert_eq!(m.len(), 3);
    assert_eq!(
        m[&("LOS".to_owned(), "curved: Tanker 0 m/s".to_owned())],
        2.0
    );
    assert_eq!(
        m[&("DRL a, b".to_owned(), "curved: Mariner 0 m/s".to_owned())],
        3.0
    );
    let e = parse_single_start(
        "# experiment: curved\n# seeds: [1]\nx,y\n",
        Path::new("t.csv"),
    )
    .expect_err("header")
    .to_string();
    assert!(e.contains("line 3: expected `metric,controller"), "{e}");
    let bad = text.replace("1.5", "inf");
    let e = parse_single_start(&bad, Path::new("t.csv"))
        .expect_err("inf")
        .to_string();
    assert!(e.contains("line 4") && e.contains("`inf`"), "{e}");
}

#[test]
fn a_file_over_the_bound_is_refused_unread() {
    let dir = std::env::temp_dir().join(format!("helmsman-combine-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("big.csv");
    let file = std::fs::File::create(&f).unwrap();
    file.set_len(MAX_FILE_BYTES + 1).unwrap();
    let e = read_bounded(&f).expect_err("too big").to_string();
    assert!(e.contains("more than"), "{e}");
    let e = read_run(&dir).expect_err("no file").to_string();
    assert!(
        e.contains("suite-runs.csv: missing") && e.contains("run the experiment again"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let e = read_run(&dir).expect_err("no folder").to_string();
    assert!(
        e.starts_with("could not read") && e.contains("suite-runs.csv"),
        "{e}"
    );
}

#[test]
fn one_name_in_two_experiments_is_one_row_with_a_source_per_cell() {
    let a = run("a", &[1.0, 2.0], ("DRL x", &[&[3.0, 4.0]]), 0.0);
    let c = run_of("curved", "c", &[1.0, 2.0], ("DRL x", &[&[0.0, 1.0]]), 7.0);
    let m = merge(&[a, c]).expect("different cells never clash");
    assert_eq!(m.grid.rows, ["LOS", "LOS, tuned \"x\"", "DRL x"]);
    assert_eq!(
        m.grid.columns,
        ["straight-line: Mariner 0 m/s", "curved: Mariner 0 m/s"]
    );
    assert_eq!(
        (m.source(2, 0), m.source(2, 1)),
        (Some(("a", "DRL x")), Some(("c", "DRL x")))
    );
    let v = verdicts(&m.grid);
    assert_eq!((v[0].verdict, v[1].verdict), (Verdict::Win, Verdict::Loss));
}
