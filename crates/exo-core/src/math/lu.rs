//! LU factorisation with partial pivoting for fixed-size matrices, allocation-free.
//!
//! nalgebra's own LU needs type-level dimension bounds that const-generic code over an
//! arbitrary `N` cannot name on stable Rust; this small one is generic over any `N`.

use nalgebra::{SMatrix, SVector};

/// `P A = L U`, stored compactly (unit-diagonal `L` below, `U` on and above the diagonal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a`; `None` if a pivot is zero or not finite (singular to working precision).
    pub fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut lu = *a;
        let mut perm: [usize; N] = core::array::from_fn(|i| i);
        for k in 0..N {
            let (mut p, mut best) = (k, lu[(k, k)].abs());
            for i in (k + 1)..N {
                let v = lu[(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best.is_nan() || best <= 0.0 || best.is_infinite() {
                return None;
            }
            if p != k {
                lu.swap_rows(p, k);
                perm.swap(p, k);
            }
            let pivot = lu[(k, k)];
            for i in (k + 1)..N {
                let factor = lu[(i, k)] / pivot;
                lu[(i, k)] = factor;
                for j in (k + 1)..N {
                    lu[(i, j)] -= factor * lu[(k, j)];
                }
            }
        }
        Some(Self { lu, perm })
    }

    /// Solves `A x = b`.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = SVector::<f64, N>::from_fn(|i, _| b[self.perm[i]]);
        for i in 0..N {
            for j in 0..i {
                x[i] -= self.lu[(i, j)] * x[j];
            }
        }
        for i in (0..N).rev() {
            for j in (i + 1)..N {
                x[i] -= self.lu[(i, j)] * x[j];
            }
            x[i] /= self.lu[(i, i)];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_needing_pivoting() {
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0);
        let x = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let lu = Lu::new(&a).unwrap();
        assert!((lu.solve(&(a * x)) - x).abs().max() < 1e-14);
        assert!(Lu::new(&SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0)).is_none());
    }
}
