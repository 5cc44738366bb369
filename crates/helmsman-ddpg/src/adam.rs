//! Adam (Kingma & Ba) over one flat parameter tensor, with its state owned here so that
//! checkpoints carry the moments and the step count and resume exactly.

use tch::Tensor;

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
}
