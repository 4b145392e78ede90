//! Truncated Taylor jets: exact time derivatives by forward-mode automatic differentiation.
//!
//! The cascaded controllers of paper 001 feed the motor loop with `q_m^des` and its first two
//! time derivatives (eq. (26), (43)), which the paper does not say how to obtain. Writing the
//! model and the link-level laws once, generic over [`Real`], and evaluating them on jets gives
//! those derivatives analytically (chain and Leibniz rules, no finite differences of measured
//! signals), from the measured state, the model's predicted link acceleration and jerk, and the
//! reference's analytic derivatives.
//!
//! A `Jet<L>` holds a value and its first `L - 1` time derivatives, `[f, f', f'', ...]`; it is
//! `Copy`, lives on the stack and never allocates.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// The scalar operations the generic model and laws need; implemented for `f64` and [`Jet`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
{
    /// A constant (all derivatives zero).
    fn constant(v: f64) -> Self;
    /// The value (zeroth derivative).
    fn value(self) -> f64;
    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline]
    fn constant(v: f64) -> Self {
        v
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
}

/// A value with its first `L - 1` time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet<const L: usize> {
    /// `[f, f', f'', ...]`.
    pub d: [f64; L],
}

/// Binomial coefficient for the small orders used here (exact in `f64`).
#[inline]
fn binomial(n: usize, k: usize) -> f64 {
    let mut c = 1.0;
    for i in 0..k {
        c = c * (n - i) as f64 / (i + 1) as f64;
    }
    c
}

impl<const L: usize> Jet<L> {
    /// A jet from its derivatives.
    #[inline]
    pub const fn new(d: [f64; L]) -> Self {
        Self { d }
    }

    /// The `k`-th derivative (0 for `k >= L`).
    #[inline]
    pub fn derivative(&self, k: usize) -> f64 {
        if k < L {
            self.d[k]
        } else {
            0.0
        }
    }

    /// Square root, with the denominators of the derivative recurrence floored at
    /// `sqrt(floor)`: `d/dt sqrt(f) = f' / (2 sqrt(f))` is unbounded as `f -> 0`, and the
    /// super-twisting terms `|s|^(1/2)` reach 0 exactly when tracking is good.
    pub fn sqrt_floored(self, floor: f64) -> Self {
        let mut h = [0.0; L];
        if L == 0 {
            return Self { d: h };
        }
        h[0] = self.d[0].max(0.0).sqrt();
        let denom = 2.0 * self.d[0].max(floor).max(0.0).sqrt();
        for n in 1..L {
            // f = h^2  =>  f^(n) = sum_k C(n,k) h^(k) h^(n-k); solve for h^(n).
            let mut acc = self.d[n];
            for k in 1..n {
                acc -= binomial(n, k) * h[k] * h[n - k];
            }
            h[n] = if denom > 0.0 { acc / denom } else { 0.0 };
        }
        Self { d: h }
    }

    /// `|f|`, differentiated with the sign of the value (derivatives of `sign(f) f`).
    pub fn abs(self) -> Self {
        if self.d.first().copied().unwrap_or(0.0) < 0.0 {
            -self
        } else {
            self
        }
    }
}

impl<const L: usize> Real for Jet<L> {
    #[inline]
    fn constant(v: f64) -> Self {
        let mut d = [0.0; L];
        if L > 0 {
            d[0] = v;
        }
        Self { d }
    }
    #[inline]
    fn value(self) -> f64 {
        self.d.first().copied().unwrap_or(0.0)
    }
    /// `s' = c u'`, `c' = -s u'`, expanded by Leibniz' rule to every order. Always inlined:
    /// the caller's other `sin`/`cos` of the same value are then computed once.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let mut s = [0.0; L];
        let mut c = [0.0; L];
        if L == 0 {
            return (Self { d: s }, Self { d: c });
        }
        (s[0], c[0]) = self.d[0].sin_cos();
        for n in 1..L {
            let (mut sn, mut cn) = (0.0, 0.0);
            for k in 0..n {
                let b = binomial(n - 1, k);
                sn += b * c[k] * self.d[n - k];
                cn -= b * s[k] * self.d[n - k];
            }
            s[n] = sn;
            c[n] = cn;
        }
        (Self { d: s }, Self { d: c })
    }
}

impl<const L: usize> Add for Jet<L> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            d: core::array::from_fn(|i| self.d[i] + o.d[i]),
        }
    }
}

impl<const L: usize> Sub for Jet<L> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self {
            d: core::array::from_fn(|i| self.d[i] - o.d[i]),
        }
    }
}

impl<const L: usize> Neg for Jet<L> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self {
            d: core::array::from_fn(|i| -self.d[i]),
        }
    }
}

impl<const L: usize> Mul for Jet<L> {
    type Output = Self;
    /// Leibniz: `(fg)^(n) = sum_k C(n,k) f^(k) g^(n-k)`.
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self {
            d: core::array::from_fn(|n| {
                (0..=n)
                    .map(|k| binomial(n, k) * self.d[k] * o.d[n - k])
                    .sum()
            }),
        }
    }
}

impl<const L: usize> Div for Jet<L> {
    type Output = Self;
    /// `h = f / g`: from `f = g h`, `h^(n) = (f^(n) - sum_{k>=1} C(n,k) g^(k) h^(n-k)) / g`.
    fn div(self, o: Self) -> Self {
        let mut h = [0.0; L];
        for n in 0..L {
            let mut acc = self.d[n];
            for k in 1..=n {
                acc -= binomial(n, k) * o.d[k] * h[n - k];
            }
            h[n] = acc / o.d[0];
        }
        Self { d: h }
    }
}

impl<const L: usize> Mul<f64> for Jet<L> {
    type Output = Self;
    #[inline]
    fn mul(self, k: f64) -> Self {
        Self {
            d: core::array::from_fn(|i| self.d[i] * k),
        }
    }
}

impl<const L: usize> Add<f64> for Jet<L> {
    type Output = Self;
    #[inline]
    fn add(self, k: f64) -> Self {
        let mut d = self.d;
        if L > 0 {
            d[0] += k;
        }
        Self { d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Jets of t -> f(t) at t = 0.7 against the closed-form derivatives.
    #[test]
    fn chain_product_quotient_and_trig_rules() {
        let t = 0.7;
        let x = Jet::<4>::new([t, 1.0, 0.0, 0.0]);
        // f = sin(t^2) / (1 + t)
        let (s, _) = (x * x).sin_cos();
        let f = s / (x + 1.0);
        let h = 1e-3;
        let g = |t: f64| (t * t).sin() / (1.0 + t);
        // finite-difference references of orders 1..3
        let d1 = (g(t + h) - g(t - h)) / (2.0 * h);
        let d2 = (g(t + h) - 2.0 * g(t) + g(t - h)) / (h * h);
        let d3 =
            (g(t + 2.0 * h) - 2.0 * g(t + h) + 2.0 * g(t - h) - g(t - 2.0 * h)) / (2.0 * h * h * h);
        assert!((f.d[0] - g(t)).abs() < 1e-15);
        assert!((f.d[1] - d1).abs() < 1e-6);
        assert!((f.d[2] - d2).abs() < 1e-5);
        assert!((f.d[3] - d3).abs() < 1e-4);
    }

    #[test]
    fn sqrt_matches_closed_form_and_floors() {
        let x = Jet::<3>::new([4.0, 2.0, 1.0]);
        let r = x.sqrt_floored(0.0);
        // h = sqrt(f): h' = f'/(2h) = 0.5, h'' = (f'' - 2 h'^2) / (2h) = (1 - 0.5)/4
        assert_eq!(r.d, [2.0, 0.5, 0.125]);
        let z = Jet::<2>::new([0.0, 1.0]).sqrt_floored(1e-6);
        assert!(z.d[1].is_finite() && z.d[1] == 500.0);
    }
}
