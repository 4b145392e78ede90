//! PD control with gravity compensation, paper 001 eq. (5), on any series-elastic chain
//! ([`SeaChain`] of 1 to 7 joints; paper 001's leg is `N = 2`, the default).

use nalgebra::{SVector, Vector2};

use super::{check_limit, check_limits, clip, pair_gains, ContinuousController};
use crate::error::Result;
use crate::model::sea_chain::{split_chain, ChainLinks, SeaChain};
use crate::model::sea_leg::{LegLinks, SeaLeg};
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
/// `tau` drives the motors (Fig. 3). Measurement: the full chain state `[q, q', q_m, q_m']`.
/// `PdGravity` alone is paper 001's leg (`N = 2`, [`LegLinks`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGravity<const N: usize = 2, B = LegLinks> {
    gains: PdGravityGains<N>,
    model: SeaChain<N, B>,
    tau_max: SVector<f64, N>,
}

impl<const N: usize, B: ChainLinks<N>> PdGravity<N, B> {
    /// Builds the controller; `model` supplies `g(q_e)` (the controller's knowledge of the
    /// plant), `tau_max` the symmetric output limit on every joint.
    pub fn new(gains: PdGravityGains<N>, model: SeaChain<N, B>, tau_max: f64) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            model,
            tau_max: check_limit(tau_max)?,
        })
    }

    /// As [`Self::new`] with a limit per joint.
    pub fn with_limits(
        gains: PdGravityGains<N>,
        model: SeaChain<N, B>,
        tau_max: &SVector<f64, N>,
    ) -> Result<Self> {
        gains.validate()?;
        Ok(Self {
            gains,
            model,
            tau_max: check_limits(tau_max)?,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &PdGravityGains<N> {
        &self.gains
    }

    /// The output limit per joint, N m.
    pub fn tau_max(&self) -> &SVector<f64, N> {
        &self.tau_max
    }

    /// The controller's model of the plant.
    pub fn model(&self) -> &SeaChain<N, B> {
        &self.model
    }

    /// Eq. (5) on the link and motor states.
    #[inline]
    fn command(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdm: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, N> {
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let tau = g.kp.component_mul(&e) + g.kd.component_mul(&ed) + self.model.links().gravity(q)
            - g.motor_damping.component_mul(&(qdm - r.qd));
        clip(&tau, &self.tau_max)
    }
}

impl PdGravity {
    /// Table 4 gains, Table 2 model, 50 N m limit.
    pub fn paper() -> Self {
        let model = SeaLeg::paper();
        Self {
            gains: PdGravityGains::paper(),
            tau_max: Vector2::repeat(model.params().tau_rated),
            model,
        }
    }
}

/// `ContinuousController<4N, N, 0>` at each size.
macro_rules! pd_gravity_sizes {
    ($(($n:literal, $nx:literal)),+) => {
        $(
            impl<B: ChainLinks<$n>> ContinuousController<$nx, $n, 0> for PdGravity<$n, B> {
                type Reference = JointTrajectory<$n>;

                fn initial_state(&self) -> SVector<f64, 0> {
                    SVector::zeros()
                }

                #[inline]
                fn evaluate(
                    &self,
                    _t: f64,
                    y: &SVector<f64, $nx>,
                    _xc: &SVector<f64, 0>,
                    r: &JointTrajectory<$n>,
                ) -> (SVector<f64, $n>, SVector<f64, 0>) {
                    let (q, qd, _, qdm) = split_chain::<$n, $nx>(y);
                    (self.command(&q, &qd, &qdm, r), SVector::zeros())
                }
            }
        )+
    };
}

pd_gravity_sizes!((1, 4), (2, 8), (3, 12), (4, 16), (5, 20), (6, 24), (7, 28));
