//! Per-row scalars of stacked parameters: one value per population member (or per critic
//! of each member), held as one `f64` when all rows agree and as an `f32` tensor of the
//! rows otherwise.
//!
//! A uniform value multiplies as a scalar, exactly as the single agent's arithmetic does,
//! so a population whose members share a hyper-parameter computes with it as one agent
//! would; differing values broadcast along the leading (row) dimension.

use tch::{Device, Tensor};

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
    #[must_use]
    pub fn new(values: Vec<f64>, device: Device) -> Self {
        let first = values.first().copied().unwrap_or(0.0);
        if values.iter().all(|v| v.to_bits() == first.to_bits()) {
            return Self::Uniform(first);
        }
        let f: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        let tensor = Tensor::from_slice(&f).to_device(device);
        Self::PerRow { values, tensor }
    }

    /// The values repeated `times` times, block after block (`[v0..vP, v0..vP, ...]`): the
    /// rows of the stacked critics, critic-major.
    #[must_use]
    pub fn repeat(&self, times: usize, device: Device) -> Self {
        match self {
            Self::Uniform(v) => Self::Uniform(*v),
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
    #[must_use]
    pub fn map(&self, f: impl Fn(f64) -> f64, device: Device) -> Self {
        match self {
            Self::Uniform(v) => Self::Uniform(f(*v)),
            Self::PerRow { values, .. } => {
                Self::new(values.iter().map(|&v| f(v)).collect(), device)
            }
        }
    }

    /// `t · v`, row by row.
    pub fn mul(&self, t: &Tensor) -> Tensor {
        match self {
            Self::Uniform(v) => t * *v,
            Self::PerRow { tensor, .. } => t * along_rows(tensor, t),
        }
    }

    /// `t / v`, row by row.
    pub fn divide(&self, t: &Tensor) -> Tensor {
        match self {
            Self::Uniform(v) => t / *v,
            Self::PerRow { tensor, .. } => t / along_rows(tensor, t),
        }
    }

    /// In place: `target ← target + v·(source − target)` row by row (`lerp`).
    pub fn lerp_(&self, target: &mut Tensor, source: &Tensor) {
        let _ = match self {
            Self::Uniform(v) => target.lerp_(source, *v),
            Self::PerRow { tensor, .. } => {
                let w = along_rows(tensor, target);
                target.lerp_tensor_(source, &w)
            }
        };
    }
}

/// `values` (`[rows]`) shaped `[rows, 1, ...]` to broadcast against `t` along its first
/// dimension.
fn along_rows(values: &Tensor, t: &Tensor) -> Tensor {
    let mut shape = vec![1i64; t.dim().max(1)];
    shape[0] = -1;
    values.view(shape.as_slice())
}
