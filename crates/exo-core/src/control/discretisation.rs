//! Implicit (backward-Euler) discretisation of the super-twisting terms for a law sampled at
//! a fixed period `h` (Acary and Brogliato 2010, Syst. Control Lett. 59(5); Brogliato,
//! Polyakov and Efimov 2020, IEEE TAC 65(8)): the term applied over `[t_k, t_k + h]` is the one
//! that makes the nominal sliding dynamics take one backward-Euler step, solved in closed form
//! (set-valued `sign` included). The explicit law evaluates the terms at `s_k` and, once
//! `|s| < (h k1)^2`, overshoots zero at every sample: numerical chattering of an amplitude set
//! by the period, not by the plant. The implicit terms settle `s` at 0 without it.

use crate::error::{ensure_positive, ExoError, Result};

/// How a law sampled every `h` evaluates its super-twisting terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discretisation {
    /// The continuous-time terms evaluated at the sample (the paper's law).
    Explicit,
    /// Backward Euler at the sample period `period` (s); use it only for a run sampled at
    /// that period (in a continuous-time run it is a different, smoothed law).
    Implicit {
        /// The sampling period `h`, s (> 0).
        period: f64,
    },
}

impl Discretisation {
    /// Sampling period of an implicit discretisation chosen by name without one, s.
    pub const DEFAULT_PERIOD: f64 = 1e-3;

    /// The discretisation a caller names: `kind` `"explicit"` or `"implicit"`, and the
    /// implicit form's `period` (default [`Discretisation::DEFAULT_PERIOD`]).
    pub fn from_name(kind: &str, period: Option<f64>) -> Result<Self> {
        match kind {
            "explicit" if period.is_some() => Err(ExoError::invalid(
                "period",
                "applies to discretisation='implicit'",
            )),
            "explicit" => Ok(Self::Explicit),
            "implicit" => Self::implicit(period.unwrap_or(Self::DEFAULT_PERIOD)),
            _ => Err(ExoError::invalid(
                "discretisation",
                "unknown discretisation; expected 'explicit' or 'implicit'",
            )),
        }
    }

    /// A checked implicit discretisation.
    pub fn implicit(period: f64) -> Result<Self> {
        ensure_positive("period", period)?;
        Ok(Self::Implicit { period })
    }

    /// Checks the period.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Self::Explicit => Ok(()),
            Self::Implicit { period } => ensure_positive("period", period),
        }
    }

    /// `"explicit"` or `"implicit"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Explicit => "explicit",
            Self::Implicit { .. } => "implicit",
        }
    }
}

/// The standard super-twisting algorithm `s' = -k1 |s|^(1/2) sign(s) + z`, `z' = -k2 sign(s)`
/// (CT-ST-SMC, eq. (31)-(32)), one backward-Euler step from `(s, z)`:
/// `s+ = s + h (-k1 |s+|^(1/2) sign(s+) + z+)`, `z+ = z - h k2 Sgn(s+)` (`Sgn` set-valued).
/// With `w = s + h z`: if `|w| <= h^2 k2`, `s+ = 0` and `z+ = -s / h`; otherwise
/// `sign(s+) = sign(w)` and `r = |s+|^(1/2)` solves `r^2 + h k1 r + h^2 k2 - |w| = 0`.
/// Returns `(|s+|^(1/2) sign(s+), z+)`.
#[inline]
pub fn implicit_super_twisting(s: f64, z: f64, k1: f64, k2: f64, h: f64) -> (f64, f64) {
    let w = s + h * z;
    if w.abs() <= h * h * k2 {
        return (0.0, -s / h);
    }
    let sigma = w.signum();
    let b = h * k1;
    let r = 0.5 * (-b + (b * b + 4.0 * (w.abs() - h * h * k2)).sqrt());
    (sigma * r, z - h * k2 * sigma)
}

/// BS-ST-SMC's motor-loop form (eq. (43)-(44)) `s' = -k1 phi(s) - k2 I`, `I' = phi(s)`,
/// `phi(s) = |s|^(1/2) sign(s)`, one backward-Euler step from `(s, I)`: with `a = h (k1 + h
/// k2)` and `w = s - h k2 I`, `sign(s+) = sign(w)` and `r = |s+|^(1/2)` solves `r^2 + a r =
/// |w|` (single-valued: `phi` is continuous). Returns `phi(s+)`; the integral advances to
/// `I + h phi(s+)`.
#[inline]
pub fn implicit_twisting_integral(s: f64, integral: f64, k1: f64, k2: f64, h: f64) -> f64 {
    let w = s - h * k2 * integral;
    let a = h * (k1 + h * k2);
    let r = 0.5 * (-a + (a * a + 4.0 * w.abs()).sqrt());
    if w == 0.0 {
        0.0
    } else {
        w.signum() * r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn implicit_steps_satisfy_their_equations() {
        let (k1, k2, h) = (3.0, 40.0, 1e-3);
        for &(s, z) in &[(0.2, 1.0), (-0.3, 0.5), (1e-9, 1e-6), (0.0, 0.0)] {
            let (phi, zn) = implicit_super_twisting(s, z, k1, k2, h);
            let sn = phi.abs() * phi;
            let resid = sn - (s + h * (-k1 * phi + zn));
            assert!(resid.abs() < 1e-12, "{s} {z}: {resid}");
            if sn != 0.0 {
                assert!((zn - (z - h * k2 * sn.signum())).abs() < 1e-12);
            } else {
                assert!(((z - zn) / (h * k2)).abs() <= 1.0 + 1e-12);
            }
            let phi2 = implicit_twisting_integral(s, z, k1, k2, h);
            let in_ = z + h * phi2;
            let sn2 = phi2.abs() * phi2;
            assert!((sn2 - (s + h * (-k1 * phi2 - k2 * in_))).abs() < 1e-12);
        }
        assert!(Discretisation::implicit(0.0).is_err());
    }
}

#[cfg(test)]
mod chattering {
    use super::*;

    /// The sampled scalar loop `s' = v + d(t)`, `d = 0.5 sin(3 t)`, with the super-twisting
    /// term `v` computed every `h` (explicit or implicit) and held; exact integration of the
    /// held term (the drift is integrated analytically). Returns `(max |s|, max |v|)` over the
    /// second half of 4 s, and the largest sample-to-sample jump of `v` there.
    fn run(h: f64, implicit: bool) -> (f64, f64, f64) {
        let (k1, k2) = (3.0, 4.0);
        let (mut s, mut z) = (0.5, 0.0);
        let steps = (4.0 / h).round() as usize;
        let (mut s_max, mut v_max, mut jump, mut v_prev) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 0..steps {
            let t = k as f64 * h;
            let v = if implicit {
                let (phi, z_next) = implicit_super_twisting(s, z, k1, k2, h);
                z = z_next;
                -k1 * phi + z
            } else {
                let v = -k1 * s.abs().sqrt().copysign(s) + z;
                z -= h
                    * k2
                    * if s > 0.0 {
                        1.0
                    } else if s < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                v
            };
            // int_t^{t+h} 0.5 sin(3 tau) dtau
            let drift = 0.5 / 3.0 * ((3.0 * t).cos() - (3.0 * (t + h)).cos());
            s += h * v + drift;
            if t > 2.0 {
                s_max = s_max.max(s.abs());
                v_max = v_max.max(v.abs());
                jump = jump.max((v - v_prev).abs());
            }
            v_prev = v;
        }
        (s_max, v_max, jump)
    }

    #[test]
    fn implicit_output_is_bounded_and_its_chattering_shrinks_with_the_period() {
        let coarse = run(1e-2, true);
        let fine = run(2.5e-3, true);
        // Bounded by the perturbation it must cancel (|d| <= 0.5) plus the settling term.
        assert!(coarse.1 < 1.0 && fine.1 < 1.0, "{coarse:?} {fine:?}");
        // The perturbation acts unopposed within a hold, so |s| ~ h max|d| / 2: a quarter of
        // the period gives about a quarter of the amplitude (measured 1.25e-3 vs 5.0e-3).
        assert!(fine.0 < 0.3 * coarse.0, "{fine:?} vs {coarse:?}");
        // The term moves far less from sample to sample than the explicit law's, whose
        // |s|^(1/2) and sign terms switch around s = 0 (the explicit run is more accurate in
        // s here: its integrator learns the perturbation, the implicit z resets to -s/h).
        let explicit = run(1e-2, false);
        assert!(
            coarse.2 < 0.5 * explicit.2,
            "{coarse:?} vs explicit {explicit:?}"
        );
    }
}
