//! Backstepping with a super-twisting motor loop (BS-ST-SMC), paper 001 eq. (34)-(49).

use nalgebra::Vector2;

use super::cascade::{
    cascade_law_limits, link_jets, model_based_law, motor_reference, reference_jets,
    stateless_outer, CascadeLaw, Pair,
};
use super::realisation::MotorReference;
use super::{check_limit, pair_gains, ContinuousController};
use crate::error::Result;
use crate::model::sea_leg::{split, SeaLeg, SeaLegState};
use crate::reference::JointTrajectory;

pair_gains!(
    /// Gains of [`BacksteppingSuperTwisting`] (Table 4, `bs_stsmc`). `k1`, `k2` are controller
    /// gains, not the spring stiffnesses of Table 2.
    BacksteppingSuperTwistingGains {
        /// `K_d` of eq. (35) on the link velocity error `r`.
        kd: [366.5169, 3.1301],
        /// `Lambda` of eq. (36), 1/s.
        lambda: [96.5126, 233.2897],
        /// `K_1` of eq. (43) on `|s|^(1/2) sign(s)`.
        k1: [6760.7276, 1742.5786],
        /// `K_2` of eq. (43) on the integral of `|s|^(1/2) sign(s)`.
        k2: [308.4699, 3.8740],
    }
);

model_based_law!(
    /// BS-ST-SMC.
    ///
    /// Link stage (35)-(36): `V = q_des' - Lambda e`, `e = q_e - q_des`, `r = q_e' - V`,
    /// `q_m^des = q_e + K^-1 [M V' + C(q_e, q_e') V + g - K_d r]`.
    /// Motor stage (41)-(43): `s = e_m' + e_m` with `e_m = q_m - q_m^des`, and
    /// `tau = B q_m' + K (q_m - q_e) + J q_m^des'' - J e_m' - J [K_1 |s|^(1/2) sign(s) +
    /// K_2 integral |s|^(1/2) sign(s)]` (printed signs lost; restored so that (44) holds), which
    /// gives `s' = -K_1 |s|^(1/2) sign(s) - K_2 integral |s|^(1/2) sign(s)`. Internal states: the
    /// integral (2).
    BacksteppingSuperTwisting,
    BacksteppingSuperTwistingGains
);

impl BacksteppingSuperTwisting {
    /// Eq. (43).
    pub const HAS_SUPER_TWISTING: bool = true;

    /// Analytic: the backstepping reference (35) is smooth in the state (the non-smooth
    /// super-twisting acts in the motor loop, on `e_m`, and is never differentiated).
    pub const DEFAULT_REALISATION: MotorReference = MotorReference::Analytic;

    /// The backstepping virtual motor reference (35) with two derivatives.
    #[inline(always)]
    pub fn motor_reference(&self, y: &SeaLegState, r: &JointTrajectory<2>) -> Pair {
        let g = &self.gains;
        let (q, qd) = link_jets(&self.model, y);
        let (qr, qdr, qddr) = reference_jets(r);
        let e: Pair = [0, 1].map(|i| q[i] - qr[i]);
        let ed: Pair = [0, 1].map(|i| qd[i] - qdr[i]);
        let v: Pair = [0, 1].map(|i| qdr[i] - e[i] * g.lambda[i]);
        let vd: Pair = [0, 1].map(|i| qddr[i] - ed[i] * g.lambda[i]);
        let rigid = self.model.rigid_torque(q, qd, v, vd);
        let u: Pair = [0, 1].map(|i| rigid[i] - (qd[i] - v[i]) * g.kd[i]);
        motor_reference(&self.model, &q, &u)
    }
}

impl CascadeLaw for BacksteppingSuperTwisting {
    stateless_outer!();

    /// Eq. (41)-(43), the super-twisting motor loop; its state is the integral of
    /// `|s|^(1/2) sign(s)`.
    #[inline(always)]
    fn inner(
        &self,
        y: &SeaLegState,
        qm_des: &Pair,
        integral: &Vector2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let (q, _, qm, qdm) = split(y);
        super::chain_cascade::super_twisting_motor_torque(
            self.model.actuators(),
            &self.gains,
            self.discretisation,
            &q,
            &qm,
            &qdm,
            qm_des,
            integral,
        )
    }

    cascade_law_limits!();

    fn own_states_are_outer(&self) -> bool {
        false
    }
}
