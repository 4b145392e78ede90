//! Reference trajectories with analytic derivatives.
//!
//! A reference is anything that maps time to a sample ([`ReferenceSignal`]); the joint-space
//! references used by paper 001's controllers produce a [`JointTrajectory`] carrying position
//! and its first four derivatives (computed-torque laws need the acceleration, backstepping the
//! third and fourth derivatives through `q_m^des''`).

pub mod fourier;
pub mod piecewise;
pub mod virtual_constraint;
pub mod winter;

use nalgebra::SVector;

pub use fourier::{AngleConvention, FourierReference, GaitReference};
pub use piecewise::{Extrapolation, JointReference, PiecewisePolynomial, PolynomialPieces};
pub use virtual_constraint::{
    Bezier, ConstrainedMotion, ManifoldSample, PhaseMove, PhaseSample, PhaseSchedule,
    VirtualConstraints,
};

/// A time-indexed reference, sampled by the simulation engine at every control instant.
pub trait ReferenceSignal {
    /// What the reference produces at one instant.
    type Sample: Copy + LogRow;
    /// The sample at time `t`. Must not allocate or panic for finite `t`.
    fn sample(&self, t: f64) -> Self::Sample;
}

/// A value that can be written as one fixed-width row of a log.
pub trait LogRow {
    /// Number of `f64` columns.
    const WIDTH: usize;
    /// Appends the row's `WIDTH` values to `out`. The engine reserves the capacity first, so
    /// this never reallocates inside a run.
    fn append_row(&self, out: &mut Vec<f64>);
}

/// A joint-space reference sample: position and its first four time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTrajectory<const N: usize> {
    /// Desired position `q^des`.
    pub q: SVector<f64, N>,
    /// First derivative.
    pub qd: SVector<f64, N>,
    /// Second derivative.
    pub qdd: SVector<f64, N>,
    /// Third derivative (jerk).
    pub qddd: SVector<f64, N>,
    /// Fourth derivative (snap).
    pub qdddd: SVector<f64, N>,
}

impl<const N: usize> JointTrajectory<N> {
    /// A constant set point (all derivatives zero).
    #[inline]
    pub fn hold(q: SVector<f64, N>) -> Self {
        let z = SVector::<f64, N>::zeros();
        Self {
            q,
            qd: z,
            qdd: z,
            qddd: z,
            qdddd: z,
        }
    }
}

/// A scalar: one column.
impl LogRow for f64 {
    const WIDTH: usize = 1;
    fn append_row(&self, out: &mut Vec<f64>) {
        out.push(*self);
    }
}

/// A vector: its `N` entries.
impl<const N: usize> LogRow for SVector<f64, N> {
    const WIDTH: usize = N;
    fn append_row(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.as_slice());
    }
}

impl<const N: usize> LogRow for JointTrajectory<N> {
    const WIDTH: usize = 5 * N;
    fn append_row(&self, out: &mut Vec<f64>) {
        for v in [&self.q, &self.qd, &self.qdd, &self.qddd, &self.qdddd] {
            out.extend_from_slice(v.as_slice());
        }
    }
}
