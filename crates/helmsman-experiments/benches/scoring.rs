//! The suite's scoring of one controller on a cell's report starts, in lockstep
//! (`run_on_lanes` with `LANES` sub-environments, what the study runs) against one
//! episode after the other (`lanes = 1`), for the Mariner and the Container cells of the
//! straight-line study (its 100 report starts, the report time limit, the thesis's fixed
//! LOS tuning).
//!
//! No criterion here: a repetition scores the whole set both ways, one after the other
//! in this process, and the bench prints, per model, the median seconds of each over the
//! repetitions and their ratio, after checking that both ways score every episode with
//! the same bits:
//! `scoring model=<m> starts=<n> steps=<s> alone_s=<x> lockstep_s=<y> ratio=<x/y>`
//! (`cargo xtask bench scoring`; `REPS=<k>` sets the repetitions, default 3, and
//! `LANES=<n>` the lockstep width, default `LANES`).

use std::path::Path;
use std::time::Instant;

use helmsman_env::VesselKind;
use helmsman_experiments::evaluation::suite::RunScore;
use helmsman_experiments::study::plan::{self, Plan, PlanOptions, RowKind};
use helmsman_experiments::study::score::{
    Controller, LANES, cell_episodes, classical, run_on_lanes,
};
use helmsman_experiments::study::{file, shipped};
use helmsman_experiments::workspace::resolve;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    let r = file::load(&resolve(&shipped("straight-line")))?;
    let plan = plan::plan(&r, &PlanOptions::default())?;
    let fixed = plan
        .rows
        .iter()
        .find_map(|r| match &r.kind {
            RowKind::Fixed(cfg) => Some(cfg.clone()),
            _ => None,
        })
        .ok_or("the study has no fixed baseline")?;
    for vessel in [VesselKind::Mariner, VesselKind::Container] {
        let Some(cell) = plan.cells.iter().find(|c| c.vessel == vessel) else {
            continue;
        };
        let eps = cell_episodes(&plan, cell)?;
        let ap = classical(
            cell,
            &Plan::fixed_tuning(&fixed, cell),
            Path::new("(bench)"),
        )?;
        let c = Controller::Classical(ap);
        let groups = [(&cell.path, eps.report.as_slice())];
        let limit = plan.episodes.report_time_limit;
        let mut steps = 0;
        let keep = |r: helmsman_env::EvalResult| (r.metrics.steps, RunScore::from(&r.metrics));
        let (mut alone_s, mut lockstep_s) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            let t = Instant::now();
            let alone = run_on_lanes(&plan, cell, &c, limit, &groups, 1, keep)?;
            alone_s.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let lanes = std::env::var("LANES")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(LANES);
            let lockstep = run_on_lanes(&plan, cell, &c, limit, &groups, lanes, keep)?;
            lockstep_s.push(t.elapsed().as_secs_f64());
            let bits = |v: &[Vec<(usize, RunScore)>]| format!("{v:?}");
            if bits(&alone) != bits(&lockstep) {
                return Err(format!("{}: the lockstep scores differ", vessel.name()).into());
            }
            steps = alone[0].iter().map(|(s, _)| s).sum::<usize>();
        }
        let (a, l) = (median(alone_s), median(lockstep_s));
        println!(
            "scoring model={} starts={} steps={steps} alone_s={a:.3} lockstep_s={l:.3} ratio={:.2}",
            vessel.name(),
            eps.report.len(),
            a / l
        );
    }
    Ok(())
}
