//! Standard maneuvers: classic figures of each vessel as regression values, the
//! zig-zag switching logic, sampling and CSV output.

use helmsman_vessel::maneuver::{ManeuverOptions, rudder_step, turning_circle, zigzag};
use helmsman_vessel::{Container, Current, Integrator, Mariner, Tanker, VesselModel};

fn opts(duration: f64) -> ManeuverOptions {
    ManeuverOptions {
        duration,
        ..ManeuverOptions::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Regression values (RK4, dt = 0.1 s, from the cruise state, still water). Distances
/// in m, overshoots in degrees, switch times in s. Tolerance 1e-6 relative.
struct Figures {
    tc_rudder_deg: f64,
    tc_duration: f64,
    advance: f64,
    transfer: f64,
    tactical: f64,
    zz_deg: f64,
    zz_duration: f64,
    switches: &'static [f64],
    overshoots_deg: &'static [f64],
}

fn check_figures(m: &dyn VesselModel, f: &Figures) {
    let tc = turning_circle(m, f.tc_rudder_deg.to_radians(), &opts(f.tc_duration)).unwrap();
    let name = m.name();
    assert!(
        rel(tc.advance.unwrap(), f.advance) < 1e-6,
        "{name} advance {:?}",
        tc.advance
    );
    assert!(
        rel(tc.transfer.unwrap(), f.transfer) < 1e-6,
        "{name} transfer {:?}",
        tc.transfer
    );
    assert!(
        rel(tc.tactical_diameter.unwrap(), f.tactical) < 1e-6,
        "{name} tactical {:?}",
        tc.tactical_diameter
    );
    let z = zigzag(
        m,
        f.zz_deg.to_radians(),
        f.zz_deg.to_radians(),
        &opts(f.zz_duration),
    )
    .unwrap();
    assert_eq!(
        z.switch_times.len(),
        f.switches.len(),
        "{name} {:?}",
        z.switch_times
    );
    for (a, b) in z.switch_times.iter().zip(f.switches) {
        assert!((a - b).abs() < 1e-6, "{name} switch {a} vs {b}");
    }
    assert_eq!(z.overshoots.len(), f.overshoots_deg.len(), "{name}");
    for (a, b) in z.overshoots.iter().zip(f.overshoots_deg) {
        assert!(
            rel(a.to_degrees(), *b) < 1e-6,
            "{name} overshoot {} vs {b}",
            a.to_degrees()
        );
    }
}

#[test]
fn mariner_classic_figures() {
    // 35° turning circle: tactical diameter 1029 m = 6.4 L; 20/20 zig-zag: first
    // overshoot 7.8°.
    check_figures(
        &Mariner::new(),
        &Figures {
            tc_rudder_deg: 35.0,
            tc_duration: 400.0,
            advance: 570.179_279_790_533_3,
            transfer: 420.230_727_938_916,
            tactical: 1_029.215_787_714_035,
            zz_deg: 20.0,
            zz_duration: 300.0,
            switches: &[34.2, 135.8, 237.9],
            overshoots_deg: &[
                7.784_649_358_576_893,
                6.356_492_297_517_486_5,
                7.236_682_568_902_761,
            ],
        },
    );
}

#[test]
fn tanker_classic_figures() {
    // 10° (its limit) turning circle to port: tactical diameter 1636 m = 5.4 L; 10/10
    // zig-zag: overshoots 7.6° then 12.7° (the tanker is hard to check).
    check_figures(
        &Tanker::new(),
        &Figures {
            tc_rudder_deg: 10.0,
            tc_duration: 1200.0,
            advance: 1_652.538_269_801_269_5,
            transfer: 815.516_961_605_493_1,
            tactical: 1_635.628_962_508_842_3,
            zz_deg: 10.0,
            zz_duration: 600.0,
            switches: &[71.4, 287.1, 528.5],
            overshoots_deg: &[7.610_613_266_968_065, 12.735_666_170_551_083],
        },
    );
}

#[test]
fn container_classic_figures() {
    // 10° (its limit) turning circle: tactical diameter 1435 m = 8.2 L; 10/10 zig-zag:
    // first overshoot 3.8°.
    check_figures(
        &Container::new(),
        &Figures {
            tc_rudder_deg: 10.0,
            tc_duration: 600.0,
            advance: 983.111_966_916_297_5,
            transfer: 653.205_647_146_346_3,
            tactical: 1_434.763_675_583_083_3,
            zz_deg: 10.0,
            zz_duration: 250.0,
            switches: &[33.1, 113.0, 200.9],
            overshoots_deg: &[
                3.775_630_653_244_013,
                5.073_298_066_253_693_5,
                5.030_907_676_762_171,
            ],
        },
    );
}

#[test]
fn zigzag_switches_when_the_heading_deviation_reaches_the_switching_angle() {
    // The tanker turns to port on a positive command: its deviation is measured to port.
    let t = Tanker::new();
    let h = 10f64.to_radians();
    let o = ManeuverOptions {
        sample: 0.1,
        ..opts(600.0)
    };
    let z = zigzag(&t, h, h, &o).unwrap();
    assert_eq!(z.turn_sign, -1.0);
    let recs = &z.trajectory.records;
    for (k, ts) in z.switch_times.iter().enumerate() {
        let i = (ts / 0.1).round() as usize;
        let psi = recs[i].x[5];
        let e = -psi; // deviation towards port
        // Reached at this step, not at the previous one.
        let prev = -recs[i - 1].x[5];
        if k % 2 == 0 {
            assert!(e >= h && prev < h, "switch {k}: {e} {prev}");
            assert!(recs[i].rudder_command < 0.0 && recs[i - 1].rudder_command > 0.0);
        } else {
            assert!(e <= -h && prev > -h, "switch {k}: {e} {prev}");
            assert!(recs[i].rudder_command > 0.0);
        }
    }
}

#[test]
fn container_zigzag_is_mirror_symmetric() {
    // The container ship has no propeller side force: a negative first command mirrors
    // the maneuver exactly.
    let c = Container::new();
    let h = 10f64.to_radians();
    let a = zigzag(&c, h, h, &opts(250.0)).unwrap();
    let b = zigzag(&c, -h, h, &opts(250.0)).unwrap();
    assert_eq!(a.switch_times, b.switch_times);
    for (x, y) in a.overshoots.iter().zip(&b.overshoots) {
        assert!((x - y).abs() < 1e-12);
    }
    let (ra, rb) = (&a.trajectory.records, &b.trajectory.records);
    assert!((ra[200].x[4] + rb[200].x[4]).abs() < 1e-8);
}

#[test]
fn euler_converges_to_rk4() {
    let m = Mariner::new();
    let rk = rudder_step(&m, 0.2, &opts(100.0)).unwrap();
    let eu = rudder_step(
        &m,
        0.2,
        &ManeuverOptions {
            dt: 0.01,
            integrator: Integrator::Euler,
            ..opts(100.0)
        },
    )
    .unwrap();
    let (a, b) = (rk.records.last().unwrap(), eu.records.last().unwrap());
    assert_eq!(a.t, 100.0);
    assert!((b.t - 100.0).abs() < 1e-9);
    assert!(
        (a.x[5] - b.x[5]).abs() < 2e-3 * a.x[5].abs(),
        "{} {}",
        a.x[5],
        b.x[5]
    );
    assert!((a.x[3] - b.x[3]).abs() < 0.5, "{} {}", a.x[3], b.x[3]);
}

#[test]
fn samples_and_csv() {
    let t = Tanker::new();
    let o = ManeuverOptions {
        sample: 2.5,
        current: Current::from_degrees(0.5, 45.0),
        ..opts(20.0)
    };
    let tr = rudder_step(&t, 0.1, &o).unwrap();
    assert_eq!(tr.records.len(), 9); // t = 0, 2.5, …, 20
    assert_eq!(tr.records[0].x, t.cruise_state());
    assert_eq!(tr.records[0].t, 0.0);
    assert!((tr.records[8].t - 20.0).abs() < 1e-12);
    let mut buf = Vec::new();
    tr.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,u,v,r,x,y,psi,delta,n,U");
    assert_eq!(lines.len(), 10);
    let row1: Vec<f64> = lines[2].split(',').map(|a| a.parse().unwrap()).collect();
    assert_eq!(row1[0], 2.5);
    assert_eq!(&row1[1..9], &tr.records[1].x[..]);
    assert_eq!(row1[9], tr.records[1].speed);
    assert_eq!(
        Mariner::new().state_names().join(","),
        "u,v,r,x,y,psi,delta"
    );
    assert_eq!(
        Container::new().state_names().join(","),
        "u,v,r,x,y,psi,p,phi,delta,n"
    );
    assert_eq!(tr.column("t").unwrap()[2], 5.0);
    assert!(tr.column("nope").is_none());
    // The sample must be a whole multiple of dt.
    assert!(
        rudder_step(
            &t,
            0.1,
            &ManeuverOptions {
                sample: 0.25,
                dt: 0.1,
                ..opts(10.0)
            }
        )
        .is_err()
    );
    assert!(turning_circle(&t, 0.0, &opts(10.0)).is_err());
    assert!(zigzag(&t, 0.1, -0.1, &opts(10.0)).is_err());
}

#[test]
fn a_capsize_stops_the_maneuver_with_the_trajectory_up_to_it() {
    use helmsman_vessel::{CAPSIZE_ROLL, VesselError};
    // At 160 rpm the container ship's roll grows past 90° in a 10° turn (MSS model).
    let ship = Container::with_cruise(160.0).unwrap();
    let err = turning_circle(&ship, 10f64.to_radians(), &opts(600.0)).unwrap_err();
    let VesselError::Diverged(d) = &err else {
        panic!("{err}")
    };
    assert!(d.capsized(), "{err}");
    assert!(d.time > 0.0 && d.time < 600.0, "{err}");
    let phi = |x: &[f64]| x[7];
    let rows = &d.trajectory.records;
    let last = rows.last().unwrap();
    assert_eq!(last.t, d.time);
    assert!(phi(&last.x).abs() > CAPSIZE_ROLL && last.x.iter().all(|v| v.is_finite()));
    assert!(
        rows[..rows.len() - 1]
            .iter()
            .all(|r| phi(&r.x).abs() <= CAPSIZE_ROLL),
        "stopped at the first state past the limit"
    );
    let text = err.to_string();
    assert!(
        text.starts_with("container: the vessel state diverged at t = ")
            && text.contains("(capsized: roll φ = "),
        "{text}"
    );
    // At the nominal 80 rpm the same turn stays upright.
    assert!(turning_circle(&Container::new(), 10f64.to_radians(), &opts(600.0)).is_ok());
}

#[test]
fn steps_beyond_the_integrators_stability_are_refused() {
    let ship = Container::new();
    for (integrator, dt, ok) in [
        (Integrator::Rk4, 1.0, true),
        (Integrator::Rk4, 1000.0, false),
        (Integrator::Euler, 0.5, true),
        (Integrator::Euler, 1.0, false),
    ] {
        let o = ManeuverOptions {
            dt,
            sample: dt,
            integrator,
            ..opts(100.0)
        };
        let r = rudder_step(&ship, 0.1, &o);
        assert_eq!(r.is_ok(), ok, "{integrator} dt {dt}: {r:?}");
        if let Err(e) = r {
            assert!(e.to_string().starts_with("maneuver dt = "), "{e}");
        }
    }
}
