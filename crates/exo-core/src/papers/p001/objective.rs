//! Paper 001's tuning objective, eq. (52), and the closed-loop problem each particle solves
//! (a [`crate::tune::Objective`] over the five-law registry, [`super::laws`]).
//!
//! `J = W1 MSEp + W2 MSEv + W3 JI + W4 P_tau`, the three error terms min-max normalised
//! (`Normalization`), each averaged over the two joints, and `P_tau = max(0, |tau| - 50)` the
//! largest excess of the commanded torque over the actuator limit. For `P_tau` to see an
//! excess, tuning runs do not saturate the command (laws built with an unbounded limit): the
//! penalty, weighted by `W4 = 1e4`, is the soft constraint that keeps them within 50 N m.
//! Each evaluation simulates one settling gait cycle, then scores the next one.

use nalgebra::Vector2;

use super::laws::{Law, LawKind};
use crate::control::{
    BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, CtSmc, CtSmcGains, CtSuperTwisting,
    CtSuperTwistingGains, PdGravity, PdGravityGains, Pid, PidGains,
};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, ExoError, Result};
use crate::metrics::{jerk_index, mse, Column};
use crate::model::SeaLeg;
use crate::reference::FourierReference;
use crate::sim::{RunStatus, SimConfig, TrajectoryLog};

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

    /// The cost of a built law.
    pub fn cost_of<L: TunableLaw>(&self, law: &L) -> Result<f64> {
        let config = self.config();
        let counts = config.counts()?;
        let law = law.clone().into_law();
        let width = if self.continuous { 8 + law.states() } else { 8 };
        let mut log = TrajectoryLog::try_new(counts.rows, width, 2, 10)?;
        let status = law.run_unsaturated(
            &self.plant,
            &self.reference,
            &config,
            self.continuous,
            self.jacobian_every.max(1),
            &mut log,
        )?;
        if let RunStatus::Diverged { t } = status {
            // Finite, and larger the earlier the run blew up, so that a swarm started among
            // unstable gains still has a direction to move in (docs/assumptions.md C2).
            let horizon = self.settle + self.window;
            return Ok(DIVERGED_COST * (2.0 - (t / horizon).clamp(0.0, 1.0)));
        }
        let sample = self.dt * config.log_every as f64;
        let first = (self.settle / sample).round() as usize;
        let rows = log.rows().saturating_sub(first);
        if rows < 5 {
            return Err(ExoError::invalid("window", "too short for the metrics"));
        }
        let mut joints = [[Column::new(&log.x, width, 0, first, rows)?; 4]; 2];
        for (j, columns) in joints.iter_mut().enumerate() {
            *columns = [
                Column::new(&log.x, width, j, first, rows)?,
                Column::new(&log.x, width, 2 + j, first, rows)?,
                Column::new(&log.r, 10, j, first, rows)?,
                Column::new(&log.r, 10, 2 + j, first, rows)?,
            ];
        }
        window_cost(
            &self.weights,
            &self.normalization,
            self.tau_limit,
            sample,
            &joints,
            &log.u[first * 2..],
        )
    }
}

/// Eq. (52) of one logged window of any number of joints: `joints[j] = [q, q', q_ref,
/// q_ref']` of joint `j` sampled every `sample` seconds, `u` every commanded torque of the
/// window (any layout). The three error terms are normalised (`normalization`) per joint and
/// averaged over the joints (paper 001 has two: the factor `1/2`), `P_tau` is the largest
/// excess of `|u|` over `tau_limit`. The swarm's [`GainProblem::cost_of`] and
/// `exoctl.tune.paper001_cost` (any plant's run) both score with it.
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
    let n = normalization;
    let share = 1.0 / joints.len() as f64;
    let mut terms = [0.0; 3];
    for [q, qd, qr, qdr] in joints {
        terms[0] += share * Normalization::scale(mse(qr, q)?, n.mse_pos);
        terms[1] += share * Normalization::scale(mse(qdr, qd)?, n.mse_vel);
        terms[2] += share * Normalization::scale(jerk_index(sample, q)?, n.jerk);
    }
    let excess = u
        .iter()
        .map(|u| (u.abs() - tau_limit).max(0.0))
        .fold(0.0, f64::max);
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
