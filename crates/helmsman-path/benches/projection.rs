//! One warm-started projection step and one cold (global) projection on the thesis's
//! Table 3 spline path, and a waypoint-tracker step on Table 2.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use helmsman_path::{
    Path, ProjectionOptions, ProjectionTracker, SplinePath, Tracker, WaypointPath, WaypointTracker,
    project_global, project_local,
};

fn offset(path: &SplinePath, w: f64, d: f64) -> [f64; 2] {
    let pt = path.eval(w);
    let s = pt.speed();
    [
        pt.position[0] - d * pt.d1[1] / s,
        pt.position[1] + d * pt.d1[0] / s,
    ]
}

fn benches(c: &mut Criterion) {
    let path = SplinePath::thesis_table3(1.0).unwrap();
    let opts = ProjectionOptions::default();
    // a vessel 200 m to starboard of ω = 2500, and the warm start from one time step
    // earlier (≈ 5 m of path back)
    let p = offset(&path, 2500.0, 200.0);
    c.bench_function("project_local (warm, Table 3)", |b| {
        b.iter(|| project_local(&path, black_box(p), black_box(2499.0), &opts).unwrap())
    });
    c.bench_function("project_global (cold, Table 3)", |b| {
        b.iter(|| project_global(&path, black_box(p), &opts).unwrap())
    });
    let mut tracker = ProjectionTracker::new(&path, opts).unwrap();
    let mut w = 0.0;
    c.bench_function("ProjectionTracker::update (Table 3, moving)", |b| {
        b.iter(|| {
            w = if w >= 4990.0 { 10.0 } else { w + 1.0 };
            if w == 10.0 {
                tracker.set_omega(Some(w));
            }
            tracker
                .update(black_box(offset(&path, w, 150.0)), [3.0, 4.0])
                .unwrap()
        })
    });
    let wp = WaypointPath::thesis_table2();
    let mut wt = WaypointTracker::new(wp, None).unwrap();
    c.bench_function("WaypointTracker::update (Table 2)", |b| {
        b.iter(|| {
            wt.update(black_box([-1000.0, -1500.0]), [3.0, -4.0])
                .unwrap()
        })
    });
}

criterion_group!(projection, benches);
criterion_main!(projection);
