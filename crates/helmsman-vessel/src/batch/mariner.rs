//! `mariner.m` for four lanes, in the operation order of [`crate::Mariner`]'s port.

use super::current::{LaneModel, not_positive};
use super::lanes::{Trig, V, neg, p2, p3, rudder_servo};
use crate::{Mariner, StateLayout, VesselModel};

/// Length between perpendiculars, m.
const L: f64 = Mariner::LENGTH;

impl LaneModel<7, 1> for Mariner {
    const LAYOUT: StateLayout = Mariner::STATE_LAYOUT;

    #[allow(clippy::similar_names)]
    fn still_water<T: Trig>(&self, x: &[V; 7], ui: &[V; 1], xdot: &mut [V; 7]) -> V {
        let u0 = self.nominal_speed();
        let big_u = (p2(u0 + x[0]) + p2(x[1])).sqrt();
        let bad = not_positive(big_u);

        let delta_c = neg(ui[0]);
        let u = x[0] / big_u;
        let v = x[1] / big_u;
        let r = x[2] * L / big_u;
        let psi = x[5];
        let delta = x[6];

        let m = 798e-5;
        let iz = 39.2e-5;
        let x_g = -0.023;

        let x_udot = -42e-5;
        let y_vdot = -748e-5;
        let n_vdot = 4.646e-5;
        let x_u = -184e-5;
        let y_rdot = -9.354e-5;
        let n_rdot = -43.8e-5;
        let x_uu = -110e-5;
        let y_v = -1160e-5;
        let n_v = -264e-5;
        let x_uuu = -215e-5;
        let y_r = -499e-5;
        let n_r = -166e-5;
        let x_vv = -899e-5;
        let y_vvv = -8078e-5;
        let n_vvv = 1636e-5;
        let x_rr = 18e-5;
        let y_vvr = 15356e-5;
        let n_vvr = -5483e-5;
        let x_dd = -95e-5;
        let y_vu = -1160e-5;
        let n_vu = -264e-5;
        let x_udd = -190e-5;
        let y_ru = -499e-5;
        let n_ru = -166e-5;
        let x_rv = 798e-5;
        let y_d = 278e-5;
        let n_d = -139e-5;
        let x_vd = 93e-5;
        let y_ddd = -90e-5;
        let n_ddd = 45e-5;
        let x_uvd = 93e-5;
        let y_ud = 556e-5;
        let n_ud = -278e-5;
        let y_uud = 278e-5;
        let n_uud = -139e-5;
        let y_vdd = -4e-5;
        let n_vdd = 13e-5;
        let y_vvd = 1190e-5;
        let n_vvd = -489e-5;
        let y_0 = -4e-5;
        let n_0 = 3e-5;
        let y_0u = -8e-5;
        let n_0u = 6e-5;
        let y_0uu = -4e-5;
        let n_0uu = 3e-5;

        let m11: f64 = m - x_udot;
        let m22: f64 = m - y_vdot;
        let m23: f64 = m * x_g - y_rdot;
        let m32: f64 = m * x_g - n_vdot;
        let m33: f64 = iz - n_rdot;

        let delta_dot = rudder_servo(
            delta_c,
            delta,
            self.rudder_limit(),
            self.rudder_rate_limit(),
        );

        let (u2, v2, d2) = (p2(u), p2(v), p2(delta));
        let fx = x_u * u
            + x_uu * u2
            + x_uuu * p3(u)
            + x_vv * v2
            + x_rr * p2(r)
            + x_rv * r * v
            + x_dd * d2
            + x_udd * u * d2
            + x_vd * v * delta
            + x_uvd * u * v * delta;

        let (v3, d3) = (p3(v), p3(delta));
        let fy = y_v * v
            + y_r * r
            + y_vvv * v3
            + y_vvr * v2 * r
            + y_vu * v * u
            + y_ru * r * u
            + y_d * delta
            + y_ddd * d3
            + y_ud * u * delta
            + y_uud * u2 * delta
            + y_vdd * v * d2
            + y_vvd * v2 * delta
            + (y_0 + y_0u * u + y_0uu * u2);

        let fn_ = n_v * v
            + n_r * r
            + n_vvv * v3
            + n_vvr * v2 * r
            + n_vu * v * u
            + n_ru * r * u
            + n_d * delta
            + n_ddd * d3
            + n_ud * u * delta
            + n_uud * u2 * delta
            + n_vdd * v * d2
            + n_vvd * v2 * delta
            + (n_0 + n_0u * u + n_0uu * u2);

        let det_m22 = m22 * m33 - m23 * m32;
        let uu = p2(big_u);
        let (spsi, cpsi) = T::sin_cos(psi);

        xdot[0] = fx * (uu / L) / m11;
        xdot[1] = neg(-m33 * fy + m23 * fn_) * (uu / L) / det_m22;
        xdot[2] = (-m32 * fy + m22 * fn_) * (uu / L.powi(2)) / det_m22;
        let w = u0 / big_u + u;
        xdot[3] = (cpsi * w - spsi * v) * big_u;
        xdot[4] = (spsi * w + cpsi * v) * big_u;
        xdot[5] = r * (big_u / L);
        xdot[6] = delta_dot;
        bad
    }
}
