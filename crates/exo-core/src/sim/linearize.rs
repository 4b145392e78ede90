//! Linearisation of a closed loop about a point on the reference.

use nalgebra::{SMatrix, SVector};

use crate::control::{saturate, Controller};
use crate::model::{central_difference_jacobian, Plant};

/// Jacobian `d/dx f(t, x, sat(c(t, x, r)))` of the continuous-time closed loop with full-state
/// measurement, by central differences, about state `x` and reference sample `r`.
///
/// The controller is treated as a static map: each evaluation uses a fresh clone reset to its
/// initial state, so controllers with internal states (integrators) are linearised with those
/// states frozen at their initial values. Its eigenvalues decide local stability of the loop
/// when the controller runs much faster than the closed-loop dynamics.
pub fn continuous_closed_loop_jacobian<P, C, const NX: usize, const NU: usize>(
    plant: &P,
    controller: &C,
    t: f64,
    x: &SVector<f64, NX>,
    r: &C::Reference,
    u_limit: &SVector<f64, NU>,
) -> SMatrix<f64, NX, NX>
where
    P: Plant<NX, NU>,
    C: Controller<NX, NU> + Clone,
{
    central_difference_jacobian(
        |xp| {
            let mut c = controller.clone();
            c.reset();
            let u = saturate(&c.step(t, xp, r), u_limit);
            plant.derivative(t, xp, &u)
        },
        x,
    )
}
