//! Paper 002's tracking experiment (section IV.A): the desired trajectory eq. (44), the run
//! spec with its defaults, and the run of M1-M3 on the 4-joint arm.
//!
//! The arm tracks eq. (44) under M1 ([`ArmPdGravity`]) or M2/M3 ([`ArmPpc`]), integrated by
//! explicit RK4 with the law sampled every step (zero-order hold) and the torques clipped to
//! `u_limit`; the engine's checks (envelope, saturation, tracking) classify the run.

use nalgebra::SVector;

use super::arm::{each_arm_ppc, ArmPpc, TAU_MAX};
use crate::control::{ArmPdGravity, Controller, PpcStatus};
use crate::error::{ensure_finite, ensure_positive, Result};
use crate::model::serial_arm::join_state;
use crate::model::SerialArm;
use crate::reference::{FourierReference, JointReference, JointTrajectory};
use crate::sim::{
    run_joint_tracking, JointRun, JointRunSpec, RunChecks, RunSummary, SimConfig, TrajectoryLog,
};

type V4 = SVector<f64, 4>;

/// The initial joint position of section IV.A (at rest), rad; also eq. (44)'s offset.
pub const Q0: [f64; 4] = [0.0, 0.3, 0.0, 1.57];

/// A one-harmonic joint trajectory `q_d(t) = offset + cos * cos(w t) + sin * sin(w t)`,
/// `w = 2 pi / period`; [`DesiredTrajectory::default`] is eq. (44).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesiredTrajectory {
    /// Period, s (eq. (44): `2 pi`).
    pub period: f64,
    /// Constant term, rad.
    pub offset: V4,
    /// Cosine amplitudes, rad.
    pub cos: V4,
    /// Sine amplitudes, rad.
    pub sin: V4,
}

impl Default for DesiredTrajectory {
    /// Eq. (44): `q_d = [0.3 cos t + 0.1 sin t, 0.3 + 0.1 sin t, -0.3 cos t + 0.1 sin t,
    /// 1.57 + 0.3 cos t]`.
    fn default() -> Self {
        Self {
            period: core::f64::consts::TAU,
            offset: V4::from(Q0),
            cos: V4::from([0.3, 0.0, -0.3, 0.3]),
            sin: V4::from([0.1, 0.1, 0.1, 0.0]),
        }
    }
}

impl DesiredTrajectory {
    /// The reference signal (checks the period and the amplitudes).
    pub fn reference(&self) -> Result<FourierReference<4>> {
        FourierReference::new(self.period, self.offset, vec![self.cos], vec![self.sin])
    }
}

/// What a tracking run follows: eq. (44)'s kind of one-harmonic trajectory, or any joint
/// reference (a Fourier series, a spline or a recorded trajectory).
#[derive(Debug, Clone, PartialEq)]
pub enum TrackingReference {
    /// A one-harmonic trajectory (the default: eq. (44)).
    Harmonic(DesiredTrajectory),
    /// Any 4-joint reference.
    Signal(JointReference<4>),
}

impl TrackingReference {
    /// The reference signal (checks a harmonic trajectory's period and amplitudes).
    pub fn signal(&self) -> Result<JointReference<4>> {
        match self {
            Self::Harmonic(d) => d.reference().map(JointReference::Fourier),
            Self::Signal(r) => Ok(r.clone()),
        }
    }
}

/// One tracking run; [`TrackingSpec::default`] is section IV.A's set-up (20 s from [`Q0`] at
/// rest, 1 ms, 85 N m, eq. (44)) and the one home of each default.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingSpec {
    /// Run length, s.
    pub duration: f64,
    /// RK4 step (and control period), s.
    pub dt: f64,
    /// Initial joint position, rad.
    pub q0: V4,
    /// Initial joint velocity, rad/s.
    pub qd0: V4,
    /// Torque limit of every joint, N m.
    pub u_limit: f64,
    /// The desired trajectory.
    pub reference: TrackingReference,
    /// Log every this many steps.
    pub log_every: usize,
}

impl Default for TrackingSpec {
    fn default() -> Self {
        Self {
            duration: 20.0,
            dt: 1e-3,
            q0: V4::from(Q0),
            qd0: V4::zeros(),
            u_limit: TAU_MAX,
            reference: TrackingReference::Harmonic(DesiredTrajectory::default()),
            log_every: 1,
        }
    }
}

impl TrackingSpec {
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
        if let TrackingReference::Harmonic(d) = &self.reference {
            d.reference()?;
        }
        self.config().map(|_| ())
    }
}

/// The laws of the tracking experiment: M1, or M2/M3.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum TrackingLaw {
    /// M1: PD with gravity compensation.
    Pd(ArmPdGravity<4>),
    /// M2 or M3: prescribed performance with neural backstepping.
    Ppc(ArmPpc),
}

/// A finished tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingRun {
    /// How the run ended (with the envelope, saturation and tracking checks applied).
    pub summary: RunSummary,
    /// The log: `x` rows `[q, qd]`, `u` the applied torque.
    pub log: TrajectoryLog,
    /// The desired position at each logged time, rows of 4.
    pub q_ref: Vec<f64>,
    /// The desired velocity at each logged time, rows of 4.
    pub qd_ref: Vec<f64>,
    /// M2/M3's bound events and `e(0)`; `None` for M1.
    pub ppc: Option<(PpcStatus, V4)>,
}

fn run_law<C: Controller<8, 4, Reference = JointTrajectory<4>>>(
    plant: &SerialArm<4>,
    law: &mut C,
    reference: &JointReference<4>,
    spec: &TrackingSpec,
) -> Result<JointRun> {
    let general = JointRunSpec::<4, 8> {
        duration: spec.duration,
        dt: spec.dt,
        x0: join_state(&spec.q0, &spec.qd0),
        u_limit: V4::repeat(spec.u_limit),
        log_every: spec.log_every,
        checks: RunChecks::default(),
    };
    run_joint_tracking(plant, law, reference, plant.limits(), &general)
}

/// Runs `law` on `plant` as `spec` says and classifies the run.
pub fn run_tracking(
    plant: &SerialArm<4>,
    law: &mut TrackingLaw,
    spec: &TrackingSpec,
) -> Result<TrackingRun> {
    spec.validate()?;
    let reference = spec.reference.signal()?;
    // The general joint run (section IV.A's loop is it on the 4-joint arm).
    let run = match law {
        TrackingLaw::Pd(c) => run_law(plant, c, &reference, spec)?,
        TrackingLaw::Ppc(p) => each_arm_ppc!(p, c => run_law(plant, c, &reference, spec)?),
    };
    let ppc = match law {
        TrackingLaw::Pd(_) => None,
        TrackingLaw::Ppc(p) => Some((p.status(), p.initial_error())),
    };
    Ok(TrackingRun {
        summary: run.summary,
        log: run.log,
        q_ref: run.q_ref,
        qd_ref: run.qd_ref,
        ppc,
    })
}
