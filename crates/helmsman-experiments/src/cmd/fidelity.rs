//! `helmsman fidelity`: every combination of the declared protocol variants scored on
//! the thesis's twelve LOS cells (Tables 4 and 5), ranked by the cells within 25 % of the
//! thesis's numbers (see [`crate::fidelity`]).
//!
//! ```text
//! helmsman fidelity [--out DIR] [--threads N] [--top N] [--only project|thesis]
//! ```
//!
//! Writes `DIR/ranking.md`, `DIR/ranking.csv` (every variant) and `DIR/variants/` (one
//! Markdown and CSV table for each of the `--top` best and the named variants); prints
//! the best few. `--only` scores one named variant (a quick check).

use anyhow::{Result, bail};
use std::ffi::OsString;
use std::path::PathBuf;

use crate::fidelity::report::{departures, write_all};
use crate::fidelity::simulate::limits;
use crate::fidelity::variant::Variant;
use crate::fidelity::{CELLS, search};

const USAGE: &str =
    "usage: helmsman fidelity [--out DIR] [--threads N] [--top N] [--only project|thesis]";
/// Default `--out`.
const DEFAULT_OUT: &str = "results/fidelity";
/// Most `--threads`.
const MAX_THREADS: u64 = 256;
/// Default `--top`: variants with a table of their own.
const DEFAULT_TOP: u64 = 20;

/// The named variants: the project's protocol and "LOS (thesis)".
const NAMED: [(&str, Variant); 2] = [
    ("LOS (project)", Variant::PROJECT),
    ("LOS (thesis)", Variant::THESIS_SETTINGS),
];

/// Runs `helmsman fidelity`.
pub fn run(args: Vec<OsString>) -> Result<()> {
    use lexopt::prelude::*;
    let mut p = lexopt::Parser::from_args(args);
    let mut out = PathBuf::from(DEFAULT_OUT);
    // Default 2: the development machine's cores.
    let (mut threads, mut top, mut only) = (2u64, DEFAULT_TOP, None::<Variant>);
    while let Some(arg) = p.next()? {
        match arg {
            Long("out") => out = PathBuf::from(p.value()?),
            Long("threads") => threads = super::count(&mut p, "--threads")?,
            Long("top") => top = super::count(&mut p, "--top")?,
            Long("only") => {
                let name = p.value()?.string()?;
                only = Some(match name.as_str() {
                    "project" => Variant::PROJECT,
                    "thesis" => Variant::THESIS_SETTINGS,
                    other => bail!("--only: `{other}` is neither project nor thesis"),
                });
            }
            Short('h') | Long("help") => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(other.unexpected().into()),
        }
    }
    if !(1..=MAX_THREADS).contains(&threads) {
        bail!("--threads {threads} is out of range (allowed: 1 to {MAX_THREADS})");
    }
    super::output_folder(&out)?;
    let variants = match only {
        Some(v) => vec![v],
        None => Variant::all(),
    };
    let started = std::time::Instant::now();
    let ranked = search(&variants, threads as usize, 25, &limits)?;
    write_all(&out, &ranked, top as usize, &NAMED)?;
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
