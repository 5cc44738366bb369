//! Every shipped study end to end in its `--quick` form: tune, train, score, report; for
//! straight-line, a second run (one cell's kept scores and held-out scores lost, the
//! other's damaged) reuses the tunings and runs, scores both cells again and writes every
//! file byte for byte the same, a third and a fourth reuse kept scores and held-out
//! scores as they stand, and a re-score on another report seed trains nothing and keeps
//! the selection.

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

/// A kept score file with the reward of its first line that `pick` picks set to 12345.5
/// and its digest made to match.
fn forge(text: &str, pick: impl Fn(&str) -> bool) -> String {
    let (head, body) = text.split_at(text.find("row,seed").expect("body"));
    let line = body.lines().find(|l| pick(l)).expect("a line");
    let mut fields: Vec<&str> = line.split(',').collect();
    fields[4] = "12345.5";
    let forged_body = body.replacen(line, &fields.join(","), 1);
    let head = head
        .lines()
        .map(|l| {
            if l.starts_with("digest = ") {
                format!("digest = {}", file::digest(&forged_body))
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    format!("{head}\n{forged_body}")
}

fn read_md(p: &helmsman_experiments::study::plan::Plan) -> String {
    std::fs::read_to_string(p.out.join("verdict.md")).expect("verdict.md")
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
        // The four report files are one set: the manifest, written last, names each.
        assert_eq!(
            study::report::verify(&p.out).expect("a whole report"),
            p.digest
        );

        // The held-out runs: the chosen arm's every seed and the best baseline, on each
        // held-out path's starts, in runs.csv; their comparison in held-out.csv, which
        // the manifest names.
        let runs = std::fs::read_to_string(p.out.join("runs.csv")).expect("runs.csv");
        let held: Vec<&str> = runs.lines().filter(|l| l.contains(",held-out,")).collect();
        let per_cell = p.sets.held_out * p.cells[0].held_out.len();
        let seeds = |arm: &str| {
            p.arms
                .iter()
                .find(|a| a.name == arm)
                .map_or(0, |a| a.seeds.len())
        };
        let want: usize = v
            .iter()
            .map(|c| (seeds(&c.chosen_arm) + 1) * per_cell)
            .sum();
        assert_eq!(held.len(), want, "{name}: held-out runs");
        let summary = std::fs::read_to_string(p.out.join("held-out.csv")).expect("held-out.csv");
        assert_eq!(
            summary.lines().next(),
            Some(study::report::HELD_OUT_COLUMNS)
        );
        assert_eq!(
            summary.lines().count(),
            1 + v.len(),
            "{name}: a row per cell"
        );
        let manifest =
            std::fs::read_to_string(p.out.join(study::report::MANIFEST)).expect("manifest");
        assert!(manifest.contains("\"held-out.csv\""), "{name}");
        if !p.figures.is_empty() {
            // A figure study's figures belong to the set: each is named by the manifest,
            // and an edited one is refused naming it.
            let manifest =
                std::fs::read_to_string(p.out.join(study::report::MANIFEST)).expect("manifest");
            let mut want = vec!["figures.md"];
            for f in &p.figures {
                want.extend_from_slice(match f {
                    file::FigureKind::TrainingCurves => &["plots/training.svg", "training.csv"][..],
                    file::FigureKind::Rudder => &["plots/rudder.svg"][..],
                    file::FigureKind::CrossTrack => &["plots/cross-track.svg"][..],
                });
            }
            for f in &want {
                assert!(manifest.contains(&format!("\"{f}\"")), "{name}: {f} named");
                assert!(p.out.join(f).is_file(), "{name}: {f} written");
            }
            let fig = p.out.join(want[1]);
            let svg = std::fs::read_to_string(&fig).expect("svg");
            assert!(svg.starts_with("<svg"), "{name}: an SVG");
            std::fs::write(&fig, format!("{svg} ")).expect("edit");
            let e = study::report::verify(&p.out).expect_err("an edited figure");
            assert!(format!("{e}").contains(want[1]), "{name}: {e}");
        }
        if name != "straight-line" {
            let _ = std::fs::remove_dir_all(&p.out);
            continue; // the reuse and the re-score take the same code path for every study
        }
        // Again, as after a kill in the scoring phase: one cell's scores lost, the
        // other's damaged. The tunings and runs are reused, both cells scored again,
        // and every file comes out byte-identical.
        let runs_csv = std::fs::read_to_string(p.out.join("runs.csv")).expect("runs.csv");
        let kept: Vec<std::path::PathBuf> = (0..p.cells.len())
            .map(|ci| study::scores::file(&p, ci))
            .collect();
        let kept_text: Vec<String> = kept
            .iter()
            .map(|f| std::fs::read_to_string(f).expect("a score file per cell"))
            .collect();
        std::fs::remove_file(&kept[0]).expect("remove");
        std::fs::write(
            &kept[1],
            format!("{}0,-,report,0,1,1,1,1,1\n", kept_text[1]),
        )
        .expect("damage");
        // The same for the kept held-out scores.
        let held_out_csv =
            std::fs::read_to_string(p.out.join("held-out.csv")).expect("held-out.csv");
        let ho: Vec<std::path::PathBuf> = (0..p.cells.len())
            .map(|ci| study::scores::held_out_file(&p, ci))
            .collect();
        let ho_text: Vec<String> = ho
            .iter()
            .map(|f| std::fs::read_to_string(f).expect("a held-out score file per cell"))
            .collect();
        std::fs::remove_file(&ho[0]).expect("remove");
        std::fs::write(&ho[1], format!("{}1,-,held-out,0,1,1,1,1,1\n", ho_text[1]))
            .expect("damage");
        // A report with one file from another writing (here: edited) is no report, and
        // neither is one whose manifest a kill did not let it write.
        std::fs::write(p.out.join("verdict.md"), format!("{md}\nedited\n")).expect("edit");
        let e = study::report::verify(&p.out)
            .expect_err("a mixed report")
            .to_string();
        assert!(
            e.contains("verdict.md is not the file report.manifest names"),
            "{e}"
        );
        std::fs::remove_file(p.out.join(study::report::MANIFEST)).expect("rm manifest");
        let e = study::report::verify(&p.out)
            .expect_err("no manifest")
            .to_string();
        assert!(e.contains("no readable report.manifest"), "{e}");
        let jobs = study::jobs::list(&p);
        let report_job = jobs.last().expect("the report job");
        assert!(
            !study::jobs::is_done(&p, report_job),
            "an unfinished report is not done"
        );
        let again = study::run(&p, false).expect("second run");
        assert_eq!(again, v);
        assert_eq!(read_md(&p), md, "the report written again whole");
        assert!(study::jobs::is_done(&p, report_job));
        let read = |f: &str| std::fs::read_to_string(p.out.join(f)).expect("result file");
        assert_eq!(read("verdict.csv"), csv);
        assert_eq!(read("runs.csv"), runs_csv);
        for (f, t) in kept.iter().zip(&kept_text).chain(ho.iter().zip(&ho_text)) {
            assert_eq!(&std::fs::read_to_string(f).expect("rewritten"), t);
        }
        assert_eq!(read("held-out.csv"), held_out_csv);
        // A score file whose key and digest match is reused as it stands, not scored
        // again: a changed number (its digest made to match) shows in runs.csv.
        std::fs::write(
            &kept[0],
            forge(&kept_text[0], |l| l.starts_with("0,-,report,0,")),
        )
        .expect("forge");
        study::run(&p, false).expect("third run");
        let forged_runs = read("runs.csv");
        assert!(
            forged_runs.contains("12345.5"),
            "the kept scores were not reused"
        );
        assert!(!runs_csv.contains("12345.5"));
        std::fs::write(&kept[0], &kept_text[0]).expect("restore");
        // So are kept held-out scores: a forged start (its digest made to match) moves the
        // cell's held-out means.
        std::fs::write(&ho[1], forge(&ho_text[1], |l| l.contains(",-,held-out,0,")))
            .expect("forge");
        study::run(&p, false).expect("fourth run");
        assert_ne!(
            read("held-out.csv"),
            held_out_csv,
            "the kept held-out scores were not reused"
        );
        std::fs::write(&ho[1], &ho_text[1]).expect("restore");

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
    // Its own folder: the other tests of this binary run beside it.
    let r = file::load(&resolve(&study::shipped("straight-line"))).expect("shipped study loads");
    let out = std::env::temp_dir().join(format!("helmsman-study-rescore-{}", std::process::id()));
    let opts = plan::PlanOptions {
        quick: true,
        report_seed: Some(123_456_789),
        out: Some(out),
    };
    let mut p = plan::plan(&r, &opts).expect("plans");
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

/// Copies the files and folders under `from` into `to` (created), except those `skip`
/// names (top-level entries).
fn copy_tree(from: &std::path::Path, to: &std::path::Path, skip: &dyn Fn(&str) -> bool) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read dir").flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if skip(&name) {
            continue;
        }
        let (src, dst) = (e.path(), to.join(&name));
        if src.is_dir() {
            copy_tree(&src, &dst, &|_| false);
        } else {
            std::fs::copy(&src, &dst).expect("copy");
        }
    }
}

/// A kill at every file-system step of a study's scoring and report (the cell scores, the
/// held-out scores, every report file and the manifest), with the study's trained runs
/// and tunings kept: the same command run again writes every file byte for byte as an
/// uninterrupted run does.
#[test]
fn a_kill_at_every_file_system_step_of_the_scoring_resumes_to_the_same_report() {
    use crate::files::{assert_same_files, contents};
    use helmsman_ddpg::checkpoint::crash::{CRASH_ENV, CRASH_EXIT_STATUS};
    let dir = std::env::temp_dir().join(format!("helmsman-study-crash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp");
    // The quick straight-line study reduced to one cell: the Mariner in still water.
    let shipped = resolve(&study::shipped("straight-line"));
    let file = dir.join("one-cell.toml");
    std::fs::write(
        &file,
        format!(
            "extends = {:?}\n\
             currents = [{{ speed = 0.0, direction_deg = 0.0, fit = {{ min_speed = 0.0, max_speed = 0.0 }} }}]\n",
            shipped.display().to_string()
        ),
    )
    .expect("study file");
    let run = |out: &std::path::Path, crash_at: Option<usize>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_helmsman"));
        c.arg("experiment")
            .arg("--study")
            .arg(&file)
            .args(["--quick", "--out"])
            .arg(out);
        if let Some(n) = crash_at {
            c.env(CRASH_ENV, n.to_string());
        }
        c.output().expect("the binary runs")
    };
    // The runs record where their base tuning file is, so every run below is in one
    // folder: the uninterrupted run, then from a copy of what it had trained.
    let cut = dir.join("cut");
    let w = run(&cut, None);
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    let expected = contents(&cut);
    // What is left to do once tuning and training are done: the scores and the report.
    let trained = dir.join("trained");
    copy_tree(&cut, &trained, &|n| !["runs", "tuning"].contains(&n));
    let mut crashes = 0;
    for n in 1..200 {
        let _ = std::fs::remove_dir_all(&cut);
        copy_tree(&trained, &cut, &|_| false);
        let crashed = run(&cut, Some(n));
        if crashed.status.success() {
            break;
        }
        assert_eq!(
            crashed.status.code(),
            Some(CRASH_EXIT_STATUS),
            "crash point {n}: {}",
            String::from_utf8_lossy(&crashed.stderr)
        );
        crashes += 1;
        let resumed = run(&cut, None);
        assert!(
            resumed.status.success(),
            "resume after a kill at crash point {n}: {}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_same_files(&expected, &contents(&cut), &format!("a kill at point {n}"));
    }
    // Two writes (the temporary file synced, then renamed) for each of the cell's score
    // and held-out files and the report's files: far fewer means the crash points are
    // not where the writes are.
    eprintln!("killed and resumed at each of {crashes} crash points");
    assert!(crashes >= 14, "only {crashes} crash points");
    let _ = std::fs::remove_dir_all(&dir);
}
