//! Verdicts across runs: the suites of several experiment runs read back from their
//! `suite-runs.csv` and merged into one grid, so that each cell's best learned row and
//! best baseline are taken over all of them and the paired interval is computed from the
//! runs themselves (`helmsman verdict`).
//!
//! Cells are kept apart by experiment (`straight-line: Mariner 0 m/s` and
//! `curved: Mariner 0 m/s` are different cells). Runs may be combined only where they
//! agree: a cell's starts must be the same poses in every run that has it, and a baseline
//! row present in two runs must have scored the same there (the same controller on the
//! same starts is deterministic). A learned row whose name another run already holds in
//! that cell is renamed `NAME (RUN)`, after the folder of its run.
//!
//! ```
//! use helmsman_experiments::evaluation::combine::{merge, parse_runs};
//! let text = "# experiment: straight-line\n\
//!     controller,cell,seed,start,start_north_m,start_east_m,start_psi_rad,reward,mean_abs_ye_m,rudder_travel_rad,hard_over_fraction,final_abs_ye_m\n\
//!     LOS,Mariner 0 m/s,,0,0,0,0,10,5,1,0.1,2\n\
//!     DRL a,Mariner 0 m/s,1,0,0,0,0,12,4,1,0.1,2\n";
//! let run = parse_runs(text, "run-a".as_ref())?;
//! assert_eq!(run.grid.columns, ["straight-line: Mariner 0 m/s"]);
//! let merged = merge(&[run])?;
//! assert_eq!(merged.grid.rows, ["LOS", "DRL a"]);
//! # Ok::<(), helmsman_experiments::Error>(())
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use helmsman_env::StartPose;

use super::suite::{RunScore, SeedRuns, SuiteGrid, is_learned};
use crate::error::{Error, Result, read_err};

/// File name of a suite's runs in an experiment's output folder.
pub const RUNS_FILE: &str = "suite-runs.csv";
/// Header of [`RUNS_FILE`].
pub const RUNS_HEADER: &str = "controller,cell,seed,start,start_north_m,start_east_m,start_psi_rad,reward,mean_abs_ye_m,rudder_travel_rad,hard_over_fraction,final_abs_ye_m";
/// Largest results file read, bytes (a 100-start suite of 20 rows and 12 cells is
/// about 3 MB).
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// One run's suite as read back.
#[derive(Debug, Clone)]
pub struct RunSuite {
    /// The run's name: its output folder's name.
    pub name: String,
    /// The file it was read from.
    pub path: PathBuf,
    /// Its grid; columns named `EXPERIMENT: CELL`.
    pub grid: SuiteGrid,
}

/// Reads a text file of at most [`MAX_FILE_BYTES`].
///
/// # Errors
/// [`Error::Read`], or [`Error::Results`] for a larger file.
pub fn read_bounded(path: &Path) -> Result<String> {
    let len = std::fs::metadata(path).map_err(read_err(path))?.len();
    if len > MAX_FILE_BYTES {
        return Err(results(
            path,
            None,
            format!("{len} bytes, more than the {MAX_FILE_BYTES} a results file may hold"),
        ));
    }
    std::fs::read_to_string(path).map_err(read_err(path))
}

/// Reads the suite of the experiment output folder `dir` (its [`RUNS_FILE`]).
///
/// # Errors
/// [`Error::Read`] for a folder that cannot be read, [`Error::Results`] for a folder
/// without the file (one written before the file existed: run the experiment again,
/// which reuses its trainings) or a file that does not parse.
pub fn read_run(dir: &Path) -> Result<RunSuite> {
    let path = dir.join(RUNS_FILE);
    if dir.is_dir() && !path.exists() {
        return Err(results(
            &path,
            None,
            "missing: not an experiment's output folder, or one written before the suite \
             kept its runs (run the experiment again: it reuses the finished trainings)"
                .into(),
        ));
    }
    let text = read_bounded(&path)?;
    parse_runs(&text, &path)
}

/// The name of a run folder: its last component.
fn run_name(dir: &Path) -> String {
    dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn results(path: &Path, line: Option<usize>, reason: String) -> Error {
    Error::Results {
        path: path.to_path_buf(),
        line,
        reason,
    }
}

/// The fields of one CSV line (fields quoted with `"`, a quote doubled inside them).
///
/// # Errors
/// A reason for an unterminated quote or text after a closing one.
pub fn split_csv(line: &str) -> std::result::Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut closed = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            (true, '"') => (quoted, closed) = (false, true),
            (true, c) => cur.push(c),
            (false, ',') => {
                fields.push(std::mem::take(&mut cur));
                closed = false;
            }
            (false, '"') if cur.is_empty() && !closed => quoted = true,
            (false, _) if closed => return Err("text after a closing quote".into()),
            (false, c) => cur.push(c),
        }
    }
    if quoted {
        return Err("unterminated quote".into());
    }
    fields.push(cur);
    Ok(fields)
}

/// A results file's experiment (its `# experiment: NAME` line) and its data lines with
/// their 1-based numbers: every line after the provenance comments that is not blank,
/// the header first.
///
/// # Errors
/// [`Error::Results`] for a file without the `# experiment:` line.
fn experiment_and_lines<'t>(
    text: &'t str,
    path: &Path,
) -> Result<(&'t str, impl Iterator<Item = (usize, &'t str)>)> {
    let experiment = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# experiment:"))
        .map(str::trim)
        .ok_or_else(|| results(path, None, "no `# experiment: NAME` line".into()))?;
    let lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty())
        .map(|(i, l)| (i + 1, l));
    Ok((experiment, lines))
}

/// The name of column `i` of [`RUNS_HEADER`] (for errors).
fn column(i: usize) -> &'static str {
    RUNS_HEADER.split(',').nth(i).unwrap_or("?")
}

/// One parsed line of [`RUNS_FILE`].
struct RunLine {
    controller: String,
    cell: String,
    seed: Option<u64>,
    start: usize,
    pose: StartPose,
    score: RunScore,
}

fn parse_line(fields: &[String]) -> std::result::Result<RunLine, String> {
    let n = RUNS_HEADER.split(',').count();
    if fields.len() != n {
        return Err(format!("{} fields, expected {n}", fields.len()));
    }
    let num = |i: usize| -> std::result::Result<f64, String> {
        match fields[i].parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!(
                "{} `{}` is not a finite number",
                column(i),
                fields[i]
            )),
        }
    };
    let nonneg = |i: usize| -> std::result::Result<f64, String> {
        let x = num(i)?;
        if x < 0.0 {
            return Err(format!("{} {x} is negative", column(i)));
        }
        Ok(x)
    };
    let seed = match fields[2].as_str() {
        "" => None,
        s => Some(
            s.parse()
                .map_err(|_| format!("seed `{s}` is not a whole number"))?,
        ),
    };
    let start = fields[3]
        .parse()
        .map_err(|_| format!("start `{}` is not a whole number", fields[3]))?;
    let hard_over_fraction = num(10)?;
    if !(0.0..=1.0).contains(&hard_over_fraction) {
        return Err(format!(
            "hard_over_fraction {hard_over_fraction} is not in [0, 1]"
        ));
    }
    Ok(RunLine {
        controller: fields[0].clone(),
        cell: fields[1].clone(),
        seed,
        start,
        pose: StartPose {
            north: num(4)?,
            east: num(5)?,
            psi: num(6)?,
        },
        score: RunScore {
            reward: num(7)?,
            mean_abs_ye: nonneg(8)?,
            rudder_travel: nonneg(9)?,
            hard_over_fraction,
            final_abs_ye: nonneg(11)?,
        },
    })
}

/// Index of `name` in `names`, appended when new.
fn index_of(names: &mut Vec<String>, name: &str) -> usize {
    names.iter().position(|n| n == name).unwrap_or_else(|| {
        names.push(name.to_owned());
        names.len() - 1
    })
}

/// Runs of one (row, column, seed), by start index.
type SeedMap = HashMap<(usize, usize, Option<u64>), Vec<Option<RunScore>>>;

/// Parses the text of a [`RUNS_FILE`] (`path` names it in errors). The run's name is the
/// name of the file's folder.
///
/// # Errors
/// [`Error::Results`] with the line for a missing `# experiment:` line or header, a
/// malformed line, a start index given twice or missing, or one start at two poses.
pub fn parse_runs(text: &str, path: &Path) -> Result<RunSuite> {
    let (experiment, mut lines) = experiment_and_lines(text, path)?;
    match lines.next() {
        Some((_, h)) if h.trim_end() == RUNS_HEADER => {}
        other => {
            return Err(results(
                path,
                other.map(|(i, _)| i),
                format!("expected the header `{RUNS_HEADER}`"),
            ));
        }
    }
    let (mut rows, mut columns) = (Vec::new(), Vec::new());
    let mut order: Vec<(usize, usize, Option<u64>)> = Vec::new();
    let mut seeds: SeedMap = HashMap::new();
    let mut starts: HashMap<usize, Vec<Option<StartPose>>> = HashMap::new();
    for (i, line) in lines {
        let at = |reason: String| results(path, Some(i), reason);
        let l = split_csv(line).and_then(|f| parse_line(&f)).map_err(at)?;
        let (r, c) = (
            index_of(&mut rows, &l.controller),
            index_of(&mut columns, &format!("{experiment}: {}", l.cell)),
        );
        let poses = starts.entry(c).or_default();
        grow(poses, l.start);
        match poses[l.start] {
            Some(p) if p != l.pose => {
                return Err(at(format!("start {} at two poses in this cell", l.start)));
            }
            _ => poses[l.start] = Some(l.pose),
        }
        let key = (r, c, l.seed);
        let runs = seeds.entry(key).or_insert_with(|| {
            order.push(key);
            Vec::new()
        });
        grow(runs, l.start);
        if runs[l.start].replace(l.score).is_some() {
            return Err(at(format!("start {} given twice", l.start)));
        }
    }
    let mut grid = SuiteGrid::new(rows, columns);
    for (c, poses) in starts {
        let poses = complete(poses).ok_or_else(|| {
            results(
                path,
                None,
                format!("cell `{}`: a start is missing", grid.columns[c]),
            )
        })?;
        grid.set_starts(c, poses);
    }
    for key @ (r, c, seed) in order {
        let runs = complete(seeds.remove(&key).unwrap_or_default())
            .filter(|runs| runs.len() == grid.starts(c).len())
            .ok_or_else(|| {
                let (row, col) = (&grid.rows[r], &grid.columns[c]);
                results(
                    path,
                    None,
                    format!("`{row}` in `{col}`: a start is missing"),
                )
            })?;
        grid.push_seed(r, c, SeedRuns { seed, runs });
    }
    Ok(RunSuite {
        name: path
            .parent()
            .map_or_else(|| path.display().to_string(), run_name),
        path: path.to_path_buf(),
        grid,
    })
}

fn grow<T: Clone>(v: &mut Vec<Option<T>>, index: usize) {
    if v.len() <= index {
        v.resize(index + 1, None);
    }
}

fn complete<T>(v: Vec<Option<T>>) -> Option<Vec<T>> {
    v.into_iter().collect()
}

/// Several runs' suites as one grid.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged grid: every row and column of the runs, a baseline held by several
    /// runs once.
    pub grid: SuiteGrid,
    /// Per cell `(row, column)` of `grid` that holds runs: the run it comes from (the
    /// first that holds it, for a baseline) and the row's name there.
    pub sources: HashMap<(usize, usize), (String, String)>,
}

impl Merged {
    /// The run a cell `(row, column)` comes from and the row's name there.
    #[must_use]
    pub fn source(&self, row: usize, col: usize) -> Option<(&str, &str)> {
        self.sources
            .get(&(row, col))
            .map(|(run, name)| (run.as_str(), name.as_str()))
    }
}

/// Merges runs' suites in the order given.
///
/// # Errors
/// [`Error::Results`] when two runs hold a cell with different starts, or a baseline
/// row that scored differently in the same cell.
pub fn merge(runs: &[RunSuite]) -> Result<Merged> {
    let mut rows: Vec<String> = Vec::new();
    let mut columns: Vec<String> = Vec::new();
    let mut cells: HashMap<(usize, usize), (usize, Vec<SeedRuns>)> = HashMap::new();
    let mut starts: HashMap<usize, (usize, Vec<StartPose>)> = HashMap::new();
    let mut sources = HashMap::new();
    for (k, run) in runs.iter().enumerate() {
        let g = &run.grid;
        for (c, col) in g.columns.iter().enumerate() {
            let mc = index_of(&mut columns, col);
            match starts.get(&mc) {
                Some((first, s)) if s.as_slice() != g.starts(c) => {
                    return Err(results(
                        &run.path,
                        None,
                        format!(
                            "cell `{col}`: its starts differ from those of run `{}` \
                             (suite_starts, suite_seed, spawn or benchmark path differ)",
                            runs[*first].name
                        ),
                    ));
                }
                Some(_) => {}
                None => {
                    starts.insert(mc, (k, g.starts(c).to_vec()));
                }
            }
            for (r, row) in g.rows.iter().enumerate() {
                let seeds = g.cell(r, c);
                if seeds.is_empty() {
                    continue;
                }
                let mut name = row.clone();
                let mut mr = index_of(&mut rows, &name);
                if let Some((first, held)) = cells.get(&(mr, mc)) {
                    if !is_learned(row) {
                        if held.as_slice() != seeds {
                            return Err(results(
                                &run.path,
                                None,
                                format!(
                                    "baseline `{row}` in `{col}` scored differently in run `{}`",
                                    runs[*first].name
                                ),
                            ));
                        }
                        continue;
                    }
                    name = format!("{row} ({})", run.name);
                    mr = index_of(&mut rows, &name);
                    if cells.contains_key(&(mr, mc)) {
                        return Err(results(
                            &run.path,
                            None,
                            format!("`{name}` in `{col}` is held by two runs of this name"),
                        ));
                    }
                }
                cells.insert((mr, mc), (k, seeds.to_vec()));
                sources.insert((mr, mc), (run.name.clone(), row.clone()));
            }
        }
    }
    let mut grid = SuiteGrid::new(rows, columns);
    for (c, (_, s)) in starts {
        grid.set_starts(c, s);
    }
    let mut keys: Vec<_> = cells.keys().copied().collect();
    keys.sort_unstable();
    for key in keys {
        if let Some((_, seeds)) = cells.remove(&key) {
            for s in seeds {
                grid.push_seed(key.0, key.1, s);
            }
        }
    }
    Ok(Merged { grid, sources })
}

/// The single-start scores of a run's `table.csv` (its `cumulative_gaussian_reward`
/// rows): `(controller, EXPERIMENT: CELL) → score`, empty entries left out.
///
/// # Errors
/// [`Error::Results`] for a file without the `# experiment:` line, header or a number
/// that does not parse.
pub fn parse_single_start(text: &str, path: &Path) -> Result<HashMap<(String, String), f64>> {
    let (experiment, mut lines) = experiment_and_lines(text, path)?;
    let (at, header) = match lines.next() {
        Some((i, h)) => (i, split_csv(h).map_err(|r| results(path, Some(i), r))?),
        None => return Err(results(path, None, "no header".into())),
    };
    if header.first().map(String::as_str) != Some("metric")
        || header.get(1).map(String::as_str) != Some("controller")
    {
        return Err(results(
            path,
            Some(at),
            "expected `metric,controller,...`".into(),
        ));
    }
    let mut out = HashMap::new();
    for (i, line) in lines {
        let f = split_csv(line).map_err(|r| results(path, Some(i), r))?;
        if f.first().map(String::as_str) != Some("cumulative_gaussian_reward") {
            continue;
        }
        if f.len() != header.len() {
            return Err(results(
                path,
                Some(i),
                format!("{} fields, expected {}", f.len(), header.len()),
            ));
        }
        for (cell, v) in header.iter().zip(&f).skip(2) {
            if v.is_empty() {
                continue;
            }
            let x: f64 = v
                .parse()
                .ok()
                .filter(|x: &f64| x.is_finite())
                .ok_or_else(|| results(path, Some(i), format!("`{v}` is not a finite number")))?;
            out.insert((f[1].clone(), format!("{experiment}: {cell}")), x);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
