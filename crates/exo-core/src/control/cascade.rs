//! Shared pieces of paper 001's cascaded laws (CT-SMC, CT-ST-SMC, BS-ST-SMC): the link state
//! and reference as jets, the virtual motor reference `q_m^des` with its derivatives, and the
//! computed-torque motor loop of eq. (26).
//!
//! `q_m^des'` and `q_m^des''` are obtained analytically (see `crate::math::jet`): the link
//! acceleration and jerk come from the controller's model evaluated on the measured state
//! (`q_e'' = M^-1 (K (q_m - q_e) - C q_e' - g)` and its time derivative, which needs the
//! measured `q_m'`), the reference derivatives from the reference itself. Nothing is
//! differentiated numerically. That is the [`MotorReference::Analytic`] realisation; a law
//! may instead realise the derivatives with a command filter or Levant's differentiator
//! (`super::realisation`), whose states follow the law's own in its state vector.

use nalgebra::{SVector, Vector2};

use super::realisation::{CascadeState, MotorReference, CASCADE_STATES};
use super::{check_gains, clip, ContinuousController};

use crate::error::Result;
use crate::math::{Jet, Real};
use crate::model::sea_leg::{split, SeaLeg, SeaLegState};
use crate::reference::JointTrajectory;

/// Jets of order 2 (value, first and second time derivative).
pub type J3 = Jet<3>;

/// A pair of jets, `[hip, knee]`.
pub type Pair = [J3; 2];

/// The link state as jets: `q = [q, q', q'']`, `qd = [q', q'', q''']`, with `q''` and `q'''`
/// predicted by `model` from the measured state.
#[inline(always)]
pub fn link_jets(model: &SeaLeg, y: &SeaLegState) -> (Pair, Pair) {
    let (q, qd, qm, qdm) = split(y);
    let qdd = model.link_acceleration_of([q[0], q[1]], [qd[0], qd[1]], [qm[0], qm[1]]);
    let j1 = |v: f64, d: f64| Jet::<2>::new([v, d]);
    let jerk = model.link_acceleration_of(
        [j1(q[0], qd[0]), j1(q[1], qd[1])],
        [j1(qd[0], qdd[0]), j1(qd[1], qdd[1])],
        [j1(qm[0], qdm[0]), j1(qm[1], qdm[1])],
    );
    let qddd = [jerk[0].d[1], jerk[1].d[1]];
    (
        [0, 1].map(|i| J3::new([q[i], qd[i], qdd[i]])),
        [0, 1].map(|i| J3::new([qd[i], qdd[i], qddd[i]])),
    )
}

/// The reference as jets: `(q^des, q^des', q^des'')`, each `[value, d/dt, d2/dt2]`.
pub fn reference_jets(r: &JointTrajectory<2>) -> (Pair, Pair, Pair) {
    (
        [0, 1].map(|i| J3::new([r.q[i], r.qd[i], r.qdd[i]])),
        [0, 1].map(|i| J3::new([r.qd[i], r.qdd[i], r.qddd[i]])),
        [0, 1].map(|i| J3::new([r.qdd[i], r.qddd[i], r.qdddd[i]])),
    )
}

/// `q_m^des = q_e + K^-1 u` (eq. (25), (35)) with its first two derivatives.
#[inline(always)]
pub fn motor_reference(model: &SeaLeg, q: &Pair, u: &Pair) -> Pair {
    let k = &model.params().k;
    [0, 1].map(|i| q[i] + u[i] * (1.0 / k[i]))
}

/// The boundary-layer saturation `sat(s / phi)` of eq. (22) on a jet: linear (derivatives
/// pass through) inside the layer, constant outside.
pub fn sat_jet(s: J3, phi: f64) -> J3 {
    let x = s * (1.0 / phi);
    if x.value() > 1.0 {
        J3::constant(1.0)
    } else if x.value() < -1.0 {
        J3::constant(-1.0)
    } else {
        x
    }
}

/// `|s|^(1/2) sign(s)` on a jet. The value is exact; the first derivative
/// `s' / (2 |s|^(1/2))` has its denominator floored at `2 sqrt(floor)`; the second derivative,
/// which grows like `|s|^(-3/2)` and would inject unbounded spikes into `q_m^des''` whenever
/// the surface crosses zero, is not fed forward (taken as 0). See `docs/assumptions.md`.
pub fn signed_sqrt_jet(s: J3, floor: f64) -> J3 {
    let root = s.abs().sqrt_floored(floor);
    let first = if s.value() < 0.0 { -root } else { root };
    J3::new([first.d[0], first.d[1], 0.0])
}

/// `|s|^(1/2) sign(s)`.
#[inline]
pub fn signed_sqrt(s: f64) -> f64 {
    s.abs().sqrt().copysign(s)
}

/// `sign(s)` with `sign(0) = 0`.
#[inline]
pub fn sign(s: f64) -> f64 {
    if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Gains of the computed-torque motor loop, eq. (26) (Table 4: `Kp_motor`, `Kv_motor`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorLoopGains<const N: usize = 2> {
    /// `K_p` on the motor position error, N m/rad.
    pub kp: SVector<f64, N>,
    /// `K_v` on the motor velocity error, N m s/rad.
    pub kv: SVector<f64, N>,
}

impl<const N: usize> MotorLoopGains<N> {
    /// Checks both gains (finite, not negative), named `kp_motor` and `kv_motor`.
    pub(crate) fn validate(&self) -> Result<()> {
        check_gains("kp_motor", &self.kp)?;
        check_gains("kv_motor", &self.kv)
    }
}

/// Eq. (26): `tau = J q_m^des'' - K_v (q_m' - q_m^des') - K_p (q_m - q_m^des) + B q_m' +
/// K (q_m - q_e)`, which turns the motor error dynamics into `J e'' + K_v e' + K_p e = 0`.
#[inline(always)]
pub fn computed_torque_motor_loop(
    model: &SeaLeg,
    gains: &MotorLoopGains,
    y: &SeaLegState,
    qm_des: &Pair,
) -> Vector2<f64> {
    let (q, _, qm, qdm) = split(y);
    super::chain_cascade::computed_torque_motor_torque(
        model.actuators(),
        gains,
        &q,
        &qm,
        &qdm,
        qm_des,
    )
}

/// Moves the motor states of `y` onto a cascade's virtual reference: `q_m = q_m^des`, then
/// `q_m' = q_m^des'` (the value of `q_m^des` does not depend on `q_m`; its derivative does,
/// through the predicted link acceleration, hence two passes).
pub fn start_on_motor_reference(
    y: &SeaLegState,
    motor_reference: impl Fn(&SeaLegState) -> Pair,
) -> SeaLegState {
    let mut x = *y;
    let first = motor_reference(&x);
    x[4] = first[0].d[0];
    x[5] = first[1].d[0];
    let second = motor_reference(&x);
    x[6] = second[0].d[1];
    x[7] = second[1].d[1];
    x
}

/// A cascaded law split into its two stages, so that they can run at different rates: the
/// outer link stage (sampled, as the paper's 21 Hz myRIO loop) produces the virtual motor
/// reference `q_m^des` with two derivatives, and the inner motor stage (a motor drive's own,
/// much faster loop) tracks it. Each stage may carry two internal states (zeros if unused):
/// CT-ST-SMC's `z` is an outer state, BS-ST-SMC's integral an inner one.
pub trait CascadeLaw {
    /// Outer stage: `(q_m^des with two derivatives, d/dt outer states)`.
    fn outer(
        &self,
        y: &SeaLegState,
        outer_state: &Vector2<f64>,
        r: &JointTrajectory<2>,
    ) -> (Pair, Vector2<f64>);

    /// Inner stage: `(motor torque before saturation, d/dt inner states)`.
    fn inner(
        &self,
        y: &SeaLegState,
        motor_reference: &Pair,
        inner_state: &Vector2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>);

    /// The output limit per joint, N m.
    fn output_limit(&self) -> Vector2<f64>;

    /// How `q_m^des'` and `q_m^des''` are realised.
    fn realisation(&self) -> MotorReference;

    /// The law's own states in use (CT-SMC: 0; CT-ST-SMC, BS-ST-SMC: 2).
    fn own_states(&self) -> usize {
        2
    }

    /// True when the law's two own states belong to the outer stage (CT-ST-SMC's `z`), false
    /// when to the inner stage (BS-ST-SMC's integral; CT-SMC has none).
    fn own_states_are_outer(&self) -> bool;

    /// Both stages at once, as the continuous-time law: `(saturated torque, outer rates,
    /// inner rates)`.
    fn both(
        &self,
        y: &SeaLegState,
        outer_state: &Vector2<f64>,
        inner_state: &Vector2<f64>,
        r: &JointTrajectory<2>,
    ) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let (reference, outer_rate) = self.outer(y, outer_state, r);
        let (tau, inner_rate) = self.inner(y, &reference, inner_state);
        (clip(&tau, &self.output_limit()), outer_rate, inner_rate)
    }
}

/// The continuous-time law on its full state `xc = [own (2), realisation (8)]`: outer stage,
/// realisation of `q_m^des'`, `q_m^des''`, inner stage. Returns the saturated torque and the
/// rates of `xc`.
#[inline(always)]
pub fn evaluate_cascade<L: CascadeLaw>(
    law: &L,
    y: &SeaLegState,
    xc: &CascadeState,
    r: &JointTrajectory<2>,
) -> (Vector2<f64>, CascadeState) {
    if matches!(law.realisation(), MotorReference::Analytic) {
        evaluate_cascade_as::<L, true>(law, y, xc, r)
    } else {
        evaluate_cascade_as::<L, false>(law, y, xc, r)
    }
}

/// [`evaluate_cascade`] for a realisation known to be the analytic one (`ANALYTIC`) or not.
/// A command filter or Levant's differentiator reads the value of `q_m^des` only (as the chain
/// cascades hand it), so with `ANALYTIC = false` the derivatives the law's jets carry are dead
/// and the compiler drops their computation (the jerk from the model, the jets' products and
/// quotients); the values are the same operations either way.
#[inline(always)]
fn evaluate_cascade_as<L: CascadeLaw, const ANALYTIC: bool>(
    law: &L,
    y: &SeaLegState,
    xc: &CascadeState,
    r: &JointTrajectory<2>,
) -> (Vector2<f64>, CascadeState) {
    let own = Vector2::new(xc[0], xc[1]);
    let zero = Vector2::zeros();
    let outer_is_own = law.own_states_are_outer();
    let (outer_state, inner_state) = if outer_is_own {
        (own, zero)
    } else {
        (zero, own)
    };
    let (analytic, outer_rate) = law.outer(y, &outer_state, r);
    let (reference, mut rates) = if ANALYTIC {
        (analytic, CascadeState::zeros())
    } else {
        let value = |i: usize| J3::new([analytic[i].d[0], 0.0, 0.0]);
        law.realisation().realise_pair(&[value(0), value(1)], xc)
    };
    let (tau, inner_rate) = law.inner(y, &reference, &inner_state);
    let own_rate = if outer_is_own { outer_rate } else { inner_rate };
    rates[0] = own_rate[0];
    rates[1] = own_rate[1];
    (clip(&tau, &law.output_limit()), rates)
}

/// A cascaded law whose realisation of `q_m^des'`, `q_m^des''` is known to be the analytic one
/// (`ANALYTIC = true`) or a command filter or Levant's differentiator (`false`), as a
/// continuous-time law that evaluates that branch of [`evaluate_cascade`] without testing the
/// realisation at every right-hand side. The same numbers as the law itself; what it changes
/// is the code: with no branch in the right-hand side, the compiler computes `sin`/`cos` of the
/// link angles once for the law and the plant (two branches cannot share them with the plant's
/// derivative after them).
#[derive(Debug, Clone, Copy)]
pub struct KnownRealisation<'a, L, const ANALYTIC: bool>(&'a L);

/// A cascaded law as the [`KnownRealisation`] its realisation makes it.
#[derive(Debug, Clone, Copy)]
pub enum ByRealisation<'a, L> {
    /// The analytic realisation.
    Analytic(KnownRealisation<'a, L, true>),
    /// A command filter or Levant's differentiator.
    Realised(KnownRealisation<'a, L, false>),
}

impl<'a, L: CascadeLaw> KnownRealisation<'a, L, true> {
    /// `law`, by the kind of its realisation.
    pub fn of(law: &'a L) -> ByRealisation<'a, L> {
        if matches!(law.realisation(), MotorReference::Analytic) {
            ByRealisation::Analytic(KnownRealisation(law))
        } else {
            ByRealisation::Realised(KnownRealisation(law))
        }
    }
}

impl<L, const ANALYTIC: bool> ContinuousController<8, 2, CASCADE_STATES>
    for KnownRealisation<'_, L, ANALYTIC>
where
    L: CascadeLaw + ContinuousController<8, 2, CASCADE_STATES, Reference = JointTrajectory<2>>,
{
    type Reference = JointTrajectory<2>;

    fn initial_state(&self) -> CascadeState {
        self.0.initial_state()
    }

    fn start_states(
        &self,
        t: f64,
        y: &SeaLegState,
        xc: &CascadeState,
        r: &JointTrajectory<2>,
    ) -> CascadeState {
        self.0.start_states(t, y, xc, r)
    }

    fn consistent_start(
        &self,
        t: f64,
        y: &SeaLegState,
        xc: &CascadeState,
        r: &JointTrajectory<2>,
    ) -> SeaLegState {
        self.0.consistent_start(t, y, xc, r)
    }

    #[inline(always)]
    fn evaluate(
        &self,
        _t: f64,
        y: &SeaLegState,
        xc: &CascadeState,
        r: &JointTrajectory<2>,
    ) -> (Vector2<f64>, CascadeState) {
        evaluate_cascade_as::<L, ANALYTIC>(self.0, y, xc, r)
    }
}

/// `xc` with the realisation states in steady state on the value of `q_m^des` at `(y, r)`.
pub fn start_cascade_states<L: CascadeLaw>(
    law: &L,
    y: &SeaLegState,
    xc: &CascadeState,
    r: &JointTrajectory<2>,
) -> CascadeState {
    let own = Vector2::new(xc[0], xc[1]);
    let outer_state = if law.own_states_are_outer() {
        own
    } else {
        Vector2::zeros()
    };
    let (analytic, _) = law.outer(y, &outer_state, r);
    law.realisation().start_pair(&analytic, xc)
}

/// `y` with the motors on the realised reference at the start (see
/// [`start_on_motor_reference`]; the realisation states started by [`start_cascade_states`]).
pub fn consistent_cascade_start<L: CascadeLaw>(
    law: &L,
    y: &SeaLegState,
    xc: &CascadeState,
    r: &JointTrajectory<2>,
) -> SeaLegState {
    let start = start_cascade_states(law, y, xc, r);
    let own = Vector2::new(start[0], start[1]);
    let outer_state = if law.own_states_are_outer() {
        own
    } else {
        Vector2::zeros()
    };
    start_on_motor_reference(y, |x| {
        let (analytic, _) = law.outer(x, &outer_state, r);
        law.realisation().realise_pair(&analytic, &start).0
    })
}

/// The motor reference held from the last outer sample at `t_k` and extrapolated with its
/// own derivatives, `q(t) = q + q' tau + q'' tau^2 / 2`, `tau = t - t_k`: what a drive's
/// trajectory interpolator does between set-points from a slower supervisor.
pub fn extrapolate(reference: &Pair, tau: f64) -> Pair {
    [0, 1].map(|i| {
        let d = reference[i].d;
        J3::new([
            d[0] + d[1] * tau + 0.5 * d[2] * tau * tau,
            d[1] + d[2] * tau,
            d[2],
        ])
    })
}

/// The struct, constructor and accessors shared by the cascaded laws (fields `gains`,
/// `model`, `tau_max`, `realisation`, `discretisation`; the gains type has `paper()` and
/// `validate()`), with the law's doc comment passed through.
macro_rules! model_based_law {
    ($(#[$doc:meta])* $law:ident, $gains:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $law {
            gains: $gains,
            model: SeaLeg,
            tau_max: Vector2<f64>,
            realisation: $crate::control::realisation::MotorReference,
            discretisation: $crate::control::Discretisation,
        }

        impl $law {
            /// Builds the law with its default realisation of `q_m^des'`, `q_m^des''`
            /// ([`Self::DEFAULT_REALISATION`]); `model` is the controller's knowledge of the leg.
            pub fn new(gains: $gains, model: SeaLeg, tau_max: f64) -> Result<Self> {
                gains.validate()?;
                Ok(Self {
                    gains,
                    model,
                    tau_max: check_limit(tau_max)?,
                    realisation: Self::DEFAULT_REALISATION,
                    discretisation: $crate::control::Discretisation::Explicit,
                })
            }

            /// Table 4 gains on the Table 2 model, 50 N m limit, the default realisation.
            pub fn paper() -> Self {
                Self {
                    gains: $gains::paper(),
                    model: SeaLeg::paper(),
                    tau_max: Vector2::repeat(50.0),
                    realisation: Self::DEFAULT_REALISATION,
                    discretisation: $crate::control::Discretisation::Explicit,
                }
            }

            /// The same law with another realisation of `q_m^des'`, `q_m^des''` (checked).
            pub fn with_realisation(
                mut self,
                realisation: $crate::control::realisation::MotorReference,
            ) -> Result<Self> {
                realisation.validate()?;
                self.realisation = realisation;
                Ok(self)
            }

            /// The same law with its super-twisting terms discretised as given (checked; CT-SMC
            /// has none and refuses the implicit form).
            pub fn with_discretisation(
                mut self,
                discretisation: $crate::control::Discretisation,
            ) -> Result<Self> {
                discretisation.validate()?;
                if !Self::HAS_SUPER_TWISTING
                    && discretisation != $crate::control::Discretisation::Explicit
                {
                    return Err($crate::error::ExoError::invalid(
                        "discretisation",
                        "this law has no super-twisting term to discretise",
                    ));
                }
                self.discretisation = discretisation;
                Ok(self)
            }

            /// How the super-twisting terms are discretised.
            pub fn discretisation(&self) -> $crate::control::Discretisation {
                self.discretisation
            }

            /// How `q_m^des'`, `q_m^des''` are realised.
            pub fn realisation(&self) -> $crate::control::realisation::MotorReference {
                self.realisation
            }

            /// The gains.
            pub fn gains(&self) -> &$gains {
                &self.gains
            }

            /// The controller's model.
            pub fn model(&self) -> &SeaLeg {
                &self.model
            }

            /// The output limit per joint, N m.
            pub fn tau_max(&self) -> &Vector2<f64> {
                &self.tau_max
            }
        }

        impl ContinuousController<8, 2, { $crate::control::realisation::CASCADE_STATES }> for $law {
            type Reference = JointTrajectory<2>;

            fn initial_state(&self) -> $crate::control::realisation::CascadeState {
                $crate::control::realisation::CascadeState::zeros()
            }

            fn start_states(
                &self,
                _t: f64,
                y: &SeaLegState,
                xc: &$crate::control::realisation::CascadeState,
                r: &JointTrajectory<2>,
            ) -> $crate::control::realisation::CascadeState {
                $crate::control::cascade::start_cascade_states(self, y, xc, r)
            }

            fn consistent_start(
                &self,
                _t: f64,
                y: &SeaLegState,
                xc: &$crate::control::realisation::CascadeState,
                r: &JointTrajectory<2>,
            ) -> SeaLegState {
                $crate::control::cascade::consistent_cascade_start(self, y, xc, r)
            }

            #[inline(always)]
            fn evaluate(
                &self,
                _t: f64,
                y: &SeaLegState,
                xc: &$crate::control::realisation::CascadeState,
                r: &JointTrajectory<2>,
            ) -> (Vector2<f64>, $crate::control::realisation::CascadeState) {
                $crate::control::cascade::evaluate_cascade(self, y, xc, r)
            }
        }
    };
}
pub(crate) use model_based_law;

/// `CascadeLaw::output_limit` and `CascadeLaw::realisation` of a law built by
/// [`model_based_law`] (fields `tau_max`, `realisation`).
macro_rules! cascade_law_limits {
    () => {
        fn output_limit(&self) -> Vector2<f64> {
            self.tau_max
        }

        fn realisation(&self) -> $crate::control::realisation::MotorReference {
            self.realisation
        }
    };
}
pub(crate) use cascade_law_limits;

/// `CascadeLaw::inner` of the computed-torque laws: the motor loop of eq. (26), stateless.
macro_rules! computed_torque_inner {
    () => {
        #[inline(always)]
        fn inner(
            &self,
            y: &SeaLegState,
            reference: &Pair,
            _: &Vector2<f64>,
        ) -> (Vector2<f64>, Vector2<f64>) {
            (
                $crate::control::cascade::computed_torque_motor_loop(
                    &self.model,
                    &self.gains.motor,
                    y,
                    reference,
                ),
                Vector2::zeros(),
            )
        }
    };
}
pub(crate) use computed_torque_inner;

/// `CascadeLaw::outer` of a law whose link stage has no state of its own (CT-SMC, BS-ST-SMC):
/// its `motor_reference(y, r)` and a zero rate.
macro_rules! stateless_outer {
    () => {
        #[inline(always)]
        fn outer(
            &self,
            y: &SeaLegState,
            _: &Vector2<f64>,
            r: &JointTrajectory<2>,
        ) -> (Pair, Vector2<f64>) {
            (self.motor_reference(y, r), Vector2::zeros())
        }
    };
}
pub(crate) use stateless_outer;
