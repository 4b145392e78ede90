//! The Gaussian radial basis function network of paper 002, eq. (7)-(8):
//!
//! ```text
//! f(X) = W^T S(X)                                   (7)
//! S_j(X) = exp(-||X - C_j||^2 / sigma_j^2)          (8),  j = 1..D
//! ```
//!
//! `L` inputs, `D` nodes, both fixed at compile time so that evaluating the basis never
//! allocates. The weights are not part of the network: an adaptive law owns them (one weight
//! vector per output, eq. (37)).
//!
//! Node placement: a full grid over `L` inputs (the paper's 16 inputs over `[-3, 3]` each) has
//! `k^16` nodes for `k` levels per input, which is not feasible. [`RbfNetwork::diagonal`]
//! places the `D` centres on the diagonal of the input box, `C_j = c_j (1, ..., 1)` with `c_j`
//! evenly spaced over `[lo, hi]`, the usual reading of "centres evenly spaced in [-3, 3]" in
//! the RBF adaptive-control literature; [`RbfNetwork::new`] accepts any centres and widths.

use nalgebra::{SMatrix, SVector};

use crate::error::{ensure_finite, ensure_positive, ExoError, Result};

/// A Gaussian RBF network with `L` inputs and `D` nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RbfNetwork<const L: usize, const D: usize> {
    /// Centres, one column per node.
    centres: SMatrix<f64, L, D>,
    /// `1 / sigma_j^2` per node.
    inv_width_sq: SVector<f64, D>,
}

impl<const L: usize, const D: usize> RbfNetwork<L, D> {
    /// A network with the given centres (one column per node) and widths `sigma_j > 0`.
    pub fn new(centres: SMatrix<f64, L, D>, widths: SVector<f64, D>) -> Result<Self> {
        ensure_finite("centres", centres.as_slice())?;
        for w in widths.iter() {
            ensure_positive("width", *w)?;
        }
        Ok(Self {
            centres,
            inv_width_sq: widths.map(|w| 1.0 / (w * w)),
        })
    }

    /// `D` centres evenly spaced on the diagonal of `[lo, hi]^L`, all of width `width`
    /// (the paper: `[-3, 3]`, width 10). With `D = 1` the single centre sits at the midpoint.
    pub fn diagonal(lo: f64, hi: f64, width: f64) -> Result<Self> {
        ensure_finite("lo", &[lo])?;
        ensure_finite("hi", &[hi])?;
        if hi < lo {
            return Err(ExoError::invalid("hi", "must not be below lo"));
        }
        let centres = SMatrix::<f64, L, D>::from_fn(|_, j| {
            if D == 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * j as f64 / (D - 1) as f64
            }
        });
        Self::new(centres, SVector::repeat(width))
    }

    /// The centres, one column per node.
    pub fn centres(&self) -> &SMatrix<f64, L, D> {
        &self.centres
    }

    /// The basis vector `S(X)`, eq. (8).
    #[inline]
    pub fn basis(&self, x: &SVector<f64, L>) -> SVector<f64, D> {
        SVector::<f64, D>::from_fn(|j, _| {
            gaussian(
                x.iter(),
                self.centres.column(j).iter(),
                self.inv_width_sq[j],
            )
        })
    }

    /// The network output `W^T S(X)`, eq. (7), for `K` outputs (one column of `w` each).
    #[inline]
    pub fn output<const K: usize>(
        &self,
        w: &SMatrix<f64, D, K>,
        x: &SVector<f64, L>,
    ) -> SVector<f64, K> {
        w.transpose() * self.basis(x)
    }
}

/// `exp(-||x - c||^2 / sigma^2)` with `inv_width_sq = 1 / sigma^2`.
#[inline]
fn gaussian<'a>(
    x: impl Iterator<Item = &'a f64>,
    c: impl Iterator<Item = &'a f64>,
    inv_width_sq: f64,
) -> f64 {
    let d2: f64 = x.zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
    (-d2 * inv_width_sq).exp()
}

/// A Gaussian basis with `L` inputs and a node count chosen at run time (for networks whose
/// size is a user parameter, such as paper 000's `Omega` network); the basis vector is written
/// into a buffer taken at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianBasis<const L: usize> {
    centres: Vec<SVector<f64, L>>,
    inv_width_sq: f64,
    values: Vec<f64>,
}

impl<const L: usize> GaussianBasis<L> {
    /// Nodes at `centres`, all of width `width > 0`.
    pub fn new(centres: Vec<SVector<f64, L>>, width: f64) -> Result<Self> {
        ensure_positive("width", width)?;
        if centres.is_empty() {
            return Err(ExoError::invalid("centres", "need at least one node"));
        }
        for c in &centres {
            ensure_finite("centres", c.as_slice())?;
        }
        let n = centres.len();
        Ok(Self {
            centres,
            inv_width_sq: 1.0 / (width * width),
            values: vec![0.0; n],
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false (a basis has at least one node).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The basis vector at `x`.
    #[inline]
    pub fn evaluate(&mut self, x: &SVector<f64, L>) -> &[f64] {
        for (v, c) in self.values.iter_mut().zip(&self.centres) {
            *v = gaussian(x.iter(), c.iter(), self.inv_width_sq);
        }
        &self.values
    }
}
