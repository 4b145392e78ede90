//! The allocation as a sparse, non-condensed QP solved by Clarabel, built once and updated.
//!
//! Variables, per horizon step `k = 1..H`: the stimulation `u_m[k-1]`, the activation
//! `a_m[k]`, the motor-limit slack `s_k` and, in the SQP only, the fatigue `mu_m[k]` (5 or 7
//! per step). The motor torque `m_k` and the weighted FES residuals
//! `r_m[k] = sqrt(w / (mu + U)) tau_m / tau_c` are affine in the step's `(a, mu)` once
//! linearised about the nominal plan, so they are substituted into the cost (a small block
//! per step) and into the motor-limit rows instead of being variables:
//!
//! `min  sum_k delta (m_k^2 + r_e[k]^2 + r_f[k]^2 + rho s_k^2 + rho_1 s_k)`
//! `     + sum_m sum_k (eps_u delta u^2 + eps_du (u[k] - u[k-1])^2)`
//!
//! subject to the activation's exact zero-order hold (`2 H` equalities), in the SQP the
//! linearised fatigue step (`2 H` more), and `7 H` inequalities (`0 <= u <= 1`, `s >= 0`,
//! `|m_k| <= M + s_k`). The KKT system is banded (`14 H` or `18 H` rows). An earlier form with
//! `m` and `r` as variables (`24 H` rows) took twice as long per solve. The sparsity pattern
//! is fixed at construction (explicit zeros kept, presolve off) and only values are updated
//! (`update_P`, `update_q`, `update_A`, `update_b`). No bound is infinite.

pub use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::ipm::{InteriorPoint, IpmStatus, Stop};
use super::{
    AllocationInput, AllocationSolver, AllocationStatus, AllocatorConfig, Formulation, Horizon,
};
use crate::error::{ExoError, Result};

/// Makes `solver`'s repeat solves allocate nothing (docs/assumptions.md, E7).
///
/// Every `solve()` resets Clarabel's root timer "solve", which drops its child timers and, with
/// them, the map of "IP iteration"'s children: the first "scale cones" of the next solve
/// re-allocates that map (one heap allocation per solve, measured with the counting allocator).
/// Clarabel has no setting to turn its timers off, but `DefaultSolver::timers` and
/// `Timers::start_as_current` are public: one outer timer, started here and never stopped,
/// makes every later "solve" its child, which the reset no longer reaches, so the subtree and
/// its maps persist. The answers keep their bits (timers only time); `info.solve_time` then sums
/// over all solves, which is why no `time_limit` is set. One solve here builds the subtree, so
/// that the caller's first solve is already allocation-free.
fn quiet_timers(solver: &mut DefaultSolver<f64>) {
    if let Some(timers) = solver.timers.as_mut() {
        timers.start_as_current("exoctl");
    }
    solver.solve();
}

/// Variable layout of one horizon step `k = 1..H`: `u_m[k-1]`, `a_m[k]`, the slack `s_k` and,
/// in the SQP only, `mu_m[k]`.
#[derive(Debug, Clone, Copy)]
struct Layout {
    per_step: usize,
    with_fatigue: bool,
}

impl Layout {
    fn new(formulation: Formulation) -> Self {
        let with_fatigue = matches!(formulation, Formulation::Sqp { .. });
        Self {
            per_step: if with_fatigue { 7 } else { 5 },
            with_fatigue,
        }
    }
    #[inline]
    fn u(&self, m: usize, k: usize) -> usize {
        self.per_step * (k - 1) + m
    }
    #[inline]
    fn a(&self, m: usize, k: usize) -> usize {
        self.per_step * (k - 1) + 2 + m
    }
    #[inline]
    fn slack(&self, k: usize) -> usize {
        self.per_step * (k - 1) + 4
    }
    /// Only with fatigue variables.
    #[inline]
    fn mu(&self, m: usize, k: usize) -> usize {
        self.per_step * (k - 1) + 5 + m
    }
    /// The joint-state variables of step `k` that the cost and the motor torque depend on:
    /// `[a_e, a_f, mu_e, mu_f]` (the last two only with fatigue variables).
    fn block(&self, k: usize) -> ([usize; 4], usize) {
        (
            [self.a(0, k), self.a(1, k), self.mu(0, k), self.mu(1, k)],
            if self.with_fatigue { 4 } else { 2 },
        )
    }
    fn equalities(&self, h: usize) -> usize {
        if self.with_fatigue {
            4 * h
        } else {
            2 * h
        }
    }
}

/// The interior method starts an SQP's later QPs from the previous QP's point, its slacks and
/// multipliers lifted to at least this (docs/assumptions.md, Q3: measured over a closed-loop
/// rise, 1694 interior-point iterations cold, 1337 / 1213 / 1128 / 1091 with floors 1e-1 /
/// 1e-3 / 1e-4 / 1e-5, answers as close to Clarabel's; `f64::INFINITY` turns it off).
const WARM: f64 = 1e-4;

/// Inequality rows per step: `u <= upper` (2), `-u <= -lower` (2), `-s <= 0`, `+-m - s <= M`.
const INEQUALITIES_PER_STEP: usize = 7;

/// Triplets with stable slot numbers, turned into a CSC matrix that keeps explicit zeros.
struct Pattern {
    entries: Vec<(usize, usize, f64)>,
}

impl Pattern {
    fn new() -> Self {
        Self {
            entries: Vec::new(),
        }
    }
    fn push(&mut self, row: usize, col: usize, value: f64) -> usize {
        self.entries.push((row, col, value));
        self.entries.len() - 1
    }
    /// The CSC matrix and, per slot, its index in `nzval`.
    fn build(&self, m: usize, n: usize) -> (CscMatrix<f64>, Vec<usize>) {
        let mut order: Vec<usize> = (0..self.entries.len()).collect();
        order.sort_by_key(|&i| (self.entries[i].1, self.entries[i].0));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(order.len());
        let mut nzval = Vec::with_capacity(order.len());
        let mut position = vec![0usize; order.len()];
        for (pos, &slot) in order.iter().enumerate() {
            let (r, c, v) = self.entries[slot];
            colptr[c + 1] += 1;
            rowval.push(r);
            nzval.push(v);
            position[slot] = pos;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        (CscMatrix::new(m, n, colptr, rowval, nzval), position)
    }
}

/// Slots of the coefficients that change between allocations.
#[derive(Debug)]
struct Slots {
    /// Per `(m, k)` at `m * H + k - 1`: the fatigue-step couplings (SQP, `k >= 2`).
    fatigue_mu: Vec<usize>,
    fatigue_a: Vec<usize>,
    /// Per step `k` at `4 (k - 1) + i`: the motor-row coefficients of the block variable `i`,
    /// for the upper and the lower motor limit.
    motor_upper: Vec<usize>,
    motor_lower: Vec<usize>,
    /// Per step: the upper triangle of the block's cost, at `10 (k - 1) + index(i, j)`.
    cost_block: Vec<usize>,
}

/// Index of `(i, j)`, `i <= j < 4`, in a packed upper triangle.
#[inline]
fn packed(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// What solves the QP: Clarabel, or exoctl's banded interior-point method on the same data.
enum Backend {
    Clarabel(Box<DefaultSolver<f64>>),
    Interior { ipm: Box<InteriorPoint>, stop: Stop },
}

/// The QP of one allocator.
pub struct AllocationQp {
    backend: Backend,
    horizon: usize,
    layout: Layout,
    /// Current non-zero values (CSC order) of `P` and `A` and their slot positions.
    p_values: Vec<f64>,
    p_position: Vec<usize>,
    a_values: Vec<f64>,
    a_position: Vec<usize>,
    slots: Slots,
    /// Copies of the problem data last sent (for inspection and independent checks).
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    x: Vec<f64>,
}

impl core::fmt::Debug for AllocationQp {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("AllocationQp")
            .field("horizon", &self.horizon)
            .field("variables", &self.q.len())
            .field("constraints", &self.b.len())
            .finish()
    }
}

/// The QP data last solved: `min x'Px/2 + q'x  s.t.  A x + s = b`, `s` in `{0}^n_eq x R+^rest`.
#[derive(Debug, Clone, Copy)]
pub struct QpData<'a> {
    /// Upper triangle of `P` (CSC).
    pub p: &'a CscMatrix<f64>,
    /// `q`.
    pub q: &'a [f64],
    /// `A` (CSC).
    pub a: &'a CscMatrix<f64>,
    /// `b`.
    pub b: &'a [f64],
    /// Number of equality rows (the first rows of `A`).
    pub equalities: usize,
    /// The last primal solution.
    pub x: &'a [f64],
}

/// A dense row-major copy of a CSC matrix, mirrored when `symmetric` (Clarabel keeps the
/// upper triangle of `P`); `TooLarge` naming the horizon when the copy exceeds the limits.
pub fn dense(m: &CscMatrix<f64>, symmetric: bool) -> Result<Vec<f64>> {
    let mut out = crate::limits::try_vec(
        "horizon",
        m.m.saturating_mul(m.n),
        0.0,
        "the dense copy grows with the square of the horizon: use a shorter horizon, \
         or raise exoctl.set_limits(max_bytes=...)",
    )?;
    for c in 0..m.n {
        let (start, end) = (m.colptr[c], m.colptr[c + 1]);
        for (&r, &v) in m.rowval[start..end].iter().zip(&m.nzval[start..end]) {
            if let Some(slot) = out.get_mut(r * m.n + c) {
                *slot = v;
            }
            if let (true, Some(slot)) = (symmetric && r != c, out.get_mut(c * m.n + r)) {
                *slot = v;
            }
        }
    }
    Ok(out)
}

impl AllocationQp {
    /// Builds the pattern and the solver for `config` (whose solver must be Clarabel).
    pub fn new(config: &AllocatorConfig) -> Result<Self> {
        let (formulation, clarabel) = match config.solver {
            AllocationSolver::Clarabel(f) => (f, true),
            AllocationSolver::Interior(f) => (f, false),
            AllocationSolver::Gradient { .. } => {
                return Err(ExoError::invalid(
                    "solver",
                    "the QP needs the Clarabel or the interior solver",
                ))
            }
        };
        let layout = Layout::new(formulation);
        let h = config.horizon;
        let n = layout.per_step * h;
        let equalities = layout.equalities(h);
        let rows = equalities + INEQUALITIES_PER_STEP * h;
        let dt = config.step;
        let w = config.weights;
        let limit = config.motor_limit / config.torque_scale;

        let mut slots = Slots {
            fatigue_mu: vec![0; 2 * h],
            fatigue_a: vec![0; 2 * h],
            motor_upper: vec![0; 4 * h],
            motor_lower: vec![0; 4 * h],
            cost_block: vec![0; 10 * h],
        };
        // P: stimulation penalties and slack constant, the block of (a, mu) per step updated.
        let mut p = Pattern::new();
        for k in 1..=h {
            for m in 0..2 {
                let uses = if k < h { 2.0 } else { 1.0 };
                p.push(
                    layout.u(m, k),
                    layout.u(m, k),
                    2.0 * (w.stimulation * dt + w.stimulation_rate * uses),
                );
                if k >= 2 {
                    p.push(
                        layout.u(m, k - 1),
                        layout.u(m, k),
                        -2.0 * w.stimulation_rate,
                    );
                }
            }
            p.push(layout.slack(k), layout.slack(k), 2.0 * dt * w.slack);
            let (vars, nb) = layout.block(k);
            for j in 0..nb {
                for i in 0..=j {
                    // Both orders of a pair land in the upper triangle: vars are increasing.
                    let (r, c) = (vars[i].min(vars[j]), vars[i].max(vars[j]));
                    slots.cost_block[10 * (k - 1) + packed(i, j)] = p.push(r, c, 0.0);
                }
            }
        }
        let (p_csc, p_position) = p.build(n, n);

        let mut a = Pattern::new();
        let mut b = vec![0.0; rows];
        for k in 1..=h {
            for m in 0..2 {
                let alpha = config.muscles[m].activation_pole(dt);
                // Activation, exact zero-order hold.
                let row = 2 * (k - 1) + m;
                a.push(row, layout.a(m, k), 1.0);
                a.push(row, layout.u(m, k), -(1.0 - alpha));
                if k >= 2 {
                    a.push(row, layout.a(m, k - 1), -alpha);
                }
                if layout.with_fatigue {
                    // Fatigue step, linearised about the nominal.
                    let row = 2 * h + 2 * (k - 1) + m;
                    a.push(row, layout.mu(m, k), 1.0);
                    if k >= 2 {
                        let s = m * h + k - 1;
                        slots.fatigue_mu[s] = a.push(row, layout.mu(m, k - 1), 0.0);
                        slots.fatigue_a[s] = a.push(row, layout.a(m, k - 1), 0.0);
                    }
                }
            }
            let q0 = equalities + INEQUALITIES_PER_STEP * (k - 1);
            for m in 0..2 {
                a.push(q0 + m, layout.u(m, k), 1.0);
                b[q0 + m] = config.stimulation_bounds.1;
                a.push(q0 + 2 + m, layout.u(m, k), -1.0);
                b[q0 + 2 + m] = -config.stimulation_bounds.0;
            }
            a.push(q0 + 4, layout.slack(k), -1.0);
            let (vars, nb) = layout.block(k);
            for (i, var) in vars.iter().enumerate().take(nb) {
                slots.motor_upper[4 * (k - 1) + i] = a.push(q0 + 5, *var, 0.0);
                slots.motor_lower[4 * (k - 1) + i] = a.push(q0 + 6, *var, 0.0);
            }
            a.push(q0 + 5, layout.slack(k), -1.0);
            a.push(q0 + 6, layout.slack(k), -1.0);
            b[q0 + 5] = limit;
            b[q0 + 6] = limit;
        }
        let (a_csc, a_position) = a.build(rows, n);
        let mut q = vec![0.0; n];
        for k in 1..=h {
            q[layout.slack(k)] = dt * w.slack_linear;
        }
        let cones = [
            SupportedConeT::ZeroConeT(equalities),
            SupportedConeT::NonnegativeConeT(INEQUALITIES_PER_STEP * h),
        ];
        let settings = DefaultSettings::<f64> {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_iter: config.qp_max_iterations,
            // Measured: refinement doubled the solve time (up to 10 extra triangular solves
            // per KKT solve) with no change to the answer on this normalised, well-scaled QP;
            // the agreement tests (gradient method, fresh solver, OSQP) check it.
            iterative_refinement_enable: false,
            // The QP's own tolerance (`AllocatorConfig::qp_tolerance`, default 1e-6 on this
            // normalised problem: far below a stimulator's 1e-3 resolution; measured 5.4
            // instead of 7.2 interior-point iterations than Clarabel's default 1e-8).
            tol_gap_abs: config.qp_tolerance,
            tol_gap_rel: config.qp_tolerance,
            tol_feas: config.qp_tolerance,
            tol_ktratio: (10.0 * config.qp_tolerance).min(1e-4),
            ..DefaultSettings::default()
        };
        let backend = if clarabel {
            Backend::Clarabel(Box::new(
                DefaultSolver::new(&p_csc, &q, &a_csc, &b, &cones, settings.clone()).map_err(
                    |_| ExoError::SolverFailed {
                        name: "config",
                        reason: "Clarabel refused the allocation QP",
                    },
                )?,
            ))
        } else {
            Backend::Interior {
                ipm: Box::new(InteriorPoint::new(&p_csc, &a_csc, equalities)),
                stop: Stop {
                    tolerance: config.qp_tolerance,
                    max_iterations: config.qp_max_iterations,
                },
            }
        };
        let mut qp = Self {
            backend,
            horizon: h,
            layout,
            p_values: p_csc.nzval.clone(),
            p_position,
            a_values: a_csc.nzval.clone(),
            a_position,
            slots,
            p: p_csc,
            a: a_csc,
            q,
            b,
            x: vec![0.0; n],
        };
        // Clarabel equilibrates once, on the data it is built with; built with the updated
        // coefficients still zero, the scaling fits no real problem (measured: 11 instead of 6
        // interior-point iterations). So fill in a typical problem first (fresh muscles at half
        // activation, full torque gains, no demand) and build the solver on that.
        let mut typical = Horizon::new(*config);
        let gains = [
            vec![config.muscles[0].peak_torque; h],
            vec![config.muscles[1].peak_torque; h],
        ];
        let demand = vec![0.0; h];
        let input = AllocationInput {
            demand: &demand,
            gains: [&gains[0], &gains[1]],
            activation: [0.5, 0.5],
            fatigue: [1.0, 1.0],
            previous: [0.5, 0.5],
        };
        typical.predict(&vec![0.5; 2 * h], &input);
        qp.linearise(&typical, &input);
        qp.p.nzval.copy_from_slice(&qp.p_values);
        qp.a.nzval.copy_from_slice(&qp.a_values);
        if let Backend::Clarabel(solver) = &mut qp.backend {
            **solver =
                DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &cones, settings).map_err(|_| {
                    ExoError::SolverFailed {
                        name: "config",
                        reason: "Clarabel refused the allocation QP",
                    }
                })?;
            quiet_timers(solver);
        }
        Ok(qp)
    }

    /// The data of the last QP and its solution.
    pub fn data(&self) -> QpData<'_> {
        QpData {
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            equalities: self.layout.equalities(self.horizon),
            x: &self.x,
        }
    }

    /// Writes `P`, `q`, `A` and `b` for the linearisation about the horizon's prediction.
    fn linearise(&mut self, horizon: &Horizon, input: &AllocationInput<'_>) {
        let cfg = horizon.config;
        let layout = self.layout;
        let h = cfg.horizon;
        let (dt, tc) = (cfg.step, cfg.torque_scale);
        let w = cfg.weights;
        let limit = cfg.motor_limit / tc;
        let equalities = layout.equalities(h);
        let (_, nb) = layout.block(1);
        for k in 1..=h {
            // Motor torque m = c + g . v and weighted FES residuals r_m = d_m + h_m . v over
            // the block v = [a_e, a_f, (mu_e, mu_f)], linearised about the prediction.
            let mut g = [0.0; 4];
            let mut hv = [[0.0; 4]; 2];
            let mut d = [0.0; 2];
            let mut c = input.demand[k - 1] / tc;
            for m in 0..2 {
                let i = horizon.state(m, k);
                let (a_bar, mu_bar) = (horizon.activation[i], horizon.fatigue[i]);
                let gain = input.gains[m][k - 1];
                let dir = cfg.muscles[m].direction;
                let (r, r_mu, r_a) = horizon.fes_residual(gain, mu_bar, a_bar);
                g[m] = -dir * gain * mu_bar / tc;
                hv[m][m] = r_a;
                if layout.with_fatigue {
                    g[2 + m] = -dir * gain * a_bar / tc;
                    hv[m][2 + m] = r_mu;
                    c += dir * gain * mu_bar * a_bar / tc;
                    d[m] = r - r_a * a_bar - r_mu * mu_bar;
                } else {
                    d[m] = r - r_a * a_bar;
                }
                // Equality right-hand sides.
                if k == 1 {
                    let alpha = cfg.muscles[m].activation_pole(cfg.step);
                    self.b[m] = alpha * input.activation[m];
                }
                if layout.with_fatigue {
                    let row = 2 * h + 2 * (k - 1) + m;
                    if k == 1 {
                        // mu[1] depends only on the measured state: exact.
                        self.b[row] = mu_bar;
                    } else {
                        let j = horizon.state(m, k - 1);
                        let (f_mu, f_a) = (
                            horizon.fatigue_mu[m * h + k - 1],
                            horizon.fatigue_a[m * h + k - 1],
                        );
                        let s = m * h + k - 1;
                        self.a_values[self.a_position[self.slots.fatigue_mu[s]]] = -f_mu;
                        self.a_values[self.a_position[self.slots.fatigue_a[s]]] = -f_a;
                        self.b[row] =
                            mu_bar - f_mu * horizon.fatigue[j] - f_a * horizon.activation[j];
                    }
                }
            }
            let (vars, _) = layout.block(k);
            for j in 0..nb {
                for i in 0..=j {
                    let v = 2.0 * dt * (g[i] * g[j] + hv[0][i] * hv[0][j] + hv[1][i] * hv[1][j]);
                    self.p_values
                        [self.p_position[self.slots.cost_block[10 * (k - 1) + packed(i, j)]]] = v;
                }
                self.q[vars[j]] = 2.0 * dt * (c * g[j] + d[0] * hv[0][j] + d[1] * hv[1][j]);
                let s = 4 * (k - 1) + j;
                self.a_values[self.a_position[self.slots.motor_upper[s]]] = g[j];
                self.a_values[self.a_position[self.slots.motor_lower[s]]] = -g[j];
            }
            let q0 = equalities + INEQUALITIES_PER_STEP * (k - 1);
            self.b[q0 + 5] = limit - c;
            self.b[q0 + 6] = limit + c;
        }
        for m in 0..2 {
            self.q[layout.u(m, 1)] = -2.0 * w.stimulation_rate * input.previous[m];
        }
    }

    /// Runs the QP (frozen) or the SQP from the warm start `nominal`; writes the plan.
    /// Returns `(status, QPs solved, interior-point iterations)`.
    pub(crate) fn solve(
        &mut self,
        horizon: &mut Horizon,
        formulation: Formulation,
        input: &AllocationInput<'_>,
        nominal: &[f64],
        plan: &mut [f64],
    ) -> (AllocationStatus, u32, u32) {
        let h = self.horizon;
        let (frozen, max_qps, tolerance) = match formulation {
            Formulation::FrozenFatigue => (true, 1, f64::INFINITY),
            Formulation::Sqp {
                max_iterations,
                tolerance,
            } => (false, max_iterations, tolerance),
        };
        plan.copy_from_slice(nominal);
        let mut status = AllocationStatus::AlmostSolved;
        let mut inner = 0;
        for qp in 1..=max_qps {
            horizon.predict(plan, input);
            self.linearise(horizon, input);
            self.p.nzval.copy_from_slice(&self.p_values);
            self.a.nzval.copy_from_slice(&self.a_values);
            let quality = match &mut self.backend {
                Backend::Clarabel(solver) => {
                    let updated = solver
                        .update_P(&self.p_values)
                        .and_then(|_| solver.update_A(&self.a_values))
                        .and_then(|_| solver.update_b(&self.b))
                        .and_then(|_| solver.update_q(&self.q));
                    if updated.is_err() {
                        return (AllocationStatus::Fallback, qp, inner);
                    }
                    solver.solve();
                    inner += solver.info.iterations;
                    let quality = match solver.solution.status {
                        SolverStatus::Solved => AllocationStatus::Solved,
                        SolverStatus::AlmostSolved => AllocationStatus::AlmostSolved,
                        _ => return (AllocationStatus::Fallback, qp, inner),
                    };
                    self.x.copy_from_slice(&solver.solution.x);
                    quality
                }
                Backend::Interior { ipm, stop } => {
                    let warm = (qp > 1 && WARM.is_finite()).then_some(WARM);
                    let status = ipm.solve(&self.p, &self.q, &self.a, &self.b, *stop, warm);
                    inner += ipm.iterations;
                    let quality = match status {
                        IpmStatus::Solved => AllocationStatus::Solved,
                        IpmStatus::AlmostSolved => AllocationStatus::AlmostSolved,
                        IpmStatus::Failed => return (AllocationStatus::Fallback, qp, inner),
                    };
                    self.x.copy_from_slice(ipm.x());
                    quality
                }
            };
            let mut change = 0.0_f64;
            for m in 0..2 {
                for k in 1..=h {
                    let (lo, hi) = horizon.config.stimulation_bounds;
                    let v = self.x[self.layout.u(m, k)].clamp(lo, hi);
                    let slot = &mut plan[m * h + k - 1];
                    change = change.max((v - *slot).abs());
                    *slot = v;
                }
            }
            if !change.is_finite() {
                return (AllocationStatus::Fallback, qp, inner);
            }
            status = quality;
            if frozen || change <= tolerance {
                return (status, qp, inner);
            }
            if qp == max_qps {
                status = AllocationStatus::AlmostSolved;
            }
        }
        (status, max_qps, inner)
    }
}
