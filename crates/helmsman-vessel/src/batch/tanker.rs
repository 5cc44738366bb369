//! `tanker.m` for four lanes, in the operation order of [`crate::Tanker`]'s port.

use super::current::{LaneModel, not_positive};
use super::lanes::{Trig, V, p2, rudder_servo, sign};
use crate::{StateLayout, Tanker, VesselModel};
use wide::{CmpGe, CmpLt};

/// Length, m.
const L: f64 = Tanker::LENGTH;

impl LaneModel<8, 3> for Tanker {
    const LAYOUT: StateLayout = Tanker::STATE_LAYOUT;

    #[allow(clippy::similar_names, clippy::too_many_lines)]
    fn still_water<T: Trig>(&self, x: &[V; 8], ui: &[V; 3], xdot: &mut [V; 8]) -> V {
        let u = x[0];
        let v = x[1];
        let r = x[2];
        let psi = x[5];
        let delta = x[6];
        let n = x[7] / 60.0;

        let delta_c = ui[0];
        let n_c = ui[1] / 60.0;
        let h = ui[2];

        let n_max = Tanker::MAX_RPM;

        let t = 0.22;
        let tm = 50.0;
        let t_draft = Tanker::DRAFT;

        let cun = 0.605;
        let cnn = 38.2;

        let tuu = -0.00695;
        let tun = -0.00063;
        let tnn = 0.0000354;

        let m11 = 1.050;
        let m22 = 2.020;
        let m33 = 0.1232;

        let d11 = 2.020;
        let d22 = -0.752;
        let d33 = -0.231;

        let xuuz = -0.0061;
        let y_t = 0.04;
        let n_t = -0.02;
        let xuu = -0.0377;
        let yvv = -2.400;
        let nvr = -0.300;
        let xvv = 0.3;
        let yuv = -1.205;
        let nuv = -0.451;
        let xudotz = -0.05;
        let yvdotz = -0.387;
        let nrdotz = -0.0045;
        let yurz = 0.182;
        let nurz = -0.047;
        let xvrz = 0.387;
        let yvvz = -1.5;
        let nvrz = -0.120;
        let xccdd = -0.093;
        let nuvz = -0.241;
        let xccbd = 0.152;
        let yccd = 0.208;
        let nccd = -0.098;
        let xvvzz = 0.0125;
        let yccbbd = -2.16;
        let nccbbd = 0.688;
        let yccbbdz = -0.191;
        let nccbbdz = 0.344;

        let mut bad = h.cmp_lt(V::splat(Tanker::MIN_DEPTH));
        let z = t_draft / (h - t_draft);
        let yuvz = z
            .cmp_ge(V::splat(0.8))
            .blend(-0.85 * (1.0 - 0.8 / z), V::ZERO);

        let delta_dot = rudder_servo(
            delta_c,
            delta,
            self.rudder_limit(),
            self.rudder_rate_limit(),
        );

        let n_c = n_c
            .abs()
            .cmp_ge(V::splat(n_max / 60.0))
            .blend(sign(n_c) * n_max / 60.0, n_c);
        let n_dot = 1.0 / tm * (n_c - n) * 60.0;

        bad |= not_positive(u);

        let beta = T::atan(v / u);
        let u2 = p2(u);
        let g_t = 1.0 / L * tuu * u2 + tun * u * n + L * tnn * n.abs() * n;
        let c2 = cun * u * n + cnn * p2(n);
        bad |= c2.cmp_lt(V::ZERO);
        let c = c2.sqrt();
        let cc = c.abs() * c;

        let (v2, d2) = (p2(v), p2(delta));
        let g_x = 1.0 / L
            * (xuu * u2
                + L * d11 * v * r
                + xvv * v2
                + xccdd * cc * d2
                + xccbd * cc * beta * delta
                + L * g_t * (1.0 - t)
                + xuuz * u2 * z
                + L * xvrz * v * r * z
                + xvvzz * v2 * p2(z));

        let (babs, dabs, vabs) = (beta.abs(), delta.abs(), v.abs());
        let g_y = 1.0 / L
            * (yuv * u * v
                + yvv * vabs * v
                + yccd * cc * delta
                + L * d22 * u * r
                + yccbbd * cc * babs * beta * dabs
                + y_t * g_t * L
                + L * yurz * u * r * z
                + yuvz * u * v * z
                + yvvz * vabs * v * z
                + yccbbdz * cc * babs * beta * dabs * z);

        let g_ln = nuv * u * v
            + L * nvr * vabs * r
            + nccd * cc * delta
            + L * d33 * u * r
            + nccbbd * cc * babs * beta * dabs
            + L * n_t * g_t
            + L * nurz * u * r * z
            + nuvz * u * v * z
            + L * nvrz * vabs * r * z
            + nccbbdz * cc * babs * beta * dabs * z;

        let m11 = m11 - xudotz * z;
        let m22 = m22 - yvdotz * z;
        let m33 = m33 - nrdotz * z;

        let (spsi, cpsi) = T::sin_cos(psi);
        xdot[0] = g_x / m11;
        xdot[1] = g_y / m22;
        xdot[2] = g_ln / (L.powi(2) * m33);
        xdot[3] = cpsi * u - spsi * v;
        xdot[4] = spsi * u + cpsi * v;
        xdot[5] = r;
        xdot[6] = delta_dot;
        xdot[7] = n_dot;
        bad
    }
}
