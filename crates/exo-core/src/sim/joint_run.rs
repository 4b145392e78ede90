//! A joint-space tracking run of any plant whose state starts with its joint positions and
//! velocities (`[q, q', ...]`: a rigid arm, a series-elastic chain): the plant under a
//! controller of its full state, on any joint reference, explicit RK4 with the law sampled
//! every step (zero-order hold), torques clipped to the actuator limit and to the joints'
//! `effort`, and the engine's checks (envelope, joint limits, saturation, tracking)
//! classifying the run.

use nalgebra::SVector;

use super::{simulate, IdentitySensor, Rk4, RunChecks, RunSummary, SimConfig, TrajectoryLog};
use crate::error::{ensure_finite, ExoError, Result};
use crate::feedback::Controller;
use crate::model::{JointLimits, Plant};
use crate::reference::{JointTrajectory, ReferenceSignal};

/// One tracking run of an `N`-joint plant with state size `NX` (at least `2 N`). No defaults
/// here: the caller (a binding, a paper's wing) owns them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRunSpec<const N: usize, const NX: usize> {
    /// Run length, s.
    pub duration: f64,
    /// RK4 step (and control period), s.
    pub dt: f64,
    /// Initial plant state.
    pub x0: SVector<f64, NX>,
    /// Torque limit of each joint, N m (the joints' `effort` limits clip it further).
    pub u_limit: SVector<f64, N>,
    /// Log every this many steps.
    pub log_every: usize,
    /// The run's checks (saturation share, tracking bound, envelope).
    pub checks: RunChecks,
}

impl<const N: usize, const NX: usize> JointRunSpec<N, NX> {
    /// The engine's timing (checked).
    pub fn config(&self) -> Result<SimConfig> {
        let mut config = SimConfig::new(self.duration, self.dt);
        config.log_every = self.log_every;
        config.counts()?;
        Ok(config)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        if NX < 2 * N {
            return Err(ExoError::ShapeMismatch {
                name: "x0",
                expected: 2 * N,
                got: NX,
            });
        }
        ensure_finite("x0", self.x0.as_slice())?;
        for v in self.u_limit.iter() {
            crate::error::ensure_positive("u_limit", *v)?;
        }
        self.checks.validate()?;
        self.config().map(|_| ())
    }
}

/// A finished joint tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRun {
    /// How the run ended (with the envelope, joint-limit, saturation and tracking checks).
    pub summary: RunSummary,
    /// The log: `x` rows of the plant state (`NX`), `u` the applied torque (`N`).
    pub log: TrajectoryLog,
    /// The desired position at each logged time, rows of `N`.
    pub q_ref: Vec<f64>,
    /// The desired velocity at each logged time, rows of `N`.
    pub qd_ref: Vec<f64>,
    /// The torque limit applied per joint (the spec's, clipped to the joints' `effort`).
    pub u_limit: Vec<f64>,
}

/// Runs `law` on `plant` along `reference` as `spec` says, with the plant's joint `limits`,
/// and classifies the run.
pub fn run_joint_tracking<P, C, R, const N: usize, const NX: usize>(
    plant: &P,
    law: &mut C,
    reference: &R,
    limits: &[JointLimits; N],
    spec: &JointRunSpec<N, NX>,
) -> Result<JointRun>
where
    P: Plant<NX, N>,
    C: Controller<NX, N, Reference = JointTrajectory<N>>,
    R: ReferenceSignal<Sample = JointTrajectory<N>>,
{
    spec.validate()?;
    let config = spec.config()?;
    let u_limit = SVector::<f64, N>::from_fn(|i, _| spec.u_limit[i].min(limits[i].effort));
    let mut log = TrajectoryLog::try_new(config.counts()?.rows, NX, N, 0)?;
    let mut summary = simulate(
        plant,
        law,
        reference,
        &mut IdentitySensor,
        &mut Rk4,
        &spec.x0,
        &u_limit,
        &config,
        &mut log,
    )?;
    let rows = log.rows();
    let mut q_ref = Vec::with_capacity(rows * N);
    let mut qd_ref = Vec::with_capacity(rows * N);
    for t in log.t.iter() {
        let s = reference.sample(*t);
        q_ref.extend_from_slice(s.q.as_slice());
        qd_ref.extend_from_slice(s.qd.as_slice());
    }
    let angles: [usize; N] = core::array::from_fn(|i| i);
    let velocities: [usize; N] = core::array::from_fn(|i| N + i);
    summary.check_log(&log, &angles, &velocities, u_limit.as_slice(), &spec.checks);
    summary.check_joint_limits(&log, &angles, &velocities, limits);
    summary.check_tracking(
        &log,
        |i| {
            (0..N)
                .map(|j| (q_ref[i * N + j] - log.x[i * NX + j]).abs())
                .fold(0.0, f64::max)
        },
        &spec.checks,
    );
    Ok(JointRun {
        summary,
        log,
        q_ref,
        qd_ref,
        u_limit: u_limit.as_slice().to_vec(),
    })
}
