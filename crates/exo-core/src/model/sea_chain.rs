//! Series elastic actuation on any serial chain: paper 001's eq. (1) for `N` joints.
//!
//! ```text
//! M(q) q'' + C(q, q') q' + g(q) + D q' = K (q_m - q) = tau_SEA        link side
//! J q_m'' + B q_m' + K (q_m - q) = tau                                motor side
//! ```
//!
//! Each joint has a spring of stiffness `K_i` between its link and its motor, a reflected motor
//! inertia `J_i` and motor damping `B_i`; `D` is an optional viscous resistance on the links.
//! The link side is any [`ChainLinks`]: a [`SerialArm`] of 1 to 7 joints (from DH or a URDF),
//! or paper 001's closed-form 2-DOF leg ([`super::sea_leg::LegLinks`]), whose chain is the
//! [`super::SeaLeg`] preset.
//!
//! State ordering: `x = [q (N), q' (N), q_m (N), q_m' (N)]`, so `Plant<4N, N>`; the input is the
//! motor torque `tau` (N).

use nalgebra::SVector;

use super::serial_arm::SerialArm;
use super::{JointDynamics, Plant};
use crate::error::{ensure_non_negative, ensure_positive, named, Result};

/// The link side of a series-elastic chain: rigid-body dynamics that can solve for the link
/// accelerations under the spring torque. Implementations must not allocate or panic on finite
/// input; a singular inertia matrix gives NaN accelerations (the engines report a divergence).
pub trait ChainLinks<const N: usize>: JointDynamics<N> {
    /// `q'' = M(q)^-1 (tau_SEA - C(q, q') q' - g(q) - D q')`, the link half of eq. (1).
    fn link_acceleration(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        spring_torque: &SVector<f64, N>,
        link_damping: &SVector<f64, N>,
    ) -> SVector<f64, N>;

    /// `M(q) a + C(q, q') v + g(q)`: the link torque that gives the acceleration `a` with the
    /// Coriolis matrix acting on `v` (`v = q'` for computed torque; the backstepping reference
    /// velocity `V` of paper 001's eq. (35)). `C` is the Christoffel-symbol matrix, for which
    /// `M' - 2 C` is skew-symmetric (the backstepping proof needs it).
    fn rigid_torque(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> SVector<f64, N>;
}

/// The arm's own joint friction (its `viscous` parameters) acts on top of the link damping `D`.
impl<const N: usize> ChainLinks<N> for SerialArm<N> {
    #[inline]
    fn link_acceleration(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        spring_torque: &SVector<f64, N>,
        link_damping: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let tau = spring_torque - link_damping.component_mul(qd);
        self.forward_dynamics(q, qd, &tau)
            .unwrap_or_else(|| SVector::repeat(f64::NAN))
    }

    /// One RNEA pass for `M a + C(q, q') q' + g`; for `v != q'`, the Christoffel form's
    /// `C(q, q') v - C(q, q') q' = B(q', v - q')` of the symmetric bilinear form `B` with
    /// `B(w, w) = C(q, w) w`, by polarisation: `B(x, y) = (h(x + y) - h(x - y)) / 4`,
    /// `h(w) = C(q, w) w` (two more passes without gravity).
    #[inline]
    fn rigid_torque(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut tau = self.rnea(q, qd, a, 1.0);
        if v != qd {
            let d = v - qd;
            tau += (self.coriolis(q, &(qd + d)) - self.coriolis(q, &(qd - d))) * 0.25;
        }
        tau
    }
}

/// The actuators of a series-elastic chain, one per joint (paper 001, Table 2 for its leg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaActuators<const N: usize> {
    /// Spring stiffness `K = diag(k_i)`, N m/rad (positive).
    pub stiffness: SVector<f64, N>,
    /// Reflected motor inertia `J = diag(J_i)`, kg m^2 (positive).
    pub motor_inertia: SVector<f64, N>,
    /// Motor viscous damping `B = diag(b_i)`, N m s/rad (not negative).
    pub motor_damping: SVector<f64, N>,
    /// Viscous resistance on each link, `-D q'`, N m s/rad (not negative).
    pub link_damping: SVector<f64, N>,
    /// The rated motor torque per joint, N m (positive): the actuator limit laws default to.
    pub torque_limit: SVector<f64, N>,
}

impl<const N: usize> SeaActuators<N> {
    /// The same actuator on every joint, no link damping.
    pub fn uniform(
        stiffness: f64,
        motor_inertia: f64,
        motor_damping: f64,
        torque_limit: f64,
    ) -> Self {
        Self {
            stiffness: SVector::repeat(stiffness),
            motor_inertia: SVector::repeat(motor_inertia),
            motor_damping: SVector::repeat(motor_damping),
            link_damping: SVector::zeros(),
            torque_limit: SVector::repeat(torque_limit),
        }
    }

    /// Checks every value, naming the field.
    pub fn validate(&self) -> Result<()> {
        for i in 0..N {
            for (name, v) in named!(self => stiffness, motor_inertia, torque_limit) {
                ensure_positive(name, v[i])?;
            }
            for (name, v) in named!(self => motor_damping, link_damping) {
                ensure_non_negative(name, v[i])?;
            }
        }
        Ok(())
    }
}

/// A series-elastic chain: links `B` driven through springs by motors, `Plant<4N, N>` for `N`
/// in 1..=7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaChain<const N: usize, B> {
    pub(crate) links: B,
    pub(crate) actuators: SeaActuators<N>,
}

impl<const N: usize, B: ChainLinks<N>> SeaChain<N, B> {
    /// Series elastic actuators on `links`, after checking the actuators.
    pub fn with_actuators(links: B, actuators: SeaActuators<N>) -> Result<Self> {
        actuators.validate()?;
        Ok(Self { links, actuators })
    }

    /// The link side.
    pub fn links(&self) -> &B {
        &self.links
    }

    /// The actuators.
    pub fn actuators(&self) -> &SeaActuators<N> {
        &self.actuators
    }

    /// The spring torque `tau_SEA = K (q_m - q)` from link and motor positions.
    #[inline]
    pub fn spring_torque_of(&self, q: &SVector<f64, N>, qm: &SVector<f64, N>) -> SVector<f64, N> {
        self.actuators.stiffness.component_mul(&(qm - q))
    }

    /// Motor positions that hold the links at `q` against gravity: `q_m = q + K^-1 g(q)`.
    #[inline]
    pub fn motor_position_on(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        q + self
            .links
            .gravity(q)
            .component_div(&self.actuators.stiffness)
    }

    /// Link and motor accelerations `(q'', q_m'')` of eq. (1).
    #[inline]
    pub fn accelerations(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qm: &SVector<f64, N>,
        qdm: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let a = &self.actuators;
        let spring = self.spring_torque_of(q, qm);
        let qdd = self
            .links
            .link_acceleration(q, qd, &spring, &a.link_damping);
        let qddm =
            (tau - a.motor_damping.component_mul(qdm) - spring).component_div(&a.motor_inertia);
        (qdd, qddm)
    }

    /// Total mechanical energy: link and motor kinetic, spring and gravity potential.
    pub fn energy_of(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qm: &SVector<f64, N>,
        qdm: &SVector<f64, N>,
    ) -> f64 {
        let a = &self.actuators;
        let link_kinetic = 0.5 * qd.dot(&(self.links.mass_matrix(q) * qd));
        let motor_kinetic = 0.5 * qdm.dot(&a.motor_inertia.component_mul(qdm));
        let deflection = qm - q;
        let spring = 0.5 * deflection.dot(&a.stiffness.component_mul(&deflection));
        link_kinetic + motor_kinetic + spring + self.links.potential_energy(q)
    }
}

/// Splits a chain state of length `NX = 4 N` into `(q, q', q_m, q_m')`.
#[inline]
pub fn split_chain<const N: usize, const NX: usize>(
    x: &SVector<f64, NX>,
) -> (
    SVector<f64, N>,
    SVector<f64, N>,
    SVector<f64, N>,
    SVector<f64, N>,
) {
    let block = |k: usize| SVector::<f64, N>::from_fn(|i, _| x[k * N + i]);
    (block(0), block(1), block(2), block(3))
}

/// Joins `(q, q', q_m, q_m')` into a chain state of length `NX = 4 N`.
#[inline]
pub fn join_chain<const N: usize, const NX: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qm: &SVector<f64, N>,
    qdm: &SVector<f64, N>,
) -> SVector<f64, NX> {
    SVector::<f64, NX>::from_fn(|i, _| {
        let j = i % N;
        match i / N {
            0 => q[j],
            1 => qd[j],
            2 => qm[j],
            _ => qdm[j],
        }
    })
}

/// The state-sized methods and `Plant<4N, N>` at each size `(N, 4N)` (stable Rust cannot write
/// `4 N` as a type).
macro_rules! sea_chain_sizes {
    ($(($n:literal, $nx:literal)),+) => {
        $(
            impl<B: ChainLinks<$n>> SeaChain<$n, B> {
                /// A state with the links at `(q, q')` and the motors wound so that the springs
                /// hold the links against gravity (`q_m = q + K^-1 g(q)`), `q_m' = q'`.
                pub fn state_on(&self, q: &SVector<f64, $n>, qd: &SVector<f64, $n>) -> SVector<f64, $nx> {
                    join_chain::<$n, $nx>(q, qd, &self.motor_position_on(q), qd)
                }

                /// The spring torque `tau_SEA = K (q_m - q)` of a state.
                #[inline]
                pub fn spring_torque(&self, x: &SVector<f64, $nx>) -> SVector<f64, $n> {
                    let (q, _, qm, _) = split_chain::<$n, $nx>(x);
                    self.spring_torque_of(&q, &qm)
                }

                /// The link accelerations `q''` of a state (the link half of eq. (1)).
                #[inline]
                pub fn link_acceleration(&self, x: &SVector<f64, $nx>) -> SVector<f64, $n> {
                    let (q, qd, qm, _) = split_chain::<$n, $nx>(x);
                    let spring = self.spring_torque_of(&q, &qm);
                    self.links.link_acceleration(&q, &qd, &spring, &self.actuators.link_damping)
                }

                /// Total mechanical energy of a state.
                pub fn energy(&self, x: &SVector<f64, $nx>) -> f64 {
                    let (q, qd, qm, qdm) = split_chain::<$n, $nx>(x);
                    self.energy_of(&q, &qd, &qm, &qdm)
                }
            }

            impl<B: ChainLinks<$n>> Plant<$nx, $n> for SeaChain<$n, B> {
                /// Eq. (1): link dynamics driven by the spring torque, motor dynamics by `tau`.
                #[inline(always)]
                fn derivative(&self, _t: f64, x: &SVector<f64, $nx>, tau: &SVector<f64, $n>) -> SVector<f64, $nx> {
                    let (q, qd, qm, qdm) = split_chain::<$n, $nx>(x);
                    let (qdd, qddm) = self.accelerations(&q, &qd, &qm, &qdm, tau);
                    join_chain::<$n, $nx>(&qd, &qdd, &qdm, &qddm)
                }
            }
        )+
    };
}

sea_chain_sizes!((1, 4), (2, 8), (3, 12), (4, 16), (5, 20), (6, 24), (7, 28));
