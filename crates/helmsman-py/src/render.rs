//! The `rgb_array` frame of an environment: the path, the vessel's trail and its outline,
//! drawn north-up (east to the right) on plotters' bitmap backend into an H×W×3 `u8`
//! buffer.
//!
//! The view is the bounding box of the trail and the vessel, widened to at least
//! [`MIN_SPAN_LPP`] ship lengths and by [`MARGIN`] on each side, then to the frame's
//! aspect ratio, so one metre is the same number of pixels in both directions. The
//! outline is drawn to scale (beam [`BEAM_LPP`]·L_pp) but at least [`MIN_OUTLINE_PX`]
//! pixels long and [`MIN_BEAM_PX`] wide, so that it stays visible on a view kilometres
//! wide.

use helmsman_env::PathGeometry;
use helmsman_path::Path as _;
use helmsman_vessel::Pose;
use plotters::prelude::*;

use crate::error::{BindError, BindResult};

/// The smallest span of the view, in ship lengths.
pub const MIN_SPAN_LPP: f64 = 20.0;
/// The margin around the trail and the vessel, as a share of the view's span.
pub const MARGIN: f64 = 0.1;
/// The beam of the drawn outline, as a share of L_pp (the three MSS models' beams are
/// 0.14–0.15 L_pp).
pub const BEAM_LPP: f64 = 0.15;
/// The smallest length of the drawn outline, pixels.
pub const MIN_OUTLINE_PX: f64 = 16.0;
/// The smallest beam of the drawn outline, pixels.
pub const MIN_BEAM_PX: f64 = 6.0;
/// Allowed frame sizes, pixels per side.
pub const SIZE_RANGE: std::ops::RangeInclusive<usize> = 16..=4096;
/// Points sampled along a curved path.
const PATH_SAMPLES: usize = 2048;

/// The sea.
pub const SEA: RGBColor = RGBColor(235, 243, 250);
/// The path.
pub const PATH: RGBColor = RGBColor(40, 40, 40);
/// The trail.
pub const TRAIL: RGBColor = RGBColor(30, 110, 230);
/// The vessel's hull.
pub const HULL: RGBColor = RGBColor(210, 40, 30);

/// A frame size, checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameSize {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
}

impl FrameSize {
    /// Checks that both sides are within [`SIZE_RANGE`].
    pub fn new(width: usize, height: usize) -> BindResult<Self> {
        for (field, v) in [("render_width", width), ("render_height", height)] {
            if !SIZE_RANGE.contains(&v) {
                return Err(BindError::Range {
                    field,
                    value: v as f64,
                    allowed: "an integer number of pixels in [16, 4096]",
                });
            }
        }
        Ok(Self { width, height })
    }
}

/// The mapping from NED metres to pixels: `col = (east − east0)·k`, `row = (north0 − north)·k`.
#[derive(Debug, Clone, Copy)]
struct View {
    north0: f64,
    east0: f64,
    k: f64,
}

impl View {
    /// The view of the points `pts` ([north, east]) for a vessel of length `length`.
    fn fit(pts: &[[f64; 2]], length: f64, size: FrameSize) -> Self {
        let (mut n_lo, mut n_hi, mut e_lo, mut e_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in pts.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
            n_lo = n_lo.min(p[0]);
            n_hi = n_hi.max(p[0]);
            e_lo = e_lo.min(p[1]);
            e_hi = e_hi.max(p[1]);
        }
        if n_lo > n_hi {
            (n_lo, n_hi, e_lo, e_hi) = (0.0, 0.0, 0.0, 0.0);
        }
        let min_span = MIN_SPAN_LPP * length;
        let widen = |lo: f64, hi: f64| {
            let mid = 0.5 * (lo + hi);
            let half = 0.5 * (hi - lo).max(min_span) * (1.0 + 2.0 * MARGIN);
            (mid, half)
        };
        let (n_mid, mut n_half) = widen(n_lo, n_hi);
        let (e_mid, mut e_half) = widen(e_lo, e_hi);
        let (w, h) = (size.width as f64, size.height as f64);
        // Equal scale on both axes: widen the side that is short for the frame's aspect.
        if e_half / n_half < w / h {
            e_half = n_half * w / h;
        } else {
            n_half = e_half * h / w;
        }
        Self {
            north0: n_mid + n_half,
            east0: e_mid - e_half,
            k: w / (2.0 * e_half),
        }
    }

    /// The pixel (column, row) of a point, as reals.
    fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[1] - self.east0) * self.k, (self.north0 - p[0]) * self.k]
    }
}

/// Clips the segment a–b (pixels) to the rectangle [lo, hi]² (Liang–Barsky), or `None`
/// if it lies outside.
fn clip(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for axis in 0..2 {
        for (p, q) in [
            (-d[axis], a[axis] - lo[axis]),
            (d[axis], hi[axis] - a[axis]),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
    }
    (t0 <= t1).then(|| {
        (
            [a[0] + t0 * d[0], a[1] + t0 * d[1]],
            [a[0] + t1 * d[0], a[1] + t1 * d[1]],
        )
    })
}

/// The polyline `pts` (NED) as pixel runs clipped to the frame (plus a border of a few
/// pixels, so that thick lines reach the edge).
fn pixel_runs(pts: &[[f64; 2]], view: &View, size: FrameSize) -> Vec<Vec<(i32, i32)>> {
    let lo = [-4.0, -4.0];
    let hi = [size.width as f64 + 4.0, size.height as f64 + 4.0];
    let round = |p: [f64; 2]| (p[0].round() as i32, p[1].round() as i32);
    let mut runs: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut open = false;
    for w in pts.windows(2) {
        let (a, b) = (view.px(w[0]), view.px(w[1]));
        if !(a.iter().chain(&b).all(|v| v.is_finite())) {
            open = false;
            continue;
        }
        match clip(a, b, lo, hi) {
            Some((ca, cb)) => {
                if !open {
                    runs.push(vec![round(ca)]);
                }
                if let Some(run) = runs.last_mut() {
                    run.push(round(cb));
                }
                // A segment cut at its end leaves the frame: the next one starts anew.
                open = cb == b;
            }
            None => open = false,
        }
    }
    runs
}

/// The points of the path, [north, east].
fn path_points(geometry: &PathGeometry) -> Vec<[f64; 2]> {
    match geometry {
        PathGeometry::Straight(p, _) => p.waypoints().to_vec(),
        PathGeometry::Curved(p) => {
            let (a, b) = p.range();
            (0..=PATH_SAMPLES)
                .map(|i| p.position(a + (b - a) * i as f64 / PATH_SAMPLES as f64))
                .collect()
        }
    }
}

/// The hull outline at `pose` (NED): a pointed bow, straight sides and a square stern.
fn outline(pose: &Pose, length: f64, view: &View) -> Vec<(i32, i32)> {
    let l = length.max(MIN_OUTLINE_PX / view.k);
    let b = (BEAM_LPP * l).max(MIN_BEAM_PX / view.k);
    let body = [
        [0.5 * l, 0.0],
        [0.2 * l, 0.5 * b],
        [-0.5 * l, 0.5 * b],
        [-0.5 * l, -0.5 * b],
        [0.2 * l, -0.5 * b],
    ];
    let (s, c) = pose.psi.sin_cos();
    body.iter()
        .map(|q| {
            let ned = [
                pose.north + c * q[0] - s * q[1],
                pose.east + s * q[0] + c * q[1],
            ];
            let p = view.px(ned);
            (p[0].round() as i32, p[1].round() as i32)
        })
        .collect()
}

fn draw_error<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> BindError {
    BindError::Render {
        message: e.to_string(),
    }
}

/// The frame (H×W×3, row-major, RGB) of the path `geometry`, the trail `trail`
/// ([north, east] per step) and a vessel of length `length` m at `pose`.
pub fn frame(
    geometry: &PathGeometry,
    trail: &[[f64; 2]],
    pose: &Pose,
    length: f64,
    size: FrameSize,
) -> BindResult<Vec<u8>> {
    let mut pts = trail.to_vec();
    pts.push([pose.north, pose.east]);
    let view = View::fit(&pts, length, size);
    let mut buf = vec![0_u8; size.width * size.height * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (size.width as u32, size.height as u32))
            .into_drawing_area();
        root.fill(&SEA).map_err(draw_error)?;
        for run in pixel_runs(&path_points(geometry), &view, size) {
            root.draw(&PathElement::new(run, PATH.stroke_width(2)))
                .map_err(draw_error)?;
        }
        for run in pixel_runs(trail, &view, size) {
            root.draw(&PathElement::new(run, TRAIL.stroke_width(2)))
                .map_err(draw_error)?;
        }
        if pose.north.is_finite() && pose.east.is_finite() && pose.psi.is_finite() {
            let hull = outline(pose, length, &view);
            root.draw(&Polygon::new(hull.clone(), HULL.filled()))
                .map_err(draw_error)?;
            let mut closed = hull;
            closed.push(closed[0]);
            root.draw(&PathElement::new(closed, BLACK.stroke_width(1)))
                .map_err(draw_error)?;
        }
        root.present().map_err(draw_error)?;
    }
    Ok(buf)
}
