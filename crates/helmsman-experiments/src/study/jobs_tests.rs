//! The job list, the one-job executor's refusals and the Slurm scripts (no training:
//! finished jobs are stood in for by their records).

use super::jobs::{self, JobKind};
use super::plan::{self, Plan, PlanOptions};
use super::{execute, file, slurm};
use crate::error::Error;
use crate::workspace::resolve;
use std::path::PathBuf;

/// The quick straight-line study planned into a fresh temporary results folder.
fn quick(name: &str) -> Plan {
    let out = std::env::temp_dir().join(format!("helmsman-jobs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let r = file::load(&resolve("configs/studies/straight-line.toml".as_ref())).expect("loads");
    let opts = PlanOptions {
        quick: true,
        out: Some(out),
        ..Default::default()
    };
    plan::plan(&r, &opts).expect("plans")
}

/// Stands in for a finished tuning of cell `c`: its record (this digest) and base file.
fn fake_tuning(p: &Plan, c: usize) {
    let rec = jobs::tuning_record(p, c);
    std::fs::create_dir_all(rec.parent().expect("folder")).expect("tuning folder");
    let t = super::tune::CellTuning {
        study_digest: p.digest.clone(),
        laws: Vec::new(),
    };
    std::fs::write(&rec, toml::to_string(&t).expect("toml")).expect("record");
    std::fs::write(&p.cells[c].base_file, "").expect("base");
}

#[test]
fn the_list_is_tunings_then_trainings_then_the_report_with_their_dependencies() {
    let p = quick("list");
    let list = jobs::list(&p);
    let c = p.cells.len();
    assert_eq!(list.len(), c + p.jobs.len() + 1);
    for (i, j) in list.iter().enumerate() {
        assert_eq!(j.index, i);
        assert!(
            j.cores >= 1 && j.memory_mib > 0 && j.expected_s > 0.0,
            "{j:?}"
        );
    }
    assert!(list[..c].iter().all(|j| matches!(j.kind, JobKind::Tune(_))));
    for (ji, job) in p.jobs.iter().enumerate() {
        let j = &list[c + ji];
        assert_eq!(j.kind, JobKind::Train(ji));
        assert_eq!(j.outputs, vec![job.spec.dir.path().to_path_buf()]);
        // Residual arms read their cell's tuned base: they wait for its tuning.
        assert_eq!(j.after, vec![job.cell]);
        assert_eq!(j.inputs, vec![p.cells[job.cell].base_file.clone()]);
    }
    let report = &list[list.len() - 1];
    assert_eq!(report.kind, JobKind::Report);
    assert_eq!(report.after, (0..list.len() - 1).collect::<Vec<_>>());
    let cp = jobs::critical_path_s(&list);
    let tune_max = list[..c].iter().map(|j| j.expected_s).fold(0.0, f64::max);
    let train_max = list[c..list.len() - 1]
        .iter()
        .map(|j| j.expected_s)
        .fold(0.0, f64::max);
    assert!((cp - (tune_max + train_max + report.expected_s)).abs() < 1e-9);
    assert!(jobs::wall_estimate_s(&list, 1, 1) >= jobs::wall_estimate_s(&list, 4, 2));
    let tsv = jobs::tsv(&p, &list);
    assert_eq!(tsv.lines().count(), list.len() + 1);
    assert!(jobs::json(&p, &list).starts_with("[\n  {\"index\": 0, \"kind\": \"tune\""));
    let _ = std::fs::remove_dir_all(&p.out);
}

#[test]
fn the_report_refuses_naming_every_missing_tuning_and_run() {
    let p = quick("refuse");
    fake_tuning(&p, 0);
    let err = execute::report(&p).expect_err("nothing trained");
    let Some(Error::MissingRuns { missing, .. }) = err.downcast_ref::<Error>() else {
        panic!("expected MissingRuns, got {err:#}");
    };
    let mut expected = vec![jobs::tuning_record(&p, 1)];
    expected.extend(p.jobs.iter().map(|j| j.spec.dir.path().to_path_buf()));
    assert_eq!(missing, &expected);
    assert!(err.to_string().contains(&p.jobs[0].spec.name));
    assert!(!p.out.join("verdict.csv").exists());
    let _ = std::fs::remove_dir_all(&p.out);
}

#[test]
fn a_job_refuses_an_index_beyond_the_list_and_a_training_before_its_tuning() {
    let p = quick("refuse-job");
    let n = jobs::list(&p).len();
    let err = execute::run_job(&p, n).expect_err("no such job");
    assert!(matches!(
        err.downcast_ref::<Error>(),
        Some(Error::NoSuchJob { index, count, .. }) if *index == n && *count == n
    ));
    let first_training = p.cells.len();
    let err = execute::run_job(&p, first_training).expect_err("tuning missing");
    assert!(matches!(
        err.downcast_ref::<Error>(),
        Some(Error::JobInput { after: 0, .. })
    ));
    assert!(!p.jobs[0].spec.dir.path().exists(), "nothing was trained");
    let _ = std::fs::remove_dir_all(&p.out);
}

#[test]
fn the_scripts_hold_the_unfinished_jobs_as_requeueable_arrays_and_a_dependent_report() {
    let p = quick("scripts");
    let opts = slurm::Options {
        study: "straight-line".into(),
        binary: PathBuf::from("/opt/bin/helmsman"),
        partition: Some("gpu".into()),
        account: Some("lab".into()),
        throttle: Some(3),
        time: None,
    };
    let list = jobs::list(&p);
    let c = p.cells.len();
    let last = list.len() - 1;
    let b = slurm::batches(&p, &list, &opts);
    assert_eq!(b.len(), 3);
    let (tune, train, report) = (&b[0].script, &b[1].script, &b[2].script);
    assert!(tune.contains(&format!("#SBATCH --array=0-{}%3\n", c - 1)));
    assert!(train.contains(&format!("#SBATCH --array={c}-{}%3\n", last - 1)));
    for s in [tune, train, report] {
        for line in [
            "#SBATCH --requeue\n",
            "#SBATCH --open-mode=append\n",
            "#SBATCH --partition=gpu\n",
            "#SBATCH --account=lab\n",
            "HELMSMAN=\"${HELMSMAN:-/opt/bin/helmsman}\"\n",
        ] {
            assert!(s.contains(line), "{line} missing from\n{s}");
        }
    }
    assert!(!tune.contains("kill-on-invalid-dep"));
    assert!(train.contains("#SBATCH --kill-on-invalid-dep=yes\n") && b[0].after.is_empty());
    assert_eq!(b[1].after, ["tune"]);
    assert_eq!(b[2].after, ["tune", "train"]);
    let args = slurm::sbatch_args(std::path::Path::new("report.sbatch"), &["7", "8"]);
    assert_eq!(
        args,
        ["--parsable", "--dependency=afterok:7:8", "report.sbatch"]
    );
    assert!(train.contains("study run-job straight-line \"$SLURM_ARRAY_TASK_ID\" --quick --out"));
    assert!(report.contains(&format!("study run-job straight-line {last} --quick --out")));

    // Finished jobs drop out: the tunings done and one run done leave the other runs
    // (no longer waiting for anything) and the report.
    for ci in 0..c {
        fake_tuning(&p, ci);
    }
    let done = &p.jobs[1].spec;
    std::fs::create_dir_all(done.dir.path()).expect("run folder");
    done.dir.mark_done(done.episodes).expect("marker");
    let b = slurm::batches(&p, &jobs::list(&p), &opts);
    let stages: Vec<&str> = b.iter().map(|x| x.stage).collect();
    assert_eq!(stages, ["train", "report"]);
    let mut left: Vec<usize> = (c..last).collect();
    left.retain(|&i| i != c + 1);
    assert_eq!(b[0].indices, left);
    assert!(b[0].after.is_empty());
    assert_eq!(b[1].after, ["train"]);
    assert!(
        b[0].script
            .contains(&format!("#SBATCH --array={}%3\n", jobs::ranges(&left)))
    );
    let _ = std::fs::remove_dir_all(&p.out);
}

#[test]
fn ranges_and_time_limits_are_written_as_slurm_reads_them() {
    assert_eq!(jobs::ranges(&[]), "");
    assert_eq!(jobs::ranges(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
    assert_eq!(slurm::time_limit(0.0), "00:10:00");
    assert_eq!(slurm::time_limit(3600.0), "04:10:00");
}
