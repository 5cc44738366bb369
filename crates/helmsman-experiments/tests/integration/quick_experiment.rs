//! The straight-line experiment end to end in its `--quick` form (2 training episodes of
//! 200 steps per run, Mariner only, 300 s evaluations): trains, evaluates LOS and DRL,
//! writes the tables and figures (with the reference LOS rows); a second invocation
//! reuses the finished trainings. The multi-start suite writes `suite.csv` and
//! `verdicts.csv` beside `table.csv`.

use helmsman_experiments::config::ReferenceLos;
use helmsman_experiments::experiment::{self, Options, Prepared};
use helmsman_experiments::plan::ExperimentKind;

#[test]
fn quick_straight_line_writes_table_and_figures_and_reuses_runs() {
    let opts = Options {
        quick: true,
        ..Options::default()
    };
    let mut exp = Prepared::new(ExperimentKind::StraightLine, opts).expect("shipped config parses");
    assert_eq!(exp.name, "straight-line-quick");
    let out = std::env::temp_dir().join(format!("helmsman-quick-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    exp.cfg.output = Some(out.clone());
    // A reference baseline with the shipped tuning must reproduce the LOS row exactly.
    exp.cfg.evaluate.reference_los.push(ReferenceLos {
        name: "LOS again".into(),
        file: "configs/los.toml".into(),
    });
    experiment::run(&exp).expect("quick experiment runs");

    let md = std::fs::read_to_string(out.join("table.md")).expect("table.md");
    for row in [
        "| LOS |",
        "| DRL minimal |",
        "| DRL extended |",
        "| DRL minimal + SSEC |",
        "| ILOS (tuned on training episodes) |",
        "| ALOS (tuned on training episodes) |",
    ] {
        assert!(md.contains(row), "table.md lacks {row}:\n{md}");
    }
    assert!(md.contains("Mariner 0 m/s") && md.contains("Mariner 0.9 m/s"));
    // The runs table shows each run's validation return beside LOS's on the same episodes.
    let run_row = md
        .lines()
        .find(|l| l.starts_with("| mariner-minimal-no-current-s1 |"))
        .expect("runs table row");
    let cells: Vec<&str> = run_row.split('|').map(str::trim).collect();
    assert_eq!(cells.len(), 8, "{run_row}");
    assert!(cells[6].parse::<f64>().is_ok(), "LOS cell: {run_row}");
    let row = |name: &str| table_row(&out, "cumulative_gaussian_reward", name);
    let los = row("LOS");
    assert_eq!(los.len(), 2);
    assert_eq!(row("LOS again"), los);
    for law in ["LOS", "ILOS", "ALOS"] {
        let tuned = row(&format!("{law} (tuned on training episodes)"));
        assert_eq!(tuned.len(), 2);
        assert!(tuned.iter().all(|v| v.is_finite()), "{law}: {tuned:?}");
    }
    // At most one point per simulated second of the 300 s evaluation.
    assert!(
        los.iter()
            .all(|v| v.is_finite() && (0.0..=301.0).contains(v)),
        "{los:?}"
    );
    check_suite_files(&out);
    check_combined_verdict(&out);
    for f in [
        "plots/mariner-0ms.svg",
        "plots/mariner-0p9ms.svg",
        "plots/training.svg",
        "eval/mariner-0ms/los.csv",
        "eval/mariner-0ms/los-ref1.csv",
        "eval/mariner-0ms/los-ref2.csv",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let runs = out.join("runs");
    let guide = std::fs::read_to_string(runs.join("mariner-minimal-no-current-s1/guide-los.toml"))
        .expect("a guided run records its guide");
    assert!(
        guide.contains("lambda") && guide.contains("lookahead_lpp"),
        "{guide}"
    );
    let marker = runs.join("mariner-minimal-no-current-s1").join("done");
    let before = std::fs::metadata(&marker)
        .and_then(|m| m.modified())
        .expect("done marker");
    // Second run: finished trainings are reused, not trained again.
    experiment::run(&exp).expect("second run");
    let after = std::fs::metadata(&marker)
        .and_then(|m| m.modified())
        .expect("done marker");
    assert_eq!(before, after, "a finished training was run again");
    let _ = std::fs::remove_dir_all(&out);
}

/// The data lines of a CSV file after its provenance comments.
fn csv_lines(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

/// `suite.csv` has the header and a row per controller and cell over the quick
/// suite's 3 starts; `verdicts.csv` has a verdict for every cell.
fn check_suite_files(out: &std::path::Path) {
    let suite = csv_lines(&out.join("suite.csv"));
    assert_eq!(
        suite[0],
        "controller,cell,n,mean,ci95_low,ci95_high,mean_abs_ye_m,rudder_travel_deg,hard_over_percent,settled_share"
    );
    let cells = ["Mariner 0 m/s", "Mariner 0.9 m/s"];
    for controller in [
        "LOS",
        "LOS again",
        "ILOS (tuned on training episodes)",
        "ALOS (tuned on training episodes)",
        "DRL minimal",
        "DRL extended + SSEC",
    ] {
        for cell in cells {
            let prefix = format!("{controller},{cell},");
            let row = suite
                .iter()
                .find(|l| l.starts_with(&prefix))
                .unwrap_or_else(|| panic!("no {prefix} row in suite.csv:\n{suite:?}"));
            let v: Vec<f64> = row[prefix.len()..]
                .split(',')
                .map(|x| x.parse().expect("number"))
                .collect();
            assert_eq!(v.len(), 8, "{row}");
            assert_eq!(v[0], 3.0, "quick suite: 3 starts, one seed: {row}");
            assert!(
                v[2] <= v[1] && v[1] <= v[3],
                "interval around the mean: {row}"
            );
            assert!((0.0..=1.0).contains(&v[7]), "settled share: {row}");
        }
    }
    // The shipped tuning again: the same starts give the same numbers as LOS.
    let tail = |name: &str| {
        suite
            .iter()
            .find(|l| l.starts_with(&format!("{name},Mariner 0 m/s,")))
            .map(|l| l.splitn(3, ',').nth(2).expect("values").to_owned())
    };
    assert_eq!(tail("LOS"), tail("LOS again"));
    let verdicts = csv_lines(&out.join("verdicts.csv"));
    assert_eq!(
        verdicts[0],
        "cell,best_baseline,best_learned,diff_mean,diff_ci95_low,diff_ci95_high,verdict"
    );
    assert_eq!(verdicts.len(), 1 + cells.len(), "{verdicts:?}");
    for (line, cell) in verdicts[1..].iter().zip(cells) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 7, "{line}");
        assert_eq!(f[0], cell);
        assert!(
            !f[1].starts_with("DRL") && f[2].starts_with("DRL"),
            "{line}"
        );
        // The best baseline is the best of every baseline row (LOS, the tuned LOS, ILOS
        // and ALOS), by the suite mean.
        let mean_of = |name: &str| -> f64 {
            let prefix = format!("{name},{cell},");
            let row = suite.iter().find(|l| l.starts_with(&prefix)).expect("row");
            row[prefix.len()..]
                .split(',')
                .nth(1)
                .expect("mean")
                .parse()
                .expect("number")
        };
        let best = suite[1..]
            .iter()
            .filter(|l| !l.starts_with("DRL") && l.contains(&format!(",{cell},")))
            .map(|l| l[..l.find(&format!(",{cell},")).expect("cell")].to_owned())
            .map(|name| mean_of(&name))
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(mean_of(f[1]), best, "{line}");
        let (m, lo, hi): (f64, f64, f64) = (
            f[3].parse().expect("mean"),
            f[4].parse().expect("low"),
            f[5].parse().expect("high"),
        );
        assert!(lo <= m && m <= hi, "{line}");
        let expect = if lo > 0.0 {
            "win"
        } else if hi < 0.0 {
            "loss"
        } else {
            "tie"
        };
        assert_eq!(f[6], expect, "{line}");
    }
}

/// `suite-runs.csv` read back gives the run's own verdicts (the same rows, the interval
/// to the 3 decimals of `verdicts.csv`); a copy of the run merged with it keeps one of
/// each baseline and renames the copy's learned rows.
fn check_combined_verdict(out: &std::path::Path) {
    use helmsman_experiments::evaluation::combine::{merge, read_run};
    use helmsman_experiments::evaluation::suite::verdicts;
    let run = read_run(out).expect("suite-runs.csv reads back");
    let own = csv_lines(&out.join("verdicts.csv"));
    let again = verdicts(&merge(std::slice::from_ref(&run)).expect("merges").grid);
    assert_eq!(again.len(), own.len() - 1);
    for (v, line) in again.iter().zip(&own[1..]) {
        let want = format!(
            "{},{},{},{:.3},{:.3},{:.3},{}",
            v.cell.split_once(": ").map_or(v.cell.as_str(), |(_, c)| c),
            v.best_baseline,
            v.best_learned,
            v.diff.mean,
            v.diff.low,
            v.diff.high,
            v.verdict
        );
        assert_eq!(want.replace("-0.000", "0.000"), *line);
    }
    let mut copy = run.clone();
    copy.name = "copy".into();
    let both = merge(&[run.clone(), copy]).expect("a copy agrees");
    let learned = run
        .grid
        .rows
        .iter()
        .filter(|r| r.starts_with("DRL"))
        .count();
    assert_eq!(both.grid.rows.len(), run.grid.rows.len() + learned);
    assert!(both.grid.rows.contains(&"DRL minimal (copy)".to_owned()));
    // `helmsman verdict` finds every suite row in the run's table.csv.
    let verdict_out =
        std::env::temp_dir().join(format!("helmsman-quick-verdict-{}", std::process::id()));
    helmsman_experiments::cmd::verdict::run_from(vec![
        "--run".into(),
        out.as_os_str().to_owned(),
        "--out".into(),
        verdict_out.as_os_str().to_owned(),
        // The quick experiment trains one seed per row.
        "--min-seeds".into(),
        "1".into(),
    ])
    .expect("a verdict over the quick experiment");
    assert!(verdict_out.join("verdict.csv").is_file());
    let _ = std::fs::remove_dir_all(&verdict_out);
}

/// The row `metric,controller,<cells>` of `table.csv`.
fn table_row(out: &std::path::Path, metric: &str, controller: &str) -> Vec<f64> {
    let prefix = format!("{metric},{controller},");
    csv_lines(&out.join("table.csv"))
        .iter()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no {prefix} row"))
        .split(',')
        .skip(2)
        .map(|v| v.parse().expect("number"))
        .collect()
}

/// The residual straight-line experiment in its quick form: its runs record their base,
/// and the learned controller is evaluated acting on that base. After two guided
/// episodes its correction is near zero (the actor's last layer starts within ±3e-3),
/// or exactly zero where the selection hands on the base alone because no checkpoint
/// beat it; either way it steers as the tuned LOS does. Evaluated without the base, its
/// near-zero rudder command would leave the vessel on its initial heading.
#[test]
fn quick_residual_runs_record_their_base_and_are_evaluated_on_it() {
    let opts = Options {
        quick: true,
        config: Some("configs/experiments/straight-line-residual.toml".into()),
        ..Options::default()
    };
    let mut exp = Prepared::new(ExperimentKind::StraightLine, opts).expect("shipped config parses");
    let out = std::env::temp_dir().join(format!("helmsman-quick-residual-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    exp.cfg.output = Some(out.clone());
    experiment::run(&exp).expect("quick residual experiment runs");
    let rec = std::fs::read_to_string(
        out.join("runs/mariner-residual-minimal-no-current-s1/residual.toml"),
    )
    .expect("a residual run records its base");
    assert!(
        rec.contains("authority = 0.5") && rec.contains("[base]"),
        "{rec}"
    );
    let tuned = table_row(
        &out,
        "mean_abs_cross_track_m",
        "LOS (tuned on training episodes)",
    );
    let plain = table_row(&out, "mean_abs_cross_track_m", "LOS");
    let learned = table_row(&out, "mean_abs_cross_track_m", "DRL residual-minimal");
    for (t, l) in tuned.iter().zip(&learned) {
        assert!(
            (t - l).abs() <= 0.01 * t,
            "residual {l} m vs its base {t} m"
        );
    }
    // The 0.9 m/s cell tells the two LOS tunings apart, so the match is with the base.
    assert!(
        (plain[1] - tuned[1]).abs() > 0.1 * tuned[1],
        "{plain:?} vs {tuned:?}"
    );
    // A second invocation reuses the finished residual runs (their recorded guide is
    // the base) instead of refusing or training them again.
    let marker = out.join("runs/mariner-residual-minimal-no-current-s1/done");
    let stamp = || {
        std::fs::metadata(&marker)
            .and_then(|m| m.modified())
            .expect("done")
    };
    let before = stamp();
    experiment::run(&exp).expect("a finished residual experiment runs again");
    assert_eq!(
        before,
        stamp(),
        "a finished residual training was run again"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_holdout_suite_scores_the_finished_runs_on_fresh_starts() {
    let opts = Options {
        quick: true,
        ..Options::default()
    };
    let mut exp = Prepared::new(ExperimentKind::StraightLine, opts).expect("shipped config parses");
    let out = std::env::temp_dir().join(format!("helmsman-holdout-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    exp.cfg.output = Some(out.clone());
    let own = exp.cfg.evaluate.suite_seed;
    // Before the runs have trained: refused, and nothing is trained.
    exp.opts.holdout_suite = Some(own + 1000);
    let e = experiment::run(&exp).expect_err("untrained runs");
    assert!(format!("{e:#}").contains("has not finished"), "{e:#}");
    exp.opts.holdout_suite = None;
    experiment::run(&exp).expect("quick experiment runs");
    // The experiment's own seed, or one whose starts overlap it, is refused.
    for seed in [own, own + 1] {
        exp.opts.holdout_suite = Some(seed);
        let e = experiment::run(&exp).expect_err("overlapping seed");
        assert!(format!("{e:#}").contains("suite_seed"), "{e:#}");
    }
    let seed = own + 1000;
    exp.opts.holdout_suite = Some(seed);
    let before = std::fs::read_to_string(out.join("suite-runs.csv")).expect("suite-runs.csv");
    experiment::run(&exp).expect("holdout suite");
    let dir = helmsman_experiments::experiment::benchmark::holdout_dir(&out, seed);
    assert_eq!(
        dir.file_name().and_then(|n| n.to_str()),
        Some(format!("helmsman-holdout-{}-holdout-{seed}", std::process::id()).as_str())
    );
    let held = std::fs::read_to_string(dir.join("suite-runs.csv")).expect("holdout runs");
    assert!(dir.join("suite.csv").is_file() && dir.join("verdicts.csv").is_file());
    assert_eq!(
        std::fs::read(dir.join("table.csv")).expect("table.csv"),
        std::fs::read(out.join("table.csv")).expect("table.csv")
    );
    // The same rows and cells on other starts; the experiment's own files are untouched.
    let body = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    assert_eq!(body(&held).len(), body(&before).len());
    assert_ne!(body(&held), body(&before));
    assert_eq!(
        std::fs::read_to_string(out.join("suite-runs.csv")).expect("suite-runs.csv"),
        before
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&dir);
}
