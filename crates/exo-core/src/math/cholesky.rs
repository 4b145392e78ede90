//! Cholesky factorisation `A = L L^T` of a fixed-size symmetric positive-definite matrix,
//! allocation-free (Golub and Van Loan, Matrix Computations, 4th ed., Algorithm 4.2.1, the
//! column-by-column "gaxpy" form). Half the work of an LU and no pivoting: the solver for
//! the joint-space inertia matrix of [`crate::model::SerialArm`] (Featherstone, Rigid Body
//! Dynamics Algorithms, 2008, sec. 6.2).
//!
//! Like [`super::lu::Lu`] it is generic over any `N` on stable Rust (nalgebra's own needs
//! type-level dimension bounds that const-generic code cannot name).

use nalgebra::{SMatrix, SVector};

/// The lower-triangular factor `L` of `A = L L^T` (entries above the diagonal unused), with
/// the reciprocals of its diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cholesky<const N: usize> {
    l: SMatrix<f64, N, N>,
    inv_diag: [f64; N],
}

impl<const N: usize> Cholesky<N> {
    /// Factorises the symmetric `a` (only its lower triangle is read); `None` unless it is
    /// positive definite to working precision (a pivot not strictly positive, or not finite).
    pub fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = SMatrix::<f64, N, N>::zeros();
        let mut inv_diag = [0.0; N];
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            // A NaN pivot fails `is_finite`.
            if d <= 0.0 || !d.is_finite() {
                return None;
            }
            let ljj = d.sqrt();
            l[(j, j)] = ljj;
            inv_diag[j] = 1.0 / ljj;
            for i in (j + 1)..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s * inv_diag[j];
            }
        }
        Some(Self { l, inv_diag })
    }

    /// Solves `A x = b`: `L y = b` forward, then `L^T x = y` backward.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = *b;
        for i in 0..N {
            let mut s = x[i];
            for k in 0..i {
                s -= self.l[(i, k)] * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for k in (i + 1)..N {
                s -= self.l[(k, i)] * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_spd_system_and_refuses_an_indefinite_one() {
        let b = SMatrix::<f64, 3, 3>::new(2.0, 0.3, -0.5, 0.1, 1.5, 0.2, -0.4, 0.7, 1.0);
        let a = b * b.transpose() + SMatrix::<f64, 3, 3>::identity() * 0.1;
        let x = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let chol = Cholesky::new(&a).unwrap();
        assert!((chol.solve(&(a * x)) - x).abs().max() < 1e-13);
        let l = chol.l.lower_triangle();
        assert!((l * l.transpose() - a).abs().max() < 1e-14);
        // Symmetric but indefinite (eigenvalues 3 and -1), and singular.
        assert!(Cholesky::new(&SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0)).is_none());
        assert!(Cholesky::new(&SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0)).is_none());
        assert!(Cholesky::new(&SMatrix::<f64, 1, 1>::new(f64::NAN)).is_none());
    }
}
