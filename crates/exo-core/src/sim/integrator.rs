//! Fixed-step integrators behind one trait.
//!
//! The engine holds the plant input constant over a step (zero-order hold), so an integrator
//! sees an autonomous-in-`u` system, [`OdeSystem`]. Implicit and exponential methods for the
//! stiff cascaded loops of paper 001 use [`OdeSystem::jacobian`], which defaults to the plant's
//! state Jacobian.

use nalgebra::{SMatrix, SVector};

use crate::math::Lu;
use crate::model::Plant;

/// A right-hand side `x' = f(t, x)` (a plant with its input held).
pub trait OdeSystem<const NX: usize> {
    /// `f(t, x)`.
    fn rhs(&self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX>;
    /// `df/dx (t, x)`.
    fn jacobian(&self, t: f64, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX>;
    /// [`OdeSystem::jacobian`] given `fx = f(t, x)` (a system whose Jacobian is a difference
    /// quotient about `f(t, x)` reuses it instead of evaluating it again; the default ignores
    /// it).
    fn jacobian_from(
        &self,
        t: f64,
        x: &SVector<f64, NX>,
        _fx: &SVector<f64, NX>,
    ) -> SMatrix<f64, NX, NX> {
        self.jacobian(t, x)
    }
    /// `df/dt (t, x)` at fixed `x` (a forward difference by default). Rosenbrock methods need
    /// it for non-autonomous systems: without it a stiff mode that follows a time-varying
    /// forcing lags by about one step.
    fn time_derivative(&self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.time_derivative_from(t, x, &self.rhs(t, x))
    }
    /// [`OdeSystem::time_derivative`] given `fx = f(t, x)`: the same forward difference
    /// without evaluating `f(t, x)` again.
    fn time_derivative_from(
        &self,
        t: f64,
        x: &SVector<f64, NX>,
        fx: &SVector<f64, NX>,
    ) -> SVector<f64, NX> {
        let h = f64::EPSILON.sqrt() * t.abs().max(1.0);
        (self.rhs(t + h, x) - fx) / h
    }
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
    /// Forgets anything carried between steps (a reused Jacobian); called at the start of a run.
    fn reset(&mut self) {}
}

/// The classical fourth-order Runge-Kutta method. Explicit: stable only while `dt` times the
/// fastest closed-loop pole stays inside RK4's stability region (about 2.8 on the real axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rk4;

impl<const NX: usize> Integrator<NX> for Rk4 {
    // Always inlined into the engine's loop: the first stage then evaluates the plant in the
    // same function as the law's sample at the same state, and the compiler computes the
    // `sin`/`cos` both take of the joint angles once (pure functions of the same bits; a PD+G
    // step makes 9 calls instead of 11, docs/assumptions.md Y).
    #[inline(always)]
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

/// ROS2, the two-stage, second-order, L-stable Rosenbrock W-method of Verwer, Spee, Blom and
/// Hundsdorfer (SIAM J. Sci. Comput. 20, 1999), `gamma = 1 + 1/sqrt(2)`:
///
/// ```text
/// W = I - gamma h J,   W k1 = f(t, x) + gamma h f_t,
/// W k2 = f(t + h, x + h k1) - 2 k1 - gamma h f_t,   x(t + h) = x + h (3/2 k1 + 1/2 k2)
/// ```
///
/// (the `f_t` terms are those of the autonomised system with time as a state; the closed
/// loops here are driven by a time-varying reference, and without them the stiff motor
/// states lag their slow manifold by about one step).
///
/// As a W-method it keeps second order for any matrix `J`, so the Jacobian may be
/// approximate and reused for `refresh_every` steps. L-stability damps the stiff modes of
/// the cascaded motor loops (poles near -2.5e5 rad/s) at any step size instead of blowing up.
/// Two linear solves per step with a fixed-size LU: no allocation. A singular `W` yields a
/// non-finite state, which the engine reports as divergence.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2<const NX: usize> {
    /// Recompute the Jacobian every this many steps (1: every step).
    pub refresh_every: usize,
    jac: SMatrix<f64, NX, NX>,
    age: usize,
    /// The factorised `W` of the last step and its `dt`: reused while the Jacobian is and the
    /// step is the same (the same matrix, so the same factors).
    w: Option<(f64, Lu<NX>)>,
}

impl<const NX: usize> Ros2<NX> {
    /// The Jacobian recomputed every step.
    pub fn new() -> Self {
        Self::with_refresh(1)
    }

    /// The Jacobian recomputed every `refresh_every` steps (at least 1).
    pub fn with_refresh(refresh_every: usize) -> Self {
        Self {
            refresh_every: refresh_every.max(1),
            jac: SMatrix::zeros(),
            age: usize::MAX,
            w: None,
        }
    }
}

impl<const NX: usize> Default for Ros2<NX> {
    fn default() -> Self {
        Self::new()
    }
}

const ROS2_GAMMA: f64 = 1.0 + core::f64::consts::FRAC_1_SQRT_2;

impl<const NX: usize> Integrator<NX> for Ros2<NX> {
    fn step<S: OdeSystem<NX>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, NX>,
        dt: f64,
    ) -> SVector<f64, NX> {
        // f(t, x) once: the Jacobian's difference quotients, f_t's and k1 use the same value.
        let fx = sys.rhs(t, x);
        if self.age >= self.refresh_every {
            self.jac = sys.jacobian_from(t, x, &fx);
            self.age = 0;
            self.w = None;
        }
        self.age += 1;
        let lu = match self.w {
            Some((h, lu)) if h == dt => lu,
            _ => {
                let w = SMatrix::<f64, NX, NX>::identity() - self.jac * (ROS2_GAMMA * dt);
                let Some(lu) = Lu::new(&w) else {
                    self.w = None;
                    return SVector::<f64, NX>::repeat(f64::NAN);
                };
                self.w = Some((dt, lu));
                lu
            }
        };
        let ft = sys.time_derivative_from(t, x, &fx) * (ROS2_GAMMA * dt);
        let k1 = lu.solve(&(fx + ft));
        let k2 = lu.solve(&(sys.rhs(t + dt, &(x + k1 * dt)) - k1 * 2.0 - ft));
        x + (k1 * 1.5 + k2 * 0.5) * dt
    }

    fn name(&self) -> &'static str {
        "ros2"
    }

    fn reset(&mut self) {
        self.age = usize::MAX;
        self.w = None;
    }
}
