//! How close a variant comes to the thesis: cells within 25 % of the thesis's number,
//! then the mean |ln(ours / thesis)| over the cells.

use super::Cell;
use super::variant::Variant;

/// A cell counts as reproduced when |ours − thesis| ≤ this share of the thesis's number.
pub const TOLERANCE: f64 = 0.25;
/// Scores below this are taken as this in the log ratio (a run that earns nothing has
/// no logarithm), in reward units (one step on the path).
pub const SCORE_FLOOR: f64 = 1.0;

/// Whether `ours` is within [`TOLERANCE`] of `thesis` (> 0).
#[must_use]
pub fn within(ours: f64, thesis: f64) -> bool {
    (ours - thesis).abs() <= TOLERANCE * thesis
}

/// ln(max(ours, [`SCORE_FLOOR`]) / thesis).
#[must_use]
pub fn log_ratio(ours: f64, thesis: f64) -> f64 {
    (ours.max(SCORE_FLOOR) / thesis).ln()
}

/// One variant's scores in a set of cells and its standing.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessed {
    /// The variant.
    pub variant: Variant,
    /// Our score in each cell, in the order of the cells assessed.
    pub scores: Vec<f64>,
    /// Cells within [`TOLERANCE`].
    pub within: usize,
    /// Mean |[`log_ratio`]| over the cells.
    pub mean_abs_log: f64,
}

/// Assesses `variant`'s `scores` in `cells` (same length) against the thesis.
#[must_use]
pub fn assess(variant: Variant, cells: &[Cell], scores: Vec<f64>) -> Assessed {
    let within_n = cells
        .iter()
        .zip(&scores)
        .filter(|(c, s)| within(**s, c.thesis()))
        .count();
    let n = cells.len().min(scores.len()).max(1) as f64;
    let mean_abs_log = cells
        .iter()
        .zip(&scores)
        .map(|(c, s)| log_ratio(*s, c.thesis()).abs())
        .sum::<f64>()
        / n;
    Assessed {
        variant,
        scores,
        within: within_n,
        mean_abs_log,
    }
}

/// Sorts best first: more cells within [`TOLERANCE`], then a smaller mean |log ratio|;
/// ties keep the given order.
pub fn rank(assessed: &mut [Assessed]) {
    assessed.sort_by(|a, b| {
        b.within
            .cmp(&a.within)
            .then(a.mean_abs_log.total_cmp(&b.mean_abs_log))
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fidelity::CELLS;
    use crate::fidelity::variant::Tuning;

    #[test]
    fn within_is_inclusive_at_a_quarter() {
        // Thesis 1000: 750 and 1250 are within, 749 and 1251 are not.
        assert!(within(750.0, 1000.0) && within(1250.0, 1000.0));
        assert!(!within(749.0, 1000.0) && !within(1251.0, 1000.0));
    }

    #[test]
    fn ranking_by_hand() {
        // Table 4's Mariner cells: thesis 1885 and 1137.
        let cells = &CELLS[..2];
        let a = assess(Variant::PROJECT, cells, vec![1885.0, 0.0]);
        // One cell exact, one that earns nothing: |ln(1/1137)| / 2.
        assert_eq!(a.within, 1);
        assert!((a.mean_abs_log - 1137f64.ln() / 2.0).abs() < 1e-12);
        let mut thesis = Variant::PROJECT;
        thesis.tuning = Tuning::Thesis;
        // 1508 = 0.8 · 1885 and 1421.25 = 1.25 · 1137: both within.
        let b = assess(thesis, cells, vec![1508.0, 1421.25]);
        assert_eq!(b.within, 2);
        let want = ((0.8f64).ln().abs() + (1.25f64).ln().abs()) / 2.0;
        assert!((b.mean_abs_log - want).abs() < 1e-12);
        // Same count as b, closer: 1885 and 1137 exactly.
        let mut third = thesis;
        third.start = crate::fidelity::variant::Start::FirstWaypoint;
        let c = assess(third, cells, vec![1885.0, 1137.0]);
        assert_eq!((c.within, c.mean_abs_log), (2, 0.0));
        let mut all = vec![a.clone(), b.clone(), c.clone()];
        rank(&mut all);
        assert_eq!(all, vec![c, b, a]);
    }
}
