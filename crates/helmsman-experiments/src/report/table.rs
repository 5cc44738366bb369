//! Result tables written as Markdown and CSV.

use std::fmt::Write as _;

/// A table of numbers with row and column labels (column labels may have two levels,
/// e.g. vessel over current, as in the thesis's Tables 4 and 5).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Caption written above the Markdown table.
    pub title: String,
    /// Upper-level column groups: `(label, number of columns spanned)`.
    pub groups: Vec<(String, usize)>,
    /// Column labels.
    pub columns: Vec<String>,
    /// Rows: label and one value per column (`None`: not run).
    pub rows: Vec<(String, Vec<Option<f64>>)>,
    /// Spread of each value over training seeds (sample standard deviation), in the
    /// shape of `rows`; empty, or `None` in a cell, where there is none. Markdown shows
    /// it as `value ± spread`.
    pub spread: Vec<Vec<Option<f64>>>,
    /// Decimal places in the Markdown rendering.
    pub decimals: usize,
    /// Mark the best value of each column in bold (larger is better unless `lower_is_better`).
    pub mark_best: bool,
    /// Whether smaller values are better (errors, times).
    pub lower_is_better: bool,
}

impl Table {
    fn best_in_column(&self, c: usize) -> Option<f64> {
        let vals = self
            .rows
            .iter()
            .filter_map(|(_, v)| v.get(c).copied().flatten());
        if self.lower_is_better {
            vals.fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.min(v))))
        } else {
            vals.fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v))))
        }
    }

    fn spread_at(&self, row: usize, col: usize) -> Option<f64> {
        self.spread
            .get(row)
            .and_then(|r| r.get(col).copied().flatten())
            .filter(|x| x.is_finite())
    }

    /// Whether any cell has a spread.
    #[must_use]
    pub fn has_spread(&self) -> bool {
        self.spread.iter().flatten().any(Option::is_some)
    }

    /// The table of the spreads (same labels, the spreads as values, nothing marked).
    #[must_use]
    pub fn spread_table(&self) -> Self {
        Self {
            rows: self
                .rows
                .iter()
                .enumerate()
                .map(|(r, (label, vals))| {
                    let v = (0..vals.len()).map(|c| self.spread_at(r, c)).collect();
                    (label.clone(), v)
                })
                .collect(),
            spread: Vec::new(),
            mark_best: false,
            ..self.clone()
        }
    }

    fn flat_header(&self) -> Vec<String> {
        let mut out = Vec::with_capacity(self.columns.len());
        let mut i = 0;
        for (g, n) in &self.groups {
            for _ in 0..*n {
                if let Some(c) = self.columns.get(i) {
                    out.push(format!("{g} {c}"));
                }
                i += 1;
            }
        }
        out.extend(self.columns.iter().skip(i).cloned());
        out
    }

    /// Markdown rendering (group labels folded into the header: `Mariner 0 m/s`).
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        if !self.title.is_empty() {
            let _ = writeln!(s, "**{}**\n", self.title);
        }
        let header = self.flat_header();
        let _ = writeln!(s, "| | {} |", header.join(" | "));
        let _ = writeln!(s, "|---|{}", "---:|".repeat(header.len()));
        let best: Vec<Option<f64>> = (0..header.len()).map(|c| self.best_in_column(c)).collect();
        for (r, (label, vals)) in self.rows.iter().enumerate() {
            let cells: Vec<String> = vals
                .iter()
                .enumerate()
                .map(|(c, v)| match v {
                    None => "–".to_owned(),
                    Some(x) if !x.is_finite() => format!("{x}"),
                    Some(x) => {
                        let mut t = fixed(*x, self.decimals);
                        if self.mark_best && best[c] == Some(*x) && self.rows.len() > 1 {
                            t = format!("**{t}**");
                        }
                        match self.spread_at(r, c) {
                            Some(sd) => format!("{t} ± {}", fixed(sd, self.decimals)),
                            None => t,
                        }
                    }
                })
                .collect();
            let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
        }
        s
    }

    /// CSV rendering: one header line, full precision, empty cells for runs not made.
    #[must_use]
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let header: Vec<String> = self.flat_header().iter().map(|h| csv_field(h)).collect();
        let _ = writeln!(s, "controller,{}", header.join(","));
        for (label, vals) in &self.rows {
            let cells: Vec<String> = vals
                .iter()
                .map(|v| v.map(|x| format!("{x}")).unwrap_or_default())
                .collect();
            let _ = writeln!(s, "{},{}", csv_field(label), cells.join(","));
        }
        s
    }
}

/// `x` with `decimals` places, without the sign of a value that rounds to zero ("-0").
#[must_use]
pub fn fixed(x: f64, decimals: usize) -> String {
    let t = format!("{x:.decimals$}");
    match t.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => t,
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        Table {
            title: "Cumulative Gaussian reward".into(),
            groups: vec![("Mariner".into(), 2)],
            columns: vec!["0 m/s".into(), "0.9 m/s".into()],
            rows: vec![
                ("LOS".into(), vec![Some(1885.0), Some(1137.0)]),
                ("DRL, minimal".into(), vec![Some(2174.4), None]),
            ],
            spread: Vec::new(),
            decimals: 0,
            mark_best: true,
            lower_is_better: false,
        }
    }

    #[test]
    fn markdown_shows_the_spread_over_seeds() {
        let mut t = sample();
        t.spread = vec![vec![None, None], vec![Some(12.34), None]];
        let md = t.markdown();
        assert!(md.contains("| DRL, minimal | **2174** ± 12 | – |"), "{md}");
        assert!(md.contains("| LOS | 1885 | **1137** |"), "{md}");
        assert!(t.has_spread());
        let s = t.spread_table();
        assert_eq!(s.rows[1].1, vec![Some(12.34), None]);
        assert!(!s.has_spread() && !s.mark_best);
    }

    #[test]
    fn markdown_marks_best_and_missing() {
        let md = sample().markdown();
        assert!(md.contains("| | Mariner 0 m/s | Mariner 0.9 m/s |"), "{md}");
        assert!(md.contains("| LOS | 1885 | **1137** |"), "{md}");
        assert!(md.contains("| DRL, minimal | **2174** | – |"), "{md}");
    }

    #[test]
    fn values_rounding_to_zero_lose_their_sign() {
        assert_eq!(fixed(-0.3, 0), "0");
        assert_eq!(fixed(-0.04, 1), "0.0");
        assert_eq!(fixed(-0.6, 0), "-1");
        assert_eq!(fixed(12.345, 2), "12.35");
    }

    #[test]
    fn csv_quotes_and_keeps_precision() {
        let csv = sample().csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "controller,Mariner 0 m/s,Mariner 0.9 m/s");
        assert_eq!(lines[2], "\"DRL, minimal\",2174.4,");
    }
}
