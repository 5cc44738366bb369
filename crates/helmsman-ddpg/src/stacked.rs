//! The actor and critic of [`crate::net`] for many parameter sets at once.
//!
//! Stacked parameters are a `[R, N]` tensor whose row `r` is one flat parameter vector of
//! a [`Layout`]; inputs are `[R, n, width]` (row `r`'s minibatch). Every layer of all `R`
//! networks is one batched matrix product (`baddbmm` of `[R, n, in] × [R, in, out]` plus
//! the bias), so the work per operator call grows with `R` while the number of calls does
//! not. Row `r` computes what [`Layout::actor`] / [`Layout::critic`] compute on that row
//! alone, up to the summation order inside the matrix products.

use tch::Tensor;

use crate::net::Layout;

/// Views `[R, shape...]` of the blocks of stacked parameters `[R, N]`.
pub fn views(layout: &Layout, params: &Tensor) -> Vec<Tensor> {
    let rows = params.size()[0];
    layout
        .blocks
        .iter()
        .map(|b| {
            let mut shape = Vec::with_capacity(b.shape.len() + 1);
            shape.push(rows);
            shape.extend_from_slice(&b.shape);
            params
                .narrow(1, b.offset as i64, b.numel() as i64)
                .view(shape.as_slice())
        })
        .collect()
}

/// `W·h + b` per row on transposed activations: `h` `[R, in, n]` (one column per
/// sample), `w` `[R, out, in]`, `b` `[R, out]`; the result is `[R, out, n]`. Keeping the
/// activations transposed makes the weight gradients of the backward pass
/// (`∂L/∂yᵀ · hᵀ`, `[R, out, in]`) contiguous in the parameters' own layout, so that Adam
/// streams them instead of striding through them.
fn affine_t(h: &Tensor, w: &Tensor, b: &Tensor) -> Tensor {
    b.unsqueeze(2).baddbmm(w, h, 1.0, 1.0)
}

/// `[R, n, width]` ↔ `[R, width, n]` (a view).
fn flip(t: &Tensor) -> Tensor {
    t.transpose(1, 2)
}

/// Gradient-recording leaves, one per block of stacked parameters `[R, N]`, sharing their
/// storage: an in-place update of the parameters (Adam, without gradients) is seen by the
/// leaves. Differentiating with respect to the blocks rather than the flat tensor spares
/// the backward pass one zero-filled `[R, N]` gradient per block.
pub fn leaves(layout: &Layout, params: &Tensor) -> Vec<Tensor> {
    views(layout, params)
        .into_iter()
        .map(|v| v.detach().set_requires_grad(true))
        .collect()
}

/// The gradient of `loss` with respect to each of the [`leaves`] `blocks`, block by
/// block (`[R, shape...]`, in whatever strides the backward pass produced them).
pub fn block_grads(loss: &Tensor, blocks: &[Tensor]) -> Vec<Tensor> {
    Tensor::run_backward(&[loss], blocks, false, false)
}

/// Rows `start .. start + len` of every block.
pub fn narrow_rows(blocks: &[Tensor], start: i64, len: i64) -> Vec<Tensor> {
    blocks.iter().map(|b| b.narrow(0, start, len)).collect()
}

/// The actors' outputs before the tanh, `[R, n, action_dim]`, from the blocks ([`views`]
/// or [`leaves`]) of their parameters.
pub fn actor_preactivation(v: &[Tensor], x: &Tensor) -> Tensor {
    let h1 = affine_t(&flip(x), &v[0], &v[1]).relu();
    let h2 = affine_t(&h1, &v[2], &v[3]).relu();
    flip(&affine_t(&h2, &v[4], &v[5]))
}

/// The actors' normalised actions `[R, n, action_dim]` in [−1, 1].
pub fn actor(v: &[Tensor], x: &Tensor) -> Tensor {
    actor_preactivation(v, x).tanh()
}

/// The critics' values `[R, n, 1]` of `x` `[R, n, obs_dim]` and `u` `[R, n, action_dim]`,
/// from the blocks of their parameters.
pub fn critic(v: &[Tensor], x: &Tensor, u: &Tensor) -> Tensor {
    let h1 = affine_t(&flip(x), &v[0], &v[1]).relu();
    let h2 = (affine_t(&h1, &v[2], &v[4]) + v[3].bmm(&flip(u))).relu();
    flip(&affine_t(&h2, &v[5], &v[6]))
}

/// `t` (`[R, ...]`) repeated `times` times along the rows, block after block: row
/// `k·R + r` is row `r` (the input of stacked critics stored critic-major).
pub fn repeat_rows(t: &Tensor, times: i64) -> Tensor {
    if times == 1 {
        return t.shallow_clone();
    }
    let mut reps = vec![1i64; t.dim()];
    reps[0] = times;
    t.repeat(reps.as_slice())
}
