//! exoctl's own interior-point method for the allocation QP ([`super::qp`]'s data, the same
//! problem Clarabel solves): a Mehrotra predictor-corrector on
//!
//! `min x'Px/2 + q'x  s.t.  E x = e,  G x + s = h,  s >= 0`
//!
//! (`A = [E; G]`, `b = [e; h]`, the first `equalities` rows of `A` being `E`). The inequalities
//! are eliminated with their diagonal scaling `W = Z / S`, leaving the quasi-definite system
//! `[P + G'WG + dp I, E'; E, -dd I]` of the variables and the equality rows only (`9 H` or
//! `11 H` unknowns, against the `14 H` or `18 H` of Clarabel's KKT system with the inequality
//! rows). Interleaved stage by stage (each equality row just before the variable it defines),
//! the QP's stage structure keeps it within a narrow envelope, and it is factorised as
//! `L D L'` on that envelope (a skyline: no pivoting, every fill-in inside the envelope, every
//! buffer taken at construction). The regularisation `dp = dd = 1e-10` (a pivot of the wrong
//! sign or smaller than `1e-9` is replaced, as Clarabel's dynamic regularisation does) changes
//! the search direction only: residuals are computed exactly from the data, so the point the
//! method converges to is the QP's (measured: one step of iterative refinement changed no
//! answer and no iteration count, so there is none). It stops by Clarabel's rule
//! ([`InteriorPoint::solve`]).
//!
//! The allocation QP is always feasible (the motor limit is soft) and strictly convex in the
//! stimulation and the slack, so no infeasibility detection is needed: a solve that does not
//! reach the tolerance within the iteration limit, or produces a non-finite value, fails
//! (the allocator then falls back to the shifted plan). docs/assumptions.md, Q.

use clarabel::algebra::CscMatrix;

/// Fraction of the step to the boundary taken (measured over the closed-loop rise of the
/// tests: 0.99, Clarabel's default, 840 / 1128 interior-point iterations frozen / SQP; 0.995,
/// 779 / 1022 with the answers as close to Clarabel's; 0.999 ended 3e-4 away at 1e-6).
const STEP_FRACTION: f64 = 0.995;
/// Static regularisation of the primal and the dual block.
const REGULARISATION: f64 = 1e-10;
/// A pivot whose magnitude falls below this, or has the wrong sign, is replaced by it (signed).
const PIVOT_FLOOR: f64 = 1e-9;

/// When a solve stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Every tolerance of Clarabel's rule.
    pub tolerance: f64,
    /// The iteration limit.
    pub max_iterations: u32,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IpmStatus {
    /// Residuals and gap within the tolerance.
    Solved,
    /// Within a hundred times the tolerance at the iteration limit.
    AlmostSolved,
    /// Not converged, or a non-finite value.
    Failed,
}

/// Clarabel's convergence measures of an iterate ([`InteriorPoint::measures`]).
#[derive(Debug, Clone, Copy)]
struct Measures {
    primal: f64,
    dual: f64,
    gap: f64,
    gap_relative: f64,
    complementarity: f64,
}

impl Measures {
    fn finite(&self) -> bool {
        self.primal.is_finite()
            && self.dual.is_finite()
            && self.gap.is_finite()
            && self.complementarity.is_finite()
    }

    /// Clarabel's `is_solved` with every tolerance `tol`.
    fn within(&self, tol: f64) -> bool {
        (self.gap < tol || self.gap_relative < tol) && self.primal < tol && self.dual < tol
    }
}

/// A symmetric matrix on its envelope (skyline): row `i` holds columns `first[i] ..= i`
/// contiguously from `start[i]`; `L D L'` keeps every fill-in inside the envelope, so it is
/// factorised in place into `L` (unit diagonal implied) and `D`.
#[derive(Debug, Clone)]
struct Skyline {
    first: Vec<usize>,
    start: Vec<usize>,
    values: Vec<f64>,
    diagonal: Vec<f64>,
}

impl Skyline {
    /// The envelope of rows whose first stored column is `first[i] <= i`.
    fn new(first: Vec<usize>) -> Self {
        let mut start = Vec::with_capacity(first.len());
        let mut len = 0;
        for (i, &f) in first.iter().enumerate() {
            start.push(len);
            len += i + 1 - f;
        }
        let n = first.len();
        Self {
            first,
            start,
            values: vec![0.0; len],
            diagonal: vec![0.0; n],
        }
    }

    /// Slot of `(i, j)`, `first[i] <= j <= i`.
    #[inline]
    fn slot(&self, i: usize, j: usize) -> usize {
        self.start[i] + j - self.first[i]
    }

    /// The row `i`'s stored entries left of the diagonal (columns `first[i] .. i`).
    #[inline]
    fn row(&self, i: usize) -> &[f64] {
        let s = self.start[i];
        &self.values[s..s + i - self.first[i]]
    }

    /// `L D L'` in place, row by row (up-looking); `positive[i]` tells the pivot's expected
    /// sign. Pivots of the wrong sign or too small are replaced by `PIVOT_FLOOR` with the
    /// expected sign. `work` holds one row (`L_ik d_k`).
    fn factorise(&mut self, positive: &[bool], work: &mut [f64]) {
        for i in 0..self.first.len() {
            let fi = self.first[i];
            let si = self.start[i];
            for j in fi..i {
                let fj = self.first[j];
                let k0 = fi.max(fj);
                let sj = self.start[j];
                let lj = &self.values[sj + k0 - fj..sj + j - fj];
                let dot: f64 = lj
                    .iter()
                    .zip(&work[k0 - fi..j - fi])
                    .map(|(a, b)| a * b)
                    .sum();
                let d = self.diagonal[j];
                let l = (self.values[si + j - fi] - dot) / d;
                self.values[si + j - fi] = l;
                work[j - fi] = l * d;
            }
            let li = &self.values[si..si + i - fi];
            let dot: f64 = li.iter().zip(&work[..i - fi]).map(|(a, b)| a * b).sum();
            let mut d = self.values[si + i - fi] - dot;
            let ok = if positive[i] {
                d > PIVOT_FLOOR
            } else {
                d < -PIVOT_FLOOR
            };
            if !ok {
                d = if positive[i] {
                    PIVOT_FLOOR
                } else {
                    -PIVOT_FLOOR
                };
            }
            self.diagonal[i] = d;
        }
    }

    /// Solves `L D L' x = b` in place.
    fn solve(&self, x: &mut [f64]) {
        let n = self.first.len();
        for i in 0..n {
            let fi = self.first[i];
            let dot: f64 = self.row(i).iter().zip(&x[fi..i]).map(|(l, v)| l * v).sum();
            x[i] -= dot;
        }
        for (v, d) in x.iter_mut().zip(&self.diagonal) {
            *v /= d;
        }
        for i in (0..n).rev() {
            let v = x[i];
            let fi = self.first[i];
            for (xk, l) in x[fi..i].iter_mut().zip(self.row(i)) {
                *xk -= l * v;
            }
        }
    }
}

/// The interior-point solver of one allocation QP's pattern, with every buffer.
#[derive(Debug, Clone)]
pub struct InteriorPoint {
    /// Variables, equality rows, inequality rows.
    n: usize,
    equalities: usize,
    inequalities: usize,
    /// Position in the factorised order of variable `j` (`position[j]`) and of equality row `r`
    /// (`position[n + r]`).
    position: Vec<usize>,
    /// Envelope slots of `P`'s stored entries (CSC order), and of `E`'s.
    p_slot: Vec<usize>,
    /// Per `A` entry (CSC order): its envelope slot if an equality row, `usize::MAX` otherwise.
    e_slot: Vec<usize>,
    /// The inequality rows in CSR form (`G` only): row `r` is `row_start[r]..row_start[r+1]`
    /// of `(column, A entry index)`.
    row_start: Vec<usize>,
    row_entries: Vec<(usize, usize)>,
    /// Envelope slot of each pair `(i <= j)` of each inequality row's entries, in row order.
    pair_slot: Vec<usize>,
    band: Skyline,
    /// `[P, E'; E, 0]` on the envelope, assembled once per solve.
    fixed: Vec<f64>,
    /// The expected sign of each pivot (factorised order): positive for a variable, negative for an
    /// equality row.
    positive: Vec<bool>,
    // Iterates and work vectors.
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    s: Vec<f64>,
    rd: Vec<f64>,
    re: Vec<f64>,
    ri: Vec<f64>,
    w: Vec<f64>,
    rhs: Vec<f64>,
    sol: Vec<f64>,
    dx: Vec<f64>,
    dz: Vec<f64>,
    ds: Vec<f64>,
    ds_aff: Vec<f64>,
    dz_aff: Vec<f64>,
    tmp: Vec<f64>,
    /// Scratch of the factorisation (one envelope row).
    factor_work: Vec<f64>,
    /// Interior-point iterations of the last solve.
    pub iterations: u32,
}

impl InteriorPoint {
    /// The solver for QPs with the patterns of `p` (upper triangle) and `a` (the first
    /// `equalities` rows equalities, the rest inequalities).
    pub fn new(p: &CscMatrix<f64>, a: &CscMatrix<f64>, equalities: usize) -> Self {
        let n = p.n;
        let rows = a.m;
        let inequalities = rows - equalities;
        // Order: each equality row right before the last variable it involves (the variable it
        // defines, in the QP's stage order), so that its pivot follows an eliminated
        // variable's and is well away from zero.
        let mut last = vec![0usize; equalities];
        for c in 0..n {
            for &r in &a.rowval[a.colptr[c]..a.colptr[c + 1]] {
                if r < equalities {
                    last[r] = last[r].max(c);
                }
            }
        }
        let mut keys: Vec<(usize, usize, usize)> = (0..n).map(|j| (j, 1, j)).collect();
        keys.extend((0..equalities).map(|r| (last[r], 0, n + r)));
        keys.sort_unstable();
        let mut position = vec![0usize; n + equalities];
        for (pos, &(_, _, item)) in keys.iter().enumerate() {
            position[item] = pos;
        }
        // CSR of the inequality rows.
        let mut count = vec![0usize; inequalities + 1];
        for &r in &a.rowval {
            if r >= equalities {
                count[r - equalities + 1] += 1;
            }
        }
        for r in 0..inequalities {
            count[r + 1] += count[r];
        }
        let row_start = count.clone();
        let mut fill = count;
        let mut row_entries = vec![(0usize, 0usize); row_start[inequalities]];
        for c in 0..n {
            for idx in a.colptr[c]..a.colptr[c + 1] {
                let r = a.rowval[idx];
                if r >= equalities {
                    let g = r - equalities;
                    row_entries[fill[g]] = (c, idx);
                    fill[g] += 1;
                }
            }
        }
        // The envelope: each row's first column over every entry of the reduced matrix.
        let dim = n + equalities;
        let mut first: Vec<usize> = (0..dim).collect();
        let mut widen = |i: usize, j: usize| {
            let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
            first[hi] = first[hi].min(lo);
        };
        for c in 0..n {
            for &r in &p.rowval[p.colptr[c]..p.colptr[c + 1]] {
                widen(position[r], position[c]);
            }
            for &r in &a.rowval[a.colptr[c]..a.colptr[c + 1]] {
                if r < equalities {
                    widen(position[n + r], position[c]);
                }
            }
        }
        for g in 0..inequalities {
            let entries = &row_entries[row_start[g]..row_start[g + 1]];
            for &(ci, _) in entries {
                for &(cj, _) in entries {
                    widen(position[ci], position[cj]);
                }
            }
        }
        let widest = (0..dim).map(|i| i - first[i]).max().unwrap_or(0);
        let band = Skyline::new(first);
        let lower = |i: usize, j: usize| {
            let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
            band.slot(hi, lo)
        };
        let mut p_slot = Vec::with_capacity(p.nzval.len());
        for c in 0..n {
            for &r in &p.rowval[p.colptr[c]..p.colptr[c + 1]] {
                p_slot.push(lower(position[r], position[c]));
            }
        }
        let mut e_slot = vec![usize::MAX; a.nzval.len()];
        for c in 0..n {
            let range = a.colptr[c]..a.colptr[c + 1];
            for (slot, &r) in e_slot[range.clone()].iter_mut().zip(&a.rowval[range]) {
                if r < equalities {
                    *slot = lower(position[n + r], position[c]);
                }
            }
        }
        let mut pair_slot = Vec::new();
        for g in 0..inequalities {
            let entries = &row_entries[row_start[g]..row_start[g + 1]];
            for (i, &(ci, _)) in entries.iter().enumerate() {
                for &(cj, _) in &entries[..=i] {
                    pair_slot.push(lower(position[ci], position[cj]));
                }
            }
        }
        let mut positive = vec![true; dim];
        for r in 0..equalities {
            positive[position[n + r]] = false;
        }
        Self {
            n,
            equalities,
            inequalities,
            position,
            p_slot,
            e_slot,
            row_start,
            row_entries,
            pair_slot,
            fixed: vec![0.0; band.values.len()],
            band,
            positive,
            x: vec![0.0; n],
            y: vec![0.0; equalities],
            z: vec![0.0; inequalities],
            s: vec![0.0; inequalities],
            rd: vec![0.0; n],
            re: vec![0.0; equalities],
            ri: vec![0.0; inequalities],
            w: vec![0.0; inequalities],
            rhs: vec![0.0; dim],
            sol: vec![0.0; dim],
            dx: vec![0.0; n],
            dz: vec![0.0; inequalities],
            ds: vec![0.0; inequalities],
            ds_aff: vec![0.0; inequalities],
            dz_aff: vec![0.0; inequalities],
            tmp: vec![0.0; inequalities],
            factor_work: vec![0.0; widest + 1],
            iterations: 0,
        }
    }

    /// The reduced matrix's order and the number of entries of its envelope.
    pub fn envelope(&self) -> (usize, usize) {
        (self.band.first.len(), self.band.values.len())
    }

    /// The last primal solution.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Assembles `[P + G'WG, E'; E, 0]` into the envelope, with the static regularisation
    /// `+dp` / `-dd` on the diagonal when `regularise`.
    fn assemble(&mut self, a: &CscMatrix<f64>, regularise: bool) {
        let band = &mut self.band;
        band.values.copy_from_slice(&self.fixed);
        let mut pair = 0;
        for g in 0..self.inequalities {
            let entries = &self.row_entries[self.row_start[g]..self.row_start[g + 1]];
            let w = self.w[g];
            for (i, &(_, ii)) in entries.iter().enumerate() {
                let vi = w * a.nzval[ii];
                for &(_, jj) in &entries[..=i] {
                    band.values[self.pair_slot[pair]] += vi * a.nzval[jj];
                    pair += 1;
                }
            }
        }
        if regularise {
            for (i, &pos) in self.positive.iter().enumerate() {
                let slot = band.slot(i, i);
                band.values[slot] += if pos { REGULARISATION } else { -REGULARISATION };
            }
        }
    }

    /// The part of the reduced matrix that stays over a solve, `[P, E'; E, 0]`, into `fixed`.
    fn assemble_fixed(&mut self, p: &CscMatrix<f64>, a: &CscMatrix<f64>) {
        self.fixed.fill(0.0);
        for (&slot, &v) in self.p_slot.iter().zip(&p.nzval) {
            self.fixed[slot] += v;
        }
        for (&slot, &v) in self.e_slot.iter().zip(&a.nzval) {
            if slot != usize::MAX {
                self.fixed[slot] += v;
            }
        }
    }

    /// Solves the reduced system for `rhs` (factorised order) into `sol`.
    fn solve_reduced(&mut self) {
        self.sol.copy_from_slice(&self.rhs);
        self.band.solve(&mut self.sol);
    }

    /// `G v` into `out` (inequality rows only).
    fn g_times(a: &CscMatrix<f64>, equalities: usize, v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (c, vc) in v.iter().enumerate() {
            for idx in a.colptr[c]..a.colptr[c + 1] {
                let r = a.rowval[idx];
                if r >= equalities {
                    out[r - equalities] += a.nzval[idx] * vc;
                }
            }
        }
    }

    /// The reduced right-hand side for `-rd - G' t` (primal) and `-re` (dual), `t` in `tmp`.
    fn reduced_rhs(&mut self, a: &CscMatrix<f64>) {
        let n = self.n;
        for c in 0..n {
            let mut v = -self.rd[c];
            for idx in a.colptr[c]..a.colptr[c + 1] {
                let r = a.rowval[idx];
                if r >= self.equalities {
                    v -= a.nzval[idx] * self.tmp[r - self.equalities];
                }
            }
            self.rhs[self.position[c]] = v;
        }
        for r in 0..self.equalities {
            self.rhs[self.position[n + r]] = -self.re[r];
        }
    }

    /// The residuals of the current iterate and Clarabel's convergence measures (its rule in
    /// `DefaultInfo::update`, on unscaled data): the relative primal and dual residuals
    /// `|r_p| / max(1, |b|_inf + |x| + |s|)`, `|r_d| / max(1, |q|_inf + |x| + |z|)` (2-norms
    /// otherwise), the absolute and relative gap between the primal and the dual objective.
    fn measures(
        &mut self,
        p: &CscMatrix<f64>,
        q: &[f64],
        a: &CscMatrix<f64>,
        b: &[f64],
    ) -> Measures {
        let (n, neq) = (self.n, self.equalities);
        self.rd.copy_from_slice(q);
        let mut quad = 0.0;
        for c in 0..n {
            for idx in p.colptr[c]..p.colptr[c + 1] {
                let r = p.rowval[idx];
                let v = p.nzval[idx];
                self.rd[r] += v * self.x[c];
                if r != c {
                    self.rd[c] += v * self.x[r];
                    quad += 2.0 * v * self.x[r] * self.x[c];
                } else {
                    quad += v * self.x[r] * self.x[c];
                }
            }
        }
        let dot = |u: &[f64], v: &[f64]| -> f64 { u.iter().zip(v).map(|(a, b)| a * b).sum() };
        let linear = dot(q, &self.x);
        let dual_linear = dot(&b[..neq], &self.y) + dot(&b[neq..], &self.z);
        for (re, be) in self.re.iter_mut().zip(&b[..neq]) {
            *re = -be;
        }
        for (ri, (s, h)) in self.ri.iter_mut().zip(self.s.iter().zip(&b[neq..])) {
            *ri = s - h;
        }
        for c in 0..n {
            let xc = self.x[c];
            let mut dual = 0.0;
            for idx in a.colptr[c]..a.colptr[c + 1] {
                let r = a.rowval[idx];
                let v = a.nzval[idx];
                if r < neq {
                    self.re[r] += v * xc;
                    dual += v * self.y[r];
                } else {
                    self.ri[r - neq] += v * xc;
                    dual += v * self.z[r - neq];
                }
            }
            self.rd[c] += dual;
        }
        let norm = |v: &[f64]| dot(v, v).sqrt();
        let inf = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let (nx, ns, nz) = (norm(&self.x), norm(&self.s), norm(&self.z));
        let primal_cost = 0.5 * quad + linear;
        let dual_cost = -dual_linear - 0.5 * quad;
        let gap = (primal_cost - dual_cost).abs();
        Measures {
            primal: (dot(&self.re, &self.re) + dot(&self.ri, &self.ri)).sqrt()
                / (inf(b) + nx + ns).max(1.0),
            dual: norm(&self.rd) / (inf(q) + nx + nz).max(1.0),
            gap,
            gap_relative: gap / primal_cost.abs().min(dual_cost.abs()).max(1.0),
            complementarity: dot(&self.s, &self.z),
        }
    }

    /// The largest step in `(0, 1]` keeping `v + alpha dv >= 0`.
    fn max_step(v: &[f64], dv: &[f64]) -> f64 {
        let mut alpha = 1.0_f64;
        for (x, d) in v.iter().zip(dv) {
            if *d < 0.0 {
                alpha = alpha.min(-x / d);
            }
        }
        alpha
    }

    /// Minimises the QP. Solved by Clarabel's rule with every tolerance `tolerance`: the
    /// relative primal and dual residuals below it and the absolute or the relative gap
    /// between the primal and the dual objective below it; at the iteration limit, within a
    /// hundred times it is `AlmostSolved`, otherwise `Failed`. `warm`: start from the last
    /// solve's point (the same pattern, nearby data), its slacks and multipliers floored at
    /// this, instead of the cold start.
    pub fn solve(
        &mut self,
        p: &CscMatrix<f64>,
        q: &[f64],
        a: &CscMatrix<f64>,
        b: &[f64],
        stop: Stop,
        warm: Option<f64>,
    ) -> IpmStatus {
        let Stop {
            tolerance,
            max_iterations,
        } = stop;
        let (n, neq, m) = (self.n, self.equalities, self.inequalities);
        self.iterations = 0;
        if let Some(floor) = warm {
            // Warm start from the last solve (the same pattern, nearby data): its primal and
            // dual point, with the slacks and multipliers lifted off the boundary.
            for (s, z) in self.s.iter_mut().zip(self.z.iter_mut()) {
                *s = s.max(floor);
                *z = z.max(floor);
            }
        } else {
            // Start: minimise x'Px/2 + q'x + |Gx - h|^2/2 subject to Ex = e (W = I), then move
            // s = h - Gx and z into the interior.
            self.w.fill(1.0);
            self.assemble_fixed(p, a);
            self.assemble(a, true);
            self.band.factorise(&self.positive, &mut self.factor_work);
            for (c, qc) in q.iter().enumerate() {
                let mut v = -qc;
                for idx in a.colptr[c]..a.colptr[c + 1] {
                    let r = a.rowval[idx];
                    if r >= neq {
                        v += a.nzval[idx] * b[r];
                    }
                }
                self.rhs[self.position[c]] = v;
            }
            for (r, br) in b[..neq].iter().enumerate() {
                self.rhs[self.position[n + r]] = *br;
            }
            self.solve_reduced();
            for c in 0..n {
                self.x[c] = self.sol[self.position[c]];
            }
            for r in 0..neq {
                self.y[r] = self.sol[self.position[n + r]];
            }
            Self::g_times(a, neq, &self.x, &mut self.tmp);
            for g in 0..m {
                self.s[g] = b[neq + g] - self.tmp[g];
                self.z[g] = -self.s[g];
            }
            let shift = |v: &mut [f64]| {
                let lowest = v.iter().fold(f64::INFINITY, |acc, x| acc.min(*x));
                let by = if lowest <= 0.0 { 1.0 - lowest } else { 0.0 };
                for x in v.iter_mut() {
                    *x = (*x + by).max(1e-2);
                }
            };
            shift(&mut self.s);
            shift(&mut self.z);
        }
        while self.iterations < max_iterations {
            let measures = self.measures(p, q, a, b);
            if !measures.finite() {
                return IpmStatus::Failed;
            }
            if measures.within(tolerance) {
                return IpmStatus::Solved;
            }
            self.iterations += 1;
            let mu = measures.complementarity / m as f64;
            for g in 0..m {
                self.w[g] = self.z[g] / self.s[g];
            }
            self.assemble(a, true);
            self.band.factorise(&self.positive, &mut self.factor_work);
            // Predictor: r_c = s z; t = W r_i - z.
            for g in 0..m {
                self.tmp[g] = self.w[g] * self.ri[g] - self.z[g];
            }
            self.direction(a);
            for g in 0..m {
                self.ds_aff[g] = self.ds[g];
                self.dz_aff[g] = self.dz[g];
            }
            let alpha =
                Self::max_step(&self.s, &self.ds_aff).min(Self::max_step(&self.z, &self.dz_aff));
            let mut mu_aff = 0.0;
            for g in 0..m {
                mu_aff +=
                    (self.s[g] + alpha * self.ds_aff[g]) * (self.z[g] + alpha * self.dz_aff[g]);
            }
            mu_aff /= m as f64;
            let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            // Corrector: r_c = s z + ds_aff dz_aff - sigma mu; t = W r_i - r_c / s.
            for g in 0..m {
                let rc = self.s[g] * self.z[g] + self.ds_aff[g] * self.dz_aff[g] - sigma * mu;
                self.tmp[g] = self.w[g] * self.ri[g] - rc / self.s[g];
            }
            self.direction(a);
            let alpha = (STEP_FRACTION
                * Self::max_step(&self.s, &self.ds).min(Self::max_step(&self.z, &self.dz)))
            .min(1.0);
            for c in 0..n {
                self.x[c] += alpha * self.dx[c];
            }
            for r in 0..neq {
                self.y[r] += alpha * self.sol[self.position[n + r]];
            }
            for g in 0..m {
                self.s[g] += alpha * self.ds[g];
                self.z[g] += alpha * self.dz[g];
            }
        }
        let measures = self.measures(p, q, a, b);
        if !measures.finite() {
            IpmStatus::Failed
        } else if measures.within(tolerance) {
            IpmStatus::Solved
        } else if measures.within(100.0 * tolerance) {
            IpmStatus::AlmostSolved
        } else {
            IpmStatus::Failed
        }
    }

    /// The Newton direction for `t` in `tmp` (the eliminated inequality terms): `dx`, the
    /// dual step in `sol`'s equality positions, `dz = W G dx + t`, `ds = -r_i - G dx`.
    fn direction(&mut self, a: &CscMatrix<f64>) {
        let n = self.n;
        self.reduced_rhs(a);
        self.solve_reduced();
        for c in 0..n {
            self.dx[c] = self.sol[self.position[c]];
        }
        let mut gdx = core::mem::take(&mut self.ds);
        Self::g_times(a, self.equalities, &self.dx, &mut gdx);
        for (g, v) in gdx.iter_mut().enumerate() {
            self.dz[g] = self.w[g] * *v + self.tmp[g];
            *v = -self.ri[g] - *v;
        }
        self.ds = gdx;
    }
}
