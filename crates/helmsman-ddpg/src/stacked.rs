//! The actor and critic of [`crate::net`] for many parameter sets at once.
//!
//! Stacked parameters are a `[R, N]` tensor whose row `r` is one flat parameter vector of
//! a [`Layout`]; inputs are `[R, n, width]` (row `r`'s minibatch). Every layer of all `R`
//! networks is one batched matrix product (`baddbmm` of `[R, n, in] × [R, in, out]` plus
//! the bias), so the work per operator call grows with `R` while the number of calls does
//! not. Row `r` computes what [`Layout::actor`] / [`Layout::critic`] compute on that row
//! alone, up to the summation order inside the matrix products.

use tch::Tensor;

use crate::net::{Layout, NetKind};

/// Views `[R, shape...]` of the blocks of stacked parameters `[R, N]`.
fn views(layout: &Layout, params: &Tensor) -> Vec<Tensor> {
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

/// `x·Wᵀ + b` per row: `x` `[R, n, in]`, `w` `[R, out, in]`, `b` `[R, out]`.
fn affine(x: &Tensor, w: &Tensor, b: &Tensor) -> Tensor {
    b.unsqueeze(1).baddbmm(x, &w.transpose(1, 2), 1.0, 1.0)
}

/// The actors' outputs before the tanh, `[R, n, action_dim]`.
pub fn actor_preactivation(layout: &Layout, params: &Tensor, x: &Tensor) -> Tensor {
    debug_assert_eq!(layout.kind, NetKind::Actor);
    let v = views(layout, params);
    let h1 = affine(x, &v[0], &v[1]).relu();
    let h2 = affine(&h1, &v[2], &v[3]).relu();
    affine(&h2, &v[4], &v[5])
}

/// The actors' normalised actions `[R, n, action_dim]` in [−1, 1].
pub fn actor(layout: &Layout, params: &Tensor, x: &Tensor) -> Tensor {
    actor_preactivation(layout, params, x).tanh()
}

/// The critics' values `[R, n, 1]` of `x` `[R, n, obs_dim]` and `u` `[R, n, action_dim]`.
pub fn critic(layout: &Layout, params: &Tensor, x: &Tensor, u: &Tensor) -> Tensor {
    debug_assert_eq!(layout.kind, NetKind::Critic);
    let v = views(layout, params);
    let h1 = affine(x, &v[0], &v[1]).relu();
    let h2 = (affine(&h1, &v[2], &v[4]) + u.bmm(&v[3].transpose(1, 2))).relu();
    affine(&h2, &v[5], &v[6])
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
