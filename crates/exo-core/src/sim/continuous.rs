//! The continuous-time closed loop: plant and control-law states integrated together.
//!
//! This is the faithful simulation of a law whose sampled implementation would need a sample
//! rate beyond what a study can afford (paper 001's cascaded laws: motor-loop poles near
//! `-K_v / J`, about -2.5e5 rad/s with Table 4's gains). The augmented system is stiff; use an
//! L-stable integrator ([`super::Ros2`]) or a very small RK4 step.

use nalgebra::{SMatrix, SVector};

use super::engine::{at_limit, check_run, RunStatus, RunSummary, SimConfig, TrajectoryLog};
use super::integrator::{Integrator, OdeSystem};
use crate::error::{ensure_finite, ExoError, Result};
use crate::feedback::{saturate, ContinuousController};
use crate::model::{forward_difference_jacobian, Plant};
use crate::reference::{LogRow, ReferenceSignal};

/// Plant, law and reference as one ODE over the augmented state `[x (NX), x_c (NC)]`, of size
/// `NA = NX + NC` (checked by [`ClosedLoop::new`]; stable Rust cannot write the sum as a type).
#[derive(Debug)]
pub struct ClosedLoop<'a, P, C, R, const NX: usize, const NC: usize, const NU: usize> {
    plant: &'a P,
    law: &'a C,
    reference: &'a R,
    u_limit: SVector<f64, NU>,
}

impl<'a, P, C, R, const NX: usize, const NC: usize, const NU: usize>
    ClosedLoop<'a, P, C, R, NX, NC, NU>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
{
    /// Joins plant, law and reference; `NA` must equal `NX + NC`.
    pub fn new<const NA: usize>(
        plant: &'a P,
        law: &'a C,
        reference: &'a R,
        u_limit: SVector<f64, NU>,
    ) -> Result<Self> {
        if NA != NX + NC {
            return Err(ExoError::ShapeMismatch {
                name: "augmented state",
                expected: NX + NC,
                got: NA,
            });
        }
        ensure_finite("u_limit", u_limit.as_slice())?;
        Ok(Self {
            plant,
            law,
            reference,
            u_limit,
        })
    }

    /// Splits an augmented state into plant and law states.
    #[inline]
    pub fn split<const NA: usize>(z: &SVector<f64, NA>) -> (SVector<f64, NX>, SVector<f64, NC>) {
        (
            SVector::<f64, NX>::from_fn(|i, _| z[i]),
            SVector::<f64, NC>::from_fn(|i, _| z[NX + i]),
        )
    }

    /// Joins plant and law states.
    #[inline]
    pub fn join<const NA: usize>(x: &SVector<f64, NX>, xc: &SVector<f64, NC>) -> SVector<f64, NA> {
        SVector::<f64, NA>::from_fn(|i, _| if i < NX { x[i] } else { xc[i - NX] })
    }

    /// The applied (saturated) command at an augmented state.
    pub fn command<const NA: usize>(&self, t: f64, z: &SVector<f64, NA>) -> SVector<f64, NU> {
        let (x, xc) = Self::split(z);
        let r = self.reference.sample(t);
        saturate(&self.law.evaluate(t, &x, &xc, &r).0, &self.u_limit)
    }
}

impl<P, C, R, const NX: usize, const NC: usize, const NU: usize, const NA: usize> OdeSystem<NA>
    for ClosedLoop<'_, P, C, R, NX, NC, NU>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
{
    #[inline]
    fn rhs(&self, t: f64, z: &SVector<f64, NA>) -> SVector<f64, NA> {
        let (x, xc) = Self::split(z);
        let r = self.reference.sample(t);
        let (u, xc_rate) = self.law.evaluate(t, &x, &xc, &r);
        let xdot = self.plant.derivative(t, &x, &saturate(&u, &self.u_limit));
        Self::join(&xdot, &xc_rate)
    }

    /// Forward differences (`NA + 1` evaluations): a W-method such as ROS2 keeps its order
    /// with an approximate Jacobian, so the cheaper one-sided difference is enough.
    fn jacobian(&self, t: f64, z: &SVector<f64, NA>) -> SMatrix<f64, NA, NA> {
        forward_difference_jacobian(|zp| self.rhs(t, zp), z, &self.rhs(t, z))
    }
}

/// Integrates the continuous-time closed loop from `x0` (plant) and the law's initial states.
///
/// The log's state rows hold the augmented state `[x, x_c]` (width `NA`), the command rows the
/// saturated command at the logged instant. `config.control_period` is ignored (the law acts
/// continuously); every logged row counts as a control sample in the summary.
#[allow(clippy::too_many_arguments)]
pub fn simulate_continuous<
    P,
    C,
    R,
    I,
    const NX: usize,
    const NC: usize,
    const NU: usize,
    const NA: usize,
>(
    plant: &P,
    law: &C,
    reference: &R,
    integrator: &mut I,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
    I: Integrator<NA>,
{
    let counts = SimConfig {
        control_period: config.dt,
        ..*config
    }
    .counts()?;
    check_run(
        &counts,
        x0.as_slice(),
        u_limit.as_slice(),
        log,
        (NA, NU, R::Sample::WIDTH),
    )?;
    let system = ClosedLoop::new::<NA>(plant, law, reference, *u_limit)?;
    integrator.reset();
    log.clear();
    let dt = config.dt;
    let xc0 = law.start_states(
        config.t0,
        x0,
        &law.initial_state(),
        &reference.sample(config.t0),
    );
    let mut z: SVector<f64, NA> = ClosedLoop::<P, C, R, NX, NC, NU>::join(x0, &xc0);
    let mut summary = RunSummary::started();
    for k in 0..=counts.steps {
        let t = config.t0 + k as f64 * dt;
        if k % config.log_every == 0 {
            let (x, xc) = ClosedLoop::<P, C, R, NX, NC, NU>::split(&z);
            let r = reference.sample(t);
            let raw = law.evaluate(t, &x, &xc, &r).0;
            let u = saturate(&raw, u_limit);
            summary.control_samples += 1;
            if at_limit(&u, u_limit) {
                summary.saturated_samples += 1;
            }
            log.append(t, &z, &u, &r);
        }
        if k == counts.steps {
            break;
        }
        if k % crate::limits::CHECK_EVERY == 0 {
            crate::limits::check_interrupt()?;
        }
        z = integrator.step(&system, t, &z, dt);
        summary.steps += 1;
        if !z.iter().all(|v| v.is_finite()) {
            summary.status = RunStatus::Diverged { t: t + dt };
            break;
        }
    }
    summary.rows = log.rows();
    Ok(summary)
}
