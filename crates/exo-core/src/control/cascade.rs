//! Shared pieces of paper 001's cascaded laws (CT-SMC, CT-ST-SMC, BS-ST-SMC): the link state
//! and reference as jets, the virtual motor reference `q_m^des` with its derivatives, and the
//! computed-torque motor loop of eq. (26).
//!
//! `q_m^des'` and `q_m^des''` are obtained analytically (see `crate::math::jet`): the link
//! acceleration and jerk come from the controller's model evaluated on the measured state
//! (`q_e'' = M^-1 (K (q_m - q_e) - C q_e' - g)` and its time derivative, which needs the
//! measured `q_m'`), the reference derivatives from the reference itself. Nothing is
//! differentiated numerically.

use nalgebra::Vector2;

use super::clip;

use crate::math::{Jet, Real};
use crate::model::sea_leg::{split, SeaLeg, SeaLegState};
use crate::reference::JointTrajectory;

/// Jets of order 2 (value, first and second time derivative).
pub type J3 = Jet<3>;

/// A pair of jets, `[hip, knee]`.
pub type Pair = [J3; 2];

/// The link state as jets: `q = [q, q', q'']`, `qd = [q', q'', q''']`, with `q''` and `q'''`
/// predicted by `model` from the measured state.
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
pub struct MotorLoopGains {
    /// `K_p` on the motor position error, N m/rad.
    pub kp: Vector2<f64>,
    /// `K_v` on the motor velocity error, N m s/rad.
    pub kv: Vector2<f64>,
}

/// Eq. (26): `tau = J q_m^des'' - K_v (q_m' - q_m^des') - K_p (q_m - q_m^des) + B q_m' +
/// K (q_m - q_e)`, which turns the motor error dynamics into `J e'' + K_v e' + K_p e = 0`.
pub fn computed_torque_motor_loop(
    model: &SeaLeg,
    gains: &MotorLoopGains,
    y: &SeaLegState,
    qm_des: &Pair,
) -> Vector2<f64> {
    let (q, _, qm, qdm) = split(y);
    let p = model.params();
    Vector2::from_fn(|i, _| {
        let e = qm[i] - qm_des[i].d[0];
        let ed = qdm[i] - qm_des[i].d[1];
        p.j[i] * qm_des[i].d[2] - gains.kv[i] * ed - gains.kp[i] * e
            + p.b[i] * qdm[i]
            + p.k[i] * (qm[i] - q[i])
    })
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

/// Constructor and accessors shared by the cascaded laws (fields `gains`, `model`, `tau_max`;
/// the gains type has `paper()` and `validate()`).
macro_rules! model_based_law {
    ($law:ident, $gains:ident) => {
        impl $law {
            /// Builds the law; `model` is the controller's knowledge of the leg.
            pub fn new(gains: $gains, model: SeaLeg, tau_max: f64) -> Result<Self> {
                gains.validate()?;
                Ok(Self {
                    gains,
                    model,
                    tau_max: check_limit(tau_max)?,
                })
            }

            /// Table 4 gains on the Table 2 model, 50 N m limit.
            pub fn paper() -> Self {
                Self {
                    gains: $gains::paper(),
                    model: SeaLeg::paper(),
                    tau_max: Vector2::repeat(50.0),
                }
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
    };
}
pub(crate) use model_based_law;
