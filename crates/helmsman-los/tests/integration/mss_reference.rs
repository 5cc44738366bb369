//! ILOS and ALOS against MSS's own `GNC/ILOSpsi.m` and `GNC/ALOSpsi.m`, run in GNU
//! Octave by `tests/data/mss_reference.m` on the Table 2 waypoint path (four
//! switches, then past the last waypoint). The positions go through this workspace's
//! waypoint tracker; the laws get its path errors.

use helmsman_frames::wrap_to_pi;
use helmsman_los::{AlosGuidance, Guidance, IlosGuidance, PathErrors, YawRateFeedforward};
use helmsman_path::{PathTracker, Tracker, WaypointPath};

/// Settings of `mss_reference.m`.
const H: f64 = 0.5;
const DELTA: f64 = 500.0;
const KAPPA: f64 = 0.2;
const GAMMA: f64 = 1e-4;

struct Row {
    north: f64,
    east: f64,
    ilos_psi: f64,
    ilos_y_e: f64,
    alos_psi: f64,
    alos_y_e: f64,
    alos_beta_hat: f64,
    alos_k: usize,
}

fn rows() -> Vec<Row> {
    let text = include_str!("../data/mss_reference.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("north,east,ilos_psi_ref,ilos_y_e,alos_psi_ref,alos_y_e,alos_beta_hat,alos_k_active")
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Row {
                north: v[0],
                east: v[1],
                ilos_psi: v[2],
                ilos_y_e: v[3],
                alos_psi: v[4],
                alos_y_e: v[5],
                alos_beta_hat: v[6],
                alos_k: v[7] as usize,
            }
        })
        .collect()
}

#[test]
fn ilos_and_alos_match_mss_step_by_step() {
    let rows = rows();
    assert_eq!(rows.len(), 109);
    let path = WaypointPath::thesis_table2();
    let mut tracker = PathTracker::waypoint(path, None).unwrap();
    let ff = YawRateFeedforward::PathRate;
    let mut ilos = Guidance::from(IlosGuidance::new(DELTA, KAPPA, ff).unwrap());
    // A bound far above the estimates reached: MSS's script has no projection.
    let mut alos = Guidance::from(AlosGuidance::new(DELTA, GAMMA, 1.5, ff).unwrap());
    let mut segments = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let frame = tracker.update([row.north, row.east], [0.0, 0.0]).unwrap();
        let path = PathErrors::from(&frame);
        segments.push(frame.segment.unwrap());
        // Same leg as MSS at every sample (MSS reports the same y_e to both laws).
        assert!(
            (path.y_e - row.ilos_y_e).abs() < 1e-9,
            "row {i}: y_e {} vs {}",
            path.y_e,
            row.ilos_y_e
        );
        assert_eq!(row.ilos_y_e, row.alos_y_e);
        // MSS's estimate is reported before its update, ours is read before the step.
        assert!(
            (alos.state().crab_estimate - row.alos_beta_hat).abs() < 1e-12,
            "row {i}"
        );
        let si = ilos.step(&path, 0.0, H).unwrap();
        let sa = alos.step(&path, 0.0, H).unwrap();
        assert!(
            wrap_to_pi(si.psi_d - row.ilos_psi).abs() < 1e-12,
            "ILOS row {i}: {} vs {}",
            si.psi_d,
            row.ilos_psi
        );
        assert!(
            wrap_to_pi(sa.psi_d - row.alos_psi).abs() < 1e-12,
            "ALOS row {i}: {} vs {}",
            sa.psi_d,
            row.alos_psi
        );
        // MSS's k_active is the waypoint after this step's switching decision: it leads
        // the tracker's segment by one sample at each corner.
        let k = row.alos_k;
        assert!(
            k == segments[i] + 1 || k == segments[i] + 2,
            "row {i}: k {k}"
        );
    }
    // Four legs visited in order (every switch happened), the estimate and the integral
    // moved visibly.
    let mut legs = segments.clone();
    legs.dedup();
    assert_eq!(legs, vec![0, 1, 2, 3]);
    assert!(alos.state().crab_estimate.abs() > 0.01);
    assert!(ilos.state().integral.abs() > 1.0, "{:?}", ilos.state());
    // Reset returns both to the start: the first row again.
    ilos.reset();
    alos.reset();
    let mut t = PathTracker::waypoint(WaypointPath::thesis_table2(), None).unwrap();
    let p = PathErrors::from(&t.update([rows[0].north, rows[0].east], [0.0, 0.0]).unwrap());
    assert!(wrap_to_pi(ilos.step(&p, 0.0, H).unwrap().psi_d - rows[0].ilos_psi).abs() < 1e-12);
}
