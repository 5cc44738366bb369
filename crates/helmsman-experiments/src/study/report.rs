//! The study's files, from the plan, the grid and the verdicts only: `study.resolved.toml`
//! (with its digest), `runs.csv` (every run on every set), `verdict.csv`, `verdict.md`.
//! Each file is written through a temporary file and a rename.
//!
//! A figure study adds its figures ([`super::figures`]: `figures.md`, `plots/*.svg`,
//! `training.csv`). The files belong together, and they share the results folder with the study's runs
//! and tunings, so they cannot be swapped in as one folder. Instead the set has a
//! manifest, [`MANIFEST`] (`report.manifest`), that names each file with the digest of
//! its text: it is removed before the first file is written and written after the last,
//! and [`verify`] (the report job's "done" test, the shipped results' test) requires
//! it. A kill while the report is written leaves no manifest, so an old file beside a
//! new one is never taken for a report.

use std::fmt::Write as _;
use std::path::Path;

use super::evaluate::Grid;
use super::held_out::HeldOutCell;
use super::plan::{Cell, Plan, Row, RowKind};
use super::score::Set;
use super::verdict::{CellVerdict, report_mean, selection_mean, sentence};
use crate::error::{Result, write_err};
use crate::evaluation::suite::RunScore;

/// The columns of `verdict.csv`.
pub const VERDICT_COLUMNS: &str = "study,digest,cell,chosen_arm,best_baseline,diff_mean,\
diff_ci95_low,diff_ci95_high,p_improve,mean_abs_ye_m_learned,mean_abs_ye_m_baseline,verdict,\
learned_mean,baseline_mean,gain,rudder_travel_ratio,hard_over_ratio,seeds,report_starts,\
thesis_start_learned,thesis_start_baseline";

/// The manifest of a study's report (see the module documentation).
pub const MANIFEST: &str = "report.manifest";

/// The report files, in the order they are written.
pub const REPORT_FILES: [&str; 4] = [
    "study.resolved.toml",
    "runs.csv",
    "verdict.csv",
    "verdict.md",
];

/// `study.resolved.toml`: the digest line, then the resolved study.
#[must_use]
pub fn resolved_file(plan: &Plan) -> String {
    format!(
        "# The resolved study {} (every default written out); its digest names it.\n\
         digest = \"fnv1a64:{}\"\n{}",
        plan.file.display(),
        plan.digest,
        plan.resolved
    )
}

/// `runs.csv`: one line per run of every row, seed and set; then the held-out runs
/// (set `held-out`, episode `k · starts + j` for start `j` of held-out path `k`).
#[must_use]
pub fn runs_csv(plan: &Plan, grid: &Grid, held: &[Option<HeldOutCell>]) -> String {
    let mut s = String::from(
        "cell,row,kind,seed,set,episode,reward,mean_abs_ye_m,rudder_travel_rad,hard_over_fraction,final_abs_ye_m\n",
    );
    for (cell, res) in plan.cells.iter().zip(&grid.cells) {
        for (row, seeds) in plan.rows.iter().zip(&res.rows) {
            for sr in seeds {
                let seed = sr.seed.map(|s| s.to_string()).unwrap_or_default();
                let sets = [
                    (Set::Selection, sr.selection.as_slice()),
                    (Set::Report, sr.report.as_slice()),
                    (Set::ThesisStart, std::slice::from_ref(&sr.thesis)),
                ];
                for (set, list) in sets {
                    run_lines(&mut s, cell, row, &seed, set.name(), list);
                }
            }
        }
    }
    for (cell, h) in plan.cells.iter().zip(held) {
        let Some(h) = h else { continue };
        run_lines(
            &mut s,
            cell,
            &plan.rows[h.baseline_row],
            "",
            HELD_OUT,
            &h.baseline,
        );
        for (seed, runs) in &h.learned {
            let row = &plan.rows[h.learned_row];
            run_lines(&mut s, cell, row, &seed.to_string(), HELD_OUT, runs);
        }
    }
    s
}

/// The set name of the held-out runs in `runs.csv`.
pub const HELD_OUT: &str = "held-out";

/// The `runs.csv` lines of one row's runs on one set.
fn run_lines(s: &mut String, cell: &Cell, row: &Row, seed: &str, set: &str, runs: &[RunScore]) {
    let kind = match row.kind {
        RowKind::Fixed(_) => "fixed",
        RowKind::Tuned(_) => "tuned",
        RowKind::Learned(_) => "learned",
    };
    for (k, r) in runs.iter().enumerate() {
        let _ = writeln!(
            s,
            "{},{},{kind},{seed},{set},{k},{:?},{:?},{:?},{:?},{:?}",
            cell.slug,
            csv_field(&row.name),
            r.reward,
            r.mean_abs_ye,
            r.rudder_travel,
            r.hard_over_fraction,
            r.final_abs_ye
        );
    }
}

/// A CSV field, quoted when it holds a comma or a quote.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// `verdict.csv`.
#[must_use]
pub fn verdict_csv(plan: &Plan, v: &[CellVerdict]) -> String {
    let mut s = format!("{VERDICT_COLUMNS}\n");
    for c in v {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.3},{:.3},{:.3},{:.4},{:.2},{:.2},{},{:.3},{:.3},{:.5},{:.4},{:.4},{},{},{:.3},{:.3}",
            plan.name,
            plan.digest,
            csv_field(&c.cell),
            csv_field(&c.chosen_arm),
            csv_field(&c.best_baseline),
            c.diff.mean,
            c.diff.low,
            c.diff.high,
            c.p_improve,
            c.mean_abs_ye_m.0,
            c.mean_abs_ye_m.1,
            c.verdict,
            c.learned_mean,
            c.baseline_mean,
            c.gain,
            c.rudder_travel_ratio,
            c.hard_over_ratio,
            c.seeds,
            c.starts,
            c.thesis_start.0,
            c.thesis_start.1,
        );
    }
    s
}

/// The verdict table in Markdown (also printed at the end of a run).
#[must_use]
pub fn verdict_table(v: &[CellVerdict]) -> String {
    let mut s = String::from(
        "| cell | chosen arm | best baseline | learned | baseline | difference [95 % CI] | gain | P(improve) | mean \\|y_e\\| m (learned / baseline) | rudder travel ratio | verdict |\n\
         |---|---|---|---:|---:|---|---:|---:|---|---:|---|\n",
    );
    for c in v {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.1} | {:+.1} [{:+.1}, {:+.1}] | {:+.1} % | {:.2} | {:.1} / {:.1} | {:.2} | **{}** |",
            c.cell,
            c.chosen_arm,
            c.best_baseline,
            c.learned_mean,
            c.baseline_mean,
            c.diff.mean,
            c.diff.low,
            c.diff.high,
            c.gain * 100.0,
            c.p_improve,
            c.mean_abs_ye_m.0,
            c.mean_abs_ye_m.1,
            c.rudder_travel_ratio,
            c.verdict
        );
    }
    s
}

/// Every row's selection and report means per cell, and the effort of each.
fn rows_table(plan: &Plan, grid: &Grid) -> String {
    let mut s = String::from("| row | effort (fitting episodes per cell) |");
    for c in &plan.cells {
        let _ = write!(s, " {} (selection / report) |", c.title);
    }
    s.push_str("\n|---|---:|");
    s.push_str(&"---|".repeat(plan.cells.len()));
    s.push('\n');
    for (ri, row) in plan.rows.iter().enumerate() {
        let effort = match row.kind {
            RowKind::Fixed(_) => "0".to_owned(),
            RowKind::Tuned(_) => grid
                .cells
                .first()
                .and_then(|c| {
                    let law = crate::tuning::law_title(match row.kind {
                        RowKind::Tuned(k) => k,
                        _ => return None,
                    });
                    c.tuning
                        .laws
                        .iter()
                        .find(|l| l.law.eq_ignore_ascii_case(law))
                        .map(|l| l.episodes.to_string())
                })
                .unwrap_or_default(),
            RowKind::Learned(a) => {
                let arm = &plan.arms[a];
                format!("{} × {} seeds", arm.episodes_per_run, arm.seeds.len())
            }
        };
        let _ = write!(s, "| {} | {effort} |", row.name);
        for res in &grid.cells {
            let seeds = &res.rows[ri];
            if seeds.is_empty() {
                s.push_str(" – |");
            } else {
                let _ = write!(
                    s,
                    " {:.1} / {:.1} |",
                    selection_mean(seeds),
                    report_mean(seeds)
                );
            }
        }
        s.push('\n');
    }
    s
}

/// `verdict.md`.
#[must_use]
pub fn verdict_md(
    plan: &Plan,
    grid: &Grid,
    v: &[CellVerdict],
    held: &[Option<HeldOutCell>],
) -> String {
    let sets = plan.sets;
    let mut md = format!(
        "# {name}: {question}\n\n{sentence}\n\n{table}\n\
         Study `{file}`, digest `{digest}`{quick}. Report starts: seeds {rs} + k, k < {rn}, drawn \
         from the digest; selection episodes: seeds {ss} + k, k < {sn}, from each cell's \
         fitting distribution. The arm of a cell is the one with the best selection mean \
         over all its seeds; the baseline is the one with the best report mean. Scores \
         are the cumulative Gaussian reward (σ = 10 m) of a benchmark run.\n\n\
         ## Every row (mean cumulative Gaussian reward)\n\n{rows}\n\
         Tuned rows were searched per cell on the selection episodes (effort: selection \
         episodes run by the search, in the first cell); learned rows' effort is their \
         training episodes per run.\n\n\
         ## The thesis's single start (reported, never used to choose)\n\n{thesis}",
        name = plan.name,
        question = plan.question,
        sentence = sentence(plan, v),
        table = verdict_table(v),
        file = plan.file.display(),
        digest = plan.digest,
        quick = if plan.quick { " (--quick)" } else { "" },
        rs = sets.report_seed,
        rn = sets.report,
        ss = sets.selection_seed,
        sn = sets.selection,
        rows = rows_table(plan, grid),
        thesis = thesis_table(v),
    );
    if held.iter().any(Option::is_some) {
        md.push_str(&held_out_md(plan, held));
    }
    md
}

/// The held-out section of `verdict.md`.
fn held_out_md(plan: &Plan, held: &[Option<HeldOutCell>]) -> String {
    let h0 = plan.cells.iter().find(|c| !c.held_out.is_empty());
    let paths = h0.map_or(0, |c| c.held_out.len());
    let mut s = format!(
        "\n## Held-out paths (generalisation, reported beside the verdict, never used for it)\n\n\
         Each cell's chosen arm (every seed) and best baseline on {paths} paths of the \
         benchmark path's family that nothing was fitted, tuned or selected on (each \
         waypoint but the first moved by up to ±{off} m, north and east, from seeds \
         {seed} + k), {starts} starts each (seeds {seed} + (k + 1)·65536 + j), in the \
         cell's current: the same paired comparison as the verdict's.\n\n\
         | cell | chosen arm | best baseline | learned | baseline | difference [95 % CI] | gain | P(improve) | mean \\|y_e\\| m (learned / baseline) |\n\
         |---|---|---|---:|---:|---|---:|---:|---|\n",
        off = plan.held_out_offset,
        seed = super::plan::HELD_OUT_SEED,
        starts = plan.sets.held_out,
    );
    for (cell, h) in plan.cells.iter().zip(held) {
        let (Some(h), Some(m)) = (h, h.as_ref().and_then(|h| h.summary)) else {
            continue;
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.1} | {:+.1} [{:+.1}, {:+.1}] | {:+.1} % | {:.2} | {:.1} / {:.1} |",
            cell.title,
            plan.rows[h.learned_row].name,
            plan.rows[h.baseline_row].name,
            m.learned_mean,
            m.baseline_mean,
            m.diff.mean,
            m.diff.low,
            m.diff.high,
            100.0 * m.gain,
            m.p_improve,
            m.mean_abs_ye_m.0,
            m.mean_abs_ye_m.1
        );
    }
    s
}

/// The columns of `held-out.csv`.
pub const HELD_OUT_COLUMNS: &str = "study,digest,cell,chosen_arm,best_baseline,paths,starts,\
diff_mean,diff_ci95_low,diff_ci95_high,p_improve,learned_mean,baseline_mean,gain,\
mean_abs_ye_m_learned,mean_abs_ye_m_baseline";

/// `held-out.csv`: one row per cell with held-out runs.
#[must_use]
pub fn held_out_csv(plan: &Plan, held: &[Option<HeldOutCell>]) -> String {
    let mut s = format!("{HELD_OUT_COLUMNS}\n");
    for (cell, h) in plan.cells.iter().zip(held) {
        let (Some(h), Some(m)) = (h, h.as_ref().and_then(|h| h.summary)) else {
            continue;
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.4},{:.3},{:.3},{:.5},{:.2},{:.2}",
            plan.name,
            plan.digest,
            cell.title,
            csv_field(&plan.rows[h.learned_row].name),
            csv_field(&plan.rows[h.baseline_row].name),
            cell.held_out.len(),
            plan.sets.held_out,
            m.diff.mean,
            m.diff.low,
            m.diff.high,
            m.p_improve,
            m.learned_mean,
            m.baseline_mean,
            m.gain,
            m.mean_abs_ye_m.0,
            m.mean_abs_ye_m.1
        );
    }
    s
}

/// The thesis's start per cell: the chosen arm (mean over seeds) against the baseline.
fn thesis_table(v: &[CellVerdict]) -> String {
    let mut s = String::from("| cell | chosen arm | best baseline |\n|---|---:|---:|\n");
    for c in v {
        let _ = writeln!(
            s,
            "| {} | {:.1} | {:.1} |",
            c.cell, c.thesis_start.0, c.thesis_start.1
        );
    }
    s
}

/// Writes every file of the report into the plan's results folder: the four of
/// [`REPORT_FILES`], then the study's figures ([`super::figures`]), then the manifest
/// naming them all.
///
/// # Errors
/// A figure that cannot be drawn, or an unwritable file.
pub fn write(
    plan: &Plan,
    grid: &Grid,
    v: &[CellVerdict],
    held: &[Option<HeldOutCell>],
) -> Result<()> {
    let out = &plan.out;
    let manifest = out.join(MANIFEST);
    match std::fs::remove_file(&manifest) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(write_err(&manifest)(e));
        }
        _ => {}
    }
    let texts = [
        resolved_file(plan),
        runs_csv(plan, grid, held),
        verdict_csv(plan, v),
        verdict_md(plan, grid, v, held),
    ];
    let mut files: Vec<(String, String)> = REPORT_FILES
        .iter()
        .map(|n| (*n).to_owned())
        .zip(texts)
        .collect();
    if held.iter().any(Option::is_some) {
        files.push(("held-out.csv".into(), held_out_csv(plan, held)));
    }
    files.extend(super::figures::files(plan, grid, v)?);
    for (name, text) in &files {
        crate::report::write_text(&out.join(name), text)?;
    }
    crate::report::write_text(&manifest, &manifest_text(plan, &files))
}

/// The manifest of the report files' texts, in the order they are written.
fn manifest_text(plan: &Plan, files: &[(String, String)]) -> String {
    let mut s = format!(
        "# The report files of study {} that belong together, each with the digest of its\n\
         # text; written after them (see `helmsman_experiments::study::report`).\n\
         study_digest = \"fnv1a64:{}\"\n\n[files]\n",
        plan.name, plan.digest
    );
    for (name, text) in files {
        let _ = writeln!(s, "\"{name}\" = \"fnv1a64:{}\"", super::file::digest(text));
    }
    s
}

/// Checks that `dir` holds a whole report: its manifest, and each report file with the
/// text the manifest names. Returns the digest of the study it reports.
///
/// # Errors
/// [`crate::Error::Report`] naming the folder and what is missing or differs.
pub fn verify(dir: &Path) -> Result<String> {
    let bad = |reason: String| crate::Error::Report {
        dir: dir.to_path_buf(),
        reason,
    };
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad(format!(
            "no readable {MANIFEST} ({e}): the report was not written, or a kill interrupted it"
        ))
    })?;
    let m: toml::Table = toml::from_str(&text).map_err(|e| bad(format!("{MANIFEST}: {e}")))?;
    let field =
        |t: &toml::Table, k: &str| t.get(k).and_then(toml::Value::as_str).map(str::to_owned);
    let study = field(&m, "study_digest")
        .and_then(|d| d.strip_prefix("fnv1a64:").map(str::to_owned))
        .ok_or_else(|| bad(format!("{MANIFEST} names no study_digest")))?;
    let files = m
        .get("files")
        .and_then(toml::Value::as_table)
        .ok_or_else(|| bad(format!("{MANIFEST} has no [files] table")))?;
    for name in REPORT_FILES {
        if !files.contains_key(name) {
            return Err(bad(format!("{MANIFEST} does not name {name}")));
        }
    }
    for (name, want) in files {
        let want = want
            .as_str()
            .ok_or_else(|| bad(format!("{MANIFEST}: {name} names no digest")))?;
        if name
            .split('/')
            .any(|p| p.is_empty() || p == "." || p == "..")
        {
            return Err(bad(format!(
                "{MANIFEST} names {name:?}, not a file inside the report folder"
            )));
        }
        let got = std::fs::read_to_string(dir.join(name))
            .map(|t| format!("fnv1a64:{}", super::file::digest(&t)))
            .map_err(|e| bad(format!("{name}: {e}")))?;
        if got != want {
            return Err(bad(format!(
                "{name} is not the file {MANIFEST} names ({got}, named {want}): a mixed or edited report"
            )));
        }
    }
    Ok(study)
}
