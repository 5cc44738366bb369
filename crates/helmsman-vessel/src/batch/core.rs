//! The batched stepper of one model: states, inputs and currents of N vessels in
//! chunks of four lanes (structure of arrays within a chunk), RK4 or Euler steps in the
//! scalar [`Stepper`]'s operation order, and the scalar stepper for lanes that fail.

use super::current::{LaneCurrent, LaneModel, derivatives};
use super::lanes::{Exact, LANES, Simd, Trig, V, lanes, mask, non_finite};
use crate::common::{check_current, check_len};
use crate::{Current, Integrator, Stepper, VesselError};

/// Which transcendental functions the lanes use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LaneMath {
    /// std's `sin`, `cos`, `atan` lane by lane: every step equals the scalar
    /// [`Stepper`]'s bit for bit. Default.
    #[default]
    Exact,
    /// SIMD polynomial approximations of `sin`, `cos`, `atan` (a few units in the last
    /// place from std's): faster, and within about 1e-15 relative of the scalar step.
    Fast,
}

/// N vessels of one model `M` with `D` states and `I` inputs.
#[derive(Debug, Clone)]
pub(crate) struct Core<M, const D: usize, const I: usize> {
    model: M,
    integrator: Integrator,
    dt: f64,
    math: LaneMath,
    len: usize,
    x: Vec<[[f64; LANES]; D]>,
    ui: Vec<[[f64; LANES]; I]>,
    current: Vec<[Current; LANES]>,
    lane_current: Vec<LaneCurrent>,
    scalar: Stepper,
}

fn load<const K: usize>(a: &[[f64; LANES]; K]) -> [V; K] {
    a.map(V::new)
}

impl<M: LaneModel<D, I>, const D: usize, const I: usize> Core<M, D, I> {
    /// `len` vessels at the model's cruise state and input, in still water.
    pub(crate) fn new(
        model: M,
        integrator: Integrator,
        dt: f64,
        len: usize,
    ) -> Result<Self, VesselError> {
        let scalar = Stepper::new(integrator, dt, D)?;
        let chunks = len.div_ceil(LANES);
        let x0 = model.cruise_state();
        let u0 = model.cruise_input();
        let x = std::array::from_fn(|i| [x0[i]; LANES]);
        let ui = std::array::from_fn(|i| [u0[i]; LANES]);
        let none = [Current::NONE; LANES];
        Ok(Self {
            integrator,
            dt,
            math: LaneMath::Exact,
            len,
            x: vec![x; chunks],
            ui: vec![ui; chunks],
            current: vec![none; chunks],
            lane_current: vec![LaneCurrent::new(&none); chunks],
            scalar,
            model,
        })
    }

    pub(crate) fn model(&self) -> &M {
        &self.model
    }
    pub(crate) fn len(&self) -> usize {
        self.len
    }
    pub(crate) fn dt(&self) -> f64 {
        self.dt
    }
    pub(crate) fn integrator(&self) -> Integrator {
        self.integrator
    }
    pub(crate) fn set_math(&mut self, math: LaneMath) {
        self.math = math;
    }
    pub(crate) fn math(&self) -> LaneMath {
        self.math
    }

    fn index(&self, i: usize) -> Result<(usize, usize), VesselError> {
        if i < self.len {
            Ok((i / LANES, i % LANES))
        } else {
            Err(VesselError::Dimension {
                what: "vessel index + 1",
                got: i + 1,
                expected: self.len,
            })
        }
    }

    pub(crate) fn set_state(&mut self, i: usize, x: &[f64]) -> Result<(), VesselError> {
        check_len("state", x.len(), D)?;
        let (c, l) = self.index(i)?;
        for (k, v) in x.iter().enumerate() {
            self.x[c][k][l] = *v;
        }
        Ok(())
    }

    pub(crate) fn state(&self, i: usize, x: &mut [f64]) -> Result<(), VesselError> {
        check_len("state", x.len(), D)?;
        let (c, l) = self.index(i)?;
        for (k, v) in x.iter_mut().enumerate() {
            *v = self.x[c][k][l];
        }
        Ok(())
    }

    pub(crate) fn set_input(&mut self, i: usize, ui: &[f64]) -> Result<(), VesselError> {
        check_len("input", ui.len(), I)?;
        let (c, l) = self.index(i)?;
        for (k, v) in ui.iter().enumerate() {
            self.ui[c][k][l] = *v;
        }
        Ok(())
    }

    pub(crate) fn set_current(&mut self, i: usize, current: Current) -> Result<(), VesselError> {
        check_current(&current)?;
        let (c, l) = self.index(i)?;
        if self.current[c][l] == current {
            return Ok(());
        }
        self.current[c][l] = current;
        self.lane_current[c] = LaneCurrent::new(&self.current[c]);
        Ok(())
    }

    /// One step of every vessel `i` with `active[i]`; a vessel whose step fails keeps
    /// its state, gets the scalar stepper's error in `errors[i]` and `active[i] = false`.
    pub(crate) fn step(
        &mut self,
        active: &mut [bool],
        errors: &mut [Option<VesselError>],
    ) -> Result<(), VesselError> {
        check_len("active flags", active.len(), self.len)?;
        check_len("error slots", errors.len(), self.len)?;
        for c in 0..self.x.len() {
            let base = c * LANES;
            let on: [bool; LANES] =
                std::array::from_fn(|l| base + l < self.len && active[base + l]);
            if on.iter().any(|&b| b) {
                let failed = self.step_chunk(c, on);
                for l in (0..LANES).filter(|&l| failed[l]) {
                    if let Err(e) = self.scalar_lane(c, l) {
                        active[base + l] = false;
                        errors[base + l] = Some(e);
                    }
                }
            }
        }
        Ok(())
    }

    /// Steps the lanes `on` of chunk `c`; returns the lanes the SIMD step could not
    /// take (left unchanged, for the scalar stepper).
    fn step_chunk(&mut self, c: usize, on: [bool; LANES]) -> [bool; LANES] {
        let x = load(&self.x[c]);
        let ui = load(&self.ui[c]);
        let cur = self.lane_current[c];
        let (next, bad) = match self.math {
            LaneMath::Exact => self.advance::<Exact>(&x, &ui, &cur),
            LaneMath::Fast => self.advance::<Simd>(&x, &ui, &cur),
        };
        let take = mask(on) & !bad;
        for (k, xk) in self.x[c].iter_mut().enumerate() {
            *xk = take.blend(next[k], x[k]).to_array();
        }
        let bad = lanes(bad);
        std::array::from_fn(|l| on[l] && bad[l])
    }

    /// The next state of four lanes and the mask of lanes where the scalar step fails
    /// or may fail.
    fn advance<T: Trig>(&self, x: &[V; D], ui: &[V; I], cur: &LaneCurrent) -> ([V; D], V) {
        let dt = self.dt;
        let mut bad = x.iter().chain(ui).fold(V::ZERO, |m, v| m | non_finite(*v));
        let mut k1 = [V::ZERO; D];
        bad |= derivatives::<T, M, D, I>(&self.model, x, ui, cur, &mut k1);
        let next = match self.integrator {
            Integrator::Euler => std::array::from_fn(|i| x[i] + dt * k1[i]),
            Integrator::Rk4 => {
                let (mut k2, mut k3, mut k4) = ([V::ZERO; D], [V::ZERO; D], [V::ZERO; D]);
                let s: [V; D] = std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]);
                bad |= derivatives::<T, M, D, I>(&self.model, &s, ui, cur, &mut k2);
                let s: [V; D] = std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]);
                bad |= derivatives::<T, M, D, I>(&self.model, &s, ui, cur, &mut k3);
                let s: [V; D] = std::array::from_fn(|i| x[i] + dt * k3[i]);
                bad |= derivatives::<T, M, D, I>(&self.model, &s, ui, cur, &mut k4);
                std::array::from_fn(|i| {
                    x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                })
            }
        };
        for v in &next {
            bad |= non_finite(*v);
        }
        (next, bad)
    }

    /// The scalar stepper on lane `l` of chunk `c`: the exact outcome of the scalar path.
    fn scalar_lane(&mut self, c: usize, l: usize) -> Result<(), VesselError> {
        let mut x: [f64; D] = std::array::from_fn(|k| self.x[c][k][l]);
        let ui: [f64; I] = std::array::from_fn(|k| self.ui[c][k][l]);
        let current = self.current[c][l];
        self.scalar.step(&self.model, &mut x, &ui, &current)?;
        for (k, v) in x.iter().enumerate() {
            self.x[c][k][l] = *v;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Container, Mariner, Tanker};

    /// Cruising vessels in a current take the SIMD step: no lane is left to the
    /// scalar stepper.
    #[test]
    fn valid_lanes_need_no_scalar_step() {
        fn check<M: LaneModel<D, I>, const D: usize, const I: usize>(m: M) {
            let mut core = Core::new(m, Integrator::Rk4, 0.1, 4).unwrap();
            for i in 0..4 {
                core.set_current(i, Current::from_degrees(0.5, 30.0 * i as f64))
                    .unwrap();
            }
            for math in [LaneMath::Exact, LaneMath::Fast] {
                core.set_math(math);
                assert_eq!(core.step_chunk(0, [true; 4]), [false; 4], "{math:?}");
            }
        }
        check(Mariner::new());
        check(Tanker::new());
        check(Container::new());
    }
}
