//! A simulated human operator at the handle of an arm (after paper 002, section II.B).
//!
//! The human holds the handle at the arm's task point and pulls it towards the point they
//! intend to be at, with the stiffness model (6) written at the hand (F1):
//!
//! ```text
//! F_h = K_h(t) (x_d(t) - x) + F_tremor(t),   tau_h = J^T F_h                        (6)
//! x_d(t) = x0 + [a_x sin(w t), a_y sin(2 w t)]   (the figure eight of IV.B, w = 2 pi / T)
//! K_h(t) = k_h0 (1 + k_gain c(t)),   c(t) = c_lo + (c_hi - c_lo) sin^2(w t)
//! F_tremor,i(t) = sum_k A_k,i sin(2 pi f_k,i t + phi_k,i),  f_k,i in [8, 12] Hz (seeded)
//! ```
//!
//! `c(t)` is the co-contraction (0 relaxed, 1 maximal), largest in the two tight turns of the
//! figure eight (`|sin w t| = 1`); it drives both the arm stiffness and the synthetic sEMG
//! ([`super::semg`]). The intention `x_d` is known to the human only: the robot sees `F_h`
//! (a force sensor at the handle) and the sEMG. Everything is a pure function of time and the
//! hand position, so the human can sit inside the integrator ([`HumanArm`]).

use nalgebra::{SVector, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, ExoError, Result};
use crate::model::serial_arm::arm_plant;
use crate::model::SerialArm;

/// Sinusoids per axis in the tremor.
pub const TREMOR_COMPONENTS: usize = 3;

/// Parameters of one simulated subject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanParams {
    /// Centre of the figure eight (and start of the task), task plane, m.
    pub centre: Vector2<f64>,
    /// Amplitudes `(a_x, a_y)` of the figure eight, m (the paper: 0.08, 0.08, i.e.
    /// `8 sin` and `16 sin cos` cm).
    pub amplitude: Vector2<f64>,
    /// Period `T` of the figure eight, s.
    pub period: f64,
    /// Relaxed hand stiffness `k_h0`, N/m.
    pub k_h0: f64,
    /// Stiffness gain of co-contraction, `K_h = k_h0 (1 + k_gain c)`.
    pub k_gain: f64,
    /// Co-contraction on the straight parts.
    pub c_lo: f64,
    /// Co-contraction in the turns.
    pub c_hi: f64,
    /// RMS tremor force per axis, N.
    pub tremor_rms: f64,
    /// Seed of the tremor's frequencies and phases (and of the sEMG noise).
    pub seed: u64,
}

impl HumanParams {
    /// Sets the scalar parameter called `name` (`period`, `k_h0`, `k_gain`, `c_lo`, `c_hi`,
    /// `tremor_rms`; `centre`, `amplitude` and `seed` are set as fields).
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let slot = match name {
            "period" => &mut self.period,
            "k_h0" => &mut self.k_h0,
            "k_gain" => &mut self.k_gain,
            "c_lo" => &mut self.c_lo,
            "c_hi" => &mut self.c_hi,
            "tremor_rms" => &mut self.tremor_rms,
            _ => {
                return Err(ExoError::invalid(
                    "subject",
                    "unknown key; known: centre, amplitude, period, k_h0, k_gain, c_lo, c_hi, \
                     tremor_rms, seed",
                ))
            }
        };
        *slot = value;
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        ensure_finite("centre", self.centre.as_slice())?;
        ensure_finite("amplitude", self.amplitude.as_slice())?;
        ensure_positive("period", self.period)?;
        ensure_positive("k_h0", self.k_h0)?;
        ensure_non_negative("k_gain", self.k_gain)?;
        ensure_non_negative("c_lo", self.c_lo)?;
        ensure_non_negative("c_hi", self.c_hi)?;
        if self.c_lo > 1.0 || self.c_hi > 1.0 {
            return Err(ExoError::invalid(
                "c_hi",
                "co-contraction must lie in [0, 1]",
            ));
        }
        ensure_non_negative("tremor_rms", self.tremor_rms)
    }
}

/// The human: intention, stiffness, tremor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Human {
    params: HumanParams,
    omega: f64,
    /// Tremor `(amplitude, angular frequency, phase)` per component and axis.
    tremor: [[(f64, f64, f64); TREMOR_COMPONENTS]; 2],
}

impl Human {
    /// Builds the subject; the tremor's frequencies (uniform in [8, 12] Hz), phases (uniform)
    /// and relative amplitudes (uniform in [0.5, 1], scaled to `tremor_rms`) come from `seed`.
    pub fn new(params: HumanParams) -> Result<Self> {
        params.validate()?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
        let mut tremor = [[(0.0, 0.0, 0.0); TREMOR_COMPONENTS]; 2];
        for axis in tremor.iter_mut() {
            let mut power = 0.0;
            for c in axis.iter_mut() {
                let f: f64 = rng.random_range(8.0..12.0);
                let phase: f64 = rng.random_range(0.0..core::f64::consts::TAU);
                let a: f64 = rng.random_range(0.5..1.0);
                power += 0.5 * a * a;
                *c = (a, core::f64::consts::TAU * f, phase);
            }
            let scale = params.tremor_rms / power.sqrt();
            for c in axis.iter_mut() {
                c.0 *= scale;
            }
        }
        Ok(Self {
            params,
            omega: core::f64::consts::TAU / params.period,
            tremor,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &HumanParams {
        &self.params
    }

    /// The intention `(x_d, x_d')` at `t` (the figure eight of section IV.B).
    #[inline]
    pub fn intention(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        let p = &self.params;
        let (s, c) = (self.omega * t).sin_cos();
        let (s2, c2) = (2.0 * self.omega * t).sin_cos();
        (
            p.centre + Vector2::new(p.amplitude[0] * s, p.amplitude[1] * s2),
            Vector2::new(
                p.amplitude[0] * self.omega * c,
                p.amplitude[1] * 2.0 * self.omega * c2,
            ),
        )
    }

    /// Co-contraction `c(t)` in [0, 1].
    #[inline]
    pub fn cocontraction(&self, t: f64) -> f64 {
        let s = (self.omega * t).sin();
        self.params.c_lo + (self.params.c_hi - self.params.c_lo) * s * s
    }

    /// Hand stiffness `K_h(t)`, N/m (the same on both axes).
    #[inline]
    pub fn stiffness(&self, t: f64) -> f64 {
        self.params.k_h0 * (1.0 + self.params.k_gain * self.cocontraction(t))
    }

    /// Tremor force at `t`, N.
    #[inline]
    pub fn tremor(&self, t: f64) -> Vector2<f64> {
        Vector2::from_fn(|i, _| {
            self.tremor[i]
                .iter()
                .map(|(a, w, ph)| a * (w * t + ph).sin())
                .sum()
        })
    }

    /// The force on the handle, eq. (6) at the hand: `K_h (x_d - x) + F_tremor`.
    #[inline]
    pub fn force(&self, t: f64, x: &Vector2<f64>) -> Vector2<f64> {
        let (xd, _) = self.intention(t);
        (xd - x) * self.stiffness(t) + self.tremor(t)
    }
}

/// The arm with the human holding its task point: `M q'' + C q' + G = tau + J^T F_h` (1),
/// with `F_h` of [`Human::force`] in the task plane (base x, y; no vertical force).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanArm<const N: usize> {
    /// The true arm.
    pub arm: SerialArm<N>,
    /// The human.
    pub human: Human,
}

impl<const N: usize> HumanArm<N> {
    /// The task point's plane position `(x, y)` and its velocity at joint state `(q, q')`.
    #[inline]
    pub fn hand(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> (Vector2<f64>, Vector2<f64>) {
        let (p, _) = self.arm.forward_kinematics(q);
        let jac = self.arm.jacobian(q);
        let v = SVector::<f64, 2>::from_fn(|r, _| (0..N).map(|j| jac[(r, j)] * qd[j]).sum());
        (Vector2::new(p[0], p[1]), v)
    }

    /// The human force at time `t` and joint position `q`.
    #[inline]
    pub fn force(&self, t: f64, q: &SVector<f64, N>) -> Vector2<f64> {
        let (p, _) = self.arm.forward_kinematics(q);
        self.human.force(t, &Vector2::new(p[0], p[1]))
    }

    /// The joint torque `J^T F_h` of the human force at `(t, q)`.
    #[inline]
    pub fn human_torque(&self, t: f64, q: &SVector<f64, N>) -> SVector<f64, N> {
        let f = self.force(t, q);
        self.arm.human_torque(q, &Vector3::new(f[0], f[1], 0.0))
    }
}

arm_plant!(HumanArm: [(4, 8)], |plant, t, q, qd, u| {
    let tau = u + plant.human_torque(t, &q);
    plant.arm.state_derivative(&q, &qd, &tau)
});
