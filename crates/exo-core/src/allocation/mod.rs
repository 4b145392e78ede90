//! Model-predictive allocation of a joint torque between FES and a motor (the method of paper
//! 000's section 3.4: eq. (27), the cost (49) and the algorithm of Table 1), and the
//! [`FesMotorSplit`] that runs one allocator per joint inside a hybrid law.
//!
//! At each allocation instant, for one joint with two stimulated muscles (extensor and
//! flexor), choose the stimulation sequence `u_m[k] in [0, 1]`, `k = 0..H-1`, over a horizon of
//! `H` steps of length `delta` that minimises the discretised eq. (49),
//!
//! `J = sum_{k=1..H} delta [ m_k^2 + sum_m w / (mu_m[k] + U) (tau_m[k] / tau_c)^2 ]`
//! `  + penalties`,
//!
//! where `tau_m[k] = g_m[k] mu_m[k] a_m[k]` is muscle `m`'s torque (`g_m` its torque-angle-
//! velocity gain along the predicted motion), the motor takes the remainder of the demand,
//! `m_k = (tau_d[k] - sum_m dir_m tau_m[k]) / tau_c` (eq. (27): `iota + varsigma = 1`), and the
//! activation and fatigue follow the muscle model exactly as the plant integrates it
//! ([`crate::model::MuscleParams`]: exact zero-order hold for the activation, the exact
//! held-activation step for the fatigue). Torques are normalised by `tau_c` (the FES torque
//! capacity by default) so that solver tolerances mean the same at any torque scale.
//!
//! The decision variable is the stimulation, not the share `iota`: the share is undefined when
//! the demand vanishes and acts only through the activation lag; it is reported as an output
//! (`share`). Added to eq. (49) (docs/assumptions.md, E6):
//!
//! - a motor-limit slack `s_k >= |m_k| - M`, penalised by `rho s^2 + rho_1 s`: a hard motor
//!   limit makes the problem infeasible exactly when the muscle is fatigued;
//! - small penalties on the stimulation and on its rate, `eps_u delta u^2 + eps_du (u[k] -
//!   u[k-1])^2`: eq. (49) penalises torques only, which leaves the stimulation weakly
//!   determined where the muscle has little leverage or the demand has the wrong sign.
//!
//! Two solvers minimise the same `J` ([`Allocator::cost`] evaluates it exactly for either):
//!
//! - [`AllocationSolver::Clarabel`]: a sparse, non-condensed QP solved by Clarabel, built
//!   once with a fixed sparsity pattern and updated every step ([`qp`]). With
//!   [`Formulation::FrozenFatigue`] the fatigue trajectory is predicted once from the previous
//!   plan and held (one QP); with [`Formulation::Sqp`] the fatigue dynamics and the bilinear
//!   torque are linearised about the current iterate (a Gauss-Newton SQP, a few QPs).
//! - [`AllocationSolver::Gradient`]: the paper's Table 1 (costate, gradient, adaptive step,
//!   projection), corrected: an activation costate is needed beside the fatigue costate
//!   ([`gradient`]).
//!
//! A failed solve never leaves the device without a command: the previous plan, shifted by
//! one step and clipped to `[0, 1]`, is returned with [`AllocationStatus::Fallback`], and
//! counted.
//!
//! [`AllocationSettings`] holds every setting with its default (the one home of the
//! defaults, for the core, the bindings and Python alike) and builds a checked
//! [`AllocatorConfig`].

pub mod gradient;
pub mod ipm;
pub mod qp;
pub mod split;

pub use split::{AllocationRecord, FesMotorSplit};

use crate::error::{ensure_finite, ensure_len, ensure_positive, ExoError, Result};
use crate::model::MuscleParams;

/// Weights of the allocation cost (eq. (49) plus the documented penalties).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationWeights {
    /// `w` of eq. (49): the price of FES torque relative to motor torque.
    pub w: f64,
    /// `U` of eq. (49) (undefined in the paper; a guard against division by zero).
    pub u_offset: f64,
    /// `eps_u`: penalty on the stimulation squared (per second of horizon).
    pub stimulation: f64,
    /// `eps_du`: penalty on the stimulation's step-to-step change squared.
    pub stimulation_rate: f64,
    /// `rho`: quadratic penalty on the motor-limit slack (per second).
    pub slack: f64,
    /// `rho_1`: linear penalty on the motor-limit slack (per second).
    pub slack_linear: f64,
}

impl Default for AllocationWeights {
    /// `w = 1`, `U = 0.1` (an FES share of about 0.52 with fresh muscle), `eps_u = 1e-3`,
    /// `eps_du = 1e-3`, `rho = 1e3`, `rho_1 = 10` (docs/assumptions.md, E6).
    fn default() -> Self {
        Self {
            w: 1.0,
            u_offset: 0.1,
            stimulation: 1e-3,
            stimulation_rate: 1e-3,
            slack: 1e3,
            slack_linear: 10.0,
        }
    }
}

/// How the QP treats the fatigue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Formulation {
    /// The fatigue trajectory predicted from the previous plan is held over the horizon: one
    /// convex QP per allocation.
    FrozenFatigue,
    /// Gauss-Newton sequential QP: fatigue dynamics, bilinear torque and the weight
    /// `w / (mu + U)` linearised about the iterate; stops when the stimulation moves by less
    /// than `tolerance` (max norm) or after `max_iterations` QPs.
    Sqp {
        /// The largest number of QPs per allocation.
        max_iterations: u32,
        /// Stopping tolerance on the stimulation change.
        tolerance: f64,
    },
}

/// Which method solves the allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AllocationSolver {
    /// The sparse QP with Clarabel.
    Clarabel(Formulation),
    /// The same QP with exoctl's own interior-point method on its banded reduced KKT system
    /// ([`ipm`]): same answer to the tolerance, several times cheaper.
    Interior(Formulation),
    /// The paper's Table 1: projected gradient with costates and an adaptive step.
    Gradient {
        /// `N_t` of Table 1 (2f-ii).
        max_iterations: u32,
        /// `eps_c` of Table 1 (2f-i): stop when the cost changes by less.
        tolerance: f64,
    },
}

/// Everything the allocator is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocatorConfig {
    /// Number of steps `H` in the horizon.
    pub horizon: usize,
    /// Step `delta` (s) of the horizon; also the period at which a device should call
    /// [`Allocator::step`] (the plan is shifted by one step between calls).
    pub step: f64,
    /// The cost weights.
    pub weights: AllocationWeights,
    /// `tau_c` (N m): torque normalisation.
    pub torque_scale: f64,
    /// Motor limit `M tau_c` (N m).
    pub motor_limit: f64,
    /// `[extensor, flexor]` of the joint.
    pub muscles: [MuscleParams; 2],
    /// Bounds `(lower, upper)` of the stimulation, within `[0, 1]` (default `(0, 1)`; a
    /// clinician's comfort limit lowers the upper bound).
    pub stimulation_bounds: (f64, f64),
    /// The solver.
    pub solver: AllocationSolver,
    /// Clarabel's gap and feasibility tolerance (default 1e-6 on the normalised QP).
    pub qp_tolerance: f64,
    /// Clarabel's interior-point iteration limit per QP (default 100; a solve that reaches it
    /// falls back).
    pub qp_max_iterations: u32,
}

/// The default torque normalisation `tau_c` of a joint: the larger muscle's peak torque (at
/// least 1 N m).
pub fn default_torque_scale(muscles: &[MuscleParams; 2]) -> f64 {
    muscles[0].peak_torque.max(muscles[1].peak_torque).max(1.0)
}

crate::error::named_enum! {
    /// The solver by name: the settings' form of [`AllocationSolver`].
    pub enum SolverKind ("Every solver with its name.") {
        /// The sparse QP with Clarabel (`"clarabel"`).
        Clarabel = "clarabel",
        /// The same QP with exoctl's banded interior-point method (`"interior"`).
        Interior = "interior",
        /// The paper's Table 1 (`"gradient"`).
        Gradient = "gradient",
    }

    /// The QP's treatment of the fatigue by name: the settings' form of [`Formulation`].
    pub enum FormulationKind ("Every formulation with its name.") {
        /// Gauss-Newton sequential QP (`"sqp"`).
        Sqp = "sqp",
        /// Fatigue held over the horizon (`"frozen"`).
        Frozen = "frozen",
    }
}

/// Every allocator setting, with its default: the one home of the defaults (the bindings and
/// Python's `AllocationSettings` start from [`AllocationSettings::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationSettings {
    /// Number of steps `H` in the horizon (default 20).
    pub horizon: usize,
    /// Step `delta` (s; default 50 ms: a 1 s horizon, a 20 Hz stimulation update).
    pub step: f64,
    /// The solver (default Clarabel).
    pub solver: SolverKind,
    /// The QP's formulation (default the SQP; Clarabel only).
    pub formulation: FormulationKind,
    /// The cost weights ([`AllocationWeights::default`]).
    pub weights: AllocationWeights,
    /// `tau_c` (N m); `None`: [`default_torque_scale`] of each joint's muscles.
    pub torque_scale: Option<f64>,
    /// Bounds of the stimulation (default `(0, 1)`).
    pub stimulation_bounds: (f64, f64),
    /// Clarabel's tolerance (default 1e-6).
    pub qp_tolerance: f64,
    /// Clarabel's iteration limit per QP (default 100).
    pub qp_max_iterations: u32,
    /// SQP or Table 1 iterations; `None`: [`Self::SQP_MAX_ITERATIONS`] or
    /// [`Self::GRADIENT_MAX_ITERATIONS`].
    pub max_iterations: Option<u32>,
    /// SQP or Table 1 tolerance; `None`: [`Self::SQP_TOLERANCE`] or
    /// [`Self::GRADIENT_TOLERANCE`].
    pub tolerance: Option<f64>,
}

impl Default for AllocationSettings {
    /// Horizon 20 of 50 ms, default weights, the SQP with Clarabel, torques normalised by the
    /// larger muscle's peak torque, Clarabel at 1e-6 and 100 iterations.
    fn default() -> Self {
        Self {
            horizon: 20,
            step: 0.05,
            solver: SolverKind::Clarabel,
            formulation: FormulationKind::Sqp,
            weights: AllocationWeights::default(),
            torque_scale: None,
            stimulation_bounds: (0.0, 1.0),
            qp_tolerance: 1e-6,
            qp_max_iterations: 100,
            max_iterations: None,
            tolerance: None,
        }
    }
}

impl AllocationSettings {
    /// The SQP's default QP limit per allocation.
    pub const SQP_MAX_ITERATIONS: u32 = 5;
    /// The SQP's default stopping tolerance on the stimulation change (finer than a
    /// stimulator's pulse-width resolution, about 1e-3 of full scale).
    pub const SQP_TOLERANCE: f64 = 1e-4;
    /// Table 1's default iteration limit `N_t`.
    pub const GRADIENT_MAX_ITERATIONS: u32 = 200;
    /// Table 1's default stopping tolerance `eps_c` on the cost change.
    pub const GRADIENT_TOLERANCE: f64 = 1e-10;

    /// The solver and formulation with their iteration defaults (the solver x formulation
    /// table; the gradient method has no formulation).
    pub fn solver(&self) -> AllocationSolver {
        match (self.solver, self.formulation) {
            (SolverKind::Clarabel, FormulationKind::Sqp) => {
                AllocationSolver::Clarabel(Formulation::Sqp {
                    max_iterations: self.max_iterations.unwrap_or(Self::SQP_MAX_ITERATIONS),
                    tolerance: self.tolerance.unwrap_or(Self::SQP_TOLERANCE),
                })
            }
            (SolverKind::Clarabel, FormulationKind::Frozen) => {
                AllocationSolver::Clarabel(Formulation::FrozenFatigue)
            }
            (SolverKind::Interior, FormulationKind::Sqp) => {
                AllocationSolver::Interior(Formulation::Sqp {
                    max_iterations: self.max_iterations.unwrap_or(Self::SQP_MAX_ITERATIONS),
                    tolerance: self.tolerance.unwrap_or(Self::SQP_TOLERANCE),
                })
            }
            (SolverKind::Interior, FormulationKind::Frozen) => {
                AllocationSolver::Interior(Formulation::FrozenFatigue)
            }
            (SolverKind::Gradient, _) => AllocationSolver::Gradient {
                max_iterations: self.max_iterations.unwrap_or(Self::GRADIENT_MAX_ITERATIONS),
                tolerance: self.tolerance.unwrap_or(Self::GRADIENT_TOLERANCE),
            },
        }
    }

    /// The configuration of a joint with these muscles and motor limit, unchecked.
    pub fn config_unchecked(
        &self,
        muscles: [MuscleParams; 2],
        motor_limit: f64,
    ) -> AllocatorConfig {
        AllocatorConfig {
            horizon: self.horizon,
            step: self.step,
            weights: self.weights,
            torque_scale: self
                .torque_scale
                .unwrap_or_else(|| default_torque_scale(&muscles)),
            motor_limit,
            muscles,
            stimulation_bounds: self.stimulation_bounds,
            solver: self.solver(),
            qp_tolerance: self.qp_tolerance,
            qp_max_iterations: self.qp_max_iterations,
        }
    }

    /// The configuration of a joint with these muscles and motor limit, checked.
    pub fn config(&self, muscles: [MuscleParams; 2], motor_limit: f64) -> Result<AllocatorConfig> {
        if self.max_iterations == Some(0) {
            return Err(ExoError::out_of_range(
                "max_iterations",
                "must be a positive integer",
            ));
        }
        if let Some(t) = self.tolerance {
            ensure_positive("tolerance", t)?;
        }
        if let Some(t) = self.torque_scale {
            ensure_positive("torque_scale", t)?;
        }
        let config = self.config_unchecked(muscles, motor_limit);
        config.validate()?;
        Ok(config)
    }
}

impl AllocatorConfig {
    /// A configuration for a joint with these muscles and motor limit, with every default
    /// of [`AllocationSettings::default`].
    pub fn new(muscles: [MuscleParams; 2], motor_limit: f64) -> Self {
        AllocationSettings::default().config_unchecked(muscles, motor_limit)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        if self.horizon == 0 {
            return Err(ExoError::invalid("horizon", "must be at least 1"));
        }
        crate::limits::Limit::MaxHorizon.check(
            "horizon",
            crate::limits::product(&[self.horizon]),
            "steps",
            "use a shorter horizon (the paper's is 20), or raise exoctl.set_limits(max_horizon=...)",
        )?;
        ensure_finite("step", &[self.step])?;
        if self.step <= 0.0 {
            return Err(ExoError::invalid("step", "must be positive"));
        }
        let w = &self.weights;
        ensure_finite(
            "weights",
            &[
                w.w,
                w.u_offset,
                w.stimulation,
                w.stimulation_rate,
                w.slack,
                w.slack_linear,
            ],
        )?;
        if w.w < 0.0
            || w.u_offset < 0.0
            || w.stimulation < 0.0
            || w.stimulation_rate < 0.0
            || w.slack <= 0.0
            || w.slack_linear < 0.0
        {
            return Err(ExoError::invalid(
                "weights",
                "must not be negative (slack must be positive)",
            ));
        }
        ensure_finite("torque_scale", &[self.torque_scale])?;
        if self.torque_scale <= 0.0 {
            return Err(ExoError::invalid("torque_scale", "must be positive"));
        }
        let (lo, hi) = self.stimulation_bounds;
        ensure_finite("stimulation_bounds", &[lo, hi])?;
        if !(0.0 <= lo && lo < hi && hi <= 1.0) {
            return Err(ExoError::invalid(
                "stimulation_bounds",
                "need 0 <= lower < upper <= 1",
            ));
        }
        if self.qp_max_iterations == 0 {
            return Err(ExoError::invalid("qp_max_iterations", "must be positive"));
        }
        ensure_finite("qp_tolerance", &[self.qp_tolerance])?;
        if !(1e-12..=1e-2).contains(&self.qp_tolerance) {
            return Err(ExoError::invalid(
                "qp_tolerance",
                "must lie in [1e-12, 1e-2]",
            ));
        }
        ensure_finite("motor_limit", &[self.motor_limit])?;
        if self.motor_limit < 0.0 {
            return Err(ExoError::invalid("motor_limit", "must not be negative"));
        }
        for m in &self.muscles {
            m.validate("muscles")?;
            if m.mu_min + w.u_offset <= 0.0 {
                return Err(ExoError::invalid(
                    "weights",
                    "u_offset must be positive when mu_min is zero (w / (mu + U) is undefined)",
                ));
            }
        }
        match self.solver {
            AllocationSolver::Clarabel(Formulation::Sqp {
                max_iterations,
                tolerance,
            })
            | AllocationSolver::Interior(Formulation::Sqp {
                max_iterations,
                tolerance,
            })
            | AllocationSolver::Gradient {
                max_iterations,
                tolerance,
            } => {
                if max_iterations == 0 || !(tolerance > 0.0 && tolerance.is_finite()) {
                    return Err(ExoError::invalid(
                        "solver",
                        "max_iterations must be positive and tolerance positive and finite",
                    ));
                }
            }
            AllocationSolver::Clarabel(Formulation::FrozenFatigue)
            | AllocationSolver::Interior(Formulation::FrozenFatigue) => {}
        }
        Ok(())
    }
}

/// What one allocation needs to know, all over the horizon `k = 1..H`.
#[derive(Debug, Clone, Copy)]
pub struct AllocationInput<'a> {
    /// Predicted joint torque demand `tau_d[k]` (N m), `k = 1..H`.
    pub demand: &'a [f64],
    /// Torque gains `g_m[k] >= 0` (N m per unit `mu a`) of `[extensor, flexor]` along the
    /// predicted motion, `k = 1..H`.
    pub gains: [&'a [f64]; 2],
    /// Current activations `a_m[0]`.
    pub activation: [f64; 2],
    /// Current fatigue `mu_m[0]`.
    pub fatigue: [f64; 2],
    /// The stimulation applied over the previous step (for the rate penalty).
    pub previous: [f64; 2],
}

/// Outcome of an allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocationStatus {
    /// Converged to tolerance.
    Solved,
    /// Clarabel's reduced-accuracy solution, or the iteration limit of the SQP / gradient
    /// method reached with a feasible (projected) plan: usable.
    AlmostSolved,
    /// The solve failed (infeasible, numerical error, non-finite result): the previous plan,
    /// shifted and clipped, was returned.
    Fallback,
}

/// The result of one allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// Stimulation to apply now, `[extensor, flexor]`, in `[0, 1]`.
    pub stimulation: [f64; 2],
    /// Predicted net FES torque at the next step (N m).
    pub fes_torque: f64,
    /// Predicted motor torque at the next step (N m), unsaturated.
    pub motor_torque: f64,
    /// FES share `iota` of the demand at the next step, clipped to `[0, 1]` (0 when the
    /// demand vanishes); the motor's share is `1 - iota` (eq. (27)).
    pub share: f64,
    /// The exact cost `J` of the returned plan.
    pub cost: f64,
    /// Outcome.
    pub status: AllocationStatus,
    /// QPs solved (Clarabel) or gradient iterations taken.
    pub iterations: u32,
    /// Interior-point iterations summed over the QPs (0 for the gradient method).
    pub inner_iterations: u32,
}

/// The horizon model shared by both solvers: predictions, the exact cost and its gradient.
/// Buffers are taken at construction.
///
/// Both `predict` and `cost` reuse what they computed last time for a stage
/// whose inputs are bit for bit the same (a muscle held at a stimulation bound, the prefix
/// of a plan a gradient step left unchanged, the same plan predicted again): the same
/// operations on the same operands give the same bits, so the results are exactly those of
/// computing everything again (docs/assumptions.md, W2).
#[derive(Debug, Clone)]
pub struct Horizon {
    config: AllocatorConfig,
    /// Each muscle's activation pole `exp(-delta / T_a)` over one step, computed once.
    alpha: [f64; 2],
    /// `a_m[k]`, `k = 0..=H`, at `m * (H + 1) + k`.
    activation: Vec<f64>,
    /// `mu_m[k]`, same layout.
    fatigue: Vec<f64>,
    /// `d mu_m[k+1] / d mu_m[k]` and `d mu_m[k+1] / d a_m[k]`, `k = 0..H-1`, at `m * H + k`.
    fatigue_mu: Vec<f64>,
    fatigue_a: Vec<f64>,
    /// Whether `activation`, `fatigue`, `fatigue_mu` and `fatigue_a` hold a prediction (each
    /// fatigue step computed from the activation and fatigue stored before it).
    predicted: bool,
    /// The cost's terms of muscle `m` at stage `k = 1..H`, at `m * H + k - 1`, with the bits
    /// of the gain, fatigue and activation they were computed from.
    stages: Vec<Stage>,
    /// The motor's normalised torque and its excess over the limit at stage `k = 1..H`, at
    /// `k - 1` (for [`Self::gradient`]).
    motor: Vec<(f64, f64)>,
    /// `dl/dmotor` at stage `k`, at `k - 1` ([`Self::gradient`]'s workspace).
    motor_slope: Vec<f64>,
}

/// One muscle's terms of the cost at one stage, as [`Horizon::cost`] computes them from the
/// gain `g`, the fatigue `mu` and the activation `a` (the bits of which are `key`).
#[derive(Debug, Clone, Copy, Default)]
struct Stage {
    key: Option<[u64; 3]>,
    /// `dir g mu a / tau_c`.
    torque: f64,
    /// `delta r^2`.
    square: f64,
    /// `2 delta r dr/da` and `2 delta r dr/dmu`.
    costate_a: f64,
    costate_mu: f64,
}

/// [`Horizon::fes_residual`] of a configuration (a free function, so that [`Horizon::cost`] can
/// call it while it writes the stages).
#[inline(always)]
fn fes_residual(config: &AllocatorConfig, g: f64, mu: f64, a: f64) -> (f64, f64, f64) {
    let w = &config.weights;
    let tc = config.torque_scale;
    let d = mu + w.u_offset;
    let root = (w.w / d).sqrt();
    let r = root * g * mu * a / tc;
    let dr_dmu = g * a / tc * w.w.sqrt() * (0.5 * mu + w.u_offset) / (d * d.sqrt());
    let dr_da = root * g * mu / tc;
    (r, dr_dmu, dr_da)
}

impl Stage {
    /// Whether the terms were computed from the inputs of bits `key`. Word by word: an
    /// array comparison lets LLVM build the key on the stack and read it back in 16 bytes,
    /// which the store buffer cannot forward (a stall of about 15 cycles per stage;
    /// docs/assumptions.md, Z).
    #[inline(always)]
    fn computed_from(&self, key: [u64; 3]) -> bool {
        match self.key {
            Some(k) => k[0] == key[0] && k[1] == key[1] && k[2] == key[2],
            None => false,
        }
    }
}

impl Horizon {
    fn new(config: AllocatorConfig) -> Self {
        let h = config.horizon;
        Self {
            config,
            alpha: config.muscles.map(|m| m.activation_pole(config.step)),
            activation: vec![0.0; 2 * (h + 1)],
            fatigue: vec![0.0; 2 * (h + 1)],
            fatigue_mu: vec![0.0; 2 * h],
            fatigue_a: vec![0.0; 2 * h],
            predicted: false,
            stages: vec![Stage::default(); 2 * h],
            motor: vec![(0.0, 0.0); h],
            motor_slope: vec![0.0; h],
        }
    }

    #[inline]
    fn state(&self, m: usize, k: usize) -> usize {
        m * (self.config.horizon + 1) + k
    }

    /// Predicts `a` and `mu` over the horizon for the plan `u` (`u[m * H + k]`). A fatigue
    /// step whose activation and fatigue are those of the last prediction is kept (its
    /// `exp` is the cost of a prediction).
    fn predict(&mut self, u: &[f64], input: &AllocationInput<'_>) {
        let h = self.config.horizon;
        let dt = self.config.step;
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
        for m in 0..2 {
            let muscle = self.config.muscles[m];
            let alpha = self.alpha[m];
            let i0 = m * (h + 1);
            let activation = &mut self.activation[i0..=i0 + h];
            let fatigue = &mut self.fatigue[i0..=i0 + h];
            let fatigue_mu = &mut self.fatigue_mu[m * h..(m + 1) * h];
            let fatigue_a = &mut self.fatigue_a[m * h..(m + 1) * h];
            let u = &u[m * h..(m + 1) * h];
            let (a0, mu0) = (input.activation[m], input.fatigue[m]);
            // `kept`: the stage's activation and fatigue are those of the last prediction.
            let mut kept = self.predicted && same(activation[0], a0) && same(fatigue[0], mu0);
            activation[0] = a0;
            fatigue[0] = mu0;
            for k in 0..h {
                let (a, mu) = (activation[k], fatigue[k]);
                let next_a = alpha * a + (1.0 - alpha) * u[k];
                // Stage k's fatigue step is kept, or computed and compared with the old one.
                let same_mu = kept || {
                    let (next, d_mu, d_a) = muscle.fatigue_step(mu, a, dt);
                    let unchanged = same(fatigue[k + 1], next);
                    fatigue[k + 1] = next;
                    fatigue_mu[k] = d_mu;
                    fatigue_a[k] = d_a;
                    unchanged
                };
                kept = same_mu && same(activation[k + 1], next_a);
                activation[k + 1] = next_a;
            }
        }
        self.predicted = true;
    }

    /// Weighted FES residual `r = sqrt(w / (mu + U)) g mu a / tau_c` and its partial
    /// derivatives `(r, dr/dmu, dr/da)`.
    #[inline]
    fn fes_residual(&self, g: f64, mu: f64, a: f64) -> (f64, f64, f64) {
        fes_residual(&self.config, g, mu, a)
    }

    /// The exact cost `J` of the plan `u` (after [`Self::predict`] with the same plan).
    fn cost(&mut self, u: &[f64], input: &AllocationInput<'_>) -> f64 {
        let cfg = self.config;
        let (h, dt, tc) = (cfg.horizon, cfg.step, cfg.torque_scale);
        let w = cfg.weights;
        let limit = cfg.motor_limit / tc;
        let dir = [cfg.muscles[0].direction, cfg.muscles[1].direction];
        // Stage k = 1..H of both muscles side by side, over slices (no bounds check per
        // stage): each muscle's terms (recomputed only when its gain, fatigue or activation
        // changed), then the motor's.
        let (activation, fatigue) = (&self.activation, &self.fatigue);
        let (extensor, flexor) = self.stages.split_at_mut(h);
        let stages = extensor
            .iter_mut()
            .zip(flexor.iter_mut())
            .zip(activation[1..=h].iter().zip(&activation[h + 2..]))
            .zip(fatigue[1..=h].iter().zip(&fatigue[h + 2..]))
            .zip(input.gains[0].iter().zip(input.gains[1]))
            .zip(input.demand.iter().zip(self.motor.iter_mut()));
        let mut total = 0.0;
        for (((((s0, s1), (&a0, &a1)), (&mu0, &mu1)), (&g0, &g1)), (&demand, motor_k)) in stages {
            let mut fes = 0.0;
            for (m, (stage, g, mu, a)) in [(s0, g0, mu0, a0), (s1, g1, mu1, a1)]
                .into_iter()
                .enumerate()
            {
                let key = [g.to_bits(), mu.to_bits(), a.to_bits()];
                if !stage.computed_from(key) {
                    let (r, dr_dmu, dr_da) = fes_residual(&cfg, g, mu, a);
                    *stage = Stage {
                        key: Some(key),
                        torque: dir[m] * g * mu * a / tc,
                        square: dt * r * r,
                        costate_a: 2.0 * dt * r * dr_da,
                        costate_mu: 2.0 * dt * r * dr_dmu,
                    };
                }
                fes += stage.torque;
                total += stage.square;
            }
            let motor = demand / tc - fes;
            let excess = motor.abs() - limit;
            let slack = excess.max(0.0);
            total += dt * (motor * motor + w.slack * slack * slack + w.slack_linear * slack);
            *motor_k = (motor, excess);
        }
        for m in 0..2 {
            let mut prev = input.previous[m];
            for &v in &u[m * h..(m + 1) * h] {
                total += w.stimulation * dt * v * v + w.stimulation_rate * (v - prev) * (v - prev);
                prev = v;
            }
        }
        total
    }

    /// `dJ/du` of the plan `u` by the discrete costates (activation and fatigue), written
    /// into `grad`, after [`Self::cost`] of the same plan (whose stage terms it reads).
    ///
    /// Table 1 (2a), with the activation costate added: `lambda[k]` is stage `k`'s own term
    /// plus the propagation of `lambda[k+1]` through `a[k+1]` and `mu[k+1]`; (2b): `dJ/du[k]
    /// = (1 - alpha) lambda_a[k+1]` plus the penalties' terms. One backward sweep (both
    /// muscles side by side) computes both, so the costates are never stored.
    fn gradient(&mut self, u: &[f64], input: &AllocationInput<'_>, grad: &mut [f64]) {
        let cfg = self.config;
        let (h, dt, tc) = (cfg.horizon, cfg.step, cfg.torque_scale);
        let w = cfg.weights;
        // dl/dmotor at each stage (then through motor = demand - sum dir g mu a).
        for (slope_k, &(motor, excess)) in self.motor_slope.iter_mut().zip(&self.motor) {
            let slack = excess.max(0.0);
            let slope = if excess > 0.0 {
                (2.0 * w.slack * slack + w.slack_linear) * motor.signum()
            } else {
                0.0
            };
            *slope_k = dt * (2.0 * motor + slope);
        }
        // Both muscles' sweeps in one loop: two independent recursions side by side, so that
        // each one's additions and multiplications wait less for their own previous result
        // (each muscle's operations are the same, in the same order).
        let dir = [cfg.muscles[0].direction, cfg.muscles[1].direction];
        // `lambda_a[k + 1]`, `lambda_mu[k + 1]` of each muscle (none beyond the horizon).
        let mut next = [(0.0, 0.0); 2];
        for j in (0..h).rev() {
            // Stage k = j + 1.
            let dl_dmotor = self.motor_slope[j];
            for (m, next) in next.iter_mut().enumerate() {
                let (next_a, next_mu) = *next;
                let i = m * (h + 1) + 1 + j;
                let (a, mu, g) = (self.activation[i], self.fatigue[i], input.gains[m][j]);
                let stage = &self.stages[m * h + j];
                let mut lambda_a = stage.costate_a - dl_dmotor * dir[m] * g * mu / tc;
                let mut lambda_mu = stage.costate_mu - dl_dmotor * dir[m] * g * a / tc;
                if j + 1 < h {
                    lambda_a += self.alpha[m] * next_a + self.fatigue_a[m * h + j + 1] * next_mu;
                    lambda_mu += self.fatigue_mu[m * h + j + 1] * next_mu;
                }
                // dJ/du[j] from lambda_a[j + 1].
                let u = &u[m * h..(m + 1) * h];
                let v = u[j];
                let prev = if j == 0 { input.previous[m] } else { u[j - 1] };
                let mut d = (1.0 - self.alpha[m]) * lambda_a
                    + 2.0 * w.stimulation * dt * v
                    + 2.0 * w.stimulation_rate * (v - prev);
                if j + 1 < h {
                    d -= 2.0 * w.stimulation_rate * (u[j + 1] - v);
                }
                grad[m * h + j] = d;
                *next = (lambda_a, lambda_mu);
            }
        }
    }

    /// Predicted net FES torque and motor torque at step `k` (after [`Self::predict`]).
    fn torques_at(&self, k: usize, input: &AllocationInput<'_>) -> (f64, f64) {
        let mut fes = 0.0;
        for m in 0..2 {
            let i = self.state(m, k);
            fes += self.config.muscles[m].direction
                * input.gains[m][k - 1]
                * self.fatigue[i]
                * self.activation[i];
        }
        (fes, input.demand[k - 1] - fes)
    }
}

/// An allocator for one joint: configuration, horizon model, the plan and the solver's
/// workspace, all allocated at construction.
#[derive(Debug)]
pub struct Allocator {
    horizon: Horizon,
    /// The current plan `u[m * H + k]`.
    plan: Vec<f64>,
    /// The nominal (warm-start) plan.
    nominal: Vec<f64>,
    /// Gradient-method work buffers.
    work: [Vec<f64>; 3],
    qp: Option<qp::AllocationQp>,
    started: bool,
    solves: u64,
    fallbacks: u64,
}

impl Allocator {
    /// Builds the allocator (and, for Clarabel, the QP with its fixed sparsity pattern).
    pub fn new(config: AllocatorConfig) -> Result<Self> {
        config.validate()?;
        let n = 2 * config.horizon;
        let qp = match config.solver {
            AllocationSolver::Clarabel(_) | AllocationSolver::Interior(_) => {
                Some(qp::AllocationQp::new(&config)?)
            }
            AllocationSolver::Gradient { .. } => None,
        };
        Ok(Self {
            horizon: Horizon::new(config),
            plan: vec![0.0; n],
            nominal: vec![0.0; n],
            work: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            qp,
            started: false,
            solves: 0,
            fallbacks: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &AllocatorConfig {
        &self.horizon.config
    }

    /// The current plan of muscle `m` (`0` extensor, `1` flexor), `k = 0..H-1`.
    pub fn plan(&self, m: usize) -> &[f64] {
        let h = self.horizon.config.horizon;
        &self.plan[(m.min(1)) * h..(m.min(1) + 1) * h]
    }

    /// Allocations made and fallbacks among them since construction or [`Self::reset`].
    pub fn counters(&self) -> (u64, u64) {
        (self.solves, self.fallbacks)
    }

    /// Forgets the plan (the next warm start is the previous stimulation held) and the
    /// counters.
    pub fn reset(&mut self) {
        self.plan.fill(0.0);
        self.started = false;
        self.solves = 0;
        self.fallbacks = 0;
    }

    /// Checks an input against the horizon.
    pub fn check_input(&self, input: &AllocationInput<'_>) -> Result<()> {
        let h = self.horizon.config.horizon;
        ensure_len("demand", input.demand.len(), h)?;
        ensure_finite("demand", input.demand)?;
        for g in input.gains {
            ensure_len("gains", g.len(), h)?;
            ensure_finite("gains", g)?;
            if g.iter().any(|v| *v < 0.0) {
                return Err(ExoError::invalid("gains", "must not be negative"));
            }
        }
        for (name, v) in [
            ("activation", input.activation),
            ("fatigue", input.fatigue),
            ("previous", input.previous),
        ] {
            ensure_finite(name, &v)?;
            if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                return Err(ExoError::invalid(name, "must lie in [0, 1]"));
            }
        }
        Ok(())
    }

    /// The exact cost `J` of a plan `u` (`u[m * H + k]`, clipped to the stimulation bounds).
    pub fn cost(&mut self, u: &[f64], input: &AllocationInput<'_>) -> Result<f64> {
        self.check_input(input)?;
        ensure_len("u", u.len(), 2 * self.horizon.config.horizon)?;
        ensure_finite("u", u)?;
        let n = u.len();
        let (lo, hi) = self.horizon.config.stimulation_bounds;
        self.work[0][..n].copy_from_slice(u);
        for v in self.work[0].iter_mut() {
            *v = v.clamp(lo, hi);
        }
        let plan = &self.work[0];
        self.horizon.predict(plan, input);
        Ok(self.horizon.cost(plan, input))
    }

    /// The exact cost `J` of a plan and its gradient `dJ/du` by the discrete costates (the
    /// gradient the Table 1 method descends), written into `gradient`.
    pub fn cost_and_gradient(
        &mut self,
        u: &[f64],
        input: &AllocationInput<'_>,
        gradient: &mut [f64],
    ) -> Result<f64> {
        self.check_input(input)?;
        let n = 2 * self.horizon.config.horizon;
        ensure_len("u", u.len(), n)?;
        ensure_len("gradient", gradient.len(), n)?;
        ensure_finite("u", u)?;
        self.horizon.predict(u, input);
        let cost = self.horizon.cost(u, input);
        self.horizon.gradient(u, input, gradient);
        Ok(cost)
    }

    /// The Clarabel QP's last data and solution (`None` for the gradient method).
    pub fn qp_data(&self) -> Option<qp::QpData<'_>> {
        self.qp.as_ref().map(|q| q.data())
    }

    /// The warm start: the previous plan shifted by one step (its last value held), or the
    /// previous stimulation held on the first call.
    fn warm_start(&mut self, input: &AllocationInput<'_>) {
        let h = self.horizon.config.horizon;
        for m in 0..2 {
            let row = &mut self.nominal[m * h..(m + 1) * h];
            if self.started {
                let plan = &self.plan[m * h..(m + 1) * h];
                row[..h - 1].copy_from_slice(&plan[1..]);
                row[h - 1] = plan[h - 1];
            } else {
                row.fill(input.previous[m]);
            }
        }
    }

    /// One allocation: solves for the plan over the horizon and returns what to apply now.
    ///
    /// Errors only on invalid input; a failed solve returns the fallback plan with
    /// [`AllocationStatus::Fallback`].
    pub fn step(&mut self, input: &AllocationInput<'_>) -> Result<Allocation> {
        self.check_input(input)?;
        self.warm_start(input);
        let (status, iterations, inner) = match self.horizon.config.solver {
            AllocationSolver::Clarabel(formulation) | AllocationSolver::Interior(formulation) => {
                match self.qp.as_mut() {
                    Some(qp) => qp.solve(
                        &mut self.horizon,
                        formulation,
                        input,
                        &self.nominal,
                        &mut self.plan,
                    ),
                    None => (AllocationStatus::Fallback, 0, 0),
                }
            }
            AllocationSolver::Gradient {
                max_iterations,
                tolerance,
            } => {
                let (status, it) = gradient::solve(
                    &mut self.horizon,
                    input,
                    &self.nominal,
                    &mut self.plan,
                    &mut self.work,
                    max_iterations,
                    tolerance,
                );
                (status, it, 0)
            }
        };
        let status =
            if status != AllocationStatus::Fallback && self.plan.iter().all(|v| v.is_finite()) {
                status
            } else {
                AllocationStatus::Fallback
            };
        if status == AllocationStatus::Fallback {
            self.plan.copy_from_slice(&self.nominal);
            self.fallbacks += 1;
        }
        let (lo, hi) = self.horizon.config.stimulation_bounds;
        for v in self.plan.iter_mut() {
            *v = v.clamp(lo, hi);
        }
        self.started = true;
        self.solves += 1;
        let h = self.horizon.config.horizon;
        self.horizon.predict(&self.plan, input);
        let cost = self.horizon.cost(&self.plan, input);
        let (fes, motor) = self.horizon.torques_at(1, input);
        let demand = input.demand[0];
        let share = if demand.abs() > 1e-9 * self.horizon.config.torque_scale {
            (fes / demand).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Ok(Allocation {
            stimulation: [self.plan[0], self.plan[h]],
            fes_torque: fes,
            motor_torque: motor,
            share,
            cost,
            status,
            iterations,
            inner_iterations: inner,
        })
    }
}
