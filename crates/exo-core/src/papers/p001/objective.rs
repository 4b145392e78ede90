//! Paper 001's tuning objective, eq. (52), and the closed-loop problem each particle solves
//! (a [`crate::tune::Objective`] over the five-law registry, [`super::laws`]).
//!
//! `J = W1 MSEp + W2 MSEv + W3 JI + W4 P_tau`, the three error terms min-max normalised
//! (`Normalization`), each averaged over the two joints, and `P_tau = max(0, |tau| - 50)` the
//! largest excess of the commanded torque over the actuator limit. For `P_tau` to see an
//! excess, tuning runs do not saturate the command (laws built with an unbounded limit): the
//! penalty, weighted by `W4 = 1e4`, is the soft constraint that keeps them within 50 N m.
//! Each evaluation simulates one settling gait cycle, then scores the next one.

use nalgebra::{SVector, Vector2};

use super::laws::{Law, LawKind};
use crate::control::{
    BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, CtSmc, CtSmcGains, CtSuperTwisting,
    CtSuperTwistingGains, PdGravity, PdGravityGains, Pid, PidGains,
};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, ExoError, Result};
use crate::metrics::{jerk_index, mse, Column, JerkIndex, MeanSquare};
use crate::model::SeaLeg;
use crate::reference::{FourierReference, JointTrajectory};
use crate::sim::{Recorder, RunStatus, SimConfig};

/// The weights of eq. (52).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// `W1` on the normalised position MSE.
    pub mse_pos: f64,
    /// `W2` on the normalised velocity MSE.
    pub mse_vel: f64,
    /// `W3` on the normalised jerk index.
    pub jerk: f64,
    /// `W4` on the torque penalty.
    pub torque: f64,
}

impl CostWeights {
    /// Section 3.1: `W1 = W2 = W3 = 1`, `W4 = 1e4`.
    pub const fn paper() -> Self {
        Self {
            mse_pos: 1.0,
            mse_vel: 1.0,
            jerk: 1.0,
            torque: 1e4,
        }
    }

    /// The weights from `(W1, W2, W3, W4)`.
    pub fn from_slice(w: &[f64]) -> Result<Self> {
        let [mse_pos, mse_vel, jerk, torque] = w[..] else {
            let (expected, got) = (4, w.len());
            return Err(ExoError::ShapeMismatch {
                name: "weights",
                expected,
                got,
            });
        };
        Ok(Self {
            mse_pos,
            mse_vel,
            jerk,
            torque,
        })
    }

    fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("weights.mse_pos", self.mse_pos),
            ("weights.mse_vel", self.mse_vel),
            ("weights.jerk", self.jerk),
            ("weights.torque", self.torque),
        ] {
            ensure_non_negative(n, v)?;
        }
        Ok(())
    }
}

/// Min-max normalisation of the three error terms, on a log10 scale.
///
/// The paper normalises "using historical empirical bounds" without giving them. The terms span
/// many orders of magnitude across controllers (Tables 5-7: MSEp 3e-8 to 1e-2 rad^2, jerk index
/// 4e4 to 9e7), so a linear min-max scale would let the largest term alone decide; the bounds
/// below enclose every value of Tables 5-7 and of our own runs of the five controllers, and each
/// term maps `log10(value)` from `[log10(lo), log10(hi)]` onto `[0, 1]` (clipped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    /// Bounds of the position MSE, rad^2.
    pub mse_pos: (f64, f64),
    /// Bounds of the velocity MSE, rad^2/s^2.
    pub mse_vel: (f64, f64),
    /// Bounds of the jerk index, rad^2/s^5.
    pub jerk: (f64, f64),
}

impl Normalization {
    /// The default bounds (see the type's documentation and `docs/assumptions.md`, C2).
    pub const fn paper() -> Self {
        Self {
            mse_pos: (1e-12, 1.0),
            mse_vel: (1e-10, 1e2),
            jerk: (1e0, 1e12),
        }
    }

    /// The bounds from 3 rows `(lo, hi)` (mse_pos, mse_vel, jerk), row-major.
    pub fn from_rows(n: &[f64]) -> Result<Self> {
        let [a, b, c, d, e, f] = n[..] else {
            let (expected, got) = (6, n.len());
            return Err(ExoError::ShapeMismatch {
                name: "normalization",
                expected,
                got,
            });
        };
        let (mse_pos, mse_vel, jerk) = ((a, b), (c, d), (e, f));
        Ok(Self {
            mse_pos,
            mse_vel,
            jerk,
        })
    }

    fn validate(&self) -> Result<()> {
        for (n, (lo, hi)) in [
            ("normalization.mse_pos", self.mse_pos),
            ("normalization.mse_vel", self.mse_vel),
            ("normalization.jerk", self.jerk),
        ] {
            ensure_positive(n, lo)?;
            ensure_positive(n, hi)?;
            if hi <= lo {
                return Err(ExoError::invalid(n, "upper bound must exceed the lower"));
            }
        }
        Ok(())
    }

    /// `value` mapped onto `[0, 1]` between `bounds` on a log scale.
    pub fn scale(value: f64, bounds: (f64, f64)) -> f64 {
        if value.is_nan() {
            return 1.0;
        }
        let (lo, hi) = (bounds.0.log10(), bounds.1.log10());
        ((value.max(f64::MIN_POSITIVE).log10() - lo) / (hi - lo)).clamp(0.0, 1.0)
    }
}

/// A law whose gains a swarm can tune: built from a flat gain vector (each named gain as a
/// `[hip, knee]` pair, in `NAMES` order) and simulated on the SEA leg.
pub trait TunableLaw: Sized + Send + Sync + Clone {
    /// Gain names, as Table 4 and the Python constructors spell them.
    const NAMES: &'static [&'static str];
    /// The law from `2 * NAMES.len()` gains, with `model` as its knowledge of the plant and an
    /// output limit of `tau_max`.
    fn from_gains(gains: &[f64], model: SeaLeg, tau_max: f64) -> Result<Self>;
    /// The flat gain vector.
    fn gain_vector(&self) -> Vec<f64>;
    /// The law as a member of the five-law registry (which runs it).
    fn into_law(self) -> Law;
}

fn pair(g: &[f64], i: usize) -> Vector2<f64> {
    Vector2::new(g[2 * i], g[2 * i + 1])
}

fn check_len(g: &[f64], n: usize) -> Result<()> {
    if g.len() != 2 * n {
        return Err(ExoError::ShapeMismatch {
            name: "gains",
            expected: 2 * n,
            got: g.len(),
        });
    }
    ensure_finite("gains", g)
}

/// Flattens `[hip, knee]` pairs in order.
fn flatten(pairs: &[Vector2<f64>]) -> Vec<f64> {
    pairs.iter().flat_map(|p| [p[0], p[1]]).collect()
}

/// [`TunableLaw`] of a law from one table: its registry variant, the gains every tuned
/// vector starts from, how the law is built from them, and each tuned gain's name with its
/// field and its `[hip, knee]` pair's index in the flat vector (the names and the fields are
/// written once, for `NAMES`, `from_gains` and `gain_vector` alike).
macro_rules! tunable_law {
    ($law:ident => $variant:ident, $base:expr, $build:expr,
     [$($name:literal $($field:ident).+ = $i:literal),+ $(,)?]) => {
        impl TunableLaw for $law {
            fn into_law(self) -> Law {
                Law::$variant(self)
            }
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn from_gains(g: &[f64], model: SeaLeg, tau_max: f64) -> Result<Self> {
                check_len(g, Self::NAMES.len())?;
                let mut gains = $base;
                $(gains.$($field).+ = pair(g, $i);)+
                ($build)(gains, model, tau_max)
            }
            fn gain_vector(&self) -> Vec<f64> {
                let g = self.gains();
                flatten(&[$(g.$($field).+),+])
            }
        }
    };
}

const ZERO: Vector2<f64> = Vector2::new(0.0, 0.0);

tunable_law!(PdGravity => PdGravity,
    PdGravityGains { kp: ZERO, kd: ZERO, motor_damping: ZERO }, PdGravity::new,
    ["kp" kp = 0, "kd" kd = 1]);

tunable_law!(Pid => Pid, PidGains { kp: ZERO, ki: ZERO, kd: ZERO },
    |gains, _model: SeaLeg, tau_max| Pid::new(gains, tau_max),
    ["kp" kp = 0, "ki" ki = 1, "kd" kd = 2]);

tunable_law!(CtSmc => CtSmc, CtSmcGains::paper(), CtSmc::new,
    ["k" k = 0, "lambda_" lambda = 1, "kp_motor" motor.kp = 2, "kv_motor" motor.kv = 3]);

tunable_law!(CtSuperTwisting => CtSuperTwisting, CtSuperTwistingGains::paper(),
    CtSuperTwisting::new, ["k1" k1 = 0, "k2" k2 = 1, "lambda_" lambda = 2,
    "kp_motor" motor.kp = 3, "kv_motor" motor.kv = 4]);

tunable_law!(BacksteppingSuperTwisting => Backstepping, BacksteppingSuperTwistingGains::paper(),
    BacksteppingSuperTwisting::new,
    ["kd" kd = 0, "lambda_" lambda = 1, "k1" k1 = 2, "k2" k2 = 3]);

/// Cost floor of a run that diverged (its state became non-finite): above any finite run's
/// cost for torques below about 1e8 N m.
pub const DIVERGED_COST: f64 = 1e12;

/// One tuning problem: a law family, the plant it is tuned on, the gait, the simulation
/// setting and the cost.
#[derive(Debug, Clone)]
pub struct GainProblem {
    /// The plant (the condition's).
    pub plant: SeaLeg,
    /// The controllers' model of the plant.
    pub model: SeaLeg,
    /// The gait.
    pub reference: FourierReference<2>,
    /// Integration step, s.
    pub dt: f64,
    /// Controller period for sampled runs, s (ignored when `continuous`).
    pub control_period: f64,
    /// Run the law in continuous time (ROS2) instead of sampled (RK4).
    pub continuous: bool,
    /// Settling time before the scored window, s (one gait cycle).
    pub settle: f64,
    /// Scored window, s (one gait cycle).
    pub window: f64,
    /// Log every this many steps (the metrics' sampling).
    pub log_every: usize,
    /// With `continuous`, recompute ROS2's Jacobian every this many steps (a W-method keeps its
    /// order with a stale Jacobian; reuse is what makes the full budget affordable).
    pub jacobian_every: usize,
    /// Eq. (52)'s weights.
    pub weights: CostWeights,
    /// The normalisation of the error terms.
    pub normalization: Normalization,
    /// The actuator limit the penalty measures against, N m (50).
    pub tau_limit: f64,
}

impl GainProblem {
    /// The actuator limit eq. (52)'s torque penalty measures against by default, N m.
    pub const DEFAULT_TAU_LIMIT: f64 = 50.0;

    /// The problem with every default: sampled every `dt = 1 ms` with RK4, one settling and
    /// one scored gait cycle, logged every step, eq. (52)'s weights and normalisation, a
    /// 50 N m limit.
    pub fn new(plant: SeaLeg, model: SeaLeg, reference: FourierReference<2>) -> Self {
        let period = reference.period();
        Self {
            plant,
            model,
            reference,
            dt: 1e-3,
            control_period: 1e-3,
            continuous: false,
            settle: period,
            window: period,
            log_every: 1,
            jacobian_every: 1,
            weights: CostWeights::paper(),
            normalization: Normalization::paper(),
            tau_limit: Self::DEFAULT_TAU_LIMIT,
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        ensure_positive("dt", self.dt)?;
        ensure_positive("control_period", self.control_period)?;
        if self.log_every < 1 || self.jacobian_every < 1 {
            let name = if self.log_every < 1 {
                "log_every"
            } else {
                "jacobian_every"
            };
            return Err(ExoError::out_of_range(name, "must be at least 1"));
        }
        ensure_positive("window", self.window)?;
        ensure_non_negative("settle", self.settle)?;
        ensure_positive("tau_limit", self.tau_limit)?;
        self.weights.validate()?;
        self.normalization.validate()?;
        self.config().counts().map(|_| ())
    }

    fn config(&self) -> SimConfig {
        SimConfig {
            t0: 0.0,
            duration: self.settle + self.window,
            dt: self.dt,
            control_period: if self.continuous {
                self.dt
            } else {
                self.control_period
            },
            log_every: self.log_every.max(1),
        }
    }

    /// The cost of one gain vector for the law of registry kind `kind` (+infinity if the
    /// gains are invalid).
    pub fn cost_of_kind(&self, kind: LawKind, gains: &[f64]) -> f64 {
        match kind {
            LawKind::PdGravity => self.cost::<PdGravity>(gains),
            LawKind::Pid => self.cost::<Pid>(gains),
            LawKind::CtSmc => self.cost::<CtSmc>(gains),
            LawKind::CtSuperTwisting => self.cost::<CtSuperTwisting>(gains),
            LawKind::Backstepping => self.cost::<BacksteppingSuperTwisting>(gains),
        }
    }

    /// The cost of one gain vector for law `L` (+infinity if the gains are invalid or the run
    /// diverges).
    pub fn cost<L: TunableLaw>(&self, gains: &[f64]) -> f64 {
        let Ok(law) = L::from_gains(gains, self.model, f64::MAX) else {
            return f64::INFINITY;
        };
        self.cost_of(&law).unwrap_or(f64::INFINITY)
    }

    /// The cost of a built law: the run scored as it goes ([`OnlineCost`]), the same
    /// numbers as from its log.
    pub fn cost_of<L: TunableLaw>(&self, law: &L) -> Result<f64> {
        let config = self.config();
        config.counts()?;
        let law = law.clone().into_law();
        let sample = self.dt * config.log_every as f64;
        let first = (self.settle / sample).round() as usize;
        let mut online = OnlineCost::new(first, sample, self.tau_limit)?;
        let status = law.run_unsaturated(
            &self.plant,
            &self.reference,
            &config,
            self.continuous,
            self.jacobian_every.max(1),
            &mut online,
        )?;
        if let RunStatus::Diverged { t } = status {
            // Finite, and larger the earlier the run blew up, so that a swarm started among
            // unstable gains still has a direction to move in (docs/assumptions.md C2).
            let horizon = self.settle + self.window;
            return Ok(DIVERGED_COST * (2.0 - (t / horizon).clamp(0.0, 1.0)));
        }
        if online.rows() < 5 {
            return Err(ExoError::invalid("window", "too short for the metrics"));
        }
        combine(&self.weights, &self.normalization, 2, online.excess, |j| {
            Ok([
                online.position[j].mean(),
                online.velocity[j].mean(),
                online.jerk[j].finish()?,
            ])
        })
    }
}

/// Eq. (52)'s terms of a tuning run accumulated row by row from the first scored row on (the
/// row `first` of the log at one sample per `sample` s): per joint the position and velocity
/// MSE against the reference ([`MeanSquare`]) and the jerk index of the link angle
/// ([`JerkIndex`]), and the largest torque excess over `tau_limit`, in the order the log's
/// columns would be read, so the cost is the one the log gives, bit for bit, without storing
/// the run (about 2 MB per PD+G evaluation) or sampling the reference's higher derivatives.
#[derive(Debug, Clone)]
pub struct OnlineCost {
    first: usize,
    row: usize,
    tau_limit: f64,
    fresh_jerk: JerkIndex,
    /// Position MSE per joint.
    pub position: [MeanSquare; 2],
    /// Velocity MSE per joint.
    pub velocity: [MeanSquare; 2],
    /// Jerk index per joint.
    pub jerk: [JerkIndex; 2],
    /// The largest `|tau| - tau_limit` over both joints (0 if never above).
    pub excess: f64,
}

impl OnlineCost {
    /// Scores the rows from `first` on, sampled every `sample` s (> 0).
    pub fn new(first: usize, sample: f64, tau_limit: f64) -> Result<Self> {
        let fresh_jerk = JerkIndex::new(sample)?;
        Ok(Self {
            first,
            row: 0,
            tau_limit,
            fresh_jerk,
            position: [MeanSquare::default(); 2],
            velocity: [MeanSquare::default(); 2],
            jerk: [fresh_jerk; 2],
            excess: 0.0,
        })
    }

    /// Rows scored so far.
    pub fn rows(&self) -> usize {
        self.position[0].len()
    }
}

impl<const NZ: usize> Recorder<NZ, 2, JointTrajectory<2>> for OnlineCost {
    fn begin(&mut self) {
        *self = Self {
            row: 0,
            position: [MeanSquare::default(); 2],
            velocity: [MeanSquare::default(); 2],
            jerk: [self.fresh_jerk; 2],
            excess: 0.0,
            ..*self
        };
    }

    #[inline]
    fn record(&mut self, _t: f64, z: &SVector<f64, NZ>, u: &Vector2<f64>, r: &JointTrajectory<2>) {
        const { assert!(NZ >= 4, "a scored state holds q_e and q_e' first") };
        let row = self.row;
        self.row += 1;
        if row < self.first {
            return;
        }
        for j in 0..2 {
            self.position[j].push(r.q[j] - z[j]);
            self.velocity[j].push(r.qd[j] - z[2 + j]);
            self.jerk[j].push(z[j]);
        }
        for v in u.iter() {
            self.excess = f64::max(self.excess, (v.abs() - self.tau_limit).max(0.0));
        }
    }
}

/// Eq. (52) of one logged window of any number of joints: `joints[j] = [q, q', q_ref,
/// q_ref']` of joint `j` sampled every `sample` seconds, `u` every commanded torque of the
/// window (any layout). The three error terms are normalised (`normalization`) per joint and
/// averaged over the joints (paper 001 has two: the factor `1/2`), `P_tau` is the largest
/// excess of `|u|` over `tau_limit`: what `exoctl.tune.paper001_cost` scores any plant's run
/// with. The swarm's [`GainProblem::cost_of`] scores as its run goes ([`OnlineCost`]); both
/// end in the same combination of the terms.
pub fn window_cost(
    weights: &CostWeights,
    normalization: &Normalization,
    tau_limit: f64,
    sample: f64,
    joints: &[[Column<'_>; 4]],
    u: &[f64],
) -> Result<f64> {
    if joints.is_empty() {
        return Err(ExoError::invalid("joints", "at least one joint"));
    }
    weights.validate()?;
    normalization.validate()?;
    ensure_positive("tau_limit", tau_limit)?;
    let excess = u
        .iter()
        .map(|u| (u.abs() - tau_limit).max(0.0))
        .fold(0.0, f64::max);
    combine(weights, normalization, joints.len(), excess, |j| {
        let [q, qd, qr, qdr] = &joints[j];
        Ok([mse(qr, q)?, mse(qdr, qd)?, jerk_index(sample, q)?])
    })
}

/// Eq. (52) from each joint's `[MSEp, MSEv, JI]` (`measure(j)`, `j < joints`) and the torque
/// excess `P_tau`: the error terms normalised and averaged over the joints (`1/2` each on the
/// leg), weighted, plus `W4 P_tau`. Its one home: the swarm's online score and
/// [`window_cost`] both end here.
fn combine(
    weights: &CostWeights,
    normalization: &Normalization,
    joints: usize,
    excess: f64,
    mut measure: impl FnMut(usize) -> Result<[f64; 3]>,
) -> Result<f64> {
    let n = normalization;
    let share = 1.0 / joints as f64;
    let mut terms = [0.0; 3];
    for j in 0..joints {
        let [position, velocity, jerk] = measure(j)?;
        terms[0] += share * Normalization::scale(position, n.mse_pos);
        terms[1] += share * Normalization::scale(velocity, n.mse_vel);
        terms[2] += share * Normalization::scale(jerk, n.jerk);
    }
    let w = weights;
    Ok(w.mse_pos * terms[0] + w.mse_vel * terms[1] + w.jerk * terms[2] + w.torque * excess)
}

/// Eq. (52) for one law of the registry: the [`crate::tune::Objective`] a swarm minimises.
#[derive(Debug, Clone)]
pub struct GainObjective {
    /// Which law's gains a particle holds.
    pub kind: LawKind,
    /// The closed-loop problem each particle solves.
    pub problem: GainProblem,
}

impl crate::tune::Objective for GainObjective {
    fn dims(&self) -> usize {
        2 * self.kind.gain_names().len()
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.problem.cost_of_kind(self.kind, x)
    }
}
