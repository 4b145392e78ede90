//! PID control, paper 001 eq. (11)-(12), on any series-elastic chain of 1 to 7 joints
//! (paper 001's leg is `N = 2`, the default).

use nalgebra::{SVector, Vector2};

use super::{check_limit, check_limits, clip, pair_gains, ContinuousController};
use crate::error::Result;
use crate::model::sea_chain::split_chain;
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
/// compensation, `tau` drives the motors (Fig. 3). Internal states: `xi` (N). Measurement:
/// the chain state `[q, q', q_m, q_m']` (only the link half is used).
///
/// Anti-windup (not in the paper): conditional integration. While a joint's unsaturated
/// command exceeds the limit and its error would drive it further out, that joint's integral
/// is frozen (`xi' = 0`), so the integral cannot wind up during saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<const N: usize = 2> {
    gains: PidGains<N>,
    tau_max: SVector<f64, N>,
}

impl<const N: usize> Pid<N> {
    /// Builds the law; `tau_max` is the symmetric output limit on every joint.
    pub fn new(gains: PidGains<N>, tau_max: f64) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            tau_max: check_limit(tau_max)?,
        })
    }

    /// As [`Self::new`] with a limit per joint.
    pub fn with_limits(gains: PidGains<N>, tau_max: &SVector<f64, N>) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            tau_max: check_limits(tau_max)?,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains<N> {
        &self.gains
    }

    /// The output limit per joint, N m.
    pub fn tau_max(&self) -> &SVector<f64, N> {
        &self.tau_max
    }

    /// Eq. (11)-(12) with conditional integration: the command and `xi'`.
    #[inline]
    fn command(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        xi: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let raw = g.kp.component_mul(&e) + g.kd.component_mul(&ed) + g.ki.component_mul(xi);
        let rate = SVector::<f64, N>::from_fn(|i, _| {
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

impl Pid {
    /// Table 4 gains, 50 N m limit.
    pub fn paper() -> Self {
        Self {
            gains: PidGains::paper(),
            tau_max: Vector2::repeat(50.0),
        }
    }
}

/// `ContinuousController<4N, N, N>` at each size.
macro_rules! pid_sizes {
    ($(($n:literal, $nx:literal)),+) => {
        $(
            impl ContinuousController<$nx, $n, $n> for Pid<$n> {
                type Reference = JointTrajectory<$n>;

                fn initial_state(&self) -> SVector<f64, $n> {
                    SVector::zeros()
                }

                #[inline]
                fn evaluate(
                    &self,
                    _t: f64,
                    y: &SVector<f64, $nx>,
                    xi: &SVector<f64, $n>,
                    r: &JointTrajectory<$n>,
                ) -> (SVector<f64, $n>, SVector<f64, $n>) {
                    let (q, qd, _, _) = split_chain::<$n, $nx>(y);
                    self.command(&q, &qd, xi, r)
                }
            }
        )+
    };
}

pid_sizes!((1, 4), (2, 8), (3, 12), (4, 16), (5, 20), (6, 24), (7, 28));
