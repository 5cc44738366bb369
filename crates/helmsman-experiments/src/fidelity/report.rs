//! The search's files: `ranking.csv` (every variant), `ranking.md` (the best, the named
//! variants, what each cell and each axis value can reach) and one Markdown and CSV
//! table per listed variant under `variants/`.

use std::fmt::Write as _;
use std::path::Path;

use super::rank::{Assessed, TOLERANCE, log_ratio, within};
use super::variant::{AXES, Variant};
use super::{CELLS, Cell, FidelityError};
use crate::report::FolderWriter;

/// A cell's column name in the CSV files, e.g. `table4_mariner_0`.
#[must_use]
pub fn column(cell: &Cell) -> String {
    format!(
        "{}_{}_{}",
        cell.table.title().to_lowercase().replace(' ', ""),
        cell.vessel.name(),
        if cell.current { "0p9" } else { "0" }
    )
}

/// The axes on which `v` departs from [`Variant::PROJECT`], as `axis=value` words
/// ("project protocol" when none).
#[must_use]
pub fn departures(v: &Variant) -> String {
    let base = Variant::PROJECT.values();
    let words: Vec<String> = AXES
        .iter()
        .zip(v.values().iter().zip(base))
        .filter(|(_, (a, b))| *a != b)
        .map(|(axis, (a, _))| format!("{axis}={a}"))
        .collect();
    if words.is_empty() {
        "project protocol".to_owned()
    } else {
        words.join(" ")
    }
}

/// `v` with the axes that cannot change `cell`'s run set to the project's values (so a
/// cell's settings name only what matters there).
#[must_use]
pub fn relevant(v: &Variant, cell: Cell) -> Variant {
    let k = super::simulate::SimKey::of(v, cell);
    Variant {
        tuning: k.tuning,
        rudder: k.rudder,
        start: k.start,
        switching: k.switching,
        sideslip: k.sideslip,
        current: k.current,
        steering: k.steering,
        tanker_straight: if k.doubled {
            super::variant::TankerStraight::Doubled
        } else {
            super::variant::TankerStraight::Unscaled
        },
        ..*v
    }
}

/// `ranking.csv`: one row per variant, best first.
#[must_use]
pub fn ranking_csv(ranked: &[Assessed]) -> String {
    let mut s = String::from("rank,within_25pct,mean_abs_log_ratio");
    for a in AXES {
        let _ = write!(s, ",{a}");
    }
    for c in &CELLS {
        let _ = write!(s, ",{}", column(c));
    }
    s.push('\n');
    for (i, a) in ranked.iter().enumerate() {
        let _ = write!(s, "{},{},{:.4}", i + 1, a.within, a.mean_abs_log);
        for v in a.variant.values() {
            let _ = write!(s, ",{v}");
        }
        for x in &a.scores {
            let _ = write!(s, ",{x:.1}");
        }
        s.push('\n');
    }
    s
}

fn score_cells(a: &Assessed) -> String {
    CELLS
        .iter()
        .zip(&a.scores)
        .map(|(c, x)| {
            if within(*x, c.thesis()) {
                format!("**{x:.0}**")
            } else {
                format!("{x:.0}")
            }
        })
        .collect::<Vec<_>>()
        .join(" | ")
}

fn header(first: &str) -> String {
    let cols: Vec<String> = CELLS
        .iter()
        .map(|c| {
            format!(
                "{} {} {}",
                if c.table == super::Table::Straight {
                    "T4"
                } else {
                    "T5"
                },
                crate::vessels::title(c.vessel),
                c.current_label()
            )
        })
        .collect();
    format!(
        "| {first} | within 25 % | mean \\|ln ratio\\| | {} |\n|---|---:|---:|{}\n",
        cols.join(" | "),
        "---:|".repeat(CELLS.len())
    )
}

/// `ranking.md`: the thesis's row, the `top` best variants, the named variants with
/// their rank, the best any variant reaches per cell, and per axis value.
#[must_use]
pub fn ranking_md(ranked: &[Assessed], top: usize, named: &[(&str, Variant)]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Which protocol gives the thesis's LOS numbers?\n\n\
         Written by `helmsman fidelity` ({} variants, every combination of the declared \
         axes; `crates/helmsman-experiments/src/fidelity/variant.rs` gives each value's \
         hypothesis and the thesis text behind it). A cell counts when the score is within \
         {:.0} % of the thesis's (bold); ties are broken by the mean |ln(ours/thesis)| over \
         the twelve cells (scores below 1 taken as 1). Settings are given as departures \
         from the project's protocol (the shipped LOS row).\n",
        ranked.len(),
        TOLERANCE * 100.0
    );
    let thesis_row: Vec<String> = CELLS.iter().map(|c| format!("{:.0}", c.thesis())).collect();
    s.push_str(&header("variant (rank)"));
    let _ = writeln!(s, "| thesis | 12 | 0 | {} |", thesis_row.join(" | "));
    for (name, v) in named {
        if let Some((i, a)) = ranked.iter().enumerate().find(|(_, a)| a.variant == *v) {
            let _ = writeln!(
                s,
                "| {name}: {} ({}) | {} | {:.3} | {} |",
                departures(v),
                i + 1,
                a.within,
                a.mean_abs_log,
                score_cells(a)
            );
        }
    }
    let _ = writeln!(s, "\n## The {} best\n", top.min(ranked.len()));
    s.push_str(&header("rank: settings"));
    for (i, a) in ranked.iter().take(top).enumerate() {
        let _ = writeln!(
            s,
            "| {}: {} | {} | {:.3} | {} |",
            i + 1,
            departures(&a.variant),
            a.within,
            a.mean_abs_log,
            score_cells(a)
        );
    }
    s.push_str(&per_cell(ranked));
    s.push_str(&per_axis(ranked));
    s
}

/// Per cell: how many variants reproduce it, and the closest score any variant gives.
fn per_cell(ranked: &[Assessed]) -> String {
    let mut s = String::from(
        "\n## Per cell: what any variant reaches\n\n\
         | cell | thesis | variants within 25 % | closest score (its settings) |\n|---|---:|---:|---|\n",
    );
    for (k, c) in CELLS.iter().enumerate() {
        let n = ranked
            .iter()
            .filter(|a| within(a.scores[k], c.thesis()))
            .count();
        let best = ranked.iter().min_by(|a, b| {
            log_ratio(a.scores[k], c.thesis())
                .abs()
                .total_cmp(&log_ratio(b.scores[k], c.thesis()).abs())
        });
        if let Some(b) = best {
            let _ = writeln!(
                s,
                "| {c} | {:.0} | {n} | {:.0} ({}) |",
                c.thesis(),
                b.scores[k],
                departures(&relevant(&b.variant, *c))
            );
        }
    }
    s
}

/// Per axis value: the most cells any variant with that value reproduces.
fn per_axis(ranked: &[Assessed]) -> String {
    let mut s = String::from(
        "\n## Per axis value: the most cells reproduced by a variant with it\n\n\
         | axis | value | most cells within 25 % | best mean \\|ln ratio\\| |\n|---|---|---:|---:|\n",
    );
    for (i, axis) in AXES.iter().enumerate() {
        let mut seen: Vec<&str> = Vec::new();
        for a in ranked {
            let v = a.variant.values()[i];
            if seen.contains(&v) {
                continue;
            }
            seen.push(v);
            // `ranked` is best first: the first variant with the value is its best.
            let _ = writeln!(s, "| {axis} | {v} | {} | {:.3} |", a.within, a.mean_abs_log);
        }
    }
    s
}

/// One variant's table, Markdown.
#[must_use]
pub fn variant_md(a: &Assessed, rank: usize) -> String {
    let mut s = format!(
        "# Variant {rank}: {}\n\n{}\n\n{} of {} cells within {:.0} %, mean |ln ratio| {:.3}.\n\n\
         | cell | thesis | ours | ours / thesis | within 25 % |\n|---|---:|---:|---:|---|\n",
        departures(&a.variant),
        a.variant,
        a.within,
        CELLS.len(),
        TOLERANCE * 100.0,
        a.mean_abs_log
    );
    for (c, x) in CELLS.iter().zip(&a.scores) {
        let _ = writeln!(
            s,
            "| {c} | {:.0} | {x:.1} | {:.3} | {} |",
            c.thesis(),
            x / c.thesis(),
            if within(*x, c.thesis()) { "yes" } else { "no" }
        );
    }
    s
}

/// One variant's table, CSV.
#[must_use]
pub fn variant_csv(a: &Assessed) -> String {
    let mut s = String::from("table,vessel,current_m_s,thesis,ours,ratio,within_25pct\n");
    for (c, x) in CELLS.iter().zip(&a.scores) {
        let _ = writeln!(
            s,
            "{},{},{},{:.0},{x:.1},{:.4},{}",
            c.table.title(),
            c.vessel.name(),
            if c.current { "0.9" } else { "0" },
            c.thesis(),
            x / c.thesis(),
            within(*x, c.thesis())
        );
    }
    s
}

/// Writes `ranking.csv`, `ranking.md` and, under `variants/`, the tables of the `top`
/// best and of the named variants, replacing the folder `out` as a whole
/// ([`FolderWriter`]).
///
/// # Errors
/// [`FidelityError::Write`] for a file that cannot be written, or a folder that holds
/// anything else.
pub fn write_all(
    out: &Path,
    ranked: &[Assessed],
    top: usize,
    named: &[(&str, Variant)],
) -> Result<(), FidelityError> {
    let err = |e| FidelityError::Write(Box::new(e));
    // The folder is replaced as a whole: a kill leaves the old ranking or the new one.
    let folder = FolderWriter::begin(out, |n| {
        ["ranking.csv", "ranking.md", "variants"].contains(&n)
    })
    .map_err(err)?;
    let w = |name: &Path, text: &str| folder.write(name, text).map_err(err);
    w(Path::new("ranking.csv"), &ranking_csv(ranked))?;
    w(Path::new("ranking.md"), &ranking_md(ranked, top, named))?;
    for (i, a) in ranked.iter().enumerate() {
        let listed = i < top || named.iter().any(|(_, v)| *v == a.variant);
        if !listed {
            continue;
        }
        let stem = format!("{:04}-{}", i + 1, a.variant.slug());
        w(
            &Path::new("variants").join(format!("{stem}.md")),
            &variant_md(a, i + 1),
        )?;
        w(
            &Path::new("variants").join(format!("{stem}.csv")),
            &variant_csv(a),
        )?;
    }
    folder.commit().map_err(err)
}
