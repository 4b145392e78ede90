//! Computed-torque sliding mode (CT-SMC, eq. (17)-(26)) and computed-torque super-twisting
//! sliding mode (CT-ST-SMC, eq. (27)-(33)) for the SEA leg, each with the motor loop of
//! eq. (26).

use nalgebra::{SVector, Vector2};

use super::cascade::{
    cascade_law_limits, computed_torque_inner, link_jets, model_based_law, motor_reference,
    reference_jets, sat_jet, sign, signed_sqrt_jet, stateless_outer, CascadeLaw, MotorLoopGains,
    Pair, J3,
};
use super::discretisation::{implicit_super_twisting, Discretisation};
use super::realisation::MotorReference;
use super::{check_gains, check_limit, ContinuousController};
use crate::error::{ensure_positive, Result};
use crate::math::Real;
use crate::model::sea_leg::{SeaLeg, SeaLegState};
use crate::reference::JointTrajectory;

/// Gains of [`CtSmc`] (Table 4, `ct_smc`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtSmcGains<const N: usize = 2> {
    /// Switching gain `k` of eq. (21).
    pub k: SVector<f64, N>,
    /// Surface slope `Lambda` of eq. (19), 1/s.
    pub lambda: SVector<f64, N>,
    /// Boundary-layer width `phi` of eq. (22), rad/s (not given in the paper: 0.01 by default).
    pub phi: f64,
    /// Motor loop, eq. (26).
    pub motor: MotorLoopGains<N>,
}

impl CtSmcGains<2> {
    /// Table 4 (hip, knee); `phi = 0.01` rad/s (the paper: "phi > 0 and being small").
    pub fn paper() -> Self {
        Self {
            k: Vector2::new(25.7830, 93.0843),
            lambda: Vector2::new(142.5254, 763.8570),
            phi: 0.01,
            motor: MotorLoopGains {
                kp: Vector2::new(784.6372, 394.4882),
                kv: Vector2::new(2507.4494, 940.2417),
            },
        }
    }
}

impl<const N: usize> CtSmcGains<N> {
    /// Checks every gain (finite, not negative; `phi` positive), named by its field.
    pub fn validate(&self) -> Result<()> {
        check_gains("k", &self.k)?;
        check_gains("lambda", &self.lambda)?;
        self.motor.validate()?;
        ensure_positive("phi", self.phi)
    }
}

model_based_law!(
    /// CT-SMC: the link law (21) `u_d = M (q_des'' - Lambda e' - k sat(s / phi)) + C q' + g`,
    /// `s = e' + Lambda e`, `e = q_e - q_des` (18)-(19), the virtual motor reference (25)
    /// `q_m^des = K^-1 u_d + q_e`, and the motor loop (26).
    ///
    /// The law itself is stateless ([`CascadeLaw::own_states`] is 0), yet as a
    /// [`ContinuousController`] it carries the [`CASCADE_STATES`](super::CASCADE_STATES) = 10
    /// slots of every cascade: slots 0-1 (the other cascades' own states) stay zero with zero
    /// rate, slots 2-9 hold the motor-reference realisation's states when it is a command filter
    /// or Levant's differentiator (with the default analytic realisation all ten stay zero). The
    /// count is a contract shared by the three cascades, so it is not sized per law: one
    /// `cascade` impl and one `CascadeState` type serve them, paper 001's `LawKind::states` gives
    /// the engines and the bindings one augmented width `8 + 10`, and the realisation's slots
    /// (`2 + joint * MAX_STATES + k`) and the Python result's `xc` columns (`[own (2), hip (4),
    /// knee (4)]`) sit at the same place for all three. The linearisation leaves the unused
    /// slots out ([`active_states`](super::active_states)); `tests/realisation.rs` checks they
    /// stay zero.
    CtSmc,
    CtSmcGains
);

impl CtSmc {
    /// CT-SMC's switching term is the boundary-layer `sat`, not super-twisting.
    pub const HAS_SUPER_TWISTING: bool = false;

    /// Analytic: the boundary-layer law is Lipschitz, and its jets are exact almost
    /// everywhere (`docs/assumptions.md` H2).
    pub const DEFAULT_REALISATION: MotorReference = MotorReference::Analytic;

    /// The virtual motor reference `q_m^des` with two derivatives (eq. (21), (25)).
    #[inline(always)]
    pub fn motor_reference(&self, y: &SeaLegState, r: &JointTrajectory<2>) -> Pair {
        let (q, qd) = link_jets(&self.model, y);
        let desired = reference_jets(r);
        // Joint by joint through an always-inlined function, not `[0, 1].map`: the compiler
        // kept the map's loop (and its index checks) out of line, one call per right-hand side.
        let a: Pair = [
            self.link_acceleration(0, &q, &qd, &desired),
            self.link_acceleration(1, &q, &qd, &desired),
        ];
        let u = self.model.rigid_torque(q, qd, qd, a);
        motor_reference(&self.model, &q, &u)
    }

    /// Joint `i`'s commanded link acceleration `q_des'' - Lambda e' - k sat(s / phi)` (eq. (21))
    /// as a jet, from the link jets and the reference jets `(q_des, q_des', q_des'')`.
    #[inline(always)]
    fn link_acceleration(&self, i: usize, q: &Pair, qd: &Pair, desired: &(Pair, Pair, Pair)) -> J3 {
        let g = &self.gains;
        let (qr, qdr, qddr) = desired;
        let e = q[i] - qr[i];
        let ed = qd[i] - qdr[i];
        let s = ed + e * g.lambda[i];
        qddr[i] - ed * g.lambda[i] - sat_jet(s, g.phi) * g.k[i]
    }
}

impl CascadeLaw for CtSmc {
    stateless_outer!();

    computed_torque_inner!();

    cascade_law_limits!();

    fn own_states_are_outer(&self) -> bool {
        true
    }

    fn own_states(&self) -> usize {
        0
    }
}

/// Gains of [`CtSuperTwisting`] (Table 4, `ct_stsmc`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtSuperTwistingGains<const N: usize = 2> {
    /// `k1` of eq. (31) (the `|s|^(1/2)` term).
    pub k1: SVector<f64, N>,
    /// `k2` of eq. (31) (the integral of `sign(s)`).
    pub k2: SVector<f64, N>,
    /// Surface slope `Lambda`, 1/s.
    pub lambda: SVector<f64, N>,
    /// Floor under `|s|` in the derivatives of `|s|^(1/2)` that feed `q_m^des'`, `q_m^des''`
    /// (rad/s; not in the paper, see `docs/assumptions.md`; the analytic realisation only).
    pub sqrt_floor: f64,
    /// Motor loop, eq. (26).
    pub motor: MotorLoopGains<N>,
    /// Which derivatives of the super-twisting term `v` enter `q_m^des'`, `q_m^des''` (the
    /// analytic realisation only).
    pub feedforward: SwitchingFeedforward,
}

/// How the derivatives of CT-ST-SMC's switching term `v` reach the motor loop.
///
/// `q_m^des = K^-1 u + q_e` contains `M v`; its derivative contains `M v'`, and `v' = -k1
/// d|s|^(1/2)/dt - k2 sign(s)` jumps by `2 k2` whenever `s` changes sign, so `q_m^des'` jumps
/// and `q_m^des''` is impulsive. The paper does not say how it differentiated `q_m^des`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwitchingFeedforward {
    /// `v` differentiated like everything else (the jump of `z'` included, the first
    /// derivative of `|s|^(1/2)` floored, its second not fed forward).
    Full,
    /// Only the value of `v` enters `q_m^des`; its derivatives are not fed forward (treated as
    /// piecewise constant), so the motor loop never sees the switching impulses.
    ValueOnly,
}

impl CtSuperTwistingGains<2> {
    /// Table 4 (hip, knee); `sqrt_floor = 1e-6`.
    pub fn paper() -> Self {
        Self {
            k1: Vector2::new(0.6265, 3.4022),
            k2: Vector2::new(73.6570, 34.0304),
            lambda: Vector2::new(1303.8952, 26.0235),
            sqrt_floor: 1e-6,
            motor: MotorLoopGains {
                kp: Vector2::new(2058.8544, 395.4433),
                kv: Vector2::new(1943.3713, 920.5933),
            },
            feedforward: SwitchingFeedforward::Full,
        }
    }
}

impl<const N: usize> CtSuperTwistingGains<N> {
    /// Checks every gain (finite, not negative; `sqrt_floor` positive), named by its field.
    pub fn validate(&self) -> Result<()> {
        check_gains("k1", &self.k1)?;
        check_gains("k2", &self.k2)?;
        check_gains("lambda", &self.lambda)?;
        self.motor.validate()?;
        ensure_positive("sqrt_floor", self.sqrt_floor)
    }
}

model_based_law!(
    /// CT-ST-SMC: `u = M (q_des'' - Lambda e' + v) + C q' + g` (30) with the super-twisting term
    /// (31) `v = -k1 |s|^(1/2) sign(s) + z`, `z' = -k2 sign(s)` (the signs lost in the printed
    /// text restored so that (32) is the standard super-twisting algorithm), then `q_m^des` and
    /// the motor loop as in CT-SMC. Internal states: `z` (2).
    CtSuperTwisting,
    CtSuperTwistingGains
);

impl CtSuperTwisting {
    /// Eq. (31)-(32).
    pub const HAS_SUPER_TWISTING: bool = true;

    /// A second-order critically damped command filter at 2e4 rad/s: the analytic derivative
    /// of `|s|^(1/2) sign(s)` is unbounded at `s = 0` (ill-posed), so the jets cannot be
    /// exact; a filter realises bounded derivatives of the value. 2e4 rad/s puts the filter's
    /// lag floor below 1e-11 rad^2 of knee MSEp on the ideal plant (`docs/assumptions.md` H2).
    pub const DEFAULT_REALISATION: MotorReference = MotorReference::CommandFilter {
        order: 2,
        bandwidth: 2.0e4,
    };

    /// `(q_m^des with two derivatives, z')` for internal states `z`. Implicit discretisation
    /// (period `h`): `v = -k1 phi+ + z+` from one backward-Euler step of (32)
    /// ([`implicit_super_twisting`]), `z' = (z+ - z) / h`, and only the value of `v` enters
    /// `q_m^des` (its derivatives are the realisation's).
    #[inline(always)]
    pub fn motor_reference(
        &self,
        y: &SeaLegState,
        z: &Vector2<f64>,
        r: &JointTrajectory<2>,
    ) -> (Pair, Vector2<f64>) {
        let (q, qd) = link_jets(&self.model, y);
        let desired = reference_jets(r);
        // Joint by joint through an always-inlined function, as in CT-SMC's.
        let (a0, zdot0) = self.link_acceleration(0, &q, &qd, &desired, z[0]);
        let (a1, zdot1) = self.link_acceleration(1, &q, &qd, &desired, z[1]);
        let u = self.model.rigid_torque(q, qd, qd, [a0, a1]);
        (
            motor_reference(&self.model, &q, &u),
            Vector2::new(zdot0, zdot1),
        )
    }

    /// Joint `i`'s commanded link acceleration `q_des'' - Lambda e' + v` (eq. (30)-(31)) as a
    /// jet and the rate `z'` of its state `z`, from the link jets and the reference jets
    /// `(q_des, q_des', q_des'')`.
    #[inline(always)]
    fn link_acceleration(
        &self,
        i: usize,
        q: &Pair,
        qd: &Pair,
        desired: &(Pair, Pair, Pair),
        z: f64,
    ) -> (J3, f64) {
        let g = &self.gains;
        let (qr, qdr, qddr) = desired;
        let e = q[i] - qr[i];
        let ed = qd[i] - qdr[i];
        let s = ed + e * g.lambda[i];
        if let Discretisation::Implicit { period } = self.discretisation {
            let (phi, z_next) = implicit_super_twisting(s.value(), z, g.k1[i], g.k2[i], period);
            let a = qddr[i] - ed * g.lambda[i] + J3::constant(z_next - g.k1[i] * phi);
            return (a, (z_next - z) / period);
        }
        let v = match g.feedforward {
            SwitchingFeedforward::Full => {
                // z' = -k2 sign(s) is piecewise constant: z'' = 0 almost everywhere.
                let z_jet = J3::new([z, -g.k2[i] * sign(s.value()), 0.0]);
                z_jet - signed_sqrt_jet(s, g.sqrt_floor) * g.k1[i]
            }
            SwitchingFeedforward::ValueOnly => {
                J3::constant(z - g.k1[i] * super::cascade::signed_sqrt(s.value()))
            }
        };
        (qddr[i] - ed * g.lambda[i] + v, -g.k2[i] * sign(s.value()))
    }
}

impl CascadeLaw for CtSuperTwisting {
    #[inline(always)]
    fn outer(
        &self,
        y: &SeaLegState,
        z: &Vector2<f64>,
        r: &JointTrajectory<2>,
    ) -> (Pair, Vector2<f64>) {
        self.motor_reference(y, z, r)
    }

    computed_torque_inner!();

    cascade_law_limits!();

    fn own_states_are_outer(&self) -> bool {
        true
    }
}
