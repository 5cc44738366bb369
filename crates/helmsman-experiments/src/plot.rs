//! SVG figures: re-exports [`helmsman_plot`] (`Figure`, `Panel`, `Series`, `Style`).
//!
//! ```text
//! use helmsman_experiments::plot::{Figure, Panel, Series};
//! Figure::new(vec![Panel::new("Trajectory", "east [m]", "north [m]").equal_aspect()
//!     .with(Series::line("vessel", &east, &north))]).write_svg("out.svg")?;
//! ```

pub use helmsman_plot::*;
