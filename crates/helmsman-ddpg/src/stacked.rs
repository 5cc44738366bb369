//! The actor and critic of [`crate::net`] for many parameter sets at once.
//!
//! Stacked parameters are a `[R, N]` tensor whose row `r` is one flat parameter vector of
//! a [`Layout`]; inputs are `[R, n, width]` (row `r`'s minibatch). Every layer of all `R`
//! networks is one batched matrix product (`baddbmm` of `[R, n, in] × [R, in, out]` plus
//! the bias), so the work per operator call grows with `R` while the number of calls does
//! not. Row `r` computes what [`Layout::actor`] / [`Layout::critic`] compute on that row
//! alone, up to the summation order inside the matrix products.

use tch::{TchError, Tensor};

use crate::net::Layout;

// Every function here returns libtorch's error for operands of shapes other than the
// layout's, or for an allocation that fails.

/// Views `[R, shape...]` of the blocks of stacked parameters `[R, N]`.
///
/// # Errors
/// libtorch's (see above).
pub fn views(layout: &Layout, params: &Tensor) -> Result<Vec<Tensor>, TchError> {
    let rows = params.size().first().copied().unwrap_or(0);
    layout
        .blocks
        .iter()
        .map(|b| {
            let mut shape = Vec::with_capacity(b.shape.len() + 1);
            shape.push(rows);
            shape.extend_from_slice(&b.shape);
            params
                .f_narrow(1, b.offset as i64, b.numel() as i64)?
                .f_view(shape.as_slice())
        })
        .collect()
}

/// `W·h + b` per row on transposed activations: `h` `[R, in, n]` (one column per
/// sample), `w` `[R, out, in]`, `b` `[R, out]`; the result is `[R, out, n]`. Keeping the
/// activations transposed makes the weight gradients of the backward pass
/// (`∂L/∂yᵀ · hᵀ`, `[R, out, in]`) contiguous in the parameters' own layout, so that Adam
/// streams them instead of striding through them.
fn affine_t(h: &Tensor, w: &Tensor, b: &Tensor) -> Result<Tensor, TchError> {
    b.f_unsqueeze(2)?.f_baddbmm(w, h, 1.0, 1.0)
}

/// `[R, n, width]` ↔ `[R, width, n]` (a view).
fn flip(t: &Tensor) -> Result<Tensor, TchError> {
    t.f_transpose(1, 2)
}

/// Gradient-recording leaves, one per block of stacked parameters `[R, N]`, sharing their
/// storage: an in-place update of the parameters (Adam, without gradients) is seen by the
/// leaves. Differentiating with respect to the blocks rather than the flat tensor spares
/// the backward pass one zero-filled `[R, N]` gradient per block.
///
/// # Errors
/// libtorch's (see above).
pub fn leaves(layout: &Layout, params: &Tensor) -> Result<Vec<Tensor>, TchError> {
    views(layout, params)?
        .into_iter()
        .map(|v| v.f_detach()?.f_set_requires_grad(true))
        .collect()
}

/// The gradient of `loss` with respect to each of the [`leaves`] `blocks`, block by
/// block (`[R, shape...]`, in whatever strides the backward pass produced them).
///
/// # Errors
/// libtorch's (see above).
pub fn block_grads(loss: &Tensor, blocks: &[Tensor]) -> Result<Vec<Tensor>, TchError> {
    Tensor::f_run_backward(&[loss], blocks, false, false)
}

/// Rows `start .. start + len` of every block.
///
/// # Errors
/// libtorch's (see above).
pub fn narrow_rows(blocks: &[Tensor], start: i64, len: i64) -> Result<Vec<Tensor>, TchError> {
    blocks.iter().map(|b| b.f_narrow(0, start, len)).collect()
}

/// The actors' outputs before the tanh, `[R, n, action_dim]`, from the blocks ([`views`]
/// or [`leaves`]) of their parameters.
///
/// # Errors
/// libtorch's (see above).
pub fn actor_preactivation(v: &[Tensor], x: &Tensor) -> Result<Tensor, TchError> {
    let h1 = affine_t(&flip(x)?, &v[0], &v[1])?.f_relu()?;
    let h2 = affine_t(&h1, &v[2], &v[3])?.f_relu()?;
    flip(&affine_t(&h2, &v[4], &v[5])?)
}

/// The actors' normalised actions `[R, n, action_dim]` in [−1, 1].
///
/// # Errors
/// libtorch's (see above).
pub fn actor(v: &[Tensor], x: &Tensor) -> Result<Tensor, TchError> {
    actor_preactivation(v, x)?.f_tanh()
}

/// The critics' values `[R, n, 1]` of `x` `[R, n, obs_dim]` and `u` `[R, n, action_dim]`,
/// from the blocks of their parameters.
///
/// # Errors
/// libtorch's (see above).
pub fn critic(v: &[Tensor], x: &Tensor, u: &Tensor) -> Result<Tensor, TchError> {
    let h1 = affine_t(&flip(x)?, &v[0], &v[1])?.f_relu()?;
    let hx = affine_t(&h1, &v[2], &v[4])?;
    let hu = v[3].f_bmm(&flip(u)?)?;
    let h2 = hx.f_add(&hu)?.f_relu()?;
    flip(&affine_t(&h2, &v[5], &v[6])?)
}

/// `t` (`[R, ...]`) repeated `times` times along the rows, block after block: row
/// `k·R + r` is row `r` (the input of stacked critics stored critic-major).
///
/// # Errors
/// libtorch's (see above).
pub fn repeat_rows(t: &Tensor, times: i64) -> Result<Tensor, TchError> {
    if times == 1 {
        return Ok(t.shallow_clone());
    }
    let mut reps = vec![1i64; t.dim()];
    reps[0] = times;
    t.f_repeat(reps.as_slice())
}
