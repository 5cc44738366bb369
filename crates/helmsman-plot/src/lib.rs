//! A small SVG line-chart writer for Helmsman's results.
//!
//! Figures are grids of panels; each panel has a title, labelled axes (put the unit in
//! the label) and any number of series: lines, dashed lines, markers, and shaded bands
//! (e.g. mean ± one standard deviation over seeds). Map panels can keep an equal
//! aspect ratio so that paths are drawn undistorted. Non-finite points are skipped.
//!
//! ```
//! use helmsman_plot::{Figure, Panel, Series};
//! let t: Vec<f64> = (0..100).map(f64::from).collect();
//! let y: Vec<f64> = t.iter().map(|t| (t / 10.0).sin()).collect();
//! let fig = Figure::new(vec![Panel::new("Sine", "time [s]", "value [-]")
//!     .with(Series::line("sin(t/10)", &t, &y))]);
//! let dir = std::env::temp_dir().join("helmsman-plot-doc");
//! std::fs::create_dir_all(&dir).unwrap();
//! fig.write_svg(dir.join("sine.svg")).unwrap();
//! ```

use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Errors from writing a figure.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The drawing backend failed (e.g. the file could not be written).
    #[error("could not draw {}: {source}", path.display())]
    Draw {
        /// Output path.
        path: std::path::PathBuf,
        /// The backend's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A series had x and y of different lengths.
    #[error("series `{label}` has {x} x values but {y} y values")]
    Length {
        /// Series label.
        label: String,
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Circle markers.
    Markers,
    /// Shaded band between `y` (lower) and `upper`.
    Band,
}

/// One data series of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (the lower edge for bands).
    pub y: Vec<f64>,
    /// Upper edge for bands.
    pub upper: Vec<f64>,
    /// Drawing style.
    pub style: Style,
    /// Palette index; `None` picks the next colour.
    pub color: Option<usize>,
}

impl Series {
    fn new(label: &str, x: &[f64], y: &[f64], style: Style) -> Self {
        Self {
            label: label.to_owned(),
            x: x.to_vec(),
            y: y.to_vec(),
            upper: Vec::new(),
            style,
            color: None,
        }
    }
    /// A solid line.
    #[must_use]
    pub fn line(label: &str, x: &[f64], y: &[f64]) -> Self {
        Self::new(label, x, y, Style::Line)
    }
    /// A dashed line.
    #[must_use]
    pub fn dashed(label: &str, x: &[f64], y: &[f64]) -> Self {
        Self::new(label, x, y, Style::Dashed)
    }
    /// Circle markers.
    #[must_use]
    pub fn markers(label: &str, x: &[f64], y: &[f64]) -> Self {
        Self::new(label, x, y, Style::Markers)
    }
    /// A shaded band between `lower` and `upper`.
    #[must_use]
    pub fn band(label: &str, x: &[f64], lower: &[f64], upper: &[f64]) -> Self {
        let mut s = Self::new(label, x, lower, Style::Band);
        s.upper = upper.to_vec();
        s
    }
    /// Uses palette colour `i` (so related series share a colour).
    #[must_use]
    pub fn color(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }

    /// The line through the points as runs of connected points: a run breaks at a
    /// non-finite point, and with a `band` (lo, hi) each segment is clipped to it (a
    /// segment leaving the band ends its run at the crossing, one coming back starts a
    /// new run there), so nothing outside a fixed y range is drawn at its edge.
    fn line_runs(&self, ys: &[f64], band: Option<(f64, f64)>) -> Vec<Vec<(f64, f64)>> {
        let (lo, hi) = band.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut current: Vec<(f64, f64)> = Vec::new();
        let mut prev: Option<(f64, f64)> = None;
        let flush = |current: &mut Vec<(f64, f64)>, runs: &mut Vec<Vec<(f64, f64)>>| {
            if !current.is_empty() {
                runs.push(std::mem::take(current));
            }
        };
        for (&x, &y) in self.x.iter().zip(ys) {
            if !(x.is_finite() && y.is_finite()) {
                flush(&mut current, &mut runs);
                prev = None;
                continue;
            }
            let Some((x0, y0)) = prev else {
                if (lo..=hi).contains(&y) {
                    current.push((x, y));
                }
                prev = Some((x, y));
                continue;
            };
            // Clip the segment (x0, y0)–(x, y) to lo ≤ y ≤ hi (parameter t in [0, 1]).
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            let dy = y - y0;
            if dy == 0.0 {
                if !(lo..=hi).contains(&y) {
                    t0 = 1.0;
                    t1 = 0.0;
                }
            } else {
                let (ta, tb) = ((lo - y0) / dy, (hi - y0) / dy);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
            if t0 <= t1 {
                let at = |t: f64| (x0 + t * (x - x0), (y0 + t * dy).clamp(lo, hi));
                if t0 > 0.0 {
                    flush(&mut current, &mut runs);
                    current.push(at(t0));
                } else if current.is_empty() {
                    current.push((x0, y0));
                }
                current.push(if t1 < 1.0 { at(t1) } else { (x, y) });
                if t1 < 1.0 {
                    flush(&mut current, &mut runs);
                }
            } else {
                flush(&mut current, &mut runs);
            }
            prev = Some((x, y));
        }
        flush(&mut current, &mut runs);
        runs
    }

    fn finite_points(&self, ys: &[f64]) -> Vec<(f64, f64)> {
        self.x
            .iter()
            .zip(ys)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(&x, &y)| (x, y))
            .collect()
    }
}

/// One chart of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Keep one metre on x as long as one metre on y (map views).
    pub equal_aspect: bool,
    /// Fixed y range instead of the data range.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    /// A panel with a title and axis labels.
    #[must_use]
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.to_owned(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            series: Vec::new(),
            equal_aspect: false,
            y_range: None,
        }
    }
    /// Adds a series.
    #[must_use]
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
    /// Keeps an equal aspect ratio (for paths drawn as maps).
    #[must_use]
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }
    /// Fixes the y range.
    #[must_use]
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    fn ranges(&self, w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
        let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut yr = xr;
        for s in &self.series {
            for ys in [&s.y, &s.upper] {
                for (x, y) in s.finite_points(ys) {
                    xr = (xr.0.min(x), xr.1.max(x));
                    yr = (yr.0.min(y), yr.1.max(y));
                }
            }
        }
        let fix = |r: (f64, f64)| {
            if !r.0.is_finite() {
                (0.0, 1.0)
            } else if r.1 - r.0 < 1e-12 {
                (r.0 - 1.0, r.1 + 1.0)
            } else {
                let pad = 0.04 * (r.1 - r.0);
                (r.0 - pad, r.1 + pad)
            }
        };
        let (mut xr, mut yr) = (fix(xr), fix(yr));
        if let Some(r) = self.y_range {
            yr = r;
        }
        if self.equal_aspect {
            // Plot area roughly w × h pixels: widen whichever axis is too short.
            let (sx, sy) = ((xr.1 - xr.0) / w, (yr.1 - yr.0) / h);
            if sx > sy {
                let c = 0.5 * (yr.0 + yr.1);
                let half = 0.5 * sx * h;
                yr = (c - half, c + half);
            } else {
                let c = 0.5 * (xr.0 + xr.1);
                let half = 0.5 * sy * w;
                xr = (c - half, c + half);
            }
        }
        (xr, yr)
    }
}

/// A grid of panels written as one SVG file.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Number of columns (default 1).
    pub columns: usize,
    /// Size of one panel in pixels (default 760 × 380).
    pub panel_size: (u32, u32),
    /// Optional caption over the whole figure.
    pub caption: Option<String>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(90, 90, 90),
];

impl Figure {
    /// A one-column figure of `panels`.
    #[must_use]
    pub fn new(panels: Vec<Panel>) -> Self {
        Self {
            panels,
            columns: 1,
            panel_size: (760, 380),
            caption: None,
        }
    }
    /// Sets the number of columns.
    #[must_use]
    pub fn columns(mut self, n: usize) -> Self {
        self.columns = n.max(1);
        self
    }
    /// Sets the size of one panel in pixels.
    #[must_use]
    pub fn panel_size(mut self, w: u32, h: u32) -> Self {
        self.panel_size = (w.max(100), h.max(100));
        self
    }
    /// Sets a caption drawn over the figure.
    #[must_use]
    pub fn caption(mut self, c: &str) -> Self {
        self.caption = Some(c.to_owned());
        self
    }

    /// Writes the figure as SVG, atomically: drawn in memory, written to a temporary
    /// file beside `path` (`.<name>.tmp-<pid>`), synced and renamed over `path`, so that
    /// a failed or killed write leaves the previous figure, never a torn one.
    ///
    /// # Errors
    /// [`PlotError::Length`] for a series of mismatched lengths, [`PlotError::Draw`]
    /// when drawing or writing fails (the temporary file is removed).
    pub fn write_svg(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        let mut text = String::new();
        self.draw(&mut text, path)?;
        write_atomic(path, text.as_bytes()).map_err(|e| PlotError::Draw {
            path: path.to_path_buf(),
            source: e.into(),
        })
    }

    /// The figure as SVG text, drawn in memory (`name` names it in errors).
    ///
    /// # Errors
    /// [`PlotError::Length`] for a series of mismatched lengths, [`PlotError::Draw`]
    /// when drawing fails.
    pub fn to_svg(&self, name: impl AsRef<Path>) -> Result<String, PlotError> {
        let mut text = String::new();
        self.draw(&mut text, name.as_ref())?;
        Ok(text)
    }

    /// Draws the figure as SVG into `text` (`path` names it in errors).
    fn draw(&self, text: &mut String, path: &Path) -> Result<(), PlotError> {
        for p in &self.panels {
            for s in &p.series {
                let bad = s.x.len() != s.y.len()
                    || (s.style == Style::Band && s.upper.len() != s.x.len());
                if bad {
                    return Err(PlotError::Length {
                        label: s.label.clone(),
                        x: s.x.len(),
                        y: s.y.len(),
                    });
                }
            }
        }
        let err = |e: Box<dyn std::error::Error + Send + Sync>| PlotError::Draw {
            path: path.to_path_buf(),
            source: e,
        };
        let n = self.panels.len().max(1);
        let cols = self.columns.min(n);
        let rows = n.div_ceil(cols);
        let cap_h = if self.caption.is_some() { 40 } else { 0 };
        let (pw, ph) = self.panel_size;
        let size = (pw * cols as u32, ph * rows as u32 + cap_h);
        let root = SVGBackend::with_string(text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.into()))?;
        let body = if let Some(c) = &self.caption {
            let (top, rest) = root.split_vertically(cap_h);
            top.titled(c, ("sans-serif", 22))
                .map_err(|e| err(e.into()))?;
            rest
        } else {
            root.clone()
        };
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area, (pw, ph)).map_err(err)?;
        }
        root.present().map_err(|e| err(e.into()))?;
        Ok(())
    }
}

/// Writes `bytes` to `path` through a temporary file beside it (synced, then renamed
/// over `path`); the temporary file is removed when the write fails.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(
    panel: &Panel,
    area: &Area<'_>,
    (pw, ph): (u32, u32),
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let (xr, yr) = panel.ranges(f64::from(pw) - 90.0, f64::from(ph) - 90.0);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut next = 0usize;
    let mut any_label = false;
    for s in &panel.series {
        let ci = s.color.unwrap_or_else(|| {
            let c = next;
            next += 1;
            c
        });
        let color = PALETTE[ci % PALETTE.len()];
        let pts = s.finite_points(&s.y);
        let anno = match s.style {
            Style::Line | Style::Dashed => {
                // One series per connected run; the last one drawn carries the legend
                // entry (an empty run when nothing is visible).
                let mut runs = s.line_runs(&s.y, panel.y_range);
                let labelled = runs.pop().unwrap_or_default();
                for run in runs {
                    if s.style == Style::Line {
                        chart.draw_series(LineSeries::new(run, color.stroke_width(2)))?;
                    } else {
                        chart.draw_series(DashedLineSeries::new(
                            run,
                            6,
                            4,
                            color.stroke_width(2),
                        ))?;
                    }
                }
                if s.style == Style::Line {
                    chart.draw_series(LineSeries::new(labelled, color.stroke_width(2)))?
                } else {
                    chart.draw_series(DashedLineSeries::new(
                        labelled,
                        6,
                        4,
                        color.stroke_width(2),
                    ))?
                }
            }
            Style::Markers => {
                chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))?
            }
            Style::Band => {
                let upper = s.finite_points(&s.upper);
                let mut poly = pts;
                poly.extend(upper.into_iter().rev());
                chart.draw_series(std::iter::once(Polygon::new(poly, color.mix(0.2).filled())))?
            }
        };
        if !s.label.is_empty() {
            any_label = true;
            let style = s.style;
            anno.label(s.label.as_str())
                .legend(move |(x, y)| match style {
                    Style::Band => {
                        Rectangle::new([(x, y - 5), (x + 20, y + 5)], color.mix(0.2).filled())
                            .into_dyn()
                    }
                    Style::Markers => Circle::new((x + 10, y), 4, color.filled()).into_dyn(),
                    _ => PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        .into_dyn(),
                });
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[Vec<(f64, f64)>], b: &[Vec<(f64, f64)>]) -> bool {
        a.len() == b.len()
            && a.iter().zip(b).all(|(r, q)| {
                r.len() == q.len()
                    && r.iter()
                        .zip(q)
                        .all(|(p, o)| (p.0 - o.0).abs() < 1e-12 && (p.1 - o.1).abs() < 1e-12)
            })
    }

    #[test]
    fn line_runs_break_at_gaps_and_clip_to_the_band() {
        let s = Series::line(
            "",
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            &[0.0, 10.0, 30.0, 10.0, 0.0],
        );
        let runs = s.line_runs(&s.y, Some((-20.0, 20.0)));
        let want = vec![
            vec![(0.0, 0.0), (1.0, 10.0), (1.5, 20.0)],
            vec![(2.5, 20.0), (3.0, 10.0), (4.0, 0.0)],
        ];
        assert!(close(&runs, &want), "{runs:?}");
        // Without a band the same data is one run.
        assert_eq!(s.line_runs(&s.y, None).len(), 1);
        // A gap breaks the line instead of bridging it.
        let s = Series::line("", &[0.0, 1.0, 2.0, 3.0], &[0.0, f64::NAN, 1.0, 2.0]);
        let want = vec![vec![(0.0, 0.0)], vec![(2.0, 1.0), (3.0, 2.0)]];
        assert!(close(&s.line_runs(&s.y, None), &want));
        // A segment crossing the whole band keeps only its middle; data outside is dropped.
        let s = Series::line("", &[0.0, 1.0, 2.0], &[-30.0, 30.0, 40.0]);
        let want = vec![vec![(1.0 / 6.0, -20.0), (5.0 / 6.0, 20.0)]];
        assert!(close(&s.line_runs(&s.y, Some((-20.0, 20.0))), &want));
    }

    #[test]
    fn writes_svg_with_labels_and_skips_nan() {
        let dir = std::env::temp_dir().join(format!("helmsman-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp dir");
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, f64::NAN, 4.0, 9.0];
        let fig = Figure::new(vec![
            Panel::new("Path", "east [m]", "north [m]")
                .equal_aspect()
                .with(Series::dashed("desired", &x, &x))
                .with(Series::line("vessel", &x, &y)),
            Panel::new("Band", "episode [-]", "return [-]")
                .with(Series::band("±1 sd", &x, &[0.0; 4], &[1.0; 4]))
                .with(Series::markers("mean", &x, &[0.5; 4])),
        ])
        .columns(2)
        .caption("test");
        let p = dir.join("f.svg");
        fig.write_svg(&p).expect("write");
        let svg = std::fs::read_to_string(&p).expect("read");
        assert!(svg.starts_with("<svg"));
        for needle in [
            "east [m]",
            "north [m]",
            "desired",
            "vessel",
            "±1 sd",
            "test",
        ] {
            assert!(svg.contains(needle), "missing {needle}");
        }
        assert!(!svg.contains("NaN"));
        assert_eq!(
            fig.to_svg(&p).expect("draw"),
            svg,
            "to_svg is the file's text"
        );
    }

    #[test]
    fn length_mismatch_is_an_error() {
        let fig = Figure::new(vec![Panel::new("a", "x", "y").with(Series::line(
            "bad",
            &[0.0, 1.0],
            &[0.0],
        ))]);
        let e = fig
            .write_svg(std::env::temp_dir().join("helmsman-never.svg"))
            .expect_err("must fail");
        assert!(matches!(e, PlotError::Length { x: 2, y: 1, .. }));
    }

    #[test]
    fn an_unwritable_file_is_an_error_with_its_cause() {
        use std::error::Error as _;
        let fig = Figure::new(vec![Panel::new("a", "x", "y").with(Series::line(
            "ok",
            &[0.0, 1.0],
            &[0.0, 1.0],
        ))]);
        let out = std::env::temp_dir().join("helmsman-no-such-dir/x/fig.svg");
        let e = fig.write_svg(&out).expect_err("must fail");
        assert!(
            matches!(&e, PlotError::Draw { path, .. } if *path == out),
            "{e}"
        );
        assert!(e.source().is_some(), "{e}");
    }

    #[test]
    fn equal_aspect_matches_scales() {
        let p = Panel::new("m", "e", "n").equal_aspect().with(Series::line(
            "",
            &[0.0, 1000.0],
            &[0.0, 10.0],
        ));
        let ((x0, x1), (y0, y1)) = p.ranges(600.0, 300.0);
        let (sx, sy) = ((x1 - x0) / 600.0, (y1 - y0) / 300.0);
        assert!((sx - sy).abs() < 1e-9 * sx);
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
