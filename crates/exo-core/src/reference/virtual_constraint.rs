//! Virtual constraints (paper 000's eq. (5)-(8)): joint angles as Bezier polynomials of a
//! monotone phase `rho(theta) = zeta . theta`, and a time schedule of the phase. The
//! sit-to-stand manifold and trial schedule are paper 000's presets
//! (`crate::papers::p000::preset`).
//!
//! Eq. (6) constrains `N - 1` joints to the phase; the paper's controller is fully actuated
//! and tracks one output per joint (issue 6: `ybar_1 = y_i` for every `i`), so the phase
//! itself must follow something: here a rest-to-rest minimum-jerk schedule `rho_d(t)`
//! ([`PhaseSchedule`]). The outputs are therefore (docs/assumptions.md, E4)
//!
//! - `y_p = rho(theta) - rho_d(t)` for the phase joint `p` (a joint with `zeta_p != 0`),
//! - `y_j = h_0(theta)_j - b_j(w(theta))` for every other joint `j`, eq. (5),
//!
//! so that the manifold `y = 0` is time-invariant in shape (eq. (5)-(8)) and only its
//! traversal is timed. The output Jacobian has determinant `zeta_p`: never singular.

use nalgebra::{SMatrix, SVector};

use super::{LogRow, ReferenceSignal};
use crate::error::{ensure_finite, ExoError, Result};

/// A Bezier polynomial of degree `K - 1` on `w in [0, 1]`, eq. (7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bezier<const K: usize> {
    /// The coefficients `varrho_0 .. varrho_M` (the control points).
    pub coefficients: [f64; K],
}

impl<const K: usize> Bezier<K> {
    /// `(b(w), b'(w), b''(w))` by de Casteljau on the polynomial and its derivative control
    /// points. Outside `[0, 1]` the polynomial is extended (not clamped) so that the outputs
    /// stay smooth when the phase overshoots.
    pub fn evaluate(&self, w: f64) -> (f64, f64, f64) {
        let m = K.saturating_sub(1);
        if m == 0 {
            return (self.coefficients.first().copied().unwrap_or(0.0), 0.0, 0.0);
        }
        let mut p = self.coefficients;
        let casteljau = |p: &mut [f64; K], len: usize| -> f64 {
            for r in 1..len {
                for i in 0..(len - r) {
                    p[i] = (1.0 - w) * p[i] + w * p[i + 1];
                }
            }
            p[0]
        };
        let value = casteljau(&mut p, K);
        // First-derivative control points M (c_{i+1} - c_i).
        let mut d1 = [0.0; K];
        for (i, d) in d1.iter_mut().enumerate().take(m) {
            *d = m as f64 * (self.coefficients[i + 1] - self.coefficients[i]);
        }
        let mut d2 = [0.0; K];
        for (i, d) in d2.iter_mut().enumerate().take(m.saturating_sub(1)) {
            *d = (m - 1) as f64 * (d1[i + 1] - d1[i]);
        }
        let first = casteljau(&mut d1, m);
        let second = if m >= 2 {
            casteljau(&mut d2, m - 1)
        } else {
            0.0
        };
        (value, first, second)
    }
}

/// The virtual constraints of eq. (5)-(8) over `N` joints with Bezier polynomials of `K`
/// coefficients (degree `M = K - 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualConstraints<const N: usize, const K: usize> {
    /// Phase weights `zeta` of `rho(theta) = zeta . theta`.
    pub zeta: SVector<f64, N>,
    /// `rho^-` and `rho^+` of eq. (8).
    pub rho_range: (f64, f64),
    /// The joint whose output is the phase itself (`zeta[phase_joint] != 0`).
    pub phase_joint: usize,
    /// Row `j`: the Bezier coefficients of joint `j` (row `phase_joint` is not used).
    pub coefficients: SMatrix<f64, N, K>,
}

/// The outputs of eq. (5) and what a computed-torque law needs of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintOutputs<const N: usize> {
    /// `y`.
    pub y: SVector<f64, N>,
    /// `y'`.
    pub y_dot: SVector<f64, N>,
    /// `dy/dtheta`.
    pub jacobian: SMatrix<f64, N, N>,
    /// The drift `y'' - (dy/dtheta) theta''` (velocity-product and schedule terms).
    pub drift: SVector<f64, N>,
}

/// A phase sample `(rho_d, rho_d', rho_d'')`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseSample {
    /// `rho_d`.
    pub rho: f64,
    /// `rho_d'`.
    pub rho_dot: f64,
    /// `rho_d''`.
    pub rho_ddot: f64,
}

impl<const N: usize, const K: usize> VirtualConstraints<N, K> {
    /// The phase sample `(rho_d, rho_d', rho_d'')` of a desired motion on the manifold
    /// (`rho_d = zeta . theta_d`).
    #[inline]
    pub fn phase_of(&self, r: &ManifoldSample<N>) -> PhaseSample {
        PhaseSample {
            rho: self.zeta.dot(&r.q),
            rho_dot: self.zeta.dot(&r.qd),
            rho_ddot: self.zeta.dot(&r.qdd),
        }
    }

    /// Validated constraints.
    pub fn new(
        zeta: SVector<f64, N>,
        rho_range: (f64, f64),
        phase_joint: usize,
        coefficients: SMatrix<f64, N, K>,
    ) -> Result<Self> {
        ensure_finite("zeta", zeta.as_slice())?;
        ensure_finite("rho_range", &[rho_range.0, rho_range.1])?;
        ensure_finite("coefficients", coefficients.as_slice())?;
        if K < 2 {
            return Err(ExoError::invalid(
                "coefficients",
                "need at least 2 (degree 1)",
            ));
        }
        if phase_joint >= N || zeta[phase_joint] == 0.0 {
            return Err(ExoError::invalid(
                "phase_joint",
                "must index a joint with a non-zero zeta",
            ));
        }
        if rho_range.1 <= rho_range.0 {
            return Err(ExoError::invalid("rho_range", "rho^+ must exceed rho^-"));
        }
        Ok(Self {
            zeta,
            rho_range,
            phase_joint,
            coefficients,
        })
    }

    /// `rho(theta)`.
    #[inline]
    pub fn phase(&self, theta: &SVector<f64, N>) -> f64 {
        self.zeta.dot(theta)
    }

    /// `w(rho)` of eq. (8).
    #[inline]
    pub fn normalised_phase(&self, rho: f64) -> f64 {
        (rho - self.rho_range.0) / (self.rho_range.1 - self.rho_range.0)
    }

    fn bezier(&self, j: usize) -> Bezier<K> {
        Bezier {
            coefficients: core::array::from_fn(|k| self.coefficients[(j, k)]),
        }
    }

    /// Outputs of eq. (5) at `(theta, theta')` against the phase sample `r`.
    pub fn outputs(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        r: &PhaseSample,
    ) -> ConstraintOutputs<N> {
        let span = self.rho_range.1 - self.rho_range.0;
        let rho = self.phase(theta);
        let w = self.normalised_phase(rho);
        let w_dot = self.zeta.dot(theta_dot) / span;
        let mut out = ConstraintOutputs::<N> {
            y: SVector::zeros(),
            y_dot: SVector::zeros(),
            jacobian: SMatrix::zeros(),
            drift: SVector::zeros(),
        };
        for j in 0..N {
            if j == self.phase_joint {
                out.y[j] = rho - r.rho;
                out.y_dot[j] = self.zeta.dot(theta_dot) - r.rho_dot;
                out.jacobian.set_row(j, &self.zeta.transpose());
                out.drift[j] = -r.rho_ddot;
            } else {
                let (b, b1, b2) = self.bezier(j).evaluate(w);
                out.y[j] = theta[j] - b;
                out.y_dot[j] = theta_dot[j] - b1 * w_dot;
                let mut row = -self.zeta.transpose() * (b1 / span);
                row[j] += 1.0;
                out.jacobian.set_row(j, &row);
                out.drift[j] = -b2 * w_dot * w_dot;
            }
        }
        out
    }

    /// The point of the manifold at phase `rho_d` and its first two time derivatives.
    pub fn on_manifold(&self, r: &PhaseSample) -> ManifoldSample<N> {
        let span = self.rho_range.1 - self.rho_range.0;
        let w = self.normalised_phase(r.rho);
        let (w_dot, w_ddot) = (r.rho_dot / span, r.rho_ddot / span);
        let mut s = ManifoldSample::default();
        let p = self.phase_joint;
        let (mut rest, mut rest_dot, mut rest_ddot) = (0.0, 0.0, 0.0);
        for j in 0..N {
            if j == p {
                continue;
            }
            let (b, b1, b2) = self.bezier(j).evaluate(w);
            s.q[j] = b;
            s.qd[j] = b1 * w_dot;
            s.qdd[j] = b2 * w_dot * w_dot + b1 * w_ddot;
            rest += self.zeta[j] * s.q[j];
            rest_dot += self.zeta[j] * s.qd[j];
            rest_ddot += self.zeta[j] * s.qdd[j];
        }
        s.q[p] = (r.rho - rest) / self.zeta[p];
        s.qd[p] = (r.rho_dot - rest_dot) / self.zeta[p];
        s.qdd[p] = (r.rho_ddot - rest_ddot) / self.zeta[p];
        s
    }
}

/// A joint-space sample of the desired motion on the manifold: `(theta_d, theta_d',
/// theta_d'')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManifoldSample<const N: usize> {
    /// Desired angles.
    pub q: SVector<f64, N>,
    /// Desired velocities.
    pub qd: SVector<f64, N>,
    /// Desired accelerations.
    pub qdd: SVector<f64, N>,
}

impl<const N: usize> Default for ManifoldSample<N> {
    fn default() -> Self {
        Self {
            q: SVector::zeros(),
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
    }
}

impl<const N: usize> LogRow for ManifoldSample<N> {
    const WIDTH: usize = 3 * N;
    fn append_row(&self, out: &mut Vec<f64>) {
        for v in [&self.q, &self.qd, &self.qdd] {
            out.extend_from_slice(v.as_slice());
        }
    }
}

/// The largest number of moves a [`PhaseSchedule`] holds.
pub const MAX_MOVES: usize = 32;

/// One rest-to-rest move of the phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseMove {
    /// Start time (s).
    pub start: f64,
    /// Duration (s), positive.
    pub duration: f64,
    /// Phase at the start.
    pub from: f64,
    /// Phase at the end.
    pub to: f64,
}

/// A sequence of rest-to-rest minimum-jerk moves of the phase, holding between them: a
/// sit-to-stand is one move from `rho^-` to `rho^+`, stand-to-sit the reverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSchedule {
    moves: [PhaseMove; MAX_MOVES],
    len: usize,
}

impl PhaseSchedule {
    /// A schedule from moves in time order (non-overlapping, each starting where the previous
    /// ended).
    pub fn new(moves: &[PhaseMove]) -> Result<Self> {
        if moves.is_empty() || moves.len() > MAX_MOVES {
            return Err(ExoError::invalid("moves", "need between 1 and 32 moves"));
        }
        let mut out = [PhaseMove::default(); MAX_MOVES];
        for (i, m) in moves.iter().enumerate() {
            ensure_finite("moves", &[m.start, m.duration, m.from, m.to])?;
            if m.duration <= 0.0 {
                return Err(ExoError::invalid("moves", "durations must be positive"));
            }
            if i > 0 {
                let prev = &moves[i - 1];
                if m.start < prev.start + prev.duration {
                    return Err(ExoError::invalid("moves", "moves must not overlap"));
                }
            }
            out[i] = *m;
        }
        Ok(Self {
            moves: out,
            len: moves.len(),
        })
    }

    /// The moves.
    pub fn moves(&self) -> &[PhaseMove] {
        &self.moves[..self.len]
    }

    /// The end time of the last move.
    pub fn end(&self) -> f64 {
        let last = self.moves[self.len - 1];
        last.start + last.duration
    }

    /// The phase sample at `t`: minimum-jerk `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5` within a
    /// move, held before, between and after.
    pub fn sample(&self, t: f64) -> PhaseSample {
        let moves = self.moves();
        let mut rho = moves[0].from;
        for m in moves {
            if t < m.start {
                break;
            }
            if t >= m.start + m.duration {
                rho = m.to;
                continue;
            }
            let tau = (t - m.start) / m.duration;
            let span = m.to - m.from;
            let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
            let s1 = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
            let s2 = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
            return PhaseSample {
                rho: m.from + span * s,
                rho_dot: span * s1 / m.duration,
                rho_ddot: span * s2 / (m.duration * m.duration),
            };
        }
        PhaseSample {
            rho,
            rho_dot: 0.0,
            rho_ddot: 0.0,
        }
    }
}

/// Virtual constraints traversed on a schedule: the desired joint motion of sit-to-stand and
/// stand-to-sit, sampled as a [`ManifoldSample`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstrainedMotion<const N: usize, const K: usize> {
    /// The manifold.
    pub constraints: VirtualConstraints<N, K>,
    /// Its traversal.
    pub schedule: PhaseSchedule,
}

impl<const N: usize, const K: usize> ReferenceSignal for ConstrainedMotion<N, K> {
    type Sample = ManifoldSample<N>;
    fn sample(&self, t: f64) -> ManifoldSample<N> {
        self.constraints.on_manifold(&self.schedule.sample(t))
    }
}
