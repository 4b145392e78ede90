//! The hybrid FES + motor exoskeleton (paper 000's eq. (1)-(4)), const-generic over the number
//! of joints `N`, with the muscle states an allocation (eq. (49)) predicts. The documented
//! 2-DOF sit-to-stand instance and its postures are paper 000's presets
//! (`crate::papers::p000::preset`).
//!
//! `x' = f(x) + g_F(x) u_F + g_M(x) u_M` with `x = [theta, theta']` in eq. (1). The FES input
//! does not act on the joints directly: each of the `2N` stimulated muscles (an extensor and a
//! flexor per joint) has an activation `a` and a fatigue `mu` state, and its torque is
//! `mu a phi(theta) psi(theta') scale` (see [`MuscleParams`]). The plant's state is therefore
//!
//! `x = [theta (N), theta' (N), a (2N), mu (2N)]`, `NX = 6N`,
//!
//! and its input `u = [u_F (2N) in [0, 1], u_M (N)]`, `NU = 3N`. Muscle `2i` is the extensor
//! and `2i + 1` the flexor of joint `i`. The joint dynamics
//! `J theta'' + C theta' + G = tau_p + B_F(theta, theta') (mu . a) + B_M u_M`
//! are eq. (2)-(4) with `B_M = I` (the motor input in N m) and `B_F`'s column of muscle `m`
//! equal to its signed torque gain on its joint.

use nalgebra::SVector;

use super::muscle::{MuscleParams, PassiveJoint};
use super::planar_chain::PlanarChain;
use super::{JointDynamics, Plant};
use crate::error::{ensure_finite, ExoError, Result};
use crate::math::lu::Lu;

/// The hybrid exoskeleton with joint dynamics `D`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridExo<const N: usize, D> {
    /// Joint-space rigid-body dynamics (`J`, `C theta'`, `G` of eq. (2)).
    pub dynamics: D,
    /// Per joint `[extensor, flexor]`.
    pub muscles: [[MuscleParams; 2]; N],
    /// Passive joint moments `tau_p` of eq. (2).
    pub passive: [PassiveJoint; N],
    /// Motor torque limit per joint (N m); the plant saturates `u_M` to it.
    pub motor_limit: SVector<f64, N>,
    /// A bounded external disturbance torque `v_d` (eq. (10)) per joint,
    /// `amplitude sin(2 pi frequency t)` (N m, Hz); zero by default.
    pub disturbance_amplitude: SVector<f64, N>,
    /// See `disturbance_amplitude`.
    pub disturbance_frequency: SVector<f64, N>,
}

/// Index of the activation of muscle `m` in the state.
#[inline]
pub const fn activation_index(n: usize, m: usize) -> usize {
    2 * n + m
}

/// Index of the fatigue of muscle `m` in the state.
#[inline]
pub const fn fatigue_index(n: usize, m: usize) -> usize {
    4 * n + m
}

impl<const N: usize, D: JointDynamics<N>> HybridExo<N, D> {
    /// Checks every muscle, passive and motor parameter.
    pub fn validate(&self) -> Result<()> {
        for pair in &self.muscles {
            pair[0].validate("muscles")?;
            pair[1].validate("muscles")?;
        }
        for p in &self.passive {
            p.validate("passive")?;
        }
        ensure_finite("motor_limit", self.motor_limit.as_slice())?;
        ensure_finite("disturbance", self.disturbance_amplitude.as_slice())?;
        ensure_finite("disturbance", self.disturbance_frequency.as_slice())?;
        if self.motor_limit.iter().any(|v| *v < 0.0) {
            return Err(ExoError::invalid("motor_limit", "must not be negative"));
        }
        Ok(())
    }

    /// The muscle of index `m` (`2i` extensor, `2i + 1` flexor of joint `i`).
    #[inline]
    pub fn muscle(&self, m: usize) -> &MuscleParams {
        &self.muscles[m / 2][m % 2]
    }

    /// The joint angles and velocities of a state.
    #[inline]
    pub fn joints<const NX: usize>(
        &self,
        x: &SVector<f64, NX>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let theta = SVector::<f64, N>::from_fn(|i, _| x[i]);
        let theta_dot = SVector::<f64, N>::from_fn(|i, _| x[N + i]);
        (theta, theta_dot)
    }

    /// The net FES torque per joint at state `x`: `B_F(theta, theta') (mu . a)`.
    pub fn fes_torque<const NX: usize>(&self, x: &SVector<f64, NX>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| {
            (0..2)
                .map(|side| {
                    let m = 2 * i + side;
                    self.muscle(m).torque(
                        x[fatigue_index(N, m)],
                        x[activation_index(N, m)],
                        x[i],
                        x[N + i],
                    )
                })
                .sum()
        })
    }

    /// The passive moments `tau_p` at state `x`.
    pub fn passive_torque<const NX: usize>(&self, x: &SVector<f64, NX>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| self.passive[i].moment(x[i], x[N + i]))
    }

    /// The disturbance torque at time `t`.
    #[inline]
    pub fn disturbance(&self, t: f64) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| {
            self.disturbance_amplitude[i]
                * (2.0 * core::f64::consts::PI * self.disturbance_frequency[i] * t).sin()
        })
    }

    /// The motor torque the plant applies for the command `u` (saturated).
    pub fn motor_torque<const NU: usize>(&self, u: &SVector<f64, NU>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| {
            u[2 * N + i].clamp(-self.motor_limit[i], self.motor_limit[i])
        })
    }

    /// A state at joint state `(theta, theta')` with every muscle at activation `a`
    /// and fatigue `mu`.
    pub fn state<const NX: usize>(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        a: f64,
        mu: f64,
    ) -> SVector<f64, NX> {
        const { assert!(NX == 6 * N, "a hybrid state has 6 N components") };
        let mut x = SVector::<f64, NX>::zeros();
        for i in 0..N {
            x[i] = theta[i];
            x[N + i] = theta_dot[i];
        }
        for m in 0..2 * N {
            x[activation_index(N, m)] = a;
            x[fatigue_index(N, m)] = mu;
        }
        x
    }

    /// Inverse dynamics: the actuation `J theta'' + C theta' + G - tau_p` that moves the joints
    /// along `(theta, theta', theta'')` (eq. (2) solved for the actuation).
    pub fn inverse_dynamics(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        theta_ddot: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let passive =
            SVector::<f64, N>::from_fn(|i, _| self.passive[i].moment(theta[i], theta_dot[i]));
        self.dynamics.inverse_dynamics(theta, theta_dot, theta_ddot) - passive
    }

    /// Joint accelerations from the total joint torque `tau` (eq. (2)); NaN where `J` is
    /// singular (never for a valid chain).
    pub fn joint_acceleration(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let rhs = tau - self.dynamics.coriolis(theta, theta_dot) - self.dynamics.gravity(theta);
        Lu::new(&self.dynamics.mass_matrix(theta))
            .map(|lu| lu.solve(&rhs))
            .unwrap_or_else(|| SVector::repeat(f64::NAN))
    }
}

impl<const N: usize, const NX: usize, const NU: usize, D: JointDynamics<N>> Plant<NX, NU>
    for HybridExo<N, D>
{
    /// Eq. (1)-(4) with the muscle activation and fatigue dynamics of section 2 / eq. (49).
    fn derivative(&self, t: f64, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        const {
            assert!(
                NX == 6 * N && NU == 3 * N,
                "a hybrid plant is Plant<6 N, 3 N>"
            )
        };
        let (theta, theta_dot) = self.joints(x);
        let tau = self.passive_torque(x)
            + self.fes_torque(x)
            + self.motor_torque(u)
            + self.disturbance(t);
        let theta_ddot = self.joint_acceleration(&theta, &theta_dot, &tau);
        let mut dx = SVector::<f64, NX>::zeros();
        for i in 0..N {
            dx[i] = theta_dot[i];
            dx[N + i] = theta_ddot[i];
        }
        for m in 0..2 * N {
            let muscle = self.muscle(m);
            let a = x[activation_index(N, m)];
            let mu = x[fatigue_index(N, m)];
            dx[activation_index(N, m)] = muscle.activation_rate(a, u[m]);
            dx[fatigue_index(N, m)] = muscle.fatigue_rate(mu, a);
        }
        dx
    }
}

/// The 2-DOF sit-to-stand instance: joint 1 the knee (`theta_1`), joint 2 the hip
/// (`theta_2`), shank held vertical by the orthosis, thigh and head-arms-trunk driven.
pub type SitToStandExo = HybridExo<2, PlanarChain<2>>;
