//! An admittance interaction loop on any arm of 1 to 7 joints: paper 002's outer loop
//! (Fig. 1 without its sEMG and intention parts) around any joint-space law.
//!
//! Per control sample (period `h`): the sensed handle force `F_h` drives the admittance (3),
//! `M_x x_c'' + B_x (x_c' - x_d') + K_x (x_c - x_d) = F_h`, about a rest point `x_d` (settable,
//! default the task point's start) in the arm's task plane (base-frame X and Y); the CLIK (5)
//! turns `x_c` (height held) into the joint command `(q_c, q_c')`; the inner law (M1, M3, or
//! any [`Controller`] of `[q, q']` tracking a [`JointTrajectory`]) tracks it. Paper 002's own
//! loop (`papers::p002::interaction`) adds the sEMG stiffness and the intention estimate on
//! the same pieces.

use nalgebra::{SVector, Vector2, Vector3};

use super::admittance::{Admittance, Clik, Damping};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, ExoError, Result};
use crate::feedback::Controller;
use crate::model::serial_arm::join_state;
use crate::model::SerialArm;
use crate::reference::JointTrajectory;

/// The settings of an [`AdmittanceLoop`] besides its arm and inner law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceSettings<const N: usize> {
    /// `M_x` per task axis, kg (positive).
    pub mass: Vector2<f64>,
    /// `B_x`, constant or force-adapted.
    pub damping: Damping,
    /// `K_x` per task axis, N/m (not negative; zero: a pure mass-damper).
    pub stiffness: Vector2<f64>,
    /// The CLIK gain `K_c` (positive).
    pub clik_gain: f64,
    /// The control period `h`, s (positive): the admittance and the CLIK advance by it.
    pub period: f64,
    /// The start pose, rad (the admittance and the CLIK start there, at rest).
    pub q0: SVector<f64, N>,
}

/// Paper 002's admittance (3) and CLIK (5) around the joint-space law `C` on an `N`-joint arm
/// with state `[q, q']` of size `NX = 2 N`. `step` allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct AdmittanceLoop<const N: usize, const NX: usize, C> {
    kinematics: SerialArm<N>,
    settings: AdmittanceSettings<N>,
    admittance: Admittance,
    clik: Clik<N>,
    start: Vector2<f64>,
    height: f64,
    rest: Vector2<f64>,
    inner: C,
}

impl<const N: usize, const NX: usize, C> AdmittanceLoop<N, NX, C>
where
    C: Controller<NX, N, Reference = JointTrajectory<N>>,
{
    /// The loop on `kinematics` (the controller's model of the arm, for the forward kinematics
    /// and the Jacobian) around `inner`, with the rest point at the task point of `q0`.
    pub fn new(
        kinematics: SerialArm<N>,
        inner: C,
        settings: AdmittanceSettings<N>,
    ) -> Result<Self> {
        if NX != 2 * N {
            return Err(ExoError::ShapeMismatch {
                name: "y",
                expected: 2 * N,
                got: NX,
            });
        }
        ensure_positive("period", settings.period)?;
        for k in settings.stiffness.iter() {
            ensure_non_negative("stiffness", *k)?;
        }
        ensure_finite("q0", settings.q0.as_slice())?;
        let (p0, _) = kinematics.forward_kinematics(&settings.q0);
        let start = Vector2::new(p0[0], p0[1]);
        ensure_finite("q0", start.as_slice())?;
        Ok(Self {
            kinematics,
            admittance: Admittance::new(settings.mass, settings.damping, start)?,
            clik: Clik::new(settings.clik_gain, settings.q0)?,
            settings,
            start,
            height: p0[2],
            rest: start,
            inner,
        })
    }

    /// The same loop with its rest point `x_d` at `rest` (m, task plane).
    pub fn with_rest_point(mut self, rest: Vector2<f64>) -> Result<Self> {
        ensure_finite("rest_point", rest.as_slice())?;
        self.rest = rest;
        Ok(self)
    }

    /// The admittance's output `x_c`, m.
    pub fn commanded_position(&self) -> &Vector2<f64> {
        self.admittance.position()
    }

    /// The CLIK's joint command `q_c`, rad.
    pub fn joint_command(&self) -> &SVector<f64, N> {
        self.clik.position()
    }

    /// The rest point `x_d`, m.
    pub fn rest_point(&self) -> &Vector2<f64> {
        &self.rest
    }

    /// The settings.
    pub fn settings(&self) -> &AdmittanceSettings<N> {
        &self.settings
    }

    /// The inner law.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// One control sample at `t`: the measured `q`, `q'` and the sensed force `F_h` (N, task
    /// plane; a non-finite force is read as zero); the inner law's torque.
    #[inline]
    pub fn step(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        force: &Vector2<f64>,
    ) -> SVector<f64, N> {
        let force = if force.iter().all(|v| v.is_finite()) {
            *force
        } else {
            Vector2::zeros()
        };
        // (3), the rest point fixed (x_d' = x_d'' = 0).
        self.admittance.step(
            self.settings.period,
            &force,
            &self.rest,
            &Vector2::zeros(),
            &self.settings.stiffness,
        );
        let xc = self.admittance.position();
        // (5), the height held.
        let target = Vector3::new(xc[0], xc[1], self.height);
        let (q_c, qd_c) = self
            .clik
            .step(&self.kinematics, &target, self.settings.period);
        let r = JointTrajectory {
            q: q_c,
            qd: qd_c,
            ..JointTrajectory::hold(q_c)
        };
        self.inner.step(t, &join_state::<N, NX>(q, qd), &r)
    }

    /// Back to the state after construction (the rest point kept).
    pub fn reset(&mut self) {
        self.admittance.reset(self.start);
        self.clik.reset(self.settings.q0);
        self.inner.reset();
    }
}
