//! Adam (Kingma & Ba) over one flat parameter tensor, with its state owned here so that
//! checkpoints carry the moments and the step count and resume exactly.

use tch::Tensor;

use crate::rows::Rows;

/// Adam moments and step count for one flat parameter vector.
#[derive(Debug)]
pub struct Adam {
    /// First-moment estimate `m`.
    pub m: Tensor,
    /// Second-moment estimate `v`.
    pub v: Tensor,
    /// Steps taken `t`.
    pub step: u64,
}

/// Adam hyper-parameters for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamParams {
    /// Learning rate α.
    pub lr: f64,
    /// β₁.
    pub beta1: f64,
    /// β₂.
    pub beta2: f64,
    /// ε.
    pub eps: f64,
    /// L2 weight decay λ (gradient += λ·θ).
    pub weight_decay: f64,
}

impl Adam {
    /// Zero moments shaped like `params`.
    #[must_use]
    pub fn new(params: &Tensor) -> Self {
        Self {
            m: params.detach().zeros_like(),
            v: params.detach().zeros_like(),
            step: 0,
        }
    }

    /// One step `θ ← θ − α·m̂/(sqrt(v̂) + ε)` with `m̂ = m/(1 − β₁ᵗ)`, `v̂ = v/(1 − β₂ᵗ)`,
    /// applied in place without recording gradients.
    pub fn step(&mut self, params: &mut Tensor, grad: &Tensor, p: &AdamParams) {
        tch::no_grad(|| {
            let g = if p.weight_decay > 0.0 {
                grad + &*params * p.weight_decay
            } else {
                grad.shallow_clone()
            };
            self.step += 1;
            let t = self.step as f64;
            let bc1 = 1.0 - p.beta1.powf(t);
            let bc2 = 1.0 - p.beta2.powf(t);
            let _ = self.m.lerp_(&g, 1.0 - p.beta1);
            let _ = self.v.g_mul_scalar_(p.beta2);
            let _ = self.v.addcmul_(&(&g * (1.0 - p.beta2)), &g);
            let mut denom = self.v.sqrt();
            let _ = denom.g_div_scalar_(bc2.sqrt());
            let _ = denom.g_add_scalar_(p.eps);
            let _ = params.addcdiv_(&(&self.m * (-p.lr / bc1)), &denom);
        });
    }
}

/// Adam hyper-parameters for stacked parameters `[R, N]`: learning rate and weight decay
/// may differ per row, the moment rates and ε are shared.
#[derive(Debug)]
pub struct RowAdamParams<'a> {
    /// α of every row.
    pub lr: &'a Rows,
    /// λ of every row.
    pub weight_decay: &'a Rows,
    /// β₁.
    pub beta1: f64,
    /// β₂.
    pub beta2: f64,
    /// ε.
    pub eps: f64,
}

/// Elements of one chunk of [`Adam::step_rows`]: small enough that a chunk's parameters,
/// gradient, moments and temporaries stay in a core's cache between the operator calls.
const CHUNK: i64 = 1 << 15;

impl Adam {
    /// One step of [`Adam::step`] on stacked parameters `[R, N]`, row `r` with the
    /// learning rate and weight decay of row `r`. The same element-wise arithmetic as
    /// [`Adam::step`] (bitwise equal to it for uniform rows), applied to blocks of columns
    /// in turn so that each block's several passes run in cache instead of streaming the
    /// whole population's state through memory once per pass.
    pub fn step_rows(&mut self, params: &mut Tensor, grad: &Tensor, p: &RowAdamParams<'_>) {
        tch::no_grad(|| {
            self.step += 1;
            let t = self.step as f64;
            let bc1 = 1.0 - p.beta1.powf(t);
            let bc2 = 1.0 - p.beta2.powf(t);
            let step = p.lr.map(|lr| -lr / bc1, params.device());
            let size = params.size();
            let (rows, n) = (size[0], size[1]);
            let cols = (CHUNK / rows.max(1)).max(1);
            let mut start = 0;
            while start < n {
                let len = cols.min(n - start);
                let chunk = |t: &Tensor| t.narrow(1, start, len);
                let mut pc = chunk(params);
                let g = chunk(grad);
                let g = if p.weight_decay.is_zero() {
                    g
                } else {
                    &g + p.weight_decay.mul(&pc)
                };
                let (mut m, mut v) = (chunk(&self.m), chunk(&self.v));
                let _ = m.lerp_(&g, 1.0 - p.beta1);
                let _ = v.g_mul_scalar_(p.beta2);
                let _ = v.addcmul_(&(&g * (1.0 - p.beta2)), &g);
                let mut denom = v.sqrt();
                let _ = denom.g_div_scalar_(bc2.sqrt());
                let _ = denom.g_add_scalar_(p.eps);
                let _ = pc.addcdiv_(&step.mul(&m), &denom);
                start += len;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a hand-rolled f64 Adam on the same gradients.
    #[test]
    fn matches_reference_arithmetic() {
        let p = AdamParams {
            lr: 0.1,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.01,
        };
        let mut theta = Tensor::from_slice(&[1.0f32, -2.0, 0.5]);
        let mut adam = Adam::new(&theta);
        let (mut rt, mut rm, mut rv) = ([1.0f64, -2.0, 0.5], [0.0f64; 3], [0.0f64; 3]);
        let grads = [[0.3f32, -0.1, 0.0], [0.2, 0.4, -1.0], [-0.5, 0.1, 2.0]];
        for (k, g) in grads.iter().enumerate() {
            adam.step(&mut theta, &Tensor::from_slice(g), &p);
            let t = (k + 1) as i32;
            for i in 0..3 {
                let gi = f64::from(g[i]) + 0.01 * rt[i];
                rm[i] = 0.9 * rm[i] + 0.1 * gi;
                rv[i] = 0.999 * rv[i] + 0.001 * gi * gi;
                let mh = rm[i] / (1.0 - 0.9f64.powi(t));
                let vh = rv[i] / (1.0 - 0.999f64.powi(t));
                rt[i] -= 0.1 * mh / (vh.sqrt() + 1e-8);
            }
        }
        let got = Vec::<f32>::try_from(&theta).unwrap();
        for i in 0..3 {
            assert!(
                (f64::from(got[i]) - rt[i]).abs() < 1e-5,
                "{i}: {} vs {}",
                got[i],
                rt[i]
            );
        }
        assert_eq!(adam.step, 3);
    }

    /// Rows with their own learning rate and weight decay step as separate Adams would.
    #[test]
    fn rows_step_as_separate_optimisers() {
        let dev = tch::Device::Cpu;
        let (lr, wd) = (
            Rows::new(vec![0.1, 0.02], dev),
            Rows::new(vec![0.0, 0.5], dev),
        );
        let mut theta = Tensor::from_slice(&[1.0f32, -2.0, 0.5, 3.0]).view([2, 2]);
        let mut adam = Adam::new(&theta);
        let mut rows = [
            (Tensor::from_slice(&[1.0f32, -2.0]), 0.1, 0.0),
            (Tensor::from_slice(&[0.5f32, 3.0]), 0.02, 0.5),
        ]
        .map(|(t, lr, wd)| {
            let a = Adam::new(&t);
            (t, a, lr, wd)
        });
        let grads = [[0.3f32, -0.1, 0.0, 1.0], [0.2, 0.4, -1.0, 0.1]];
        for g in grads {
            let gt = Tensor::from_slice(&g).view([2, 2]);
            let p = RowAdamParams {
                lr: &lr,
                weight_decay: &wd,
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            };
            adam.step_rows(&mut theta, &gt, &p);
            for (r, (t, a, lr, wd)) in rows.iter_mut().enumerate() {
                let q = AdamParams {
                    lr: *lr,
                    beta1: 0.9,
                    beta2: 0.999,
                    eps: 1e-8,
                    weight_decay: *wd,
                };
                a.step(t, &gt.get(r as i64), &q);
            }
        }
        let got = Vec::<f32>::try_from(&theta.view([-1])).unwrap();
        for (r, (t, _, _, _)) in rows.iter().enumerate() {
            let want = Vec::<f32>::try_from(t).unwrap();
            for k in 0..2 {
                assert!(
                    (got[2 * r + k] - want[k]).abs() < 1e-6,
                    "{got:?} vs {want:?}"
                );
            }
        }
        assert!(matches!(Rows::new(vec![3.0, 3.0], dev), Rows::Uniform(3.0)));
    }
}
