//! `helmsman fidelity`: which protocol explains the thesis's own LOS numbers?
//!
//! The thesis's LOS rows (Table 4 on the Table 2 waypoints, Table 5 on the Table 3
//! spline, three vessels × two currents: twelve cells) are deterministic, so the
//! protocol that produced them can be searched for instead of guessed. Every axis of
//! [`variant`] is one thing the thesis leaves open or states in a way the project did
//! not follow, each value a hypothesis citing the thesis text that suggests it.
//! [`simulate`] runs the LOS cascade of `helmsman-los` on the environment's vessel
//! dynamics under each combination (a run shared by all variants that cannot change
//! it), and [`rank`] counts the cells within 25 % of the thesis's numbers.
//!
//! Only the thesis's LOS rows are the target; the DRL rows are never looked at.
//!
//! ```
//! use helmsman_experiments::fidelity::CELLS;
//! assert_eq!(CELLS.len(), 12);
//! assert_eq!(CELLS[0].thesis(), 1885.0); // Table 4, Mariner, no current
//! ```

pub mod kept;
pub mod rank;
pub mod report;
pub mod simulate;
pub mod variant;

use helmsman_env::VesselKind;
use std::fmt;

/// A benchmark table of the thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Table {
    /// Table 4: the straight-line path of Table 2's waypoints.
    Straight,
    /// Table 5: the spline through Table 3's points (×2 for the tanker, §4.1.5).
    Curved,
}

impl Table {
    /// "Table 4" or "Table 5".
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Straight => "Table 4",
            Self::Curved => "Table 5",
        }
    }
}

/// One of the twelve LOS cells of Tables 4 and 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// Which table.
    pub table: Table,
    /// Which vessel.
    pub vessel: VesselKind,
    /// With the 0.9 m/s current (else none).
    pub current: bool,
}

/// The thesis's current speed in the "0.9 m/s" columns, m/s (§4.1.4: "0.9 m/s at 45°").
pub const CURRENT_SPEED: f64 = 0.9;
/// The direction of that current as the thesis prints it, degrees.
pub const CURRENT_DIRECTION_DEG: f64 = 45.0;

const fn cell(table: Table, vessel: VesselKind, current: bool) -> Cell {
    Cell {
        table,
        vessel,
        current,
    }
}

/// The twelve cells, in the thesis's column order (Mariner, Container, Tanker; 0, then
/// 0.9 m/s), Table 4 first.
pub const CELLS: [Cell; 12] = [
    cell(Table::Straight, VesselKind::Mariner, false),
    cell(Table::Straight, VesselKind::Mariner, true),
    cell(Table::Straight, VesselKind::Container, false),
    cell(Table::Straight, VesselKind::Container, true),
    cell(Table::Straight, VesselKind::Tanker, false),
    cell(Table::Straight, VesselKind::Tanker, true),
    cell(Table::Curved, VesselKind::Mariner, false),
    cell(Table::Curved, VesselKind::Mariner, true),
    cell(Table::Curved, VesselKind::Container, false),
    cell(Table::Curved, VesselKind::Container, true),
    cell(Table::Curved, VesselKind::Tanker, false),
    cell(Table::Curved, VesselKind::Tanker, true),
];

impl Cell {
    /// The cell as an ordered key: table, vessel (Mariner, Container, Tanker), current.
    fn key(&self) -> (Table, u8, bool) {
        let v = match self.vessel {
            VesselKind::Mariner => 0,
            VesselKind::Container => 1,
            VesselKind::Tanker => 2,
        };
        (self.table, v, self.current)
    }
}

impl std::hash::Hash for Cell {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cell {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.key().cmp(&other.key())
    }
}

impl Cell {
    /// The thesis's LOS number of this cell (cumulative Gaussian reward; Table 4 and
    /// Table 5, row "LOS").
    #[must_use]
    pub fn thesis(&self) -> f64 {
        use VesselKind::{Container, Mariner, Tanker};
        match (self.table, self.vessel, self.current) {
            (Table::Straight, Mariner, false) => 1885.0,
            (Table::Straight, Mariner, true) => 1137.0,
            (Table::Straight, Container, false) => 1128.0,
            (Table::Straight, Container, true) => 1138.0,
            (Table::Straight, Tanker, false) => 1597.0,
            (Table::Straight, Tanker, true) => 1022.0,
            (Table::Curved, Mariner, false) => 161.0,
            (Table::Curved, Mariner, true) => 499.0,
            (Table::Curved, Container, false) => 807.0,
            (Table::Curved, Container, true) => 829.0,
            (Table::Curved, Tanker, false) => 65.0,
            (Table::Curved, Tanker, true) => 62.0,
        }
    }

    /// The current column's label, `0 m/s` or `0.9 m/s`.
    #[must_use]
    pub fn current_label(&self) -> &'static str {
        if self.current { "0.9 m/s" } else { "0 m/s" }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} {}",
            self.table.title(),
            crate::vessels::title(self.vessel),
            self.current_label()
        )
    }
}

/// Why a fidelity search failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FidelityError {
    /// A LOS tuning file or its autopilot could not be built.
    #[error("LOS tuning")]
    Tuning(#[source] Box<crate::Error>),
    /// One benchmark run failed.
    #[error("{cell}, run {run}")]
    Run {
        /// The cell.
        cell: String,
        /// The run's settings.
        run: String,
        /// What failed.
        #[source]
        source: Box<RunError>,
    },
    /// A results file could not be written.
    #[error("results")]
    Write(#[source] Box<crate::Error>),
    /// Stopped by a request (Ctrl-C, SIGTERM) before every run was done.
    #[error(
        "interrupted: {kept} finished benchmark run(s) kept in {}; run the same command again to resume",
        dir.display()
    )]
    Interrupted {
        /// Runs kept.
        kept: usize,
        /// Where.
        dir: std::path::PathBuf,
    },
}

/// What failed inside one benchmark run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The environment refused a setting or a step.
    #[error("environment")]
    Env(#[from] helmsman_env::EnvError),
    /// The LOS cascade refused an input.
    #[error("LOS cascade")]
    Los(#[from] helmsman_los::LosError),
    /// A waypoint path or tracker could not be built or updated.
    #[error("path tracking")]
    Path(#[from] helmsman_path::PathError),
    /// The evaluation environment could not be built.
    #[error("evaluation environment")]
    Setup(#[source] Box<crate::Error>),
    /// No autopilot was built for the run's tuning and vessel.
    #[error("no {tuning} LOS autopilot for the {vessel}")]
    NoAutopilot {
        /// The tuning's name.
        tuning: &'static str,
        /// The vessel's name.
        vessel: &'static str,
    },
    /// The run never reported (a worker thread panicked).
    #[error("the run did not report")]
    Lost,
}

/// Scores every variant of `variants` in the twelve cells, one benchmark run per
/// distinct [`simulate::SimKey`], `threads` runs at a time (progress on stderr every
/// `progress_every` runs, 0 for none); `limits_of` gives each table's step budgets (the
/// search's are [`simulate::limits`]); with `kept`, finished runs are kept and taken from
/// it ([`simulate::run_all`]). Returns the variants best first ([`rank::rank`]).
///
/// # Errors
/// [`FidelityError`] for a tuning that cannot be built or a run that fails.
pub fn search(
    variants: &[variant::Variant],
    threads: usize,
    progress_every: usize,
    limits_of: &(dyn Fn(Table) -> [usize; 3] + Sync),
    kept: Option<&kept::KeptRuns>,
) -> Result<Vec<rank::Assessed>, FidelityError> {
    use std::collections::BTreeSet;
    let keys: BTreeSet<simulate::SimKey> = variants
        .iter()
        .flat_map(|v| CELLS.iter().map(|c| simulate::SimKey::of(v, *c)))
        .collect();
    // Runs in a fixed order: by key.
    let order: Vec<simulate::SimKey> = keys.into_iter().collect();
    let index: std::collections::HashMap<simulate::SimKey, usize> =
        order.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    let mut tunings: Vec<variant::Tuning> = variants.iter().map(|v| v.tuning).collect();
    tunings.sort();
    tunings.dedup();
    let vessels = [
        VesselKind::Mariner,
        VesselKind::Container,
        VesselKind::Tanker,
    ];
    let autopilots = simulate::Autopilots::build(&tunings, &vessels)?;
    if progress_every > 0 {
        eprintln!(
            "fidelity: {} variants × {} cells need {} distinct benchmark runs",
            variants.len(),
            CELLS.len(),
            order.len()
        );
    }
    let runs = simulate::run_all(
        &order,
        &autopilots,
        threads,
        progress_every,
        limits_of,
        kept,
    )?;
    let mut out: Vec<rank::Assessed> = variants
        .iter()
        .map(|v| {
            let scores = CELLS
                .iter()
                .map(|c| runs[index[&simulate::SimKey::of(v, *c)]].score(v.reward, v.time_limit))
                .collect();
            rank::assess(*v, &CELLS, scores)
        })
        .collect();
    rank::rank(&mut out);
    Ok(out)
}
