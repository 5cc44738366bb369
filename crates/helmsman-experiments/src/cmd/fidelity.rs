//! `helmsman fidelity`: every combination of the declared protocol variants scored on
//! the thesis's twelve LOS cells (Tables 4 and 5), ranked by the cells within 25 % of the
//! thesis's numbers (see [`crate::fidelity`]).
//!
//! Its options: `helmsman fidelity --help` ([`FidelityArgs`]).
//!
//! Writes `DIR/ranking.md`, `DIR/ranking.csv` (every variant) and `DIR/variants/` (one
//! Markdown and CSV table for each of the `--top` best and the named variants); prints
//! the best few. `--only` scores one named variant (a quick check).

use anyhow::Result;
use std::path::PathBuf;

use crate::fidelity::report::{departures, write_all};
use crate::fidelity::simulate::limits;
use crate::fidelity::variant::Variant;
use crate::fidelity::{CELLS, search};

/// Most `--threads`.
const MAX_THREADS: u64 = 256;

/// A named protocol variant (`--only`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Named {
    /// The project's protocol.
    Project,
    /// The thesis's settings ("LOS (thesis)").
    Thesis,
}

/// The long description of `--help` (beside the first line, the subcommand's doc).
pub const LONG_ABOUT: &str = "\
Every combination of the declared protocol variants scored on the thesis's twelve LOS
cells (Tables 4 and 5), ranked by the cells within 25 % of the thesis's numbers. Writes
OUT/ranking.md, OUT/ranking.csv (every variant) and OUT/variants/ (one Markdown and CSV
table for each of the --top best and the named variants); prints the best few.";

/// The arguments of `helmsman fidelity`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true, args_override_self = true)]
pub struct FidelityArgs {
    /// Output folder: ranking.md, ranking.csv and variants/ are written into it.
    #[arg(long, value_name = "DIR", default_value = "results/fidelity")]
    pub out: PathBuf,
    /// Worker threads, 1 to 256 (the default: the development machine's cores).
    #[arg(long, value_name = "N", default_value_t = 2, value_parser = threads)]
    pub threads: u64,
    /// Variants with a table of their own in variants/.
    #[arg(long, value_name = "N", default_value_t = 20, value_parser = super::count)]
    pub top: u64,
    /// Score this one named variant only (a quick check) [default: every variant].
    #[arg(long, value_enum, value_name = "VARIANT")]
    pub only: Option<Named>,
}

/// `--threads`: 1 to [`MAX_THREADS`].
fn threads(s: &str) -> Result<u64, String> {
    let n = super::count(s)?;
    if !(1..=MAX_THREADS).contains(&n) {
        return Err(format!("{n} is out of range (allowed: 1 to {MAX_THREADS})"));
    }
    Ok(n)
}

/// The named variants: the project's protocol and "LOS (thesis)".
const NAMED: [(&str, Variant); 2] = [
    ("LOS (project)", Variant::PROJECT),
    ("LOS (thesis)", Variant::THESIS_SETTINGS),
];

/// Runs `helmsman fidelity`.
///
/// # Errors
/// An `--out` that is a file, a failed simulation, or an unwritable output.
pub fn run(a: FidelityArgs) -> Result<()> {
    let FidelityArgs {
        out,
        threads,
        top,
        only,
    } = a;
    let only = only.map(|n| match n {
        Named::Project => Variant::PROJECT,
        Named::Thesis => Variant::THESIS_SETTINGS,
    });
    super::output_folder(&out)?;
    crate::interrupt::install()?;
    let kept = crate::fidelity::kept::KeptRuns::of(&out);
    if kept.count() > 0 {
        eprintln!(
            "fidelity: {} finished benchmark run(s) kept by an interrupted run are reused",
            kept.count()
        );
    }
    let variants = match only {
        Some(v) => vec![v],
        None => Variant::all(),
    };
    let started = std::time::Instant::now();
    // A progress line every 25 benchmark runs, or every run for a single variant's 12.
    let every = if variants.len() == 1 { 1 } else { 25 };
    let ranked = search(&variants, threads as usize, every, &limits, Some(&kept))?;
    write_all(&out, &ranked, top as usize, &NAMED)?;
    kept.clear()?;
    println!(
        "fidelity: {} variants scored in {:.0} s; results in {}",
        ranked.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    for (i, a) in ranked.iter().take(5).enumerate() {
        println!(
            "{:>4}. {:>2}/{} cells within 25 %, mean |ln ratio| {:.3}: {}",
            i + 1,
            a.within,
            CELLS.len(),
            a.mean_abs_log,
            departures(&a.variant)
        );
    }
    for (name, v) in NAMED {
        if let Some((i, a)) = ranked.iter().enumerate().find(|(_, a)| a.variant == v) {
            println!(
                "{name}: rank {}, {}/{} cells within 25 %, mean |ln ratio| {:.3}",
                i + 1,
                a.within,
                CELLS.len(),
                a.mean_abs_log
            );
        }
    }
    Ok(())
}

super::run_from!("fidelity", Fidelity);
