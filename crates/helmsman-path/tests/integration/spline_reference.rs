//! The spline matches scipy's `CubicSpline` (not-a-knot) on the reference data in
//! `tests/data/spline_reference.csv` (made by `tests/data/make_spline_reference.py`).

use helmsman_path::{Path, SplinePath};

fn case(name: &str) -> SplinePath {
    let t3k = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0];
    match name {
        "table3" => SplinePath::thesis_table3(1.0).unwrap(),
        "table3x2" => SplinePath::thesis_table3(2.0).unwrap(),
        "uneven7" => SplinePath::new(
            vec![0.0, 0.7, 1.9, 2.2, 4.0, 4.5, 7.25],
            vec![
                [0.0, 0.0],
                [3.0, 1.0],
                [5.0, -2.0],
                [6.0, -2.5],
                [4.0, -6.0],
                [3.0, -6.2],
                [-1.0, -4.0],
            ],
        )
        .unwrap(),
        "four" => SplinePath::new(
            vec![0.0, 1.0, 3.0, 3.5],
            vec![[0.0, 0.0], [1.0, 2.0], [4.0, 1.0], [5.0, 3.0]],
        )
        .unwrap(),
        "three" => SplinePath::new(
            vec![0.0, 2.0, 3.0],
            vec![[0.0, 0.0], [2.0, 3.0], [5.0, 2.0]],
        )
        .unwrap(),
        other => panic!("unknown case {other} (knots {t3k:?})"),
    }
}

#[test]
fn matches_scipy_not_a_knot() {
    let data = include_str!("../data/spline_reference.csv");
    let mut rows = 0;
    let mut seen = std::collections::BTreeSet::new();
    for line in data.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 8, "{line}");
        let v: Vec<f64> = f[1..].iter().map(|s| s.parse().unwrap()).collect();
        let path = case(f[0]);
        seen.insert(f[0].to_string());
        let pt = path.eval(v[0]);
        let got = [
            pt.position[0],
            pt.position[1],
            pt.d1[0],
            pt.d1[1],
            pt.d2[0],
            pt.d2[1],
        ];
        // tolerance relative to the magnitude of each quantity over the case
        for (k, (g, want)) in got.iter().zip(&v[1..]).enumerate() {
            let scale = 1.0 + want.abs();
            assert!(
                (g - want).abs() <= 1e-9 * scale,
                "{} omega={} quantity {k}: got {g}, scipy {want}",
                f[0],
                v[0]
            );
        }
        rows += 1;
    }
    assert_eq!(seen.len(), 5);
    assert!(rows > 150, "only {rows} reference rows");
}

#[test]
fn scaling_scales_positions_and_knots() {
    let a = SplinePath::thesis_table3(1.0).unwrap();
    let b = SplinePath::thesis_table3(2.0).unwrap();
    assert_eq!(b.range(), (0.0, 10000.0));
    assert!((b.length() - 2.0 * a.length()).abs() < 1e-6 * a.length());
    for w in [0.0, 333.0, 1000.0, 2718.0, 5000.0] {
        let (pa, pb) = (a.eval(w), b.eval(2.0 * w));
        for i in 0..2 {
            assert!(
                (pb.position[i] - 2.0 * pa.position[i]).abs() < 1e-8 * (1.0 + pa.position[i].abs())
            );
            // metres per unit ω unchanged, curvature per unit ω halved
            assert!((pb.d1[i] - pa.d1[i]).abs() < 1e-9 * (1.0 + pa.d1[i].abs()));
        }
        assert!((b.dgamma_domega(2.0 * w) - 0.5 * a.dgamma_domega(w)).abs() < 1e-12);
    }
}

#[test]
fn length_matches_dense_polyline() {
    let p = SplinePath::thesis_table3(1.0).unwrap();
    let n = 200_000;
    let mut len = 0.0;
    let mut prev = p.position(0.0);
    for i in 1..=n {
        let q = p.position(5000.0 * i as f64 / n as f64);
        len += (q[0] - prev[0]).hypot(q[1] - prev[1]);
        prev = q;
    }
    assert!((p.length() - len).abs() < 1e-3, "{} vs {len}", p.length());
}

#[test]
fn table3_length_matches_scipy_quadrature() {
    // `make_spline_reference.py` prints this (scipy.integrate.quad of |p_d'| per interval).
    let scipy_length = 20970.71344868487;
    let p = SplinePath::thesis_table3(1.0).unwrap();
    assert!((p.length() - scipy_length).abs() < 1e-6, "{}", p.length());
}
