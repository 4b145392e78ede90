//! M1 of paper 002 (section IV.A): PD control with gravity compensation for the n-joint arm,
//! `tau = -k_p e - k_d e' + G0(q)`, `e = q - q_c`, with the nominal model's gravity `G0`; a
//! [`crate::feedback::Controller`] of the arm state `[q, qd]` for every arm size, 1 to 7 joints.

use nalgebra::SVector;

use super::{arm_controller, saturate};
use crate::error::{ensure_non_negative, ensure_positive, Result};
use crate::model::SerialArm;
use crate::reference::JointTrajectory;

/// M1: `tau = -k_p e - k_d e' + G0(q)` (paper 002, section IV.A), saturated to `tau_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPdGravity<const N: usize> {
    kp: SVector<f64, N>,
    kd: SVector<f64, N>,
    model: SerialArm<N>,
    tau_max: SVector<f64, N>,
}

impl<const N: usize> ArmPdGravity<N> {
    /// Builds M1 from its diagonal gains, the nominal model and the symmetric torque limit.
    pub fn new(
        kp: SVector<f64, N>,
        kd: SVector<f64, N>,
        model: SerialArm<N>,
        tau_max: f64,
    ) -> Result<Self> {
        for i in 0..N {
            ensure_non_negative("kp", kp[i])?;
            ensure_non_negative("kd", kd[i])?;
        }
        ensure_positive("tau_max", tau_max)?;
        Ok(Self {
            kp,
            kd,
            model,
            tau_max: SVector::repeat(tau_max),
        })
    }

    /// M1 from gains and a limit its caller guarantees valid (non-negative gains, positive
    /// limit), for infallible presets.
    pub(crate) fn trusted(
        kp: SVector<f64, N>,
        kd: SVector<f64, N>,
        model: SerialArm<N>,
        tau_max: f64,
    ) -> Self {
        Self {
            kp,
            kd,
            model,
            tau_max: SVector::repeat(tau_max),
        }
    }

    /// Proportional gains.
    pub fn kp(&self) -> &SVector<f64, N> {
        &self.kp
    }

    /// Derivative gains.
    pub fn kd(&self) -> &SVector<f64, N> {
        &self.kd
    }

    /// Output limit per joint, N m.
    pub fn tau_max(&self) -> &SVector<f64, N> {
        &self.tau_max
    }

    /// The command at joint state `(q, qd)` for reference `r`.
    #[inline]
    pub fn command(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, N> {
        let e = q - r.q;
        let ed = qd - r.qd;
        let tau = -self.kp.component_mul(&e) - self.kd.component_mul(&ed) + self.model.gravity(q);
        saturate(&tau, &self.tau_max)
    }
}

arm_controller!(
    [] (1, 2) => ArmPdGravity<1>, (2, 4) => ArmPdGravity<2>, (3, 6) => ArmPdGravity<3>,
    (4, 8) => ArmPdGravity<4>, (5, 10) => ArmPdGravity<5>, (6, 12) => ArmPdGravity<6>,
    (7, 14) => ArmPdGravity<7>;
    |law, _t, q, qd, r| law.command(&q, &qd, r),
    |_| ()
);
