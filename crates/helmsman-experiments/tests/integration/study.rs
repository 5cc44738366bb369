//! Every shipped study end to end in its `--quick` form: tune, train, score, report; for
//! straight-line, a second run reuses the tunings and runs and writes the same verdict
//! bit for bit, and a re-score on another report seed trains nothing and keeps the
//! selection.

use helmsman_experiments::study::{self, file, plan};
use helmsman_experiments::workspace::resolve;

/// Plans a shipped study's quick run into a fresh folder.
fn quick(name: &str, report_seed: Option<u64>) -> plan::Plan {
    let r = file::load(&resolve(&study::shipped(name))).expect("shipped study loads");
    let out = std::env::temp_dir().join(format!("helmsman-study-{name}-{}", std::process::id()));
    let opts = plan::PlanOptions {
        quick: true,
        report_seed,
        out: Some(out),
    };
    plan::plan(&r, &opts).expect("plans")
}

#[test]
fn every_shipped_study_runs_quick_and_answers_the_same_twice() {
    for name in study::shipped_names() {
        let p = quick(&name, None);
        let _ = std::fs::remove_dir_all(&p.out);
        let v = study::run(&p, false).expect("quick study runs");
        assert_eq!(v.len(), p.cells.len(), "{name}: a verdict per cell");
        let csv = std::fs::read_to_string(p.out.join("verdict.csv")).expect("verdict.csv");
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(study::report::VERDICT_COLUMNS));
        for (line, c) in lines.zip(&v) {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f[2], c.cell);
            assert!(["win", "tie", "loss"].contains(&f[11]), "{line}");
            assert!(
                p.arms.iter().any(|a| a.name == f[3]),
                "{line}: chosen arm is an arm"
            );
        }
        let resolved =
            std::fs::read_to_string(p.out.join("study.resolved.toml")).expect("resolved");
        assert!(resolved.contains(&format!("fnv1a64:{}", p.digest)));
        let md = std::fs::read_to_string(p.out.join("verdict.md")).expect("verdict.md");
        assert!(
            md.contains(&study::verdict::sentence(&p, &v)),
            "the printed sentence is the file's"
        );
        for row in &p.rows {
            assert!(
                md.contains(&format!("| {} |", row.name)),
                "{name}: row {} missing",
                row.name
            );
        }

        if name != "straight-line" {
            let _ = std::fs::remove_dir_all(&p.out);
            continue; // the reuse and the re-score take the same code path for every study
        }
        // Again: the tunings and the runs are reused, and the verdict is the same.
        let again = study::run(&p, false).expect("second run");
        assert_eq!(again, v);
        assert_eq!(
            std::fs::read_to_string(p.out.join("verdict.csv")).expect("csv"),
            csv
        );

        // Another report seed re-scores the same runs on other starts.
        let mut other = quick(&name, Some(123_456_789));
        let from = other.out.clone();
        other.out = from.join("report-seed-123456789");
        other.reuse_from(&from);
        let v2 = study::run(&other, false).expect("re-score");
        let runs = std::fs::read_to_string(p.out.join("runs.csv")).expect("runs");
        let runs2 = std::fs::read_to_string(other.out.join("runs.csv")).expect("runs");
        let set = |text: &str, set: &str| -> Vec<String> {
            text.lines()
                .filter(|l| l.split(',').nth(4) == Some(set))
                .map(str::to_owned)
                .collect()
        };
        assert_eq!(
            set(&runs, "selection"),
            set(&runs2, "selection"),
            "{name}: same selection"
        );
        assert_ne!(
            set(&runs, "report"),
            set(&runs2, "report"),
            "{name}: fresh report starts"
        );
        assert_eq!(v2.len(), v.len());
        let _ = std::fs::remove_dir_all(&p.out);
    }
}

#[test]
fn re_scoring_refuses_a_study_whose_runs_are_not_finished() {
    let mut p = quick("straight-line", Some(123_456_789));
    let empty = p.out.join("nothing-here");
    p.reuse_from(&empty);
    let e = study::run(&p, false).expect_err("nothing is trained there");
    let text = format!("{e:#}");
    assert!(
        text.contains("tuning") || text.contains("not finished"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&p.out);
}
