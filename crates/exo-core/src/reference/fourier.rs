//! Periodic references as truncated Fourier series, and the gait reference of paper 001.

use core::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::SVector;

use super::{winter, JointTrajectory, ReferenceSignal};
use crate::error::{ensure_finite, ensure_positive, ExoError, Result};

/// A periodic joint-space reference
/// `q_j(t) = c0_j + sum_k (a_kj cos(k w t) + b_kj sin(k w t))`, `w = 2 pi / period`,
/// with its first four derivatives evaluated analytically.
///
/// Evaluation costs one `sin_cos` per sample: the harmonics follow from the angle-addition
/// recurrences `cos((k+1)x) = cos(kx) cos x - sin(kx) sin x`, `sin((k+1)x) = sin(kx) cos x +
/// cos(kx) sin x`, with the phase reduced to one period first so the recurrence starts from an
/// accurate angle.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierReference<const N: usize> {
    period: f64,
    offset: SVector<f64, N>,
    /// Cosine coefficients, harmonic-major: `cos[k - 1]` for harmonic `k`.
    cos: Vec<SVector<f64, N>>,
    /// Sine coefficients, harmonic-major.
    sin: Vec<SVector<f64, N>>,
}

impl<const N: usize> FourierReference<N> {
    /// Builds a series from its period, constant term and per-harmonic coefficients
    /// (`cos[k - 1]`, `sin[k - 1]` for harmonic `k`; both of the same length).
    pub fn new(
        period: f64,
        offset: SVector<f64, N>,
        cos: Vec<SVector<f64, N>>,
        sin: Vec<SVector<f64, N>>,
    ) -> Result<Self> {
        ensure_positive("period", period)?;
        ensure_finite("offset", offset.as_slice())?;
        if cos.len() != sin.len() {
            return Err(ExoError::ShapeMismatch {
                name: "sin",
                expected: cos.len(),
                got: sin.len(),
            });
        }
        for v in cos.iter() {
            ensure_finite("cos", v.as_slice())?;
        }
        for v in sin.iter() {
            ensure_finite("sin", v.as_slice())?;
        }
        Ok(Self {
            period,
            offset,
            cos,
            sin,
        })
    }

    /// Least-squares fit of `harmonics` harmonics to one period sampled uniformly
    /// (`samples[i]` at phase `i / samples.len()`, last sample one step before the period
    /// closes). On a uniform grid the discrete Fourier sums are the exact least-squares
    /// coefficients as long as `harmonics < samples.len() / 2`.
    pub fn fit_uniform(period: f64, samples: &[SVector<f64, N>], harmonics: usize) -> Result<Self> {
        let n = samples.len();
        if n < 3 {
            return Err(ExoError::invalid("samples", "needs at least 3 samples"));
        }
        if 2 * harmonics >= n {
            return Err(ExoError::invalid(
                "harmonics",
                "must be less than half the number of samples",
            ));
        }
        let nf = n as f64;
        let offset = samples
            .iter()
            .fold(SVector::<f64, N>::zeros(), |acc, s| acc + s)
            / nf;
        let mut cos = Vec::with_capacity(harmonics);
        let mut sin = Vec::with_capacity(harmonics);
        for k in 1..=harmonics {
            let mut a = SVector::<f64, N>::zeros();
            let mut b = SVector::<f64, N>::zeros();
            for (i, s) in samples.iter().enumerate() {
                let (sk, ck) = (TAU * (k * i) as f64 / nf).sin_cos();
                a += s * ck;
                b += s * sk;
            }
            cos.push(a * (2.0 / nf));
            sin.push(b * (2.0 / nf));
        }
        Self::new(period, offset, cos, sin)
    }

    /// The period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The number of harmonics.
    pub fn harmonics(&self) -> usize {
        self.cos.len()
    }

    /// The constant term.
    pub fn offset(&self) -> &SVector<f64, N> {
        &self.offset
    }

    /// Cosine coefficients, `[k - 1]` for harmonic `k`.
    pub fn cos_coefficients(&self) -> &[SVector<f64, N>] {
        &self.cos
    }

    /// Sine coefficients, `[k - 1]` for harmonic `k`.
    pub fn sin_coefficients(&self) -> &[SVector<f64, N>] {
        &self.sin
    }

    /// Position and first four derivatives at `t`. Always inlined: a caller that reads only
    /// some of them (PD+G and eq. (52) read `q`, `q'`; the tracking check `q`) lets the
    /// compiler drop the others' arithmetic, the values it keeps computed by the same
    /// operations (measured: 782 instructions per PD+G step went to this function, not
    /// inlined, docs/assumptions.md V).
    #[inline(always)]
    pub fn evaluate(&self, t: f64) -> JointTrajectory<N> {
        let w = TAU / self.period;
        let cycles = t / self.period;
        let phase = TAU * (cycles - crate::math::floor(cycles));
        let (s1, c1) = phase.sin_cos();
        let (mut sk, mut ck) = (s1, c1);
        let mut out = JointTrajectory::hold(self.offset);
        // The harmonic's number as a float counted up (exact: the same values as `(k + 1) as
        // f64`, without an integer conversion per harmonic).
        let mut harmonic = 0.0;
        for (a, b) in self.cos.iter().zip(self.sin.iter()) {
            harmonic += 1.0;
            let wk = w * harmonic;
            let wk2 = wk * wk;
            let even = a * ck + b * sk; // a cos + b sin
            let odd = b * ck - a * sk; // d/d(phase) of `even`
            out.q += even;
            out.qd += odd * wk;
            out.qdd -= even * wk2;
            out.qddd -= odd * (wk2 * wk);
            out.qdddd += even * (wk2 * wk2);
            let next_c = ck * c1 - sk * s1;
            sk = sk * c1 + ck * s1;
            ck = next_c;
        }
        out
    }
}

impl<const N: usize> ReferenceSignal for FourierReference<N> {
    type Sample = JointTrajectory<N>;
    #[inline(always)]
    fn sample(&self, t: f64) -> JointTrajectory<N> {
        self.evaluate(t)
    }
}

/// How clinical flexion angles are mapped into the model's joint angles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleConvention {
    /// Paper 001's model convention (default): its gravity vector (4) uses `cos(q_e1)`, so
    /// `q_e1` is the thigh angle from the horizontal: `q_e1 = hip_flexion - pi/2` (thigh hanging
    /// at `-pi/2`), and `q_e2 = -knee_flexion` (knee flexion turns the shank the other way
    /// from hip flexion).
    Horizontal,
    /// Clinical angles used unchanged as `q_e` (`q_e1 = hip_flexion`, `q_e2 = knee_flexion`).
    /// Physically this places the thigh near horizontal; it is offered because the paper's
    /// PD+G torques (Table 5) look as if the gait angles entered eq. (4) unmapped.
    Clinical,
}

/// Builder of paper 001's gait reference: Winter's normative gait fitted by a Fourier series,
/// stretched to the treadmill's cycle period and mapped into the model's angle convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitReference {
    /// Gait cycle period, s. Paper preset: 6.2 s (see `docs/assumptions.md`).
    pub period: f64,
    /// Number of harmonics of the fit (preset 6).
    pub harmonics: usize,
    /// Factor on the range of motion about the mean posture (preset 1.0: Winter's amplitudes).
    pub amplitude_scale: f64,
    /// The mapping from clinical angles to model angles.
    pub convention: AngleConvention,
}

impl GaitReference {
    /// The paper preset: 6.2 s cycle, 6 harmonics, Winter's amplitudes, horizontal convention.
    pub const fn paper() -> Self {
        Self {
            period: 6.2,
            harmonics: 6,
            amplitude_scale: 1.0,
            convention: AngleConvention::Horizontal,
        }
    }

    /// Fits and maps the reference.
    pub fn build(&self) -> Result<FourierReference<2>> {
        ensure_positive("period", self.period)?;
        if !self.amplitude_scale.is_finite() {
            return Err(ExoError::NonFinite {
                name: "amplitude_scale",
            });
        }
        if self.harmonics == 0 {
            return Err(ExoError::invalid("harmonics", "must be at least 1"));
        }
        let samples: Vec<SVector<f64, 2>> = winter::HIP_FLEXION_DEG
            .iter()
            .zip(winter::KNEE_FLEXION_DEG.iter())
            .map(|(h, k)| SVector::<f64, 2>::new(h.to_radians(), k.to_radians()))
            .collect();
        let clinical = FourierReference::fit_uniform(self.period, &samples, self.harmonics)?;
        let (sign, shift) = match self.convention {
            AngleConvention::Horizontal => (
                SVector::<f64, 2>::new(1.0, -1.0),
                SVector::<f64, 2>::new(-FRAC_PI_2, 0.0),
            ),
            AngleConvention::Clinical => (SVector::<f64, 2>::new(1.0, 1.0), SVector::zeros()),
        };
        let scale = sign * self.amplitude_scale;
        FourierReference::new(
            self.period,
            clinical.offset.component_mul(&sign) + shift,
            clinical
                .cos
                .iter()
                .map(|c| c.component_mul(&scale))
                .collect(),
            clinical
                .sin
                .iter()
                .map(|s| s.component_mul(&scale))
                .collect(),
        )
    }
}

impl Default for GaitReference {
    fn default() -> Self {
        Self::paper()
    }
}

impl core::str::FromStr for AngleConvention {
    type Err = ExoError;

    /// `"horizontal"` or `"clinical"` (an error naming `convention` otherwise).
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "horizontal" => Ok(Self::Horizontal),
            "clinical" => Ok(Self::Clinical),
            _ => Err(ExoError::invalid(
                "convention",
                "unknown convention; expected 'horizontal' or 'clinical'",
            )),
        }
    }
}
