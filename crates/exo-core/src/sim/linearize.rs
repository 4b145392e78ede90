//! Linearisation of a closed loop about a point on the reference.

use nalgebra::{SMatrix, SVector};

use super::continuous::ClosedLoop;
use crate::control::ContinuousController;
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
