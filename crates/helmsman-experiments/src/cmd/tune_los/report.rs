//! The reports of `helmsman tune-los`: `tune-los.csv` (one row per grid point and
//! benchmark condition), `tune-los.md` (the chosen tunings first, then every grid) and
//! the comment that heads each tuned file.

use helmsman_los::GuidanceKind;
use std::fmt::Write as _;

use super::args::Args;
use super::{Note, Served, VesselSetup, VesselSweeps};
use crate::tuning::{GridPoint, Tuning, law_name, law_title};
use crate::vessels;

/// Header of `tune-los.csv`.
pub const CSV_HEADER: &str = "vessel,cell_current,guidance,lambda,lookahead_lpp,kappa,\
adaptation_ratio,adaptation_gain,compensate_sideslip,validation_return,benchmark_current_speed,benchmark_return,\
chosen,shipped";

/// The symbol of a law's gridded gain: κ (ILOS), R (ALOS); none for LOS.
fn gain_symbol(law: GuidanceKind) -> Option<&'static str> {
    match law {
        GuidanceKind::Los => None,
        GuidanceKind::Ilos => Some("κ"),
        GuidanceKind::Alos => Some("R"),
    }
}

/// `{0.05, 0.1}`.
fn set(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(f64::to_string).collect();
    format!("{{{}}}", s.join(", "))
}

/// The grid in words: `λ ∈ {…} rad/s × κ ∈ {…} m/s × Δ ∈ {…} L_pp`.
fn grid_text(a: &Args, law: GuidanceKind) -> String {
    let g = a.grid(law);
    let gain = match law {
        GuidanceKind::Los => String::new(),
        GuidanceKind::Ilos => format!(" × κ ∈ {} m/s", set(g.gains)),
        GuidanceKind::Alos => format!(" × R ∈ {} (γ = R·U/(4Δ²))", set(g.gains)),
    };
    let sideslip = match law {
        GuidanceKind::Los => String::new(),
        GuidanceKind::Ilos | GuidanceKind::Alos => {
            let b: Vec<String> = g.sideslip.iter().map(bool::to_string).collect();
            format!(" × compensate_sideslip ∈ {{{}}}", b.join(", "))
        }
    };
    format!(
        "λ ∈ {} rad/s{sideslip}{gain} × Δ ∈ {} L_pp",
        set(g.lambdas),
        set(g.lookaheads)
    )
}

/// ` (β subtracted)` for an ILOS or ALOS point that subtracts the measured sideslip.
fn sideslip_note(at: &Tuning) -> &'static str {
    if at.compensate_sideslip {
        " (β subtracted)"
    } else {
        ""
    }
}

/// A point in words: `λ = 0.15, κ = 1, Δ = 2 L_pp`, with ` (β subtracted)` when ILOS or
/// ALOS subtracts the measured sideslip.
fn describe(at: &Tuning) -> String {
    let gain = match (gain_symbol(at.guidance), at.gain) {
        (Some(s), Some(g)) => format!(", {s} = {g}"),
        _ => String::new(),
    };
    format!(
        "λ = {}{gain}, Δ = {} L_pp{}",
        at.lambda,
        at.lookahead_lpp,
        sideslip_note(at)
    )
}

/// Scores in words: `607 (0 m/s), 591 (0.9 m/s); benchmark 1497 at 0 m/s, 2010 at 0.9 m/s`.
fn scores(serves: &[Served], points: &[&GridPoint]) -> String {
    let v: Vec<String> = serves
        .iter()
        .zip(points)
        .map(|(s, p)| format!("{:.0} ({})", p.validation, s.name))
        .collect();
    let b: Vec<String> = serves
        .iter()
        .zip(points)
        .flat_map(|(s, p)| s.speeds().into_iter().zip(p.benchmark.clone()))
        .map(|(speed, r)| format!("{r:.0} at {speed} m/s"))
        .collect();
    format!("selection {}; benchmark {}", v.join(", "), b.join(", "))
}

/// The distinct current speeds of a plan's cells in words: `0 m/s, 0.9 m/s`.
fn currents(plan: &crate::study::plan::Plan) -> String {
    let mut speeds: Vec<f64> = Vec::new();
    for c in &plan.cells {
        if !speeds.contains(&c.current.speed) {
            speeds.push(c.current.speed);
        }
    }
    let words: Vec<String> = speeds.iter().map(|s| format!("{s} m/s")).collect();
    words.join(", ")
}

/// The comment lines that head a law's tuned file.
pub fn file_header(
    note: &Note<'_>,
    a: &Args,
    law: GuidanceKind,
    points: usize,
    secs: f64,
) -> String {
    let text = format!(
        "{} tuned on the selection episodes of the `{}` study: per vessel the grid point \
         with the best mean return over each cell's {} selection episodes (the fitting \
         distribution's spawns and currents that tune the study's own baselines and choose \
         among its arms; never the benchmark path), averaged over the vessel's cells \
         (currents {}). Made by `{}` (git {}): grid {}, {points} points per cell, {secs:.0} s \
         for this law. Same layout as configs/los.toml; keys not written take its defaults. \
         The benchmark scores in the comments (the thesis's start) are for reference only; \
         they did not choose.",
        law_title(law),
        note.plan.name,
        note.plan.sets.selection,
        currents(note.plan),
        note.command,
        note.git,
        grid_text(a, law)
    );
    wrap_comment(&text, 88)
}

/// `text` as `# ` comment lines of at most about `width` characters.
fn wrap_comment(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.chars().count() + 1 + word.chars().count() > width && line != "#" {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
    out
}

/// The two reports, built law by law.
#[derive(Debug, Clone)]
pub struct Report {
    /// `tune-los.csv`.
    pub csv: String,
    /// `tune-los.md`, complete after [`Report::finish`].
    pub md: String,
    summary: String,
    sections: String,
}

/// One point's CSV rows, one per benchmark condition.
fn csv_rows(csv: &mut String, v: &VesselSetup, s: &Served, p: &GridPoint, flags: (bool, bool)) {
    let c = p.at.config(&v.base, v.scale);
    let (kappa, ratio, gamma) = match p.at.guidance {
        GuidanceKind::Los => (String::new(), String::new(), String::new()),
        GuidanceKind::Ilos => (c.kappa.to_string(), String::new(), String::new()),
        GuidanceKind::Alos => (
            String::new(),
            p.at.gain.map_or_else(String::new, |r| r.to_string()),
            format!("{:e}", c.adaptation_gain),
        ),
    };
    for (speed, b) in s.speeds().iter().zip(&p.benchmark) {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{kappa},{ratio},{gamma},{},{},{speed},{b},{},{}",
            v.vessel.name(),
            s.name,
            law_name(p.at.guidance),
            p.at.lambda,
            p.at.lookahead_lpp,
            p.at.compensate_sideslip,
            p.validation,
            flags.0,
            flags.1
        );
    }
}

impl Report {
    /// The reports' heads, with the shipped tuning's rows.
    pub fn new(note: &Note<'_>, setups: &[VesselSetup]) -> Self {
        let line = format!(
            "`{}`; the `{}` study's cells (currents {}); {} selection episodes per point and \
             cell; git {}",
            note.command,
            note.plan.name,
            currents(note.plan),
            note.plan.sets.selection,
            note.git
        );
        let mut csv = format!("# {line}\n{CSV_HEADER}\n");
        for v in setups {
            for (s, p) in v.serves.iter().zip(&v.shipped_points) {
                csv_rows(&mut csv, v, s, p, (false, true));
            }
        }
        let md = format!(
            "# LOS, ILOS and ALOS tuning on a study's selection episodes\n\n_{line}._\n\n\
             Each grid cell: mean return over the study cell's selection episodes (the \
             fitting distribution's spawns and currents: the score that tunes the study's \
             baselines and chooses among its arms) / cumulative Gaussian reward from the \
             thesis's start on the cell's benchmark path (reference only, not used to \
             choose). Bold: the point chosen, the best mean selection return over the \
             vessel's cells. λ in rad/s, Δ in L_pp, κ in m/s; ALOS's γ = R·U/(4Δ²) with \
             U the cruise speed; \"(β subtracted)\": ILOS or ALOS also subtracts the \
             measured sideslip, as plain LOS does (MSS's laws do not).\n"
        );
        let mut summary =
            "\n## Chosen\n\n| law | vessel | tuning | scores |\n|---|---|---|---|\n".to_owned();
        for v in setups {
            let shipped: Vec<&GridPoint> = v.shipped_points.iter().collect();
            if let Some(p) = shipped.first() {
                let _ = writeln!(
                    summary,
                    "| LOS, shipped (`configs/los.toml`) | {} | {} | {} |",
                    vessels::title(v.vessel),
                    describe(&p.at),
                    scores(&v.serves, &shipped)
                );
            }
        }
        Self {
            csv,
            md,
            summary,
            sections: String::new(),
        }
    }

    /// One law's grids, choices and rows.
    pub fn law(
        &mut self,
        a: &Args,
        law: GuidanceKind,
        setups: &[VesselSetup],
        results: &[VesselSweeps],
        secs: f64,
    ) {
        let title = law_title(law);
        let _ = writeln!(
            self.sections,
            "\n## {title}\n\nGrid: {}; {secs:.0} s for all vessels.",
            grid_text(a, law)
        );
        for (v, r) in setups.iter().zip(results) {
            for (s, pts) in v.serves.iter().zip(&r.sweeps) {
                for (i, p) in pts.iter().enumerate() {
                    csv_rows(&mut self.csv, v, s, p, (i == r.chosen, false));
                }
                self.grid_table(a, law, v, s, pts, r.chosen);
            }
            let chosen: Vec<&GridPoint> = r.sweeps.iter().map(|s| &s[r.chosen]).collect();
            let shipped: Vec<&GridPoint> = v.shipped_points.iter().collect();
            let (name, at) = (vessels::title(v.vessel), &chosen[0].at);
            let _ = writeln!(
                self.sections,
                "\nChosen for the {name}: {}: {}. Shipped LOS (`configs/los.toml`): {}: {}.",
                describe(at),
                scores(&v.serves, &chosen),
                describe(&shipped[0].at),
                scores(&v.serves, &shipped)
            );
            let _ = writeln!(
                self.summary,
                "| {title} | {name} | {} | {} |",
                describe(at),
                scores(&v.serves, &chosen)
            );
        }
    }

    /// One grid as a table: rows λ (and the gain), columns Δ.
    fn grid_table(
        &mut self,
        a: &Args,
        law: GuidanceKind,
        v: &VesselSetup,
        s: &Served,
        pts: &[GridPoint],
        chosen: usize,
    ) {
        let speeds: Vec<String> = s.speeds().iter().map(|x| format!("{x} m/s")).collect();
        let md = &mut self.sections;
        let _ = writeln!(
            md,
            "\n### {} — cell current: {}; benchmark at {}\n",
            vessels::title(v.vessel),
            s.name,
            speeds.join(", ")
        );
        let row = match gain_symbol(law) {
            Some(g) => format!("λ, {g}"),
            None => "λ".to_owned(),
        };
        let _ = write!(md, "| {row} \\ Δ |");
        for d in &a.lookaheads {
            let _ = write!(md, " {d} |");
        }
        let _ = writeln!(md, "\n|---|{}", "---:|".repeat(a.lookaheads.len()));
        for (k, chunk) in pts.chunks(a.lookaheads.len()).enumerate() {
            let at = &chunk[0].at;
            let label = at.gain.map_or_else(
                || at.lambda.to_string(),
                |g| format!("{}, {g}{}", at.lambda, sideslip_note(at)),
            );
            let _ = write!(md, "| {label} |");
            for (j, p) in chunk.iter().enumerate() {
                let val = format!("{:.0}", p.validation);
                let val = if k * a.lookaheads.len() + j == chosen {
                    format!("**{val}**")
                } else {
                    val
                };
                let b: Vec<String> = p.benchmark.iter().map(|x| format!("{x:.0}")).collect();
                let _ = write!(md, " {val} / {} |", b.join(" / "));
            }
            md.push('\n');
        }
    }

    /// Completes `tune-los.md`: the head, the chosen tunings, the total time, the grids.
    pub fn finish(&mut self, total_secs: f64) {
        let _ = writeln!(
            self.summary,
            "\nTotal wall time {total_secs:.0} s (identification and the shipped tuning's runs included)."
        );
        self.md.push_str(&self.summary);
        self.md.push_str(&self.sections);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_wrap_at_words() {
        let w = wrap_comment("aaa bbb ccc ddd", 9);
        assert_eq!(w, "# aaa bbb\n# ccc ddd\n");
        // A word longer than the width gets a line of its own.
        assert_eq!(
            wrap_comment("x abcdefghijk y", 5),
            "# x\n# abcdefghijk\n# y\n"
        );
    }

    #[test]
    fn points_are_described_with_their_gain() {
        let at = Tuning {
            guidance: GuidanceKind::Ilos,
            lambda: 0.15,
            lookahead_lpp: 2.0,
            gain: Some(1.0),
            compensate_sideslip: false,
        };
        assert_eq!(describe(&at), "λ = 0.15, κ = 1, Δ = 2 L_pp");
        let los = Tuning {
            guidance: GuidanceKind::Los,
            gain: None,
            ..at
        };
        assert_eq!(describe(&los), "λ = 0.15, Δ = 2 L_pp");
        let alos = Tuning {
            guidance: GuidanceKind::Alos,
            gain: Some(4.0),
            compensate_sideslip: true,
            ..at
        };
        assert_eq!(
            describe(&alos),
            "λ = 0.15, R = 4, Δ = 2 L_pp (β subtracted)"
        );
        assert_eq!(set(&[0.05, 1.0]), "{0.05, 1}");
    }
}
