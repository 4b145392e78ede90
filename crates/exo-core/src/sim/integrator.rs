//! Fixed-step integrators behind one trait.
//!
//! The engine holds the plant input constant over a step (zero-order hold), so an integrator
//! sees an autonomous-in-`u` system, [`OdeSystem`]. Implicit and exponential methods for the
//! stiff cascaded loops of paper 001 use [`OdeSystem::jacobian`], which defaults to the plant's
//! state Jacobian.

use nalgebra::{SMatrix, SVector};

use crate::model::Plant;

/// A right-hand side `x' = f(t, x)` (a plant with its input held).
pub trait OdeSystem<const NX: usize> {
    /// `f(t, x)`.
    fn rhs(&self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX>;
    /// `df/dx (t, x)`.
    fn jacobian(&self, t: f64, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX>;
}

/// A plant with its input held at `u` over a step.
#[derive(Debug, Clone, Copy)]
pub struct HeldInput<'a, P, const NU: usize> {
    /// The plant.
    pub plant: &'a P,
    /// The held input.
    pub u: SVector<f64, NU>,
}

impl<P: Plant<NX, NU>, const NX: usize, const NU: usize> OdeSystem<NX> for HeldInput<'_, P, NU> {
    #[inline]
    fn rhs(&self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.plant.derivative(t, x, &self.u)
    }
    fn jacobian(&self, t: f64, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX> {
        self.plant.state_jacobian(t, x, &self.u)
    }
}

/// A one-step method `x(t + dt) ~ step(sys, t, x, dt)`. Must not allocate.
pub trait Integrator<const NX: usize> {
    /// Advances `x` from `t` to `t + dt`.
    fn step<S: OdeSystem<NX>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, NX>,
        dt: f64,
    ) -> SVector<f64, NX>;
    /// A short name for reports (`"rk4"`).
    fn name(&self) -> &'static str;
}

/// The classical fourth-order Runge-Kutta method. Explicit: stable only while `dt` times the
/// fastest closed-loop pole stays inside RK4's stability region (about 2.8 on the real axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rk4;

impl<const NX: usize> Integrator<NX> for Rk4 {
    #[inline]
    fn step<S: OdeSystem<NX>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, NX>,
        dt: f64,
    ) -> SVector<f64, NX> {
        let h2 = 0.5 * dt;
        let k1 = sys.rhs(t, x);
        let k2 = sys.rhs(t + h2, &(x + k1 * h2));
        let k3 = sys.rhs(t + h2, &(x + k2 * h2));
        let k4 = sys.rhs(t + dt, &(x + k3 * dt));
        x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
    }

    fn name(&self) -> &'static str {
        "rk4"
    }
}
