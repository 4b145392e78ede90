//! PID control, paper 001 eq. (11)-(12).

use nalgebra::Vector2;

use super::{check_limit, clip, pair_gains, ContinuousController};
use crate::error::Result;
use crate::model::sea_leg::{split, SeaLegState};
use crate::reference::JointTrajectory;

pair_gains!(
    /// Gains of [`Pid`] (Table 4, `pid`).
    PidGains {
        /// `K_p`, N m/rad.
        kp: [786.6276, 108.6608],
        /// `K_i`, N m/(rad s).
        ki: [0.4697, 0.5899],
        /// `K_d`, N m s/rad.
        kd: [1.1838, 0.0],
    }
);

/// `tau = K_p e + K_d e' + K_i xi`, `xi' = e` (12), `e = q_des - q_e`; no gravity
/// compensation, `tau` drives the motors (Fig. 3). Internal states: `xi` (2).
///
/// Anti-windup (not in the paper): conditional integration. While a joint's unsaturated
/// command exceeds the limit and its error would drive it further out, that joint's integral
/// is frozen (`xi' = 0`), so the integral cannot wind up during saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    gains: PidGains,
    tau_max: Vector2<f64>,
}

impl Pid {
    /// Builds the law.
    pub fn new(gains: PidGains, tau_max: f64) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            tau_max: check_limit(tau_max)?,
        })
    }

    /// Table 4 gains, 50 N m limit.
    pub fn paper() -> Self {
        Self {
            gains: PidGains::paper(),
            tau_max: Vector2::repeat(50.0),
        }
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// The output limit per joint, N m.
    pub fn tau_max(&self) -> &Vector2<f64> {
        &self.tau_max
    }
}

impl ContinuousController<8, 2, 2> for Pid {
    type Reference = JointTrajectory<2>;

    fn initial_state(&self) -> Vector2<f64> {
        Vector2::zeros()
    }

    fn evaluate(
        &self,
        _t: f64,
        y: &SeaLegState,
        xi: &Vector2<f64>,
        r: &JointTrajectory<2>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let (q, qd, _, _) = split(y);
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let raw = g.kp.component_mul(&e) + g.kd.component_mul(&ed) + g.ki.component_mul(xi);
        let rate = Vector2::from_fn(|i, _| {
            let winding_up = raw[i].abs() > self.tau_max[i] && raw[i] * e[i] > 0.0;
            if winding_up {
                0.0
            } else {
                e[i]
            }
        });
        (clip(&raw, &self.tau_max), rate)
    }
}
