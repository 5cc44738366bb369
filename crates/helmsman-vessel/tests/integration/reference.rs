//! Derivatives agree with MSS.
//!
//! The reference points in `tests/data/*_reference.csv` were computed independently by
//! running MSS's own `.m` files in GNU Octave (see `tests/data/gen_reference.m`).

use helmsman_vessel::{Container, Current, Mariner, Tanker, VesselModel};

/// Parsed CSV: header and rows.
fn load(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("reference data present");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_owned)
        .collect::<Vec<_>>();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|a| a.parse::<f64>().expect("number"))
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>();
    for r in &rows {
        assert_eq!(r.len(), header.len());
    }
    (header, rows)
}

/// |a − b| ≤ 1e-9 |b| (plus 1e-300 so that exact zeros compare).
fn assert_close(model: &str, row: usize, names: &[String], got: &[f64], want: &[f64]) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let tol = 1e-9 * w.abs() + 1e-300;
        assert!(
            (g - w).abs() <= tol,
            "{model} row {row} {}: got {g:e}, MSS {w:e} (rel err {:e})",
            names[i],
            ((g - w) / w).abs()
        );
    }
}

fn check<M: VesselModel>(model: &M, file: &str, input_cols: usize, skip: usize) -> usize {
    let (header, rows) = load(file);
    let n = model.state_dim();
    assert_eq!(header.len(), 2 * n + input_cols + skip + 2);
    let mut with_current = 0;
    for (k, row) in rows.iter().enumerate() {
        let x = &row[..n];
        let ui = &row[n..n + input_cols];
        let c0 = n + input_cols + skip;
        let current = Current::new(row[c0], row[c0 + 1]);
        if !current.is_none() {
            with_current += 1;
        }
        let want = &row[c0 + 2..];
        let mut dx = vec![0.0; n];
        model
            .derivatives(x, ui, &current, &mut dx)
            .unwrap_or_else(|e| panic!("{file} row {k}: {e}"));
        assert_close(model.name(), k, &header[c0 + 2..], &dx, want);
    }
    assert!(rows.len() >= 40 && with_current >= 20 && with_current < rows.len());
    rows.len()
}

#[test]
fn mariner_matches_mss() {
    let (_, rows) = load("mariner_reference.csv");
    // Rows carry MSS's optional U0; group them by it.
    let mut seen_other_u0 = false;
    for (k, row) in rows.iter().enumerate() {
        let u0 = row[8];
        let ship = Mariner::with_nominal_speed(u0).unwrap();
        seen_other_u0 |= u0 != Mariner::NOMINAL_SPEED;
        let current = Current::new(row[9], row[10]);
        let mut dx = [0.0; 7];
        ship.derivatives(&row[..7], &row[7..8], &current, &mut dx)
            .unwrap_or_else(|e| panic!("row {k}: {e}"));
        let names: Vec<String> = Mariner::STATE_NAMES
            .iter()
            .map(|s| format!("d{s}"))
            .collect();
        assert_close("mariner", k, &names, &dx, &row[11..18]);
        if current.is_none() {
            let (dx2, u) = ship.mss(row[..7].try_into().unwrap(), row[7]).unwrap();
            assert_eq!(dx2, dx);
            assert!((u - ((u0 + row[0]).powi(2) + row[1].powi(2)).sqrt()).abs() < 1e-12);
        }
    }
    assert!(seen_other_u0);
}

#[test]
fn tanker_matches_mss() {
    check(&Tanker::new(), "tanker_reference.csv", 3, 0);
}

#[test]
fn container_matches_mss() {
    check(&Container::new(), "container_reference.csv", 2, 0);
}

/// Rudder-step trajectories (10° from cruise, forward Euler, dt = 0.1 s, 300 s) agree row
/// by row with the same simulation of MSS's `.m` files in Octave
/// (`tests/data/gen_trajectory.m`): this checks the stepper and the cruise states too.
fn check_trajectory<M: VesselModel>(model: &M, file: &str) {
    use helmsman_vessel::Integrator;
    use helmsman_vessel::maneuver::{ManeuverOptions, rudder_step};
    let (header, rows) = load(file);
    assert_eq!(&header[1..], model.state_names());
    let opts = ManeuverOptions {
        duration: 300.0,
        dt: 0.1,
        integrator: Integrator::Euler,
        sample: 1.0,
        ..ManeuverOptions::default()
    };
    let tr = rudder_step(model, 10f64.to_radians(), &opts).unwrap();
    assert_eq!(tr.records.len(), rows.len());
    assert_eq!(
        tr.records[0].x,
        rows[0][1..].to_vec(),
        "{file}: initial state"
    );
    let n = model.state_dim();
    // Scale of each column, for components that pass through zero.
    let scale: Vec<f64> = (0..n)
        .map(|i| rows.iter().map(|r| r[i + 1].abs()).fold(0.0, f64::max))
        .collect();
    for (rec, row) in tr.records.iter().zip(&rows) {
        assert!((rec.t - row[0]).abs() < 1e-9);
        for i in 0..n {
            let (g, w) = (rec.x[i], row[i + 1]);
            assert!(
                (g - w).abs() <= 1e-9 * (w.abs() + scale[i]),
                "{file} t = {} {}: {g} vs MSS {w}",
                row[0],
                header[i + 1]
            );
        }
    }
}

#[test]
fn euler_trajectories_match_mss() {
    check_trajectory(&Mariner::new(), "mariner_euler_step10.csv");
    check_trajectory(&Tanker::new(), "tanker_euler_step10.csv");
    check_trajectory(&Container::new(), "container_euler_step10.csv");
}
