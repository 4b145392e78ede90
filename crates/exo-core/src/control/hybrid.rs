//! Computed torque on virtual-constraint outputs for a hybrid FES + motor exoskeleton of any
//! number of joints (the baseline of paper 000, eq. (5)-(8)), with the joint torque split
//! between the stimulated muscles and the motor by a [`TorqueSplit`] (the MPC allocation's
//! `crate::allocation::FesMotorSplit` implements it; the law does not know the allocation).
//!
//! - Feedback: with the outputs `y` of [`VirtualConstraints::outputs`], `y'' = J_y theta'' +
//!   drift`, the law imposes `y'' = -kp y - kd y'`, i.e. `theta''* = J_y^-1 (-kp y - kd y' -
//!   drift)`, and the joint torque `tau_d = J theta''* + C theta' + G - tau_p` on the nominal
//!   model (eq. (2)).
//! - Split ([`TorqueSplit`]): at every control step the law hands the split the demand and a
//!   prediction of it along the desired motion (inverse dynamics at `t + k delta` plus the
//!   present feedback correction, decaying with the loop's time constant `2 / kd`); the split
//!   returns the stimulation and the motor torque.
//!
//! [`VirtualConstraints::outputs`]: crate::reference::VirtualConstraints::outputs

use nalgebra::{SMatrix, SVector};

use super::Controller;
use crate::error::{ensure_finite, ExoError, Result};
use crate::math::lu::Lu;
use crate::model::{HybridExo, JointDynamics};
use crate::reference::{ConstrainedMotion, ManifoldSample, ReferenceSignal};

/// Output-space PD gains of the computed-torque law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridGains<const N: usize> {
    /// Proportional gains (1/s^2).
    pub kp: SVector<f64, N>,
    /// Derivative gains (1/s).
    pub kd: SVector<f64, N>,
}

impl<const N: usize> HybridGains<N> {
    /// Critically damped gains of natural frequency `omega` (rad/s) on every output.
    pub fn critically_damped(omega: f64) -> Self {
        Self {
            kp: SVector::repeat(omega * omega),
            kd: SVector::repeat(2.0 * omega),
        }
    }
}

/// How a hybrid law's joint torque demand is split between the stimulated muscles (an
/// extensor and a flexor per joint) and the motor.
pub trait TorqueSplit<const N: usize> {
    /// One control step at `t`: `(stimulation, motor torque)` for the demand `tau_d` at the
    /// measured joint state, with `predict(t_k) = (demand, theta_d, theta_d')` along the
    /// desired motion for a split that plans ahead.
    fn split<P>(
        &mut self,
        t: f64,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        tau_d: &SVector<f64, N>,
        predict: P,
    ) -> (SMatrix<f64, N, 2>, SVector<f64, N>)
    where
        P: FnMut(f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

    /// Back to the state right after construction.
    fn reset(&mut self);
}

/// Joint torque that moves the nominal model along `(q, q', q'')`: `J q'' + C q' + G - tau_p`
/// (eq. (2) solved for the actuation).
pub fn feedforward<const N: usize, D: JointDynamics<N>>(
    model: &HybridExo<N, D>,
    s: &ManifoldSample<N>,
) -> SVector<f64, N> {
    model.inverse_dynamics(&s.q, &s.qd, &s.qdd)
}

/// Computed torque on the virtual-constraint outputs, with the FES / motor split.
#[derive(Debug)]
pub struct HybridComputedTorque<const N: usize, const K: usize, D, S> {
    model: HybridExo<N, D>,
    motion: ConstrainedMotion<N, K>,
    gains: HybridGains<N>,
    split: S,
    last_demand: SVector<f64, N>,
}

impl<const N: usize, const K: usize, D: JointDynamics<N>, S: TorqueSplit<N>>
    HybridComputedTorque<N, K, D, S>
{
    /// The controller on the nominal `model`, tracking `motion`.
    pub fn new(
        model: HybridExo<N, D>,
        motion: ConstrainedMotion<N, K>,
        gains: HybridGains<N>,
        split: S,
    ) -> Result<Self> {
        model.validate()?;
        ensure_finite("kp", gains.kp.as_slice())?;
        ensure_finite("kd", gains.kd.as_slice())?;
        if gains.kp.iter().any(|v| *v < 0.0) || gains.kd.iter().any(|v| *v <= 0.0) {
            return Err(ExoError::invalid(
                "gains",
                "kp must not be negative and kd must be positive",
            ));
        }
        Ok(Self {
            model,
            motion,
            gains,
            split,
            last_demand: SVector::zeros(),
        })
    }

    /// The split (muscle estimate, allocations, counters).
    pub fn split(&self) -> &S {
        &self.split
    }

    /// Mutable access to the split (to set the initial muscle estimate).
    pub fn split_mut(&mut self) -> &mut S {
        &mut self.split
    }

    /// The last joint torque demand `tau_d`.
    pub fn last_demand(&self) -> &SVector<f64, N> {
        &self.last_demand
    }

    /// The motion tracked.
    pub fn motion(&self) -> &ConstrainedMotion<N, K> {
        &self.motion
    }

    /// The computed-torque demand at `(theta, theta')` against the desired sample `r`.
    pub fn demand(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        r: &ManifoldSample<N>,
    ) -> SVector<f64, N> {
        let vc = &self.motion.constraints;
        let out = vc.outputs(theta, theta_dot, &vc.phase_of(r));
        let v = -self.gains.kp.component_mul(&out.y) - self.gains.kd.component_mul(&out.y_dot);
        let theta_ddot = Lu::new(&out.jacobian)
            .map(|lu| lu.solve(&(v - out.drift)))
            .unwrap_or_else(SVector::zeros);
        let s = ManifoldSample {
            q: *theta,
            qd: *theta_dot,
            qdd: theta_ddot,
        };
        feedforward(&self.model, &s)
    }
}

impl<
        const N: usize,
        const K: usize,
        const NY: usize,
        const NU: usize,
        D: JointDynamics<N>,
        S: TorqueSplit<N>,
    > Controller<NY, NU> for HybridComputedTorque<N, K, D, S>
{
    type Reference = ManifoldSample<N>;

    fn step(&mut self, t: f64, y: &SVector<f64, NY>, r: &ManifoldSample<N>) -> SVector<f64, NU> {
        const {
            assert!(
                NY == 2 * N && NU == 3 * N,
                "measures [theta, theta'], commands [u_F, u_M]"
            )
        };
        let theta = SVector::<f64, N>::from_fn(|i, _| y[i]);
        let theta_dot = SVector::<f64, N>::from_fn(|i, _| y[N + i]);
        let tau_d = self.demand(&theta, &theta_dot, r);
        self.last_demand = tau_d;
        let correction = tau_d - feedforward(&self.model, r);
        let motion = &self.motion;
        let kd = self.gains.kd;
        let model = &self.model;
        let (stimulation, motor) = self.split.split(t, &theta, &theta_dot, &tau_d, |tk| {
            let s = motion.sample(tk);
            let ff = feedforward(model, &s);
            let decay = SVector::<f64, N>::from_fn(|i, _| (-(tk - t) * kd[i] / 2.0).exp());
            (ff + correction.component_mul(&decay), s.q, s.qd)
        });
        let mut u = SVector::<f64, NU>::zeros();
        for i in 0..N {
            u[2 * i] = stimulation[(i, 0)];
            u[2 * i + 1] = stimulation[(i, 1)];
            u[2 * N + i] = motor[i];
        }
        u
    }

    fn reset(&mut self) {
        self.split.reset();
        self.last_demand = SVector::zeros();
    }
}
