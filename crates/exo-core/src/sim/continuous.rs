//! The continuous-time closed loop: plant and control-law states integrated together.
//!
//! This is the faithful simulation of a law whose sampled implementation would need a sample
//! rate beyond what a study can afford (paper 001's cascaded laws: motor-loop poles near
//! `-K_v / J`, about -2.5e5 rad/s with Table 4's gains). The augmented system is stiff; use an
//! L-stable integrator ([`super::Ros2`]) or a very small RK4 step. The same loop, linearised
//! about a point on the reference ([`ClosedLoop::continuous_jacobian`],
//! [`ClosedLoop::sampled_jacobian`]), decides local stability.

use nalgebra::{SMatrix, SVector};

use super::engine::{
    at_limit, check_run, check_start, check_u_limit, run_loop, LoopBody, Recorder, RunSummary,
    SimConfig, StepCounts, TrajectoryLog,
};
use super::integrator::{HeldInput, Integrator, OdeSystem, Rk4};
use crate::error::{ExoError, Result};
use crate::feedback::{saturate, ContinuousController};
use crate::model::{central_difference_jacobian, forward_difference_jacobian, Plant};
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
        check_u_limit(u_limit.as_slice())?;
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

    /// One control period of the sampled closed loop from augmented state `z = [x, x_c]` at
    /// time `t`: the law evaluated once (command held, saturated), the plant integrated over
    /// `period` with RK4 steps of about `dt`, the law's states advanced by forward Euler, as
    /// [`super::simulate`] and [`crate::feedback::Sampled`] do.
    pub fn sampled_map<const NA: usize>(
        &self,
        t: f64,
        z: &SVector<f64, NA>,
        period: f64,
        dt: f64,
    ) -> SVector<f64, NA> {
        let (x, xc) = Self::split(z);
        let (u, rate) = self.law.evaluate(t, &x, &xc, &self.reference.sample(t));
        let held = HeldInput {
            plant: self.plant,
            u: saturate(&u, &self.u_limit),
        };
        let steps = ((period / dt).round() as usize).max(1);
        let h = period / steps as f64;
        let mut x = x;
        for k in 0..steps {
            x = Rk4.step(&held, t + k as f64 * h, &x, h);
        }
        Self::join(&x, &(xc + rate * period))
    }

    /// Jacobian of the continuous-time closed loop at time `t` about the augmented state `z`,
    /// by central differences. Its eigenvalues decide local stability when the law acts
    /// continuously (or is sampled much faster than the closed-loop dynamics).
    pub fn continuous_jacobian<const NA: usize>(
        &self,
        t: f64,
        z: &SVector<f64, NA>,
    ) -> SMatrix<f64, NA, NA> {
        central_difference_jacobian(|zp| self.rhs(t, zp), z)
    }

    /// Jacobian of [`Self::sampled_map`] (central differences): the linearised one-period
    /// map of the sampled loop. Spectral radius above 1: the sampled loop is locally unstable
    /// at this sampling period, whatever the continuous-time loop does.
    pub fn sampled_jacobian<const NA: usize>(
        &self,
        t: f64,
        z: &SVector<f64, NA>,
        period: f64,
        dt: f64,
    ) -> Result<SMatrix<f64, NA, NA>> {
        crate::error::ensure_positive("control_period", period)?;
        crate::error::ensure_positive("dt", dt)?;
        // The same timing rule as the engine (a period that is not a multiple of dt is
        // refused, not rounded), and a bounded amount of work: 2 NA one-period maps of
        // `steps` RK4 steps.
        let steps = super::engine::integer_ratio("control_period", period, dt)?;
        crate::limits::Limit::MaxSteps.check(
            "control_period",
            crate::limits::product(&[steps, 2 * NA]),
            "integration steps",
            "use a shorter control_period or a larger dt, or raise exoctl.set_limits(max_steps=...)",
        )?;
        Ok(central_difference_jacobian(
            |zp| self.sampled_map(t, zp, period, dt),
            z,
        ))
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
        self.jacobian_from(t, z, &self.rhs(t, z))
    }

    fn jacobian_from(
        &self,
        t: f64,
        z: &SVector<f64, NA>,
        fz: &SVector<f64, NA>,
    ) -> SMatrix<f64, NA, NA> {
        forward_difference_jacobian(|zp| self.rhs(t, zp), z, fz)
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
    let counts = check_run(
        &continuous_timing(config),
        x0,
        u_limit,
        log,
        (NA, R::Sample::WIDTH),
    )?;
    run_continuous::<P, C, R, I, TrajectoryLog, NX, NC, NU, NA>(
        (plant, law, reference, integrator),
        x0,
        u_limit,
        (config, &counts),
        log,
    )
}

/// The law acts continuously: the control period plays no part (the grid is dt's).
fn continuous_timing(config: &SimConfig) -> SimConfig {
    SimConfig {
        control_period: config.dt,
        ..*config
    }
}

/// [`simulate_continuous`] into any [`Recorder`] (rows computed exactly as it logs them): a
/// run scored as it goes, without a log.
#[allow(clippy::too_many_arguments)]
pub fn simulate_continuous_recorded<
    P,
    C,
    R,
    I,
    L,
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
    recorder: &mut L,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
    I: Integrator<NA>,
    L: Recorder<NA, NU, R::Sample>,
{
    let counts = check_start(&continuous_timing(config), x0, u_limit)?;
    run_continuous::<P, C, R, I, L, NX, NC, NU, NA>(
        (plant, law, reference, integrator),
        x0,
        u_limit,
        (config, &counts),
        recorder,
    )
}

/// The continuous-time run after its checks.
#[allow(clippy::type_complexity)]
fn run_continuous<
    P,
    C,
    R,
    I,
    L,
    const NX: usize,
    const NC: usize,
    const NU: usize,
    const NA: usize,
>(
    (plant, law, reference, integrator): (&P, &C, &R, &mut I),
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    (config, counts): (&SimConfig, &StepCounts),
    log: &mut L,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
    I: Integrator<NA>,
    L: Recorder<NA, NU, R::Sample>,
{
    let system = ClosedLoop::new::<NA>(plant, law, reference, *u_limit)?;
    integrator.reset();
    let xc0 = law.start_states(
        config.t0,
        x0,
        &law.initial_state(),
        &reference.sample(config.t0),
    );
    let z0: SVector<f64, NA> = ClosedLoop::<P, C, R, NX, NC, NU>::join(x0, &xc0);
    let mut body = Continuous { system, integrator };
    run_loop(&mut body, z0, counts, config, log)
}

/// The continuous loop's body: every logged instant is a control sample.
struct Continuous<'a, 's, P, C, R, I, const NX: usize, const NC: usize, const NU: usize> {
    system: ClosedLoop<'a, P, C, R, NX, NC, NU>,
    integrator: &'s mut I,
}

impl<P, C, R, I, const NX: usize, const NC: usize, const NU: usize, const NA: usize>
    LoopBody<NA, NU> for Continuous<'_, '_, P, C, R, I, NX, NC, NU>
where
    P: Plant<NX, NU>,
    C: ContinuousController<NX, NU, NC, Reference = R::Sample>,
    R: ReferenceSignal,
    I: Integrator<NA>,
{
    type Row = R::Sample;

    #[inline]
    fn at(
        &mut self,
        _k: usize,
        t: f64,
        z: &SVector<f64, NA>,
        log_now: bool,
        summary: &mut RunSummary,
    ) -> Option<(SVector<f64, NU>, R::Sample)> {
        if !log_now {
            return None;
        }
        let (x, xc) = ClosedLoop::<P, C, R, NX, NC, NU>::split(z);
        let r = self.system.reference.sample(t);
        let raw = self.system.law.evaluate(t, &x, &xc, &r).0;
        let u = saturate(&raw, &self.system.u_limit);
        summary.control_samples += 1;
        if at_limit(&u, &self.system.u_limit) {
            summary.saturated_samples += 1;
        }
        Some((u, r))
    }

    #[inline]
    fn advance(&mut self, t: f64, z: &SVector<f64, NA>, dt: f64) -> SVector<f64, NA> {
        self.integrator.step(&self.system, t, z, dt)
    }
}
