//! `container.m` for four lanes, in the operation order of [`crate::Container`]'s port.

use std::f64::consts::PI;

use super::current::{LaneModel, not_positive};
use super::lanes::{Trig, V, neg, p2, p3, rudder_servo, sign};
use crate::{Container, StateLayout, VesselModel};
use wide::{CmpEq, CmpGe, CmpGt};

/// Length, m.
const L: f64 = Container::LENGTH;

impl LaneModel<10, 2> for Container {
    const LAYOUT: StateLayout = Container::STATE_LAYOUT;

    #[allow(clippy::similar_names, clippy::too_many_lines)]
    fn still_water<T: Trig>(&self, x: &[V; 10], ui: &[V; 2], xdot: &mut [V; 10]) -> V {
        let big_u = (p2(x[0]) + p2(x[1])).sqrt();
        let mut bad = !big_u.cmp_gt(V::ZERO) | not_positive(x[9]);

        let n_max = Container::MAX_RPM;

        let delta_c = ui[0];
        let n_c = ui[1] / 60.0 * L / big_u;

        let u = x[0] / big_u;
        let v = x[1] / big_u;
        let p = x[6] * L / big_u;
        let r = x[2] * L / big_u;
        let phi = x[7];
        let psi = x[5];
        let delta = x[8];
        let n = x[9] / 60.0 * L / big_u;

        let m = 0.00792;
        let mx = 0.000238;
        let my = 0.007049;
        let ix = 0.0000176;
        let alphay = 0.05;
        let lx = 0.0313;
        let ly = 0.0313;
        let iz = 0.000456;
        let jx = 0.0000034;
        let jz = 0.000419;

        let g = 9.81;
        let nabla = 21222.0;
        let ar = 33.0376;
        let delta_ = 1.8219;
        let d: f64 = 6.533;
        let gm = 0.3 / L;
        let rho = 1025.0;
        let t = 0.175;

        let w = rho * g * nabla / (rho * L.powi(2) * p2(big_u) / 2.0);

        let xuu = -0.0004226;
        let xvr = -0.00311;
        let xrr = 0.00020;
        let xphiphi = -0.00020;
        let xvv = -0.00386;

        let kv = 0.0003026;
        let kr = -0.000063;
        let kp = -0.0000075;
        let kphi = -0.000021;
        let kvvv = 0.002843;
        let krrr = -0.0000462;
        let kvvr = -0.000588;
        let kvrr = 0.0010565;
        let kvvphi = -0.0012012;
        let kvphiphi = -0.0000793;
        let krrphi = -0.000243;
        let krphiphi = 0.00003569;

        let yv = -0.0116;
        let yr = 0.00242;
        let yp = 0.0;
        let yphi = -0.000063;
        let yvvv = -0.109;
        let yrrr = 0.00177;
        let yvvr = 0.0214;
        let yvrr = -0.0405;
        let yvvphi = 0.04605;
        let yvphiphi = 0.00304;
        let yrrphi = 0.009325;
        let yrphiphi = -0.001368;

        let nv = -0.0038545;
        let nr = -0.00222;
        let np = 0.000213;
        let nphi = -0.0001424;
        let nvvv = 0.001492;
        let nrrr = -0.00229;
        let nvvr = -0.0424;
        let nvrr = 0.00156;
        let nvvphi = -0.019058;
        let nvphiphi = -0.0053766;
        let nrrphi = -0.0038592;
        let nrphiphi = 0.0024195;

        let kk = 0.631;
        let epsilon = 0.921;
        let x_r = -0.5;
        let wp = 0.184;
        let tau = 1.09;
        let xp = -0.526;
        let cpv = 0.0;
        let cpr = 0.0;
        let ga = 0.088;
        let c_rr = -0.156;
        let c_rrrr = -0.275;
        let c_rrrv = 1.96;
        let c_rx = 0.71;
        let a_h = 0.237;
        let z_r = 0.033;
        let x_h = -0.48;

        let m11: f64 = m + mx;
        let m22: f64 = m + my;
        let m32: f64 = -my * ly;
        let m42: f64 = my * alphay;
        let m33: f64 = ix + jx;
        let m44: f64 = iz + jz;

        let delta_dot = rudder_servo(
            delta_c,
            delta,
            self.rudder_limit(),
            self.rudder_rate_limit(),
        );

        let n_c = n_c * big_u / L;
        let n = n * big_u / L;
        let n_c = n_c
            .abs()
            .cmp_ge(V::splat(n_max / 60.0))
            .blend(sign(n_c) * n_max / 60.0, n_c);
        let tm = n.cmp_gt(V::splat(0.3)).blend(5.65 / n, V::splat(18.83));
        let n_dot = 1.0 / tm * (n_c - n) * 60.0;

        let (r2, r3, v2, v3, phi2) = (p2(r), p3(r), p2(v), p3(v), p2(phi));
        let v_r = ga * v + c_rr * r + c_rrrr * r3 + c_rrrv * r2 * v;
        let u_p = u * ((1.0 - wp) + tau * (p2(v + xp * r) + cpv * v + cpr * r));
        let j = u_p * big_u / (n * d);
        bad |= j.cmp_eq(V::ZERO);
        let k_t = 0.527 - 0.455 * j;
        let u_r = u_p * epsilon * (1.0 + 8.0 * kk * k_t / (PI * p2(j))).sqrt();
        let alpha_r = delta + T::atan(v_r / u_r);
        let f_n = -((6.13 * delta_) / (delta_ + 2.25))
            * (ar / L.powi(2))
            * (p2(u_r) + p2(v_r))
            * T::sin(alpha_r);
        let thrust = 2.0 * rho * d.powi(4) / (p2(big_u) * L.powi(2) * rho) * k_t * n * n.abs();

        let (sd, cd) = T::sin_cos(delta);

        let fx = xuu * p2(u)
            + (1.0 - t) * thrust
            + xvr * v * r
            + xvv * v2
            + xrr * r2
            + xphiphi * phi2
            + c_rx * f_n * sd
            + (m + my) * v * r;

        let fy = yv * v
            + yr * r
            + yp * p
            + yphi * phi
            + yvvv * v3
            + yrrr * r3
            + yvvr * v2 * r
            + yvrr * v * r2
            + yvvphi * v2 * phi
            + yvphiphi * v * phi2
            + yrrphi * r2 * phi
            + yrphiphi * r * phi2
            + (1.0 + a_h) * f_n * cd
            - (m + mx) * u * r;

        let fk = kv * v
            + kr * r
            + kp * p
            + kphi * phi
            + kvvv * v3
            + krrr * r3
            + kvvr * v2 * r
            + kvrr * v * r2
            + kvvphi * v2 * phi
            + kvphiphi * v * phi2
            + krrphi * r2 * phi
            + krphiphi * r * phi2
            - (1.0 + a_h) * z_r * f_n * cd
            + mx * lx * u * r
            - w * gm * phi;

        let fn_ = nv * v
            + nr * r
            + np * p
            + nphi * phi
            + nvvv * v3
            + nrrr * r3
            + nvvr * v2 * r
            + nvrr * v * r2
            + nvvphi * v2 * phi
            + nvphiphi * v * phi2
            + nrrphi * r2 * phi
            + nrphiphi * r * phi2
            + (x_r + a_h * x_h) * f_n * cd;

        let det_m = m22 * m33 * m44 - m32.powi(2) * m44 - m42.powi(2) * m33;
        let uu = p2(big_u);
        let (spsi, cpsi) = T::sin_cos(psi);
        let cphi = T::cos(phi);

        xdot[0] = fx * (uu / L) / m11;
        xdot[1] = neg((-m33 * m44 * fy + m32 * m44 * fk + m42 * m33 * fn_) / det_m) * (uu / L);
        xdot[2] = ((-m42 * m33 * fy + m32 * m42 * fk + fn_ * m22 * m33 - fn_ * m32.powi(2))
            / det_m)
            * (uu / L.powi(2));
        xdot[3] = (cpsi * u - spsi * cphi * v) * big_u;
        xdot[4] = (spsi * u + cpsi * cphi * v) * big_u;
        xdot[5] = cphi * r * (big_u / L);
        xdot[6] = ((-m32 * m44 * fy + fk * m22 * m44 - fk * m42.powi(2) + m32 * m42 * fn_) / det_m)
            * (uu / L.powi(2));
        xdot[7] = p * (big_u / L);
        xdot[8] = delta_dot;
        xdot[9] = n_dot;
        bad
    }
}
