//! The paper's own allocation method, Table 1: a projected gradient on the stimulation plan,
//! with the gradient from costates integrated backward in time and an adaptive step.
//!
//! Corrections to Table 1 as printed (docs/assumptions.md, Errata):
//!
//! - (2a) defines a costate for the fatigue only (`H = J_a + l^T Phi_mu`). The stimulation acts
//!   on the cost only through the activation, so without an activation costate
//!   `dH/du = 0` and (2b)'s search direction vanishes. Both costates are used here, in their
//!   exact discrete form for the discretisation both solvers share ([`super::Horizon`]), so
//!   that the gradient is exact and the method reaches the same optimum as the SQP.
//! - (2f-iii) returns to (1a), which would reset the tolerance and re-measure the state; the
//!   iteration returns to (2a).
//! - (2c)'s "adaptive setting in \[15\]" is not given: a Barzilai-Borwein step with an Armijo
//!   backtracking on the projected step.

use super::{AllocationInput, AllocationStatus, Horizon};

/// Sufficient-decrease constant of the Armijo test.
const ARMIJO: f64 = 1e-4;
/// Largest number of step halvings per iteration.
const MAX_HALVINGS: u32 = 30;

fn project(u: &mut [f64], (lo, hi): (f64, f64)) {
    for v in u.iter_mut() {
        *v = v.clamp(lo, hi);
    }
}

/// Runs Table 1 from the warm start `nominal`; writes the plan into `plan`.
pub(crate) fn solve(
    horizon: &mut Horizon,
    input: &AllocationInput<'_>,
    nominal: &[f64],
    plan: &mut Vec<f64>,
    work: &mut [Vec<f64>; 3],
    max_iterations: u32,
    tolerance: f64,
) -> (AllocationStatus, u32) {
    let [grad, candidate, candidate_grad] = work;
    // (1d)-(1e): the initial guess and its cost.
    plan.copy_from_slice(nominal);
    let bounds = horizon.config.stimulation_bounds;
    project(plan, bounds);
    horizon.predict(plan, input);
    let mut cost = horizon.cost(plan, input);
    if !cost.is_finite() {
        return (AllocationStatus::Fallback, 0);
    }
    horizon.gradient(plan, input, grad);
    // First step: move the largest component by 0.1 (stimulation is in [0, 1]).
    let gmax = grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if gmax == 0.0 {
        return (AllocationStatus::Solved, 0);
    }
    let mut sigma = 0.1 / gmax;
    for j in 1..=max_iterations {
        // (2b)-(2d): search direction -dH/du, projected step, halved until it decreases J.
        let mut halvings = 0;
        let new_cost = loop {
            for ((c, u), g) in candidate.iter_mut().zip(plan.iter()).zip(grad.iter()) {
                *c = u - sigma * g;
            }
            project(candidate, bounds);
            horizon.predict(candidate, input);
            let c = horizon.cost(candidate, input);
            let slope: f64 = candidate
                .iter()
                .zip(plan.iter())
                .zip(grad.iter())
                .map(|((c, u), g)| g * (c - u))
                .sum();
            if c <= cost + ARMIJO * slope || halvings >= MAX_HALVINGS {
                break c;
            }
            sigma *= 0.5;
            halvings += 1;
        };
        if !new_cost.is_finite() {
            return (AllocationStatus::Fallback, j);
        }
        if new_cost > cost {
            // No decrease even with the smallest step: stationary to working precision.
            return (AllocationStatus::Solved, j);
        }
        // The accepted candidate's gradient (the horizon still holds its prediction and cost
        // terms); a rejected candidate's is never computed.
        horizon.gradient(candidate, input, candidate_grad);
        // Barzilai-Borwein step for the next iteration: s.s / s.y.
        let (mut ss, mut sy) = (0.0, 0.0);
        for i in 0..plan.len() {
            let s = candidate[i] - plan[i];
            ss += s * s;
            sy += s * (candidate_grad[i] - grad[i]);
        }
        core::mem::swap(plan, candidate);
        core::mem::swap(grad, candidate_grad);
        let change = cost - new_cost;
        cost = new_cost;
        // (2f-i): quit when the cost no longer changes by more than eps_c.
        if change.abs() <= tolerance {
            return (AllocationStatus::Solved, j);
        }
        sigma = if sy > 0.0 {
            (ss / sy).clamp(1e-8, 1e8)
        } else {
            sigma * 2.0
        };
    }
    // (2f-ii): N_t reached; the plan is feasible and no worse than the warm start.
    (AllocationStatus::AlmostSolved, max_iterations)
}
