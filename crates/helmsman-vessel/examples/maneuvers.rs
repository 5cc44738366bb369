//! The standard maneuvers of the three MSS models: a 10°/10° zig-zag and a turning circle,
//! from each model's cruise state in still water (1 s samples, 0.1 s RK4 steps).
//!
//! ```text
//! cargo run -p helmsman-vessel --example maneuvers --release [-- RUDDER_DEG]
//! ```
//! `RUDDER_DEG` is the turning circle's rudder angle in degrees (default 10, within every
//! model's limit); it is clamped to each model's limit.

use helmsman_vessel::maneuver::{ManeuverOptions, turning_circle, zigzag};
use helmsman_vessel::{Container, Mariner, Tanker, VesselModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rudder_deg: f64 = match std::env::args().nth(1) {
        Some(a) => a
            .parse()
            .map_err(|e| format!("RUDDER_DEG {a:?} is not a number: {e}"))?,
        None => 10.0,
    };
    if !(rudder_deg.is_finite() && rudder_deg > 0.0) {
        return Err(format!("RUDDER_DEG = {rudder_deg} must be a finite angle > 0°").into());
    }
    let models: [Box<dyn VesselModel>; 3] = [
        Box::new(Mariner::new()),
        Box::new(Tanker::new()),
        Box::new(Container::new()),
    ];
    let opts = ManeuverOptions {
        duration: 1500.0,
        ..ManeuverOptions::default()
    };
    let m = |d: Option<f64>| d.map_or_else(|| "not reached".to_owned(), |d| format!("{d:.0} m"));
    println!(
        "model      L_pp (m)  zig-zag 1st/2nd overshoot  turning circle: rudder, advance, tactical diameter"
    );
    for model in &models {
        let ten = 10f64.to_radians();
        let zz = zigzag(model.as_ref(), ten, ten, &opts)?;
        let over = |i: usize| {
            zz.overshoots
                .get(i)
                .map_or_else(|| "-".to_owned(), |o| format!("{:.1}°", o.to_degrees()))
        };
        let rudder = rudder_deg.to_radians().min(model.rudder_limit());
        let tc = turning_circle(model.as_ref(), rudder, &opts)?;
        println!(
            "{:<10} {:>8.1}  {:>12} / {:<12} {:>5.1}°, {}, {}",
            model.name(),
            model.length(),
            over(0),
            over(1),
            rudder.to_degrees(),
            m(tc.advance),
            m(tc.tactical_diameter),
        );
    }
    Ok(())
}
