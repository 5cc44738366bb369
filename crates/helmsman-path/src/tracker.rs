//! Stateful trackers that turn a vessel position and velocity into a [`PathFrame`].

use helmsman_frames::Vec2;

use crate::PathError;
use crate::frame::{PathFrame, path_relative_velocity};
use crate::path::Path;
use crate::projection::{ProjectionOptions, project_global, project_local};
use crate::waypoint::WaypointPath;

/// A tracker follows one vessel along one path; its state (warm start, active segment)
/// lives here, never in the path.
pub trait Tracker: Send + std::fmt::Debug {
    /// Path-frame quantities for a vessel at `p` (NED, m) with velocity `p_dot` (NED, m/s).
    ///
    /// # Errors
    /// [`PathError::NonFiniteInput`] for non-finite `p` or `p_dot` (the state is left
    /// unchanged), [`PathError::DegenerateTangent`] where the path tangent vanishes,
    /// [`PathError::Numerical`] on overflow.
    fn update(&mut self, p: Vec2, p_dot: Vec2) -> Result<PathFrame, PathError>;

    /// Forgets the state: the next update starts from scratch (first segment / cold projection).
    fn reset(&mut self);

    /// Starts the next update near path parameter `omega` (clamped to the range): the
    /// projection tracker warm-starts Newton there; the waypoint tracker makes the segment
    /// containing `omega` active and clears `finished`. Use it to place a vessel on the
    /// path mid-way (e.g. a random spawn) without a global search.
    ///
    /// # Errors
    /// [`PathError::NonFiniteInput`] if `omega` is not finite (the state is left unchanged).
    fn warm_start(&mut self, omega: f64) -> Result<(), PathError>;

    /// The tracked path.
    fn path(&self) -> &dyn Path;
}

fn check_inputs(p: Vec2, p_dot: Vec2) -> Result<(), PathError> {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(PathError::NonFiniteInput {
            what: "position",
            value: p,
        });
    }
    if !(p_dot[0].is_finite() && p_dot[1].is_finite()) {
        return Err(PathError::NonFiniteInput {
            what: "velocity",
            value: p_dot,
        });
    }
    Ok(())
}

fn check_parameter(omega: f64) -> Result<(), PathError> {
    if omega.is_finite() {
        Ok(())
    } else {
        Err(PathError::NonFiniteInput {
            what: "path parameter",
            value: [omega, omega],
        })
    }
}

fn check_frame(frame: PathFrame) -> Result<PathFrame, PathError> {
    let vals = [
        frame.omega,
        frame.p_d[0],
        frame.p_d[1],
        frame.gamma_p,
        frame.dgamma_domega,
        frame.path_speed,
        frame.eps[0],
        frame.eps[1],
        frame.eps_dot[0],
        frame.eps_dot[1],
        frame.omega_dot,
        frame.gamma_p_dot,
    ];
    if vals.iter().all(|v| v.is_finite()) {
        Ok(frame)
    } else {
        Err(PathError::Numerical {
            what: "path-frame quantities",
        })
    }
}

/// Straight-line waypoint tracking (thesis eqs. 2.40–2.42): ε is measured from the
/// active segment's start waypoint p_k, and the tracker switches to the next segment
/// when the along-track distance x_e reaches the segment length, or — if an acceptance
/// radius R is set — as soon as the vessel is within R of the segment's end waypoint.
/// Passing the end of the last segment sets `finished` (sticky until [`Tracker::reset`]).
#[derive(Debug, Clone)]
pub struct WaypointTracker {
    path: WaypointPath,
    acceptance_radius: Option<f64>,
    segment: usize,
    finished: bool,
}

impl WaypointTracker {
    /// A tracker on `path` starting at segment 0. `acceptance_radius` (m) enables the
    /// circle-of-acceptance switching rule in addition to the along-track rule.
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] unless the radius is finite and > 0.
    pub fn new(path: WaypointPath, acceptance_radius: Option<f64>) -> Result<Self, PathError> {
        if let Some(r) = acceptance_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(PathError::InvalidOption {
                    name: "acceptance_radius",
                    value: r,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(Self {
            path,
            acceptance_radius,
            segment: 0,
            finished: false,
        })
    }

    /// The active segment index.
    #[must_use]
    pub fn active_segment(&self) -> usize {
        self.segment
    }

    /// The waypoint path.
    #[must_use]
    pub fn waypoint_path(&self) -> &WaypointPath {
        &self.path
    }
}

impl Tracker for WaypointTracker {
    fn update(&mut self, p: Vec2, p_dot: Vec2) -> Result<PathFrame, PathError> {
        check_inputs(p, p_dot)?;
        let segs = self.path.segments();
        let mut k = self.segment;
        let mut finished = self.finished;
        loop {
            let seg = &segs[k];
            let e = seg.errors(p);
            let in_circle = self
                .acceptance_radius
                .is_some_and(|r| (p[0] - seg.end[0]).hypot(p[1] - seg.end[1]) <= r);
            if e[0] >= seg.length || in_circle {
                if k + 1 < segs.len() {
                    k += 1;
                    continue;
                }
                finished = true;
            }
            break;
        }
        let seg = &segs[k];
        let eps = seg.errors(p);
        let eps_dot = helmsman_frames::ned_to_path(seg.gamma_p, p_dot);
        let (lo, hi) = self.path.range();
        let omega_raw = seg.omega_start + eps[0];
        let omega = omega_raw.clamp(lo, hi);
        // like the projection tracker: ω̇ = 0 while ω is pinned at a range end and the
        // vessel moves further out
        let pinned = (omega_raw >= hi && eps_dot[0] > 0.0) || (omega_raw <= lo && eps_dot[0] < 0.0);
        let frame = check_frame(PathFrame {
            omega,
            p_d: seg.start,
            gamma_p: seg.gamma_p,
            dgamma_domega: 0.0,
            path_speed: 1.0,
            eps,
            eps_dot,
            omega_dot: if pinned { 0.0 } else { eps_dot[0] },
            gamma_p_dot: 0.0,
            segment: Some(k),
            finished,
        })?;
        self.segment = k;
        self.finished = finished;
        Ok(frame)
    }

    fn reset(&mut self) {
        self.segment = 0;
        self.finished = false;
    }

    fn warm_start(&mut self, omega: f64) -> Result<(), PathError> {
        check_parameter(omega)?;
        self.segment = self.path.segment_at(omega);
        self.finished = false;
        Ok(())
    }

    fn path(&self) -> &dyn Path {
        &self.path
    }
}

/// Closest-point tracking on any [`Path`] by Newton projection (eqs. 2.48–2.58).
///
/// The first update (and the first after [`Tracker::reset`]) projects globally (coarse
/// search over the whole range, then Newton); later updates warm-start Newton from the
/// previous ω so the frame stays on the local branch of the path (thesis Fig. 16).
/// `finished` is set while ω is pinned at the end of the range with the vessel at or
/// past it (x_e ≥ 0).
#[derive(Debug)]
pub struct ProjectionTracker<P: Path = Box<dyn Path>> {
    path: P,
    options: ProjectionOptions,
    omega: Option<f64>,
}

impl<P: Path> ProjectionTracker<P> {
    /// A tracker on `path`.
    ///
    /// # Errors
    /// [`PathError::InvalidOption`] for invalid options.
    pub fn new(path: P, options: ProjectionOptions) -> Result<Self, PathError> {
        options.validate()?;
        Ok(Self {
            path,
            options,
            omega: None,
        })
    }

    /// The warm-start parameter (ω of the last update), if any.
    #[must_use]
    pub fn omega(&self) -> Option<f64> {
        self.omega
    }

    /// Sets the warm start explicitly (clamped to the range); `None` forces a cold projection.
    pub fn set_omega(&mut self, omega: Option<f64>) {
        self.omega = omega
            .filter(|w| w.is_finite())
            .map(|w| self.path.clamp_parameter(w));
    }

    /// The projection options.
    #[must_use]
    pub fn options(&self) -> &ProjectionOptions {
        &self.options
    }

    /// The tracked path, with its concrete type.
    #[must_use]
    pub fn inner(&self) -> &P {
        &self.path
    }
}

impl<P: Path> Tracker for ProjectionTracker<P> {
    fn update(&mut self, p: Vec2, p_dot: Vec2) -> Result<PathFrame, PathError> {
        check_inputs(p, p_dot)?;
        let proj = match self.omega {
            Some(w) => project_local(&self.path, p, w, &self.options)?,
            None => project_global(&self.path, p, &self.options)?,
        };
        let pt = proj.point;
        let s2 = pt.d1[0] * pt.d1[0] + pt.d1[1] * pt.d1[1];
        let speed = s2.sqrt();
        if speed.is_nan() || speed <= 1e-12 {
            return Err(PathError::DegenerateTangent { omega: pt.omega });
        }
        let gamma_p = pt.gamma_p();
        let dgamma = pt.dgamma_domega();
        let r = [p[0] - pt.position[0], p[1] - pt.position[1]];
        let eps = helmsman_frames::ned_to_path(gamma_p, r);
        // rate of the closest point: d/dt[(p − p_d)·p_d'] = 0
        let along = p_dot[0] * pt.d1[0] + p_dot[1] * pt.d1[1];
        let denom = s2 - (r[0] * pt.d2[0] + r[1] * pt.d2[1]);
        let mut omega_dot = if denom > 1e-9 * s2 {
            along / denom
        } else {
            // at or beyond the centre of curvature the closest point is not unique:
            // use the tangential rate
            along / s2
        };
        let (lo, hi) = self.path.range();
        let pinned_hi = pt.omega >= hi && omega_dot > 0.0;
        let pinned_lo = pt.omega <= lo && omega_dot < 0.0;
        if pinned_hi || pinned_lo {
            omega_dot = 0.0;
        }
        let gamma_p_dot = dgamma * omega_dot;
        let p_d_dot = [pt.d1[0] * omega_dot, pt.d1[1] * omega_dot];
        let eps_dot = path_relative_velocity(gamma_p, gamma_p_dot, r, p_dot, p_d_dot);
        let frame = check_frame(PathFrame {
            omega: pt.omega,
            p_d: pt.position,
            gamma_p,
            dgamma_domega: dgamma,
            path_speed: speed,
            eps,
            eps_dot,
            omega_dot,
            gamma_p_dot,
            segment: self.path.segment_index(pt.omega),
            finished: pt.omega >= hi && eps[0] >= 0.0,
        })?;
        self.omega = Some(pt.omega);
        Ok(frame)
    }

    fn reset(&mut self) {
        self.omega = None;
    }

    fn warm_start(&mut self, omega: f64) -> Result<(), PathError> {
        check_parameter(omega)?;
        self.omega = Some(self.path.clamp_parameter(omega));
        Ok(())
    }

    fn path(&self) -> &dyn Path {
        &self.path
    }
}

/// Either tracker behind one type, for code that picks the path kind at run time.
#[derive(Debug)]
pub enum PathTracker {
    /// Straight-line waypoint tracking with segment switching.
    Waypoint(WaypointTracker),
    /// Closest-point projection on any path.
    Projection(ProjectionTracker<Box<dyn Path>>),
}

impl PathTracker {
    /// Waypoint tracking on `path` (see [`WaypointTracker::new`]).
    ///
    /// # Errors
    /// As [`WaypointTracker::new`].
    pub fn waypoint(path: WaypointPath, acceptance_radius: Option<f64>) -> Result<Self, PathError> {
        Ok(Self::Waypoint(WaypointTracker::new(
            path,
            acceptance_radius,
        )?))
    }

    /// Projection tracking on any path (see [`ProjectionTracker::new`]).
    ///
    /// # Errors
    /// As [`ProjectionTracker::new`].
    pub fn projection(
        path: impl Path + 'static,
        options: ProjectionOptions,
    ) -> Result<Self, PathError> {
        Ok(Self::Projection(ProjectionTracker::new(
            Box::new(path) as Box<dyn Path>,
            options,
        )?))
    }
}

impl Tracker for PathTracker {
    fn update(&mut self, p: Vec2, p_dot: Vec2) -> Result<PathFrame, PathError> {
        match self {
            Self::Waypoint(t) => t.update(p, p_dot),
            Self::Projection(t) => t.update(p, p_dot),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Waypoint(t) => t.reset(),
            Self::Projection(t) => t.reset(),
        }
    }

    fn warm_start(&mut self, omega: f64) -> Result<(), PathError> {
        match self {
            Self::Waypoint(t) => t.warm_start(omega),
            Self::Projection(t) => t.warm_start(omega),
        }
    }

    fn path(&self) -> &dyn Path {
        match self {
            Self::Waypoint(t) => t.path(),
            Self::Projection(t) => t.path(),
        }
    }
}
