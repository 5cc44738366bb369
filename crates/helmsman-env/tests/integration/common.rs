//! A tiny first-order steering model for tests that need a vessel with scripted failures.

use helmsman_vessel::{
    Current, InputLayout, StateLayout, VesselError, VesselModel, derivatives_in_current,
};

/// How the toy vessel fails once it is north of `fail_north`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// Never.
    None,
    /// `derivatives` returns `VesselError::Singular`.
    Singular,
    /// `derivatives` writes NaN (a misbehaving model).
    NaN,
}

/// Constant surge speed, first-order yaw response ṙ = (k·δ − r)/T, rate-limited rudder.
#[derive(Debug, Clone)]
pub struct ToyVessel {
    pub speed: f64,
    pub fail_north: f64,
    pub failure: Failure,
    bounds: Vec<(f64, f64)>,
}

impl ToyVessel {
    pub fn new(failure: Failure, fail_north: f64) -> Self {
        Self {
            speed: 5.0,
            fail_north,
            failure,
            bounds: vec![(-0.5, 0.5)],
        }
    }
}

impl ToyVessel {
    /// The toy's equations in still water.
    fn still_water(&self, x: &[f64; 7], ui: &[f64; 1], dx: &mut [f64; 7]) {
        let dc = ui[0].clamp(-0.5, 0.5);
        let dd = (dc - x[6]).clamp(-0.1, 0.1);
        let (s, c) = x[5].sin_cos();
        dx[0] = 0.0;
        dx[1] = -0.05 * x[1];
        dx[2] = (0.02 * x[6] - x[2]) / 10.0;
        dx[3] = x[0] * c - x[1] * s;
        dx[4] = x[0] * s + x[1] * c;
        dx[5] = x[2];
        dx[6] = dd;
    }
}

impl VesselModel for ToyVessel {
    fn name(&self) -> &'static str {
        "toy"
    }
    fn state_layout(&self) -> StateLayout {
        StateLayout::three_dof(false)
    }
    fn input_layout(&self) -> InputLayout {
        InputLayout {
            dim: 1,
            rudder: 0,
            shaft: None,
            depth: None,
        }
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["u", "v", "r", "x", "y", "psi", "delta"]
    }
    fn input_names(&self) -> &'static [&'static str] {
        &["delta_c"]
    }
    fn input_bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn length(&self) -> f64 {
        100.0
    }
    fn rudder_limit(&self) -> f64 {
        0.5
    }
    fn rudder_rate_limit(&self) -> f64 {
        0.1
    }
    fn derivatives(
        &self,
        x: &[f64],
        ui: &[f64],
        current: &Current,
        dx: &mut [f64],
    ) -> Result<(), VesselError> {
        if x[3] > self.fail_north {
            match self.failure {
                Failure::None => {}
                Failure::Singular => {
                    return Err(VesselError::Singular {
                        model: "toy",
                        quantity: "U",
                        value: x[0],
                        reason: "scripted failure",
                    });
                }
                Failure::NaN => {
                    dx.fill(f64::NAN);
                    return Ok(());
                }
            }
        }
        let layout = self.state_layout();
        derivatives_in_current("toy", &layout, x, ui, current, dx, |x, ui, dx| {
            self.still_water(x, ui, dx);
            Ok(())
        })
    }
    fn cruise_state(&self) -> Vec<f64> {
        vec![self.speed, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
    fn cruise_input(&self) -> Vec<f64> {
        vec![0.0]
    }
}
