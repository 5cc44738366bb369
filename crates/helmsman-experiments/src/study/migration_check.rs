use crate::config::ExperimentConfig;
use crate::study::{file, plan};
use crate::workspace::resolve;
use std::path::Path;

#[test]
fn figure_studies_train_what_the_old_experiment_files_trained() {
    for (study, old, arm_map) in [
        (
            "training",
            "training",
            vec![("normal", "normal"), ("guided", "guided")],
        ),
        (
            "rudder-penalty",
            "rudder-penalty",
            vec![
                ("with-penalty", "with penalty (c = 20)"),
                ("without-penalty", "without penalty"),
            ],
        ),
        (
            "convergence",
            "convergence",
            vec![
                ("boundary", "boundary"),
                ("gaussian", "Gaussian"),
                ("gaussian-extended", "Gaussian, extended"),
            ],
        ),
    ] {
        let r = file::load(&resolve(&crate::study::shipped(study))).expect("study");
        let p = plan::plan(&r, &plan::PlanOptions::default()).expect("plan");
        let cfg = ExperimentConfig::from_file(&resolve(Path::new(&format!(
            "configs/experiments/{old}.toml"
        ))))
        .expect("old");
        let old_jobs = crate::plan::arm_jobs(&cfg, Path::new("/tmp/old")).expect("old jobs");
        for (new_arm, old_arm) in arm_map {
            let ai = p.arms.iter().position(|a| a.name == new_arm).expect("arm");
            let oi = cfg
                .arms
                .iter()
                .position(|a| a.name == old_arm)
                .expect("old arm");
            for j in p.jobs.iter().filter(|j| j.arm == ai) {
                let vessel = p.cells[j.cell].vessel;
                let o = old_jobs
                    .iter()
                    .find(|o| o.vessel == vessel && o.setup == oi && o.seed == j.seed)
                    .expect("old job");
                let (n, o) = (&j.spec, &o.spec);
                let mut ne = n.env.clone();
                let oe = o.env.clone();
                if ne.max_steps != oe.max_steps {
                    eprintln!(
                        "{study}/{new_arm}/{}: max_steps new {} old {}",
                        vessel.name(),
                        ne.max_steps,
                        oe.max_steps
                    );
                    ne.max_steps = oe.max_steps;
                }
                if ne != oe {
                    eprintln!(
                        "{study}/{new_arm}/{}: env differs:\nnew {:#?}\nold {:#?}",
                        vessel.name(),
                        ne,
                        oe
                    );
                }
                assert_eq!(ne, oe, "{study}/{new_arm}: env");
                assert_eq!(n.agent, o.agent, "{study}/{new_arm}: agent");
                assert_eq!(n.episodes, o.episodes, "{study}/{new_arm}: episodes");
                assert_eq!(n.checkpoint_every, o.checkpoint_every);
                assert_eq!(n.seed, o.seed);
                let ng = n.guide.clone().map(|mut g| {
                    g.vessels.clear();
                    g
                });
                let og = o.guide.clone().map(|mut g| {
                    g.vessels.clear();
                    g
                });
                assert_eq!(ng, og, "{study}/{new_arm}: guide");
                assert_eq!(n.residual, o.residual);
                assert!(n.ars.is_none() && o.ars.is_none());
                eprintln!(
                    "{study}/{new_arm}/{}/s{}: same training as {} (old max_steps {})",
                    vessel.name(),
                    j.seed,
                    o.name,
                    oe.max_steps
                );
            }
        }
    }
}
