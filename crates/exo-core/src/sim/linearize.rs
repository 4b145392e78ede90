//! Linearisation of a closed loop about a point on the reference.

use nalgebra::{SMatrix, SVector};

use super::continuous::ClosedLoop;
use crate::feedback::ContinuousController;
use crate::model::{central_difference_jacobian, Plant};
use crate::reference::ReferenceSignal;
use crate::Result;

/// Jacobian of the continuous-time closed loop (plant and law states together, size
/// `NA = NX + NC`) at time `t` about the augmented state `z`, by central differences. Its
/// eigenvalues decide local stability when the law acts continuously (or is sampled much
/// faster than the closed-loop dynamics).
pub fn continuous_closed_loop_jacobian<
    P,
    C,
    R,
    const NX: usize,
    const NC: usize,
    const NU: usize,
    const NA: usize,
>(
    plant: &P,
    law: &C,
    reference: &R,
    t: f64,
    z: &SVector<f64, NA>,
    u_limit: &SVector<f64, NU>,
) -> Result<SMatrix<f64, NA, NA>>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
{
    use super::integrator::OdeSystem;
    let system = ClosedLoop::new::<NA>(plant, law, reference, *u_limit)?;
    Ok(central_difference_jacobian(|zp| system.rhs(t, zp), z))
}

/// Jacobian of [`ClosedLoop::sampled_map`] (central differences): the linearised one-period
/// map of the sampled loop. Spectral radius above 1: the sampled loop is locally unstable at
/// this sampling period, whatever the continuous-time loop does.
#[allow(clippy::too_many_arguments)]
pub fn sampled_closed_loop_jacobian<
    P,
    C,
    R,
    const NX: usize,
    const NC: usize,
    const NU: usize,
    const NA: usize,
>(
    plant: &P,
    law: &C,
    reference: &R,
    t: f64,
    z: &SVector<f64, NA>,
    period: f64,
    dt: f64,
    u_limit: &SVector<f64, NU>,
) -> Result<SMatrix<f64, NA, NA>>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
{
    crate::error::ensure_positive("control_period", period)?;
    crate::error::ensure_positive("dt", dt)?;
    // The same timing rule as the engine (a period that is not a multiple of dt is refused,
    // not rounded), and a bounded amount of work: 2 NA one-period maps of `steps` RK4 steps.
    let steps = super::engine::integer_ratio("control_period", period, dt)?;
    crate::limits::Limit::MaxSteps.check(
        "control_period",
        crate::limits::product(&[steps, 2 * NA]),
        "integration steps",
        "use a shorter control_period or a larger dt, or raise exoctl.set_limits(max_steps=...)",
    )?;
    let system = ClosedLoop::new::<NA>(plant, law, reference, *u_limit)?;
    Ok(central_difference_jacobian(
        |zp| system.sampled_map(t, zp, period, dt),
        z,
    ))
}
