//! Adam (Kingma & Ba) over one flat parameter tensor, with its state owned here so that
//! checkpoints carry the moments and the step count and resume exactly.

use tch::{TchError, Tensor};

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
    ///
    /// # Errors
    /// libtorch's, for an allocation that fails.
    pub fn new(params: &Tensor) -> Result<Self, TchError> {
        Ok(Self {
            m: params.f_detach()?.f_zeros_like()?,
            v: params.f_detach()?.f_zeros_like()?,
            step: 0,
        })
    }

    /// One step `θ ← θ − α·m̂/(sqrt(v̂) + ε)` with `m̂ = m/(1 − β₁ᵗ)`, `v̂ = v/(1 − β₂ᵗ)`,
    /// applied in place without recording gradients. Computed as
    /// `θ ← θ + m / ((sqrt(v) + ε·sqrt(1 − β₂ᵗ)) / s)`, `s = −α·sqrt(1 − β₂ᵗ)/(1 − β₁ᵗ)`, the
    /// same quantity in fewer passes over the parameters, with `v` kept out of the
    /// subnormal floats (see `moments_step`).
    ///
    /// # Errors
    /// libtorch's, for a gradient of another shape or an allocation that fails (the
    /// parameters and moments may then be partly stepped).
    pub fn step(
        &mut self,
        params: &mut Tensor,
        grad: &Tensor,
        p: &AdamParams,
    ) -> Result<(), TchError> {
        tch::no_grad(|| {
            self.step += 1;
            let c = Coefficients::new(p.beta1, p.beta2, p.eps, self.step);
            let wd = Rows::Uniform(p.weight_decay);
            let step = Rows::Uniform(c.step_factor(p.lr));
            moments_step(params, grad, (&mut self.m, &mut self.v), &c, (&wd, &step))
        })
    }
}

/// The floor of the squared gradient the second moment moves towards, 1e-30: far above
/// the smallest normal `f32` (1.2e-38), so that `v` (which starts at 0 and then stays
/// above 1e-3·1e-30) is never subnormal, and with `sqrt` 1e-15 negligible against
/// ε·sqrt(1 − β₂ᵗ) ≥ 3e-10.
const V_FLOOR: f64 = 1e-30;
/// 2⁻¹⁰⁰: adding and subtracting it rounds first moments near zero to multiples of
/// 2⁻¹²³, so none is subnormal.
const M_FLUSH: f64 = 7.888_609_052_210_118e-31;

/// The scalars of one Adam step `t`.
#[derive(Debug, Clone, Copy)]
struct Coefficients {
    beta1: f64,
    beta2: f64,
    /// ε·sqrt(1 − β₂ᵗ).
    eps: f64,
    /// sqrt(1 − β₂ᵗ)/(1 − β₁ᵗ).
    correction: f64,
}

impl Coefficients {
    fn new(beta1: f64, beta2: f64, eps: f64, t: u64) -> Self {
        let t = t as f64;
        let bc1 = 1.0 - beta1.powf(t);
        let bc2 = (1.0 - beta2.powf(t)).sqrt();
        Self {
            beta1,
            beta2,
            eps: eps * bc2,
            correction: bc2 / bc1,
        }
    }

    /// `−α·sqrt(1 − β₂ᵗ)/(1 − β₁ᵗ)` of learning rate `lr`.
    fn step_factor(&self, lr: f64) -> f64 {
        -lr * self.correction
    }
}

/// The element-wise arithmetic of one Adam step on `theta` (in place) with gradient `g`
/// and moments `(m, v)` of the same shape: `g ← g + λθ`, `m ← m + (1 − β₁)(g − m)`,
/// `v ← v + (1 − β₂)(g² − v)`, `θ ← θ + m / ((sqrt(v) + ε') / s)`, with `λ` (`wd`) and
/// `s` (`step`) per row, with `m` rounded to multiples of 2⁻¹²³ near zero and `g²`
/// floored at 1e-30, so that no moment is ever subnormal. Ten passes over the elements (twelve with weight decay).
fn moments_step(
    theta: &mut Tensor,
    g: &Tensor,
    (m, v): (&mut Tensor, &mut Tensor),
    c: &Coefficients,
    (wd, step): (&Rows, &Rows),
) -> Result<(), TchError> {
    let g = if wd.is_zero() {
        g.shallow_clone()
    } else {
        g.f_add(&wd.mul(theta)?)?
    };
    let _ = m.f_lerp_(&g, 1.0 - c.beta1)?;
    // A parameter whose gradient stays zero (a dead ReLU unit's weights) has its moments
    // decay into the subnormal floats, where m even gets stuck (0.9 of a few subnormal
    // steps rounds back to itself) and v stays for thousands of steps; arithmetic on
    // subnormals is many times slower on x86, and libtorch's flush-to-zero switch is not
    // reachable from `tch`. So m is rounded to the grid of 2⁻¹²³ near zero (adding and
    // removing 2⁻¹⁰⁰ flushes values below 2⁻¹²⁴ and moves others by at most that; a
    // decaying m ends a few grid steps above zero, normal) and v moves towards g² floored
    // at 1e-30 (so neither g² nor v is subnormal; the square root of the floor, 1e-15, is
    // negligible against ε).
    let _ = m.f_add_scalar_(M_FLUSH)?;
    let _ = m.f_sub_scalar_(M_FLUSH)?;
    let mut g2 = g.f_square()?;
    let _ = g2.f_clamp_min_(V_FLOOR)?;
    let _ = v.f_lerp_(&g2, 1.0 - c.beta2)?;
    let mut denom = v.f_sqrt()?;
    let _ = denom.f_add_scalar_(c.eps)?;
    let denom = step.divide(&denom)?;
    let _ = theta.f_addcdiv_(m, &denom)?;
    Ok(())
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

/// Elements of one chunk of [`Adam::step_blocks`]: small enough that a chunk's
/// parameters, gradient, moments and temporaries stay in the cores' caches between the
/// passes, large enough (twice libtorch's grain of 32 768 elements) that two threads
/// share each pass.
const CHUNK: i64 = 1 << 16;

impl Adam {
    /// One step of [`Adam::step`] on stacked parameters `[R, N]` (rows laid out by
    /// `layout`), row `r` with the learning rate and weight decay of row `r`, from the
    /// gradient of every block (`[R, shape...]`, as [`crate::stacked::leaves`] receive
    /// them, in any strides). The same element-wise arithmetic as [`Adam::step`], applied
    /// to chunks of each block in turn so that each chunk's passes run in cache instead of
    /// streaming the whole population's state through memory once per pass; no flat
    /// gradient is assembled.
    ///
    /// # Errors
    /// As [`Adam::step`].
    pub fn step_blocks(
        &mut self,
        params: &mut Tensor,
        layout: &crate::net::Layout,
        grads: &[Tensor],
        p: &RowAdamParams<'_>,
    ) -> Result<(), TchError> {
        tch::no_grad(|| {
            self.step += 1;
            let c = Coefficients::new(p.beta1, p.beta2, p.eps, self.step);
            let step = p.lr.map(|lr| c.step_factor(lr), params.device())?;
            let views = |t: &Tensor| crate::stacked::views(layout, t);
            let (pv, mv, vv) = (views(params)?, views(&self.m)?, views(&self.v)?);
            for (((theta, g), m), v) in pv.iter().zip(grads).zip(&mv).zip(&vv) {
                let size = theta.size();
                let per_row: i64 = size.iter().skip(2).product::<i64>() * size[0];
                let len = (CHUNK / per_row.max(1)).max(1);
                let n = size.get(1).copied().unwrap_or(1);
                let mut start = 0;
                while start < n {
                    let k = len.min(n - start);
                    let part = |t: &Tensor| {
                        if t.dim() < 2 {
                            Ok(t.shallow_clone())
                        } else {
                            t.f_narrow(1, start, k)
                        }
                    };
                    let (mut tc, mut mc, mut vc) = (part(theta)?, part(m)?, part(v)?);
                    moments_step(
                        &mut tc,
                        &part(g)?,
                        (&mut mc, &mut vc),
                        &c,
                        (p.weight_decay, &step),
                    )?;
                    start += k;
                }
            }
            Ok(())
        })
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
        let mut adam = Adam::new(&theta).expect("moments");
        let (mut rt, mut rm, mut rv) = ([1.0f64, -2.0, 0.5], [0.0f64; 3], [0.0f64; 3]);
        let grads = [[0.3f32, -0.1, 0.0], [0.2, 0.4, -1.0], [-0.5, 0.1, 2.0]];
        for (k, g) in grads.iter().enumerate() {
            adam.step(&mut theta, &Tensor::from_slice(g), &p)
                .expect("step");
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

    /// A parameter whose gradient becomes zero keeps a normal (not subnormal) second
    /// moment however long it stays zero, and stops moving.
    #[test]
    fn second_moment_never_goes_subnormal() {
        let p = AdamParams {
            lr: 0.01,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        };
        let mut theta = Tensor::from_slice(&[0.5f32, 0.5]);
        let mut adam = Adam::new(&theta).expect("moments");
        adam.step(&mut theta, &Tensor::from_slice(&[1e-12f32, 1.0]), &p)
            .expect("step");
        let zero = Tensor::from_slice(&[0.0f32, 0.0]);
        // without the floor, v = 1e-24·0.001·0.999ⁿ is subnormal from n ≈ 41 000 on
        for _ in 0..50_000 {
            adam.step(&mut theta, &zero, &p).expect("step");
        }
        let v = Vec::<f32>::try_from(&adam.v).unwrap();
        assert!(v.iter().all(|x| x.is_normal()), "{v:?}");
        // v settles on the floor, to the rounding of its last steps
        assert!((v[0] / 1e-30 - 1.0).abs() < 1e-3, "{}", v[0]);
        let m = Vec::<f32>::try_from(&adam.m).unwrap();
        // m ends on the 2⁻¹²³ grid of the flush, a few steps of it above zero, normal
        assert!(
            m.iter()
                .all(|x| (*x == 0.0 || x.is_normal()) && x.abs() < 1e-36),
            "{m:?}"
        );
        let before = Vec::<f32>::try_from(&theta).unwrap();
        adam.step(&mut theta, &zero, &p).expect("step");
        assert_eq!(Vec::<f32>::try_from(&theta).unwrap(), before);
    }

    /// Rows with their own learning rate and weight decay, stepped block by block from
    /// per-block gradients, step as separate Adams on the flat vectors would.
    #[test]
    fn rows_step_as_separate_optimisers() {
        use crate::net::{Layout, NetKind};
        let dev = tch::Device::Cpu;
        let layout = Layout::new(NetKind::Actor, 3, 1, [5, 4], 3e-3);
        let n = layout.numel() as i64;
        let (lr, wd) = (
            Rows::new(vec![0.1, 0.02], dev).expect("rows"),
            Rows::new(vec![0.0, 0.5], dev).expect("rows"),
        );
        let mut theta = Tensor::randn([2, n], (tch::Kind::Float, dev));
        let mut adam = Adam::new(&theta).expect("moments");
        let mut rows: Vec<(Tensor, Adam, f64, f64)> = [(0, 0.1, 0.0), (1, 0.02, 0.5)]
            .into_iter()
            .map(|(r, lr, wd)| {
                let t = theta.get(r).copy();
                let a = Adam::new(&t).expect("moments");
                (t, a, lr, wd)
            })
            .collect();
        for _ in 0..3 {
            let flat = Tensor::randn([2, n], (tch::Kind::Float, dev));
            // per-block gradients, the weights' in transposed strides as backward gives them
            let grads: Vec<Tensor> = crate::stacked::views(&layout, &flat)
                .expect("views")
                .into_iter()
                .map(|g| {
                    if g.dim() == 3 {
                        g.transpose(1, 2).contiguous().transpose(1, 2)
                    } else {
                        g
                    }
                })
                .collect();
            let p = RowAdamParams {
                lr: &lr,
                weight_decay: &wd,
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            };
            adam.step_blocks(&mut theta, &layout, &grads, &p)
                .expect("step");
            for (r, (t, a, lr, wd)) in rows.iter_mut().enumerate() {
                let q = AdamParams {
                    lr: *lr,
                    beta1: 0.9,
                    beta2: 0.999,
                    eps: 1e-8,
                    weight_decay: *wd,
                };
                a.step(t, &flat.get(r as i64), &q).expect("step");
            }
        }
        for (r, (t, _, _, _)) in rows.iter().enumerate() {
            let got = Vec::<f32>::try_from(&theta.get(r as i64)).unwrap();
            let want = Vec::<f32>::try_from(t).unwrap();
            let worst = got
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-6, "row {r}: {worst}");
        }
        assert!(matches!(
            Rows::new(vec![3.0, 3.0], dev).expect("rows"),
            Rows::Uniform(3.0)
        ));
    }
}
