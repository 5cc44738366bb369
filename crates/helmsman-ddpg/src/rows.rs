//! Per-row scalars of stacked parameters: one value per population member (or per critic
//! of each member), held as one `f64` when all rows agree and as an `f32` tensor of the
//! rows otherwise.
//!
//! A uniform value multiplies as a scalar, exactly as the single agent's arithmetic does,
//! so a population whose members share a hyper-parameter computes with it as one agent
//! would; differing values broadcast along the leading (row) dimension.

use tch::{Device, TchError, Tensor};

/// One scalar per row.
#[derive(Debug)]
pub enum Rows {
    /// All rows share this value.
    Uniform(f64),
    /// Row `i` has `values[i]`.
    PerRow {
        /// The values, one per row.
        values: Vec<f64>,
        /// The same values as an `f32` tensor of shape `[rows]`.
        tensor: Tensor,
    },
}

impl Rows {
    /// The rows `values` (at least one) on `device`.
    ///
    /// # Errors
    /// libtorch's, for an allocation that fails.
    pub fn new(values: Vec<f64>, device: Device) -> Result<Self, TchError> {
        let first = values.first().copied().unwrap_or(0.0);
        if values.iter().all(|v| v.to_bits() == first.to_bits()) {
            return Ok(Self::Uniform(first));
        }
        let f: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        let tensor = Tensor::f_from_slice(&f)?.f_to_device(device)?;
        Ok(Self::PerRow { values, tensor })
    }

    /// The values repeated `times` times, block after block (`[v0..vP, v0..vP, ...]`): the
    /// rows of the stacked critics, critic-major.
    ///
    /// # Errors
    /// As [`Rows::new`].
    pub fn repeat(&self, times: usize, device: Device) -> Result<Self, TchError> {
        match self {
            Self::Uniform(v) => Ok(Self::Uniform(*v)),
            Self::PerRow { values, .. } => {
                let n = values.len();
                Self::new(
                    values.iter().copied().cycle().take(n * times).collect(),
                    device,
                )
            }
        }
    }

    /// Whether every row is exactly zero.
    #[must_use]
    pub fn is_zero(&self) -> bool {
        match self {
            Self::Uniform(v) => *v == 0.0,
            Self::PerRow { values, .. } => values.iter().all(|v| *v == 0.0),
        }
    }

    /// The value of row `i`.
    #[must_use]
    pub fn value(&self, i: usize) -> f64 {
        match self {
            Self::Uniform(v) => *v,
            Self::PerRow { values, .. } => values.get(i).copied().unwrap_or(f64::NAN),
        }
    }

    /// `f(v)` of every row.
    ///
    /// # Errors
    /// As [`Rows::new`].
    pub fn map(&self, f: impl Fn(f64) -> f64, device: Device) -> Result<Self, TchError> {
        match self {
            Self::Uniform(v) => Ok(Self::Uniform(f(*v))),
            Self::PerRow { values, .. } => {
                Self::new(values.iter().map(|&v| f(v)).collect(), device)
            }
        }
    }

    /// `t · v`, row by row.
    ///
    /// # Errors
    /// libtorch's, for rows that do not broadcast against `t` or an allocation that
    /// fails (also of [`Rows::divide`] and [`Rows::lerp_`]).
    pub fn mul(&self, t: &Tensor) -> Result<Tensor, TchError> {
        match self {
            Self::Uniform(v) => t.f_mul_scalar(*v),
            Self::PerRow { tensor, .. } => t.f_mul(&along_rows(tensor, t)?),
        }
    }

    /// `t / v`, row by row.
    ///
    /// # Errors
    /// As [`Rows::mul`].
    pub fn divide(&self, t: &Tensor) -> Result<Tensor, TchError> {
        match self {
            Self::Uniform(v) => t.f_div_scalar(*v),
            Self::PerRow { tensor, .. } => t.f_div(&along_rows(tensor, t)?),
        }
    }

    /// In place: `target ← target + v·(source − target)` row by row (`lerp`).
    ///
    /// # Errors
    /// As [`Rows::mul`].
    pub fn lerp_(&self, target: &mut Tensor, source: &Tensor) -> Result<(), TchError> {
        match self {
            Self::Uniform(v) => target.f_lerp_(source, *v).map(drop),
            Self::PerRow { tensor, .. } => {
                let w = along_rows(tensor, target)?;
                target.f_lerp_tensor_(source, &w).map(drop)
            }
        }
    }
}

/// `values` (`[rows]`) shaped `[rows, 1, ...]` to broadcast against `t` along its first
/// dimension.
fn along_rows(values: &Tensor, t: &Tensor) -> Result<Tensor, TchError> {
    let mut shape = vec![1i64; t.dim().max(1)];
    shape[0] = -1;
    values.f_view(shape.as_slice())
}
