//! Piecewise-polynomial joint references: splines through waypoints and recorded
//! trajectories, one polynomial per interval and per joint, with analytic derivatives.
//!
//! Joint `j` on interval `i` (`b_i <= t < b_{i+1}`) is `q_j(t) = sum_p c_{ip} (t - b_i)^p`,
//! `p = 0..=degree` (the local power basis of scipy's `PPoly`, with the powers ascending
//! here where `PPoly.c` lists them descending). Evaluation finds the interval by binary search
//! and takes `q` and its first four derivatives in one Horner pass (the value and derivatives of
//! a polynomial by repeated synthetic division); a derivative beyond the degree is exactly zero.
//! Outside `[b_0, b_last]` the reference either holds the end value with zero derivatives
//! ([`Extrapolation::Hold`], a set point before and after the motion) or repeats the range
//! ([`Extrapolation::Periodic`], for a cycle such as a gait); see `docs/assumptions.md` R1.
//!
//! [`JointReference`] is either kind of joint reference a run can follow (a Fourier series or
//! a piecewise polynomial), sampled by a `match` so that a run on a Fourier series performs
//! the same floating-point operations as on the series itself.

use nalgebra::SVector;

use super::{FourierReference, JointTrajectory, ReferenceSignal};
use crate::error::{named_enum, ExoError, Result};
use crate::limits::{product, try_with_capacity};

/// The highest polynomial degree a piece may have.
pub const MAX_DEGREE: usize = 7;

/// How to ask for less memory than a reference's limit allows.
const HINT: &str = "pass fewer breakpoints (resample the trajectory) or raise max_bytes";

named_enum! {
    /// What a piecewise reference gives outside its breakpoints.
    pub enum Extrapolation ("Every extrapolation by name.") {
        /// The end value (the first before the range, the last after it), derivatives zero.
        Hold = "hold",
        /// The range repeated with period `b_last - b_0`.
        Periodic = "periodic",
    }
}

/// One joint's piecewise polynomial: breakpoints `b_0 < ... < b_m` and `m (degree + 1)`
/// coefficients, interval-major, powers ascending within an interval.
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialPieces {
    breaks: Vec<f64>,
    degree: usize,
    coefficients: Vec<f64>,
    /// The value at `b_0` and at `b_last` (what [`Extrapolation::Hold`] holds).
    ends: [f64; 2],
}

impl PolynomialPieces {
    /// Checks and copies one joint's pieces: at least two strictly increasing finite
    /// `breaks`, `degree <= MAX_DEGREE`, `(breaks.len() - 1) * (degree + 1)` finite
    /// `coefficients` (interval-major, powers ascending). The sizes are checked against
    /// [`crate::limits::Limit::MaxBytes`] before anything is reserved.
    pub fn new(breaks: &[f64], degree: usize, coefficients: &[f64]) -> Result<Self> {
        if degree > MAX_DEGREE {
            return Err(ExoError::out_of_range(
                "degree",
                "must be at most 7 (the highest degree of a piece)",
            ));
        }
        if breaks.len() < 2 {
            return Err(ExoError::invalid(
                "breakpoints",
                "needs at least 2 breakpoints (one interval)",
            ));
        }
        if !breaks.iter().all(|b| b.is_finite()) {
            return Err(ExoError::NonFinite {
                name: "breakpoints",
            });
        }
        if breaks.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ExoError::invalid(
                "breakpoints",
                "must be strictly increasing",
            ));
        }
        let expected = product(&[breaks.len() - 1, degree + 1]);
        let expected = expected.and_then(|e| usize::try_from(e).ok());
        if expected != Some(coefficients.len()) {
            return Err(ExoError::ShapeMismatch {
                name: "coefficients",
                expected: expected.unwrap_or(usize::MAX),
                got: coefficients.len(),
            });
        }
        if !coefficients.iter().all(|c| c.is_finite()) {
            return Err(ExoError::NonFinite {
                name: "coefficients",
            });
        }
        let mut b = try_with_capacity("breakpoints", breaks.len(), HINT)?;
        b.extend_from_slice(breaks);
        let mut c = try_with_capacity("coefficients", coefficients.len(), HINT)?;
        c.extend_from_slice(coefficients);
        let mut pieces = Self {
            breaks: b,
            degree,
            coefficients: c,
            ends: [0.0; 2],
        };
        let (first, last) = (pieces.breaks[0], pieces.breaks[pieces.breaks.len() - 1]);
        pieces.ends = [pieces.inside(first)[0], pieces.inside(last)[0]];
        if !pieces.ends.iter().all(|v| v.is_finite()) {
            return Err(ExoError::NonFinite {
                name: "coefficients",
            });
        }
        Ok(pieces)
    }

    /// `joints` joints on the same `breaks` with the same `degree`: `coefficients` of shape
    /// `(m, degree + 1, joints)` row-major (interval, power ascending, joint), which is scipy's
    /// `PPoly.c` with its first axis reversed and moved after the interval axis.
    pub fn columns(
        breaks: &[f64],
        degree: usize,
        coefficients: &[f64],
        joints: usize,
    ) -> Result<Vec<Self>> {
        if joints == 0 {
            return Err(ExoError::invalid("joints", "needs at least one joint"));
        }
        if degree > MAX_DEGREE {
            return Err(ExoError::out_of_range(
                "degree",
                "must be at most 7 (the highest degree of a piece)",
            ));
        }
        let expected = product(&[breaks.len().saturating_sub(1), degree + 1, joints]);
        let expected = expected.and_then(|e| usize::try_from(e).ok());
        if expected != Some(coefficients.len()) {
            return Err(ExoError::ShapeMismatch {
                name: "coefficients",
                expected: expected.unwrap_or(usize::MAX),
                got: coefficients.len(),
            });
        }
        let mut column = try_with_capacity("coefficients", coefficients.len() / joints, HINT)?;
        let mut out = try_with_capacity("joints", joints, HINT)?;
        for j in 0..joints {
            column.clear();
            column.extend(coefficients.iter().skip(j).step_by(joints));
            out.push(Self::new(breaks, degree, &column)?);
        }
        Ok(out)
    }

    /// The breakpoints.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breaks
    }

    /// The degree of every piece.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The coefficients, interval-major, powers ascending.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// `(b_0, b_last)`.
    pub fn range(&self) -> (f64, f64) {
        (self.breaks[0], self.breaks[self.breaks.len() - 1])
    }

    /// The value and first four derivatives at `t`, extrapolated as `extrapolation` says.
    #[inline]
    pub fn evaluate(&self, t: f64, extrapolation: Extrapolation) -> [f64; 5] {
        let (a, b) = self.range();
        match extrapolation {
            Extrapolation::Hold if t < a => [self.ends[0], 0.0, 0.0, 0.0, 0.0],
            Extrapolation::Hold if t > b => [self.ends[1], 0.0, 0.0, 0.0, 0.0],
            Extrapolation::Hold => self.inside(t),
            Extrapolation::Periodic if (a..b).contains(&t) => self.inside(t),
            Extrapolation::Periodic => {
                let span = b - a;
                let cycles = (t - a) / span;
                self.inside(a + span * (cycles - crate::math::floor(cycles)))
            }
        }
    }

    /// The polynomial of the interval holding `t` (the first or last one beyond the range),
    /// evaluated with its derivatives: Horner's scheme carried to the Taylor coefficients
    /// `d_k = q^(k)(t) / k!` (exactly zero for `k > degree`), then scaled by `k!`.
    #[inline]
    fn inside(&self, t: f64) -> [f64; 5] {
        let intervals = self.breaks.len() - 1;
        let i = self
            .breaks
            .partition_point(|b| *b <= t)
            .saturating_sub(1)
            .min(intervals - 1);
        let s = t - self.breaks[i];
        let width = self.degree + 1;
        let c = &self.coefficients[i * width..(i + 1) * width];
        let mut d = [0.0; 5];
        for &cp in c.iter().rev() {
            for k in (1..5).rev() {
                d[k] = d[k] * s + d[k - 1];
            }
            d[0] = d[0] * s + cp;
        }
        [d[0], d[1], 2.0 * d[2], 6.0 * d[3], 24.0 * d[4]]
    }
}

/// A joint-space reference of `N` joints, each a [`PolynomialPieces`], with one
/// [`Extrapolation`] rule.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewisePolynomial<const N: usize> {
    /// Exactly `N` entries (checked by [`PiecewisePolynomial::new`]).
    joints: Vec<PolynomialPieces>,
    extrapolation: Extrapolation,
}

impl<const N: usize> PiecewisePolynomial<N> {
    /// The reference of `N` joints from one [`PolynomialPieces`] per joint.
    pub fn new(joints: Vec<PolynomialPieces>, extrapolation: Extrapolation) -> Result<Self> {
        if N == 0 {
            return Err(ExoError::invalid("joints", "needs at least one joint"));
        }
        if joints.len() != N {
            return Err(ExoError::ShapeMismatch {
                name: "joints",
                expected: N,
                got: joints.len(),
            });
        }
        Ok(Self {
            joints,
            extrapolation,
        })
    }

    /// Every joint on the same `breaks` with the same `degree` ([`PolynomialPieces::columns`]
    /// with `N` joints).
    pub fn shared(
        breaks: &[f64],
        degree: usize,
        coefficients: &[f64],
        extrapolation: Extrapolation,
    ) -> Result<Self> {
        let joints = PolynomialPieces::columns(breaks, degree, coefficients, N)?;
        Self::new(joints, extrapolation)
    }

    /// The joints' pieces.
    pub fn joints(&self) -> &[PolynomialPieces] {
        &self.joints
    }

    /// The extrapolation rule.
    pub fn extrapolation(&self) -> Extrapolation {
        self.extrapolation
    }

    /// The highest degree over the joints.
    pub fn degree(&self) -> usize {
        max_degree(&self.joints)
    }

    /// The earliest first and the latest last breakpoint over the joints.
    pub fn range(&self) -> (f64, f64) {
        span(&self.joints)
    }

    /// Position and first four derivatives at `t` (no allocation).
    pub fn evaluate(&self, t: f64) -> JointTrajectory<N> {
        let mut out = JointTrajectory::hold(SVector::<f64, N>::zeros());
        for (j, p) in self.joints.iter().enumerate().take(N) {
            let [q, qd, qdd, qddd, qdddd] = p.evaluate(t, self.extrapolation);
            out.q[j] = q;
            out.qd[j] = qd;
            out.qdd[j] = qdd;
            out.qddd[j] = qddd;
            out.qdddd[j] = qdddd;
        }
        out
    }
}

impl<const N: usize> ReferenceSignal for PiecewisePolynomial<N> {
    type Sample = JointTrajectory<N>;
    #[inline]
    fn sample(&self, t: f64) -> JointTrajectory<N> {
        self.evaluate(t)
    }
}

/// The highest degree of `joints` (0 for none).
pub fn max_degree(joints: &[PolynomialPieces]) -> usize {
    joints.iter().map(|p| p.degree).max().unwrap_or(0)
}

/// The earliest first and the latest last breakpoint of `joints`.
pub fn span(joints: &[PolynomialPieces]) -> (f64, f64) {
    joints
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            let (pa, pb) = p.range();
            (a.min(pa), b.max(pb))
        })
}

/// A joint reference a run can follow: a Fourier series or a piecewise polynomial.
#[derive(Debug, Clone, PartialEq)]
pub enum JointReference<const N: usize> {
    /// A periodic Fourier series.
    Fourier(FourierReference<N>),
    /// A spline or recorded trajectory.
    Piecewise(PiecewisePolynomial<N>),
}

impl<const N: usize> From<FourierReference<N>> for JointReference<N> {
    fn from(r: FourierReference<N>) -> Self {
        Self::Fourier(r)
    }
}

impl<const N: usize> From<PiecewisePolynomial<N>> for JointReference<N> {
    fn from(r: PiecewisePolynomial<N>) -> Self {
        Self::Piecewise(r)
    }
}

impl<const N: usize> ReferenceSignal for JointReference<N> {
    type Sample = JointTrajectory<N>;
    /// Always inlined, as [`FourierReference::evaluate`] is: the derivatives a caller does not
    /// read are not computed.
    #[inline(always)]
    fn sample(&self, t: f64) -> JointTrajectory<N> {
        match self {
            Self::Fourier(r) => r.evaluate(t),
            Self::Piecewise(r) => r.evaluate(t),
        }
    }
}
