//! Path-frame quantities of a vessel (thesis eqs. 2.52–2.58).

use helmsman_frames::{Vec2, ned_to_path};
use serde::{Deserialize, Serialize};

/// Where a vessel is relative to the path, and how fast that changes.
///
/// Path frame: origin `p_d`, x axis along the path direction γ_p, y axis to its right
/// (starboard). See `docs/conventions.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathFrame {
    /// Path parameter ω of the frame's reference point (unit of the path's parameter;
    /// m of arc length for waypoint paths). Always inside the path's range.
    pub omega: f64,
    /// Origin of the path frame in NED, m: the closest point p_d(ω) for projection
    /// tracking; the active segment's start waypoint p_k for waypoint tracking (eq. 2.42).
    pub p_d: Vec2,
    /// Path angle γ_p, rad, in (−π, π], clockwise from north (eqs. 2.40, 2.53).
    pub gamma_p: f64,
    /// dγ_p/dω, rad per unit ω (eq. 2.54); positive for a starboard turn; 0 on straight segments.
    pub dgamma_domega: f64,
    /// |p_d'(ω)|, m per unit ω (1 for waypoint paths).
    pub path_speed: f64,
    /// ε = [x_e, y_e] = R_p(γ_p)ᵀ (p − p_d), m (eqs. 2.42, 2.56). x_e: along-track,
    /// positive ahead along the path direction (≈ 0 for projection tracking except past the
    /// path ends; distance travelled from p_k for waypoint tracking). y_e: cross-track,
    /// **positive when the vessel is to starboard (right) of the path direction**.
    pub eps: Vec2,
    /// ε̇ = [ẋ_e, ẏ_e], m/s (eq. 2.58), evaluated with the frame moving at `omega_dot`.
    pub eps_dot: Vec2,
    /// ω̇ implied by the frame's motion, unit ω per s: for projection tracking the rate at
    /// which the closest point moves, ṗ·p_d' / (|p_d'|² − (p − p_d)·p_d''); for waypoint
    /// tracking ẋ_e. Either is 0 while ω is pinned at a range end with the vessel moving
    /// further out. For the thesis's ω̇ from a desired speed
    /// (eq. 2.52) use [`PathFrame::omega_dot_for_speed`].
    pub omega_dot: f64,
    /// γ̇_p = dγ_p/dω · ω̇, rad/s (eq. 2.55), with ω̇ = `omega_dot`.
    pub gamma_p_dot: f64,
    /// Index of the active straight segment (waypoint paths; `None` for curved paths).
    pub segment: Option<usize>,
    /// Whether the vessel has passed the last waypoint / the end of the parameter range.
    pub finished: bool,
}

impl PathFrame {
    /// Cross-track error y_e, m (positive to starboard of the path).
    #[must_use]
    pub fn cross_track(&self) -> f64 {
        self.eps[1]
    }

    /// Along-track error x_e, m.
    #[must_use]
    pub fn along_track(&self) -> f64 {
        self.eps[0]
    }

    /// ω̇ = U_d / |p_d'(ω)| for a desired speed along the path `u_d` (m/s), unit ω per s
    /// (eq. 2.52).
    #[must_use]
    pub fn omega_dot_for_speed(&self, u_d: f64) -> f64 {
        u_d / self.path_speed
    }

    /// γ̇_p = dγ_p/dω · U_d / |p_d'(ω)| for a desired speed `u_d` (m/s), rad/s (eqs. 2.52, 2.55).
    #[must_use]
    pub fn gamma_p_dot_for_speed(&self, u_d: f64) -> f64 {
        self.dgamma_domega * self.omega_dot_for_speed(u_d)
    }
}

/// Path-relative velocity (eq. 2.58):
/// ε̇ = R_p(γ_p)ᵀ ( [[0, γ̇_p], [−γ̇_p, 0]] (p − p_d) + ṗ − ṗ_d ).
///
/// `r` = p − p_d (m), `p_dot` = ṗ (m/s, NED), `p_d_dot` = ṗ_d = p_d'(ω) ω̇ (m/s, NED),
/// `gamma_p` (rad), `gamma_p_dot` (rad/s). Returns [ẋ_e, ẏ_e] in m/s.
#[must_use]
pub fn path_relative_velocity(
    gamma_p: f64,
    gamma_p_dot: f64,
    r: Vec2,
    p_dot: Vec2,
    p_d_dot: Vec2,
) -> Vec2 {
    let v = [
        gamma_p_dot * r[1] + p_dot[0] - p_d_dot[0],
        -gamma_p_dot * r[0] + p_dot[1] - p_d_dot[1],
    ];
    ned_to_path(gamma_p, v)
}
