//! Plants: pure ordinary differential equations `x' = f(t, x, u)` over fixed-size vectors.
//!
//! Dimensions are const-generic trait parameters, so that every plant's state and input live on
//! the stack (`SVector<f64, NX>`) and a derivative evaluation never allocates. The SEA leg of
//! paper 001 is `Plant<8, 2>`; the hybrid FES + motor leg of paper 000 (joint states plus
//! activation and fatigue per muscle) and the n-joint arm with a human in the loop of paper 002
//! fit the same trait with their own dimensions.

pub mod hybrid;
pub mod muscle;
pub mod planar_chain;
pub mod sea_chain;
pub mod sea_leg;
pub mod serial_arm;
pub mod urdf;

use crate::error::{ExoError, Result};
use nalgebra::{SMatrix, SVector};

pub use hybrid::{HybridExo, SitToStandExo};
pub use muscle::{MuscleParams, PassiveJoint};
pub use planar_chain::{PlanarChain, PlanarLink};
pub use sea_chain::{ChainLinks, SeaActuators, SeaChain};
pub use sea_leg::{HumanSegments, LegLinks, SeaLeg, SeaLegParams};
pub use serial_arm::{
    DhConvention, DhLink, JointFrame, JointLimits, Link, SerialArm, SerialArmParams,
};
pub use urdf::{UrdfChain, UrdfError};

/// Joint-space rigid-body dynamics `J(q) q'' + C(q, q') q' + G(q) = tau` of an `N`-joint
/// mechanism (paper 000's eq. (2)). Implementations must not allocate or panic on finite input.
pub trait JointDynamics<const N: usize> {
    /// The inertia matrix `J(q)` (symmetric positive definite).
    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;
    /// The Coriolis and centripetal torques `C(q, q') q'`.
    fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N>;
    /// The gravity torques `G(q) = dU/dq`.
    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N>;
    /// The potential energy `U(q)`.
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64;
    /// The inverse dynamics `J q'' + C q' + G`.
    fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.mass_matrix(q) * qdd + self.coriolis(q, qd) + self.gravity(q)
    }
}

/// A continuous-time plant `x' = f(t, x, u)`.
///
/// Implementations must be pure (no interior mutability that changes the result), must not
/// allocate and must not panic for finite `x` and `u`.
pub trait Plant<const NX: usize, const NU: usize> {
    /// The state derivative `f(t, x, u)`.
    fn derivative(&self, t: f64, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX>;

    /// The derivative with the checks a caller outside the engines needs: `t` finite, and a
    /// finite result (a finite state or input far outside the model's range can overflow,
    /// and a NaN or infinite derivative must not come back as a number).
    fn checked_derivative(
        &self,
        t: f64,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Result<SVector<f64, NX>> {
        if !t.is_finite() {
            return Err(ExoError::NonFinite { name: "t" });
        }
        let dx = self.derivative(t, x, u);
        if dx.iter().all(|v| v.is_finite()) {
            Ok(dx)
        } else {
            Err(ExoError::out_of_range(
                "x",
                "the derivative is not finite at this state and input (values far outside \
                 the model's range)",
            ))
        }
    }

    /// The Jacobian `df/dx` at `(t, x, u)`, used by implicit integrators and linearisation.
    ///
    /// The default is a central finite difference with a step scaled to each state component;
    /// plants with an analytic Jacobian should override it.
    fn state_jacobian(
        &self,
        t: f64,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> SMatrix<f64, NX, NX> {
        central_difference_jacobian(|xp| self.derivative(t, xp, u), x)
    }
}

/// Central-difference Jacobian of `f` at `x`, with steps `sqrt(eps)^(2/3)`-scaled to `|x_i|`.
pub fn central_difference_jacobian<const NX: usize, const NY: usize>(
    mut f: impl FnMut(&SVector<f64, NX>) -> SVector<f64, NY>,
    x: &SVector<f64, NX>,
) -> SMatrix<f64, NY, NX> {
    // Cube root of machine epsilon minimises truncation + rounding error of a central difference.
    let base = f64::EPSILON.cbrt();
    let mut jac = SMatrix::<f64, NY, NX>::zeros();
    let mut xp = *x;
    for i in 0..NX {
        let h = base * x[i].abs().max(1.0);
        let xi = x[i];
        xp[i] = xi + h;
        let fp = f(&xp);
        xp[i] = xi - h;
        let fm = f(&xp);
        xp[i] = xi;
        jac.set_column(i, &((fp - fm) / (2.0 * h)));
    }
    jac
}

/// Forward-difference Jacobian of `f` at `x` given `f0 = f(x)` (`N` further evaluations): half
/// the cost of [`central_difference_jacobian`], enough where an approximate Jacobian serves
/// (the W-methods in `sim`).
pub fn forward_difference_jacobian<const NX: usize>(
    mut f: impl FnMut(&SVector<f64, NX>) -> SVector<f64, NX>,
    x: &SVector<f64, NX>,
    f0: &SVector<f64, NX>,
) -> SMatrix<f64, NX, NX> {
    let mut jac = SMatrix::<f64, NX, NX>::zeros();
    let mut xp = *x;
    for i in 0..NX {
        let h = f64::EPSILON.sqrt() * x[i].abs().max(1.0);
        let xi = x[i];
        xp[i] = xi + h;
        jac.set_column(i, &((f(&xp) - f0) / h));
        xp[i] = xi;
    }
    jac
}
