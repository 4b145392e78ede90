//! Paper 001's cascaded laws on a series-elastic chain of any size (1 to 7 joints): CT-SMC
//! (eq. (17)-(26)), CT-ST-SMC (eq. (27)-(33)) and BS-ST-SMC (eq. (34)-(49)), each an outer
//! link stage that yields the virtual motor reference `q_m^des = q + K^-1 u` (eq. (25), (35))
//! and an inner motor loop that tracks it.
//!
//! The leg's own laws (`super::smc`, `super::backstepping`) differentiate `q_m^des`
//! analytically on Taylor jets through the leg's closed-form model. A general chain's link
//! model ([`ChainLinks`], e.g. a URDF arm's RNEA) is evaluated on plain numbers, so here the
//! outer stage computes the value of `q_m^des` only, and `q_m^des'`, `q_m^des''` come from a
//! command filter or Levant's differentiator ([`MotorReference`], `super::realisation`); the
//! analytic realisation is refused. The formulas are the leg's, term for term, with per-joint
//! gains: on paper 001's leg with the same realisation the two implementations agree to
//! rounding (`tests/chain_cascade.rs`).
//!
//! Internal states, `NC = N (1 + MAX_STATES)`: the law's own one per joint (CT-ST-SMC's `z`,
//! BS-ST-SMC's integral of `|s|^(1/2) sign(s)`; zero and unused for CT-SMC), then
//! [`MAX_STATES`] realisation states per joint.

use nalgebra::SVector;

use super::cascade::{sign, signed_sqrt, MotorLoopGains, J3};
use super::discretisation::{implicit_super_twisting, implicit_twisting_integral, Discretisation};
use super::realisation::{MotorReference, MAX_STATES};
use super::{
    check_limits, BacksteppingSuperTwistingGains, ContinuousController, CtSmcGains,
    CtSuperTwistingGains,
};
use crate::error::{ExoError, Result};
use crate::model::sea_chain::{split_chain, ChainLinks, SeaActuators, SeaChain};
use crate::reference::JointTrajectory;

/// Internal states per joint of a chain cascade: its own one, then the realisation's.
pub const CHAIN_CASCADE_STATES_PER_JOINT: usize = 1 + MAX_STATES;

/// The realisation a chain cascade starts with: a second-order critically damped command
/// filter at 1000 rad/s. A device loop or `exoctl.simulate_chain` samples the law and advances
/// the filter by forward Euler, whose double eigenvalue `1 - w h` is stable for `w h < 2` and
/// does not ring for `w h <= 1`: 1000 rad/s is the fastest such filter of a 1 kHz loop (lag
/// about `2 / w` = 2 ms, which the spring turns into torque error). See `docs/assumptions.md`
/// U8.
pub const CHAIN_DEFAULT_REALISATION: MotorReference = MotorReference::CommandFilter {
    order: 2,
    bandwidth: 1000.0,
};

/// The measured chain state, split: link `q`, `q'` and motor `q_m`, `q_m'`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainMeasurement<const N: usize> {
    /// Link positions, rad.
    pub q: SVector<f64, N>,
    /// Link velocities, rad/s.
    pub qd: SVector<f64, N>,
    /// Motor positions (link side of the gear), rad.
    pub qm: SVector<f64, N>,
    /// Motor velocities, rad/s.
    pub qdm: SVector<f64, N>,
}

impl<const N: usize> ChainMeasurement<N> {
    /// Splits `[q, q', q_m, q_m']`.
    #[inline]
    pub fn of<const NX: usize>(y: &SVector<f64, NX>) -> Self {
        let (q, qd, qm, qdm) = split_chain::<N, NX>(y);
        Self { q, qd, qm, qdm }
    }
}

/// The gains of one cascaded law, and its two stages on a chain. Implemented by
/// [`CtSmcGains`], [`CtSuperTwistingGains`] and [`BacksteppingSuperTwistingGains`].
pub trait ChainCascadeGains<const N: usize>: Copy + core::fmt::Debug + PartialEq {
    /// The law's name: `"ct_smc"`, `"ct_super_twisting"` or `"backstepping_super_twisting"`.
    const KIND: &'static str;
    /// Whether the law has super-twisting terms (the implicit discretisation applies).
    const HAS_SUPER_TWISTING: bool;

    /// Checks every gain, naming it.
    fn check(&self) -> Result<()>;

    /// Outer stage: the value of `u` in `q_m^des = q + K^-1 u`, and the rates of the law's
    /// own states when they belong to this stage (zeros otherwise).
    fn link_torque<B: ChainLinks<N>>(
        &self,
        links: &B,
        discretisation: Discretisation,
        y: &ChainMeasurement<N>,
        own: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>);

    /// Inner stage: the motor torque before the output limit for the realised reference
    /// `[q_m^des, q_m^des', q_m^des'']` per joint, and the rates of the law's own states when
    /// they belong to this stage (zeros otherwise).
    fn motor_torque(
        &self,
        actuators: &SeaActuators<N>,
        discretisation: Discretisation,
        y: &ChainMeasurement<N>,
        qm_des: &[J3; N],
        own: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>);
}

/// Eq. (26) on one joint: `tau = J q_m^des'' - K_v (q_m' - q_m^des') - K_p (q_m - q_m^des) +
/// B q_m' + K (q_m - q_e)`, so that the motor error obeys `J e'' + K_v e' + K_p e = 0`. The one
/// home of the computed-torque motor loop (the leg's laws call it too).
#[inline]
pub fn computed_torque_motor_torque<const N: usize>(
    actuators: &SeaActuators<N>,
    gains: &MotorLoopGains<N>,
    q: &SVector<f64, N>,
    qm: &SVector<f64, N>,
    qdm: &SVector<f64, N>,
    qm_des: &[J3; N],
) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| {
        let e = qm[i] - qm_des[i].d[0];
        let ed = qdm[i] - qm_des[i].d[1];
        actuators.motor_inertia[i] * qm_des[i].d[2] - gains.kv[i] * ed - gains.kp[i] * e
            + actuators.motor_damping[i] * qdm[i]
            + actuators.stiffness[i] * (qm[i] - q[i])
    })
}

/// Eq. (41)-(43) on every joint: the super-twisting motor loop of BS-ST-SMC on the surface
/// `s = e_m' + e_m`, `tau = B q_m' + K (q_m - q_e) + J q_m^des'' - J e_m' - J (K_1 phi +
/// K_2 I)`, `phi = |s|^(1/2) sign(s)`, `I' = phi`. Implicit discretisation (period `h`): `phi`
/// and `I` from one backward-Euler step of (44). Returns the torque and `I'`. The one home of
/// this loop (the leg's BS-ST-SMC calls it too).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn super_twisting_motor_torque<const N: usize>(
    actuators: &SeaActuators<N>,
    gains: &BacksteppingSuperTwistingGains<N>,
    discretisation: Discretisation,
    q: &SVector<f64, N>,
    qm: &SVector<f64, N>,
    qdm: &SVector<f64, N>,
    qm_des: &[J3; N],
    integral: &SVector<f64, N>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    let a = actuators;
    let g = gains;
    let mut rate = SVector::<f64, N>::zeros();
    let mut tau = SVector::<f64, N>::zeros();
    // A loop over the joints, not `SVector::from_fn`: the compiler kept `from_fn` out of line
    // in the leg's right-hand side (one call per evaluation); the loop over a constant `N` is
    // unrolled in place.
    for i in 0..N {
        let em = qm[i] - qm_des[i].d[0];
        let emd = qdm[i] - qm_des[i].d[1];
        let phi = match discretisation {
            Discretisation::Explicit => signed_sqrt(emd + em),
            Discretisation::Implicit { period } => {
                implicit_twisting_integral(emd + em, integral[i], g.k1[i], g.k2[i], period)
            }
        };
        let integral_next = match discretisation {
            Discretisation::Explicit => integral[i],
            Discretisation::Implicit { period } => integral[i] + period * phi,
        };
        rate[i] = phi;
        tau[i] = a.motor_damping[i] * qdm[i]
            + a.stiffness[i] * (qm[i] - q[i])
            + a.motor_inertia[i] * qm_des[i].d[2]
            - a.motor_inertia[i] * emd
            - a.motor_inertia[i] * (g.k1[i] * phi + g.k2[i] * integral_next);
    }
    (tau, rate)
}

/// The tracking errors of eq. (18)-(19): `e = q - q_des`, `e' = q' - q_des'`.
#[inline]
fn errors<const N: usize>(
    y: &ChainMeasurement<N>,
    r: &JointTrajectory<N>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    (y.q - r.q, y.qd - r.qd)
}

impl<const N: usize> ChainCascadeGains<N> for CtSmcGains<N> {
    const KIND: &'static str = "ct_smc";
    const HAS_SUPER_TWISTING: bool = false;

    fn check(&self) -> Result<()> {
        self.validate()
    }

    /// Eq. (21): `u = M (q_des'' - Lambda e' - k sat(s / phi)) + C q' + g`, `s = e' + Lambda e`.
    #[inline]
    fn link_torque<B: ChainLinks<N>>(
        &self,
        links: &B,
        _: Discretisation,
        y: &ChainMeasurement<N>,
        _: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let (e, ed) = errors(y, r);
        let a = SVector::<f64, N>::from_fn(|i, _| {
            let s = ed[i] + e[i] * self.lambda[i];
            let sat = (s * (1.0 / self.phi)).clamp(-1.0, 1.0);
            r.qdd[i] - ed[i] * self.lambda[i] - sat * self.k[i]
        });
        (links.rigid_torque(&y.q, &y.qd, &y.qd, &a), SVector::zeros())
    }

    #[inline]
    fn motor_torque(
        &self,
        actuators: &SeaActuators<N>,
        _: Discretisation,
        y: &ChainMeasurement<N>,
        qm_des: &[J3; N],
        _: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        (
            computed_torque_motor_torque(actuators, &self.motor, &y.q, &y.qm, &y.qdm, qm_des),
            SVector::zeros(),
        )
    }
}

impl<const N: usize> ChainCascadeGains<N> for CtSuperTwistingGains<N> {
    const KIND: &'static str = "ct_super_twisting";
    const HAS_SUPER_TWISTING: bool = true;

    fn check(&self) -> Result<()> {
        self.validate()
    }

    /// Eq. (30)-(32): `u = M (q_des'' - Lambda e' + v) + C q' + g`, `v = -k1 |s|^(1/2) sign(s)
    /// + z`, `z' = -k2 sign(s)`; implicit: `v = -k1 phi+ + z+` from one backward-Euler step.
    #[inline]
    fn link_torque<B: ChainLinks<N>>(
        &self,
        links: &B,
        discretisation: Discretisation,
        y: &ChainMeasurement<N>,
        z: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let (e, ed) = errors(y, r);
        let mut zdot = SVector::<f64, N>::zeros();
        let a = SVector::<f64, N>::from_fn(|i, _| {
            let s = ed[i] + e[i] * self.lambda[i];
            let v = match discretisation {
                Discretisation::Explicit => {
                    zdot[i] = -self.k2[i] * sign(s);
                    z[i] - self.k1[i] * signed_sqrt(s)
                }
                Discretisation::Implicit { period } => {
                    let (phi, z_next) =
                        implicit_super_twisting(s, z[i], self.k1[i], self.k2[i], period);
                    zdot[i] = (z_next - z[i]) / period;
                    z_next - self.k1[i] * phi
                }
            };
            r.qdd[i] - ed[i] * self.lambda[i] + v
        });
        (links.rigid_torque(&y.q, &y.qd, &y.qd, &a), zdot)
    }

    #[inline]
    fn motor_torque(
        &self,
        actuators: &SeaActuators<N>,
        _: Discretisation,
        y: &ChainMeasurement<N>,
        qm_des: &[J3; N],
        _: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        (
            computed_torque_motor_torque(actuators, &self.motor, &y.q, &y.qm, &y.qdm, qm_des),
            SVector::zeros(),
        )
    }
}

impl<const N: usize> ChainCascadeGains<N> for BacksteppingSuperTwistingGains<N> {
    const KIND: &'static str = "backstepping_super_twisting";
    const HAS_SUPER_TWISTING: bool = true;

    fn check(&self) -> Result<()> {
        self.validate()
    }

    /// Eq. (35)-(36): `u = M V' + C(q, q') V + g - K_d (q' - V)`, `V = q_des' - Lambda e`.
    #[inline]
    fn link_torque<B: ChainLinks<N>>(
        &self,
        links: &B,
        _: Discretisation,
        y: &ChainMeasurement<N>,
        _: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let (e, ed) = errors(y, r);
        let v = r.qd - e.component_mul(&self.lambda);
        let vd = r.qdd - ed.component_mul(&self.lambda);
        let rigid = links.rigid_torque(&y.q, &y.qd, &v, &vd);
        (rigid - (y.qd - v).component_mul(&self.kd), SVector::zeros())
    }

    #[inline]
    fn motor_torque(
        &self,
        actuators: &SeaActuators<N>,
        discretisation: Discretisation,
        y: &ChainMeasurement<N>,
        qm_des: &[J3; N],
        integral: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        super_twisting_motor_torque(
            actuators,
            self,
            discretisation,
            &y.q,
            &y.qm,
            &y.qdm,
            qm_des,
            integral,
        )
    }
}

/// A cascaded law of paper 001 on a series-elastic chain of `N` joints with link side `B`:
/// gains `G` (per joint), the controller's model of the chain, the output limit per joint,
/// the realisation of `q_m^des'`, `q_m^des''` and the discretisation of the super-twisting
/// terms. A [`ContinuousController`] of `[q, q', q_m, q_m']` with `N (1 + MAX_STATES)` internal
/// states; [`crate::control::sampled`] makes it a device-loop controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaChainCascade<const N: usize, B, G> {
    gains: G,
    model: SeaChain<N, B>,
    tau_max: SVector<f64, N>,
    realisation: MotorReference,
    discretisation: Discretisation,
}

/// CT-SMC on a chain.
pub type ChainCtSmc<const N: usize, B> = SeaChainCascade<N, B, CtSmcGains<N>>;
/// CT-ST-SMC on a chain.
pub type ChainCtSuperTwisting<const N: usize, B> = SeaChainCascade<N, B, CtSuperTwistingGains<N>>;
/// BS-ST-SMC on a chain.
pub type ChainBacksteppingSuperTwisting<const N: usize, B> =
    SeaChainCascade<N, B, BacksteppingSuperTwistingGains<N>>;

impl<const N: usize, B: ChainLinks<N>, G: ChainCascadeGains<N>> SeaChainCascade<N, B, G> {
    /// The law with [`CHAIN_DEFAULT_REALISATION`] and explicit terms (checked gains and limit).
    pub fn new(gains: G, model: SeaChain<N, B>, tau_max: &SVector<f64, N>) -> Result<Self> {
        gains.check()?;
        Ok(Self {
            gains,
            model,
            tau_max: check_limits(tau_max)?,
            realisation: CHAIN_DEFAULT_REALISATION,
            discretisation: Discretisation::Explicit,
        })
    }

    /// The same law with another realisation: a command filter or Levant's differentiator
    /// (the analytic one needs the link model on jets, which a general chain does not have).
    pub fn with_realisation(mut self, realisation: MotorReference) -> Result<Self> {
        if realisation == MotorReference::Analytic {
            return Err(ExoError::invalid(
                "motor_reference",
                "'analytic' needs the link model on Taylor jets (paper 001's leg laws have it); \
                 a chain's cascade takes 'filter' or 'levant'",
            ));
        }
        realisation.validate()?;
        self.realisation = realisation;
        Ok(self)
    }

    /// The same law with its super-twisting terms discretised as given (CT-SMC has none and
    /// refuses the implicit form).
    pub fn with_discretisation(mut self, discretisation: Discretisation) -> Result<Self> {
        discretisation.validate()?;
        if !G::HAS_SUPER_TWISTING && discretisation != Discretisation::Explicit {
            return Err(ExoError::invalid(
                "discretisation",
                "this law has no super-twisting term to discretise",
            ));
        }
        self.discretisation = discretisation;
        Ok(self)
    }

    /// The gains.
    pub fn gains(&self) -> &G {
        &self.gains
    }

    /// The controller's model of the chain.
    pub fn model(&self) -> &SeaChain<N, B> {
        &self.model
    }

    /// The output limit per joint, N m.
    pub fn tau_max(&self) -> &SVector<f64, N> {
        &self.tau_max
    }

    /// How `q_m^des'`, `q_m^des''` are realised.
    pub fn realisation(&self) -> MotorReference {
        self.realisation
    }

    /// How the super-twisting terms are discretised.
    pub fn discretisation(&self) -> Discretisation {
        self.discretisation
    }

    /// The law's own states (`xc[..N]`).
    #[inline]
    fn own<const NC: usize>(xc: &SVector<f64, NC>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| xc[i])
    }

    /// The realisation states of joint `i`.
    #[inline]
    fn realisation_states<const NC: usize>(xc: &SVector<f64, NC>, i: usize) -> [f64; MAX_STATES] {
        core::array::from_fn(|k| xc[N + i * MAX_STATES + k])
    }

    /// The value of `q_m^des = q + K^-1 u` (eq. (25), (35)) and the outer stage's own rates.
    #[inline]
    pub fn motor_reference_value(
        &self,
        y: &ChainMeasurement<N>,
        own: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let (u, rate) = self
            .gains
            .link_torque(self.model.links(), self.discretisation, y, own, r);
        let k = &self.model.actuators().stiffness;
        (y.q + u.component_div(k), rate)
    }

    /// `(saturated torque, d/dt xc)` at `(y, xc, r)`.
    #[inline]
    pub fn evaluate_states<const NX: usize, const NC: usize>(
        &self,
        y: &SVector<f64, NX>,
        xc: &SVector<f64, NC>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, NC>) {
        const { assert!(NX == 4 * N && NC == N * CHAIN_CASCADE_STATES_PER_JOINT) };
        let m = ChainMeasurement::<N>::of(y);
        let own = Self::own(xc);
        let (value, outer_rate) = self.motor_reference_value(&m, &own, r);
        let mut rates = SVector::<f64, NC>::zeros();
        let realised: [J3; N] = core::array::from_fn(|i| {
            let w = Self::realisation_states(xc, i);
            let (jet, rate) = self.realisation.realise(J3::new([value[i], 0.0, 0.0]), &w);
            for (k, v) in rate.iter().enumerate() {
                rates[N + i * MAX_STATES + k] = *v;
            }
            jet
        });
        let (tau, inner_rate) = self.gains.motor_torque(
            self.model.actuators(),
            self.discretisation,
            &m,
            &realised,
            &own,
        );
        for i in 0..N {
            rates[i] = outer_rate[i] + inner_rate[i];
        }
        let limited =
            SVector::<f64, N>::from_fn(|i, _| tau[i].clamp(-self.tau_max[i], self.tau_max[i]));
        (limited, rates)
    }

    /// `xc` with each joint's realisation in steady state on the value of `q_m^des` at
    /// `(y, r)` (derivative states zero); the own states unchanged.
    pub fn started_states<const NX: usize, const NC: usize>(
        &self,
        y: &SVector<f64, NX>,
        xc: &SVector<f64, NC>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, NC> {
        const { assert!(NX == 4 * N && NC == N * CHAIN_CASCADE_STATES_PER_JOINT) };
        let m = ChainMeasurement::<N>::of(y);
        let (value, _) = self.motor_reference_value(&m, &Self::own(xc), r);
        let mut x = *xc;
        for i in 0..N {
            let w = self.realisation.steady_state(value[i]);
            for (k, v) in w.iter().enumerate() {
                x[N + i * MAX_STATES + k] = *v;
            }
        }
        x
    }

    /// `y` with the motors on the realised reference of the started states
    /// ([`Self::started_states`]): `q_m = q_m^des` and `q_m' = ` the realised `q_m^des'`
    /// (zero: a realisation starts at rest), as the leg's laws start.
    pub fn motors_on_reference<const NX: usize, const NC: usize>(
        &self,
        y: &SVector<f64, NX>,
        xc: &SVector<f64, NC>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, NX> {
        const { assert!(NX == 4 * N && NC == N * CHAIN_CASCADE_STATES_PER_JOINT) };
        let started = self.started_states(y, xc, r);
        let m = ChainMeasurement::<N>::of(y);
        let (value, _) = self.motor_reference_value(&m, &Self::own(&started), r);
        let mut x = *y;
        for i in 0..N {
            let w = Self::realisation_states(&started, i);
            let (jet, _) = self.realisation.realise(J3::new([value[i], 0.0, 0.0]), &w);
            x[2 * N + i] = jet.d[0];
            x[3 * N + i] = jet.d[1];
        }
        x
    }
}

/// `ContinuousController<4N, N, N (1 + MAX_STATES)>` at each size `(N, 4 N, NC)`.
macro_rules! chain_cascade_sizes {
    ($(($n:literal, $nx:literal, $nc:literal)),+) => {$(
        impl<B: ChainLinks<$n>, G: ChainCascadeGains<$n>> ContinuousController<$nx, $n, $nc>
            for SeaChainCascade<$n, B, G>
        {
            type Reference = JointTrajectory<$n>;

            fn initial_state(&self) -> SVector<f64, $nc> {
                SVector::zeros()
            }

            fn start_states(
                &self,
                _t: f64,
                y: &SVector<f64, $nx>,
                xc: &SVector<f64, $nc>,
                r: &JointTrajectory<$n>,
            ) -> SVector<f64, $nc> {
                self.started_states(y, xc, r)
            }

            fn consistent_start(
                &self,
                _t: f64,
                y: &SVector<f64, $nx>,
                xc: &SVector<f64, $nc>,
                r: &JointTrajectory<$n>,
            ) -> SVector<f64, $nx> {
                self.motors_on_reference(y, xc, r)
            }

            #[inline]
            fn evaluate(
                &self,
                _t: f64,
                y: &SVector<f64, $nx>,
                xc: &SVector<f64, $nc>,
                r: &JointTrajectory<$n>,
            ) -> (SVector<f64, $n>, SVector<f64, $nc>) {
                self.evaluate_states(y, xc, r)
            }
        }
    )+};
}
chain_cascade_sizes!(
    (1, 4, 5),
    (2, 8, 10),
    (3, 12, 15),
    (4, 16, 20),
    (5, 20, 25),
    (6, 24, 30),
    (7, 28, 35)
);
