//! A joint-space tracking run of any rigid arm (1 to 7 joints): the arm `[q, qd]` under a
//! controller of its state, on any joint reference, explicit RK4 with the law sampled every
//! step (zero-order hold), torques clipped to `u_limit`, and the engine's checks (envelope,
//! saturation, tracking) classifying the run. Paper 002's tracking experiment (section IV.A)
//! is this loop on its 4-joint arm; its wing keeps its own spec and defaults.

use nalgebra::SVector;

use super::{simulate, IdentitySensor, Rk4, RunChecks, RunSummary, SimConfig, TrajectoryLog};
use crate::error::{ensure_finite, ensure_positive, Result};
use crate::feedback::Controller;
use crate::model::serial_arm::join_state;
use crate::model::Plant;
use crate::reference::{JointTrajectory, ReferenceSignal};

/// One tracking run of an `N`-joint arm. No defaults here: the caller (a binding, a paper's
/// wing) owns them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmRunSpec<const N: usize> {
    /// Run length, s.
    pub duration: f64,
    /// RK4 step (and control period), s.
    pub dt: f64,
    /// Initial joint position, rad.
    pub q0: SVector<f64, N>,
    /// Initial joint velocity, rad/s.
    pub qd0: SVector<f64, N>,
    /// Torque limit of every joint, N m.
    pub u_limit: f64,
    /// Log every this many steps.
    pub log_every: usize,
}

impl<const N: usize> ArmRunSpec<N> {
    /// The engine's timing (checked).
    pub fn config(&self) -> Result<SimConfig> {
        let mut config = SimConfig::new(self.duration, self.dt);
        config.log_every = self.log_every;
        config.counts()?;
        Ok(config)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        ensure_finite("q0", self.q0.as_slice())?;
        ensure_finite("qd0", self.qd0.as_slice())?;
        ensure_positive("u_limit", self.u_limit)?;
        self.config().map(|_| ())
    }
}

/// A finished tracking run of an `N`-joint arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmRun {
    /// How the run ended (with the envelope, saturation and tracking checks applied).
    pub summary: RunSummary,
    /// The log: `x` rows `[q, qd]` (`2 N`), `u` the applied torque (`N`).
    pub log: TrajectoryLog,
    /// The desired position at each logged time, rows of `N`.
    pub q_ref: Vec<f64>,
    /// The desired velocity at each logged time, rows of `N`.
    pub qd_ref: Vec<f64>,
}

/// Runs `law` on `plant` along `reference` as `spec` says and classifies the run (`NX = 2 N`,
/// the arm's state size; stable Rust cannot write it as `2 N`).
pub fn run_arm_tracking<P, C, R, const N: usize, const NX: usize>(
    plant: &P,
    law: &mut C,
    reference: &R,
    spec: &ArmRunSpec<N>,
) -> Result<ArmRun>
where
    P: Plant<NX, N>,
    C: Controller<NX, N, Reference = JointTrajectory<N>>,
    R: ReferenceSignal<Sample = JointTrajectory<N>>,
{
    if NX != 2 * N {
        return Err(crate::error::ExoError::ShapeMismatch {
            name: "arm state",
            expected: 2 * N,
            got: NX,
        });
    }
    spec.validate()?;
    let config = spec.config()?;
    let mut log = TrajectoryLog::try_new(config.counts()?.rows, NX, N, 0)?;
    let x0: SVector<f64, NX> = join_state(&spec.q0, &spec.qd0);
    let mut summary = simulate(
        plant,
        law,
        reference,
        &mut IdentitySensor,
        &mut Rk4,
        &x0,
        &SVector::<f64, N>::repeat(spec.u_limit),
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
    let checks = RunChecks::default();
    let angles: [usize; N] = core::array::from_fn(|i| i);
    let velocities: [usize; N] = core::array::from_fn(|i| N + i);
    summary.check_log(&log, &angles, &velocities, &[spec.u_limit; N], &checks);
    summary.check_tracking(
        &log,
        |i| {
            (0..N)
                .map(|j| (q_ref[i * N + j] - log.x[i * NX + j]).abs())
                .fold(0.0, f64::max)
        },
        &checks,
    );
    Ok(ArmRun {
        summary,
        log,
        q_ref,
        qd_ref,
    })
}
