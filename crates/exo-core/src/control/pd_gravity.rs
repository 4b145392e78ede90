//! PD control with gravity compensation, paper 001 eq. (5).

use nalgebra::{SVector, Vector2};

use super::{check_limit, clip, pair_gains, ContinuousController};
use crate::error::Result;
use crate::model::sea_leg::{split, SeaLeg, SeaLegState};
use crate::reference::JointTrajectory;

pair_gains!(
    /// Gains of [`PdGravity`].
    PdGravityGains {
        /// Proportional gains `K_p` (diagonal), N m/rad.
        kp: [209.4915, 8.9701],
        /// Derivative gains `K_d` (diagonal) on the link velocity error, N m s/rad.
        kd: [0.8808, 0.0],
        /// Not in the paper (0 reproduces eq. (5) exactly): damping on the motor velocity,
        /// `-D_m (q_m' - q_e^des')`. The paper's law puts all derivative action on the link
        /// side of the spring, which with Table 4's hip gain destabilises the motor-spring mode
        /// (see `docs/assumptions.md`); motor-side damping is the usual SEA remedy.
        motor_damping: [0.0, 0.0],
    }
);

/// `tau = K_p e + K_d e' + g(q_e)`, eq. (5), with `e = q_e^des - q_e`, `e' = q_e^des' - q_e'`;
/// `tau` drives the motors (Fig. 3). Measurement: the full SEA-leg state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGravity {
    gains: PdGravityGains,
    model: SeaLeg,
    tau_max: Vector2<f64>,
}

impl PdGravity {
    /// Builds the controller; `model` supplies `g(q_e)` (the controller's knowledge of the
    /// plant), `tau_max` the symmetric output limit.
    pub fn new(gains: PdGravityGains, model: SeaLeg, tau_max: f64) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            model,
            tau_max: check_limit(tau_max)?,
        })
    }

    /// Table 4 gains, Table 2 model, 50 N m limit.
    pub fn paper() -> Self {
        let model = SeaLeg::paper();
        Self {
            gains: PdGravityGains::paper(),
            tau_max: Vector2::repeat(model.params().tau_rated),
            model,
        }
    }

    /// The gains.
    pub fn gains(&self) -> &PdGravityGains {
        &self.gains
    }

    /// The output limit per joint, N m.
    pub fn tau_max(&self) -> &Vector2<f64> {
        &self.tau_max
    }

    /// The controller's model of the plant.
    pub fn model(&self) -> &SeaLeg {
        &self.model
    }
}

impl ContinuousController<8, 2, 0> for PdGravity {
    type Reference = JointTrajectory<2>;

    fn initial_state(&self) -> SVector<f64, 0> {
        SVector::zeros()
    }

    #[inline]
    fn evaluate(
        &self,
        _t: f64,
        y: &SeaLegState,
        _xc: &SVector<f64, 0>,
        r: &JointTrajectory<2>,
    ) -> (Vector2<f64>, SVector<f64, 0>) {
        let (q, qd, _, qdm) = split(y);
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let tau = g.kp.component_mul(&e) + g.kd.component_mul(&ed) + self.model.gravity(&q)
            - g.motor_damping.component_mul(&(qdm - r.qd));
        (clip(&tau, &self.tau_max), SVector::zeros())
    }
}
