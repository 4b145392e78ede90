//! A one-hidden-layer network `W^T Theta(V^T X)` (paper 000, eq. (11), (13)): `L` inputs,
//! `H` tanh hidden units (sized at construction), a bias unit prepended to the hidden layer
//! (`Theta: R^H -> R^(H+1)`), one output. Weights are initialised from a seed; the gradient
//! step of eq. (17)-(18) on a squared error is a method. Nothing allocates after construction.

use nalgebra::SVector;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{ExoError, Result};

/// The network, its weights and its work buffers.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp<const L: usize> {
    /// Input-to-hidden weights `V`, hidden unit `j` at `j * L .. (j + 1) * L`.
    v: Vec<f64>,
    /// Hidden-to-output weights `W`; `w[0]` is the bias unit's.
    w: Vec<f64>,
    hidden: Vec<f64>,
}

impl<const L: usize> Mlp<L> {
    /// `hidden` units, `V` drawn from `N(0, scale^2 / L)` with the seed, `W = 0` (the network
    /// starts at zero output).
    pub fn seeded(hidden: usize, seed: u64, scale: f64) -> Result<Self> {
        if hidden == 0 || hidden > 4096 {
            return Err(ExoError::invalid("hidden", "must lie in 1..=4096"));
        }
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(ExoError::invalid(
                "scale",
                "must be finite and non-negative",
            ));
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let std = scale / (L as f64).sqrt();
        let v = (0..hidden * L)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                std * z
            })
            .collect();
        Ok(Self {
            v,
            w: vec![0.0; hidden + 1],
            hidden: vec![0.0; hidden],
        })
    }

    /// Number of hidden units.
    pub fn hidden_units(&self) -> usize {
        self.hidden.len()
    }

    /// The output weights (bias first).
    pub fn output_weights(&self) -> &[f64] {
        &self.w
    }

    /// The output at `x` (the hidden activations are kept for [`Self::descend`]).
    #[inline]
    pub fn forward(&mut self, x: &SVector<f64, L>) -> f64 {
        let mut out = self.w[0];
        for (j, h) in self.hidden.iter_mut().enumerate() {
            let row = &self.v[j * L..(j + 1) * L];
            let z: f64 = row.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
            *h = z.tanh();
            out += self.w[j + 1] * *h;
        }
        out
    }

    /// One gradient step on `E = (output - target)^2 / 2` at `x`, rate `kappa_1` for `W` and
    /// `kappa_2` for `V` (eq. (17)-(18)). Returns the output before the step.
    #[inline]
    pub fn descend(&mut self, x: &SVector<f64, L>, target: f64, kappa_1: f64, kappa_2: f64) -> f64 {
        let out = self.forward(x);
        let err = out - target;
        if !err.is_finite() {
            return out;
        }
        self.w[0] -= kappa_1 * err;
        for (j, h) in self.hidden.iter().enumerate() {
            // dE/dV_j = err * w_j * (1 - h_j^2) * x, with W before its own step.
            let back = err * self.w[j + 1] * (1.0 - h * h);
            self.w[j + 1] -= kappa_1 * err * h;
            for (v, xi) in self.v[j * L..(j + 1) * L].iter_mut().zip(x.iter()) {
                *v -= kappa_2 * back * xi;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    //! The forward pass against the formula written out, and the step of [`Mlp::descend`]
    //! against the gradient of `E = (out - target)^2 / 2` by central differences over every
    //! weight (bias, output and input weights), with different rates for `W` and `V`.
    use super::*;

    const L: usize = 3;

    fn net() -> (Mlp<L>, SVector<f64, L>) {
        let mut n = Mlp::<L>::seeded(4, 11, 1.5).unwrap();
        // Non-zero output weights, so that every input weight has a gradient.
        for (k, w) in n.w.iter_mut().enumerate() {
            *w = 0.3 - 0.25 * k as f64;
        }
        (n, SVector::<f64, L>::new(0.7, -0.4, 1.1))
    }

    fn energy(n: &mut Mlp<L>, x: &SVector<f64, L>, target: f64) -> f64 {
        let e = n.forward(x) - target;
        0.5 * e * e
    }

    #[test]
    fn forward_is_w0_plus_w_tanh_v_x() {
        let (mut n, x) = net();
        let mut want = n.w[0];
        for j in 0..4 {
            let z: f64 = (0..L).map(|i| n.v[j * L + i] * x[i]).sum();
            want += n.w[j + 1] * z.tanh();
        }
        assert!((n.forward(&x) - want).abs() < 1e-15);
        // A fresh network starts at zero output, whatever the input.
        let mut fresh = Mlp::<L>::seeded(4, 11, 1.5).unwrap();
        assert_eq!(fresh.forward(&x), 0.0);
        assert!(fresh.v.iter().any(|v| *v != 0.0));
    }

    #[test]
    fn descend_steps_along_the_negative_gradient() {
        let (n0, x) = net();
        let target = 0.9;
        let h = 1e-6;
        let fd = |get: &dyn Fn(&mut Mlp<L>) -> &mut f64| {
            let (mut p, mut m) = (n0.clone(), n0.clone());
            *get(&mut p) += h;
            *get(&mut m) -= h;
            (energy(&mut p, &x, target) - energy(&mut m, &x, target)) / (2.0 * h)
        };
        let grad_w: Vec<f64> = (0..5).map(|k| fd(&|n| &mut n.w[k])).collect();
        let grad_v: Vec<f64> = (0..4 * L).map(|k| fd(&|n| &mut n.v[k])).collect();
        assert!(grad_v.iter().all(|g| g.abs() > 1e-4), "{grad_v:?}");
        let (k1, k2) = (1e-3, 3e-3);
        let mut n = n0.clone();
        let out = n.descend(&x, target, k1, k2);
        assert_eq!(
            out,
            n0.clone().forward(&x),
            "returns the output before the step"
        );
        for (k, g) in grad_w.iter().enumerate() {
            let want = n0.w[k] - k1 * g;
            assert!((n.w[k] - want).abs() < 1e-9, "w[{k}]: {} vs {want}", n.w[k]);
        }
        for (k, g) in grad_v.iter().enumerate() {
            let want = n0.v[k] - k2 * g;
            assert!((n.v[k] - want).abs() < 1e-9, "v[{k}]: {} vs {want}", n.v[k]);
        }
        // A small step lowers the error; a non-finite target changes nothing.
        let mut after = n.clone();
        assert!(energy(&mut after, &x, target) < energy(&mut n0.clone(), &x, target));
        let mut m = n0.clone();
        m.descend(&x, f64::NAN, k1, k2);
        assert_eq!((m.w, m.v), (n0.w, n0.v));
    }
}
