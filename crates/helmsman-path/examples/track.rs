//! A point moving south-west past the thesis's Table 3 spline (scaled by 2, the tanker's
//! path), tracked by the warm-started closest-point projection: prints the path parameter
//! ω, the cross-track error y_e (positive to starboard of the path), its rate and the path
//! angle γ_p every 200 s.
//!
//! ```text
//! cargo run -p helmsman-path --example track
//! ```

use helmsman_path::{PathTracker, ProjectionOptions, SplinePath, Tracker};

fn main() -> Result<(), helmsman_path::PathError> {
    let path = SplinePath::thesis_table3(2.0)?;
    let mut tracker = PathTracker::projection(path, ProjectionOptions::default())?;
    // 5 m/s towards south-west (x north, y east), starting 500 m south of the origin.
    let velocity = [-3.0, -4.0];
    println!("   t (s)    north (m)    east (m)        ω      y_e (m)  ẏ_e (m/s)  γ_p (deg)");
    for k in 0..=10 {
        let t = 200.0 * f64::from(k);
        let p = [-500.0 + velocity[0] * t, velocity[1] * t];
        let frame = tracker.update(p, velocity)?;
        println!(
            "{t:>8.0} {:>12.1} {:>11.1} {:>8.1} {:>12.1} {:>10.2} {:>10.1}",
            p[0],
            p[1],
            frame.omega,
            frame.eps[1],
            frame.eps_dot[1],
            frame.gamma_p.to_degrees()
        );
    }
    Ok(())
}
