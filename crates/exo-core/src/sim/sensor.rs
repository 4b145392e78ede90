//! A seeded encoder model, for simulating the hardware rather than the ideal loop.
//!
//! Paper 001 closes its loop on an NI myRIO at 21 Hz from encoders on the links and on the
//! motors; the drive has no tachometer, so it differentiates the encoder counts. A controller
//! tuned against [`IdentitySensor`](super::engine::IdentitySensor) never sees the resulting
//! resolution floor and differentiation noise, so [`EncoderSensor`] adds them back:
//!
//! 1. each component is either *measured* (the true value) or *derived*: the backward
//!    difference of the quantised value of a measured component over the time since the
//!    previous measurement (see [`EncoderSensor::new`]);
//! 2. it is rounded to the nearest multiple of its quantum (none if the quantum is 0);
//! 3. zero-mean Gaussian noise of its standard deviation is added (none if it is 0).
//!
//! The engine measures once per control tick, so at 21 Hz the derived velocities have a
//! resolution of `quantum * 21` per second: coarse, and intended to be.
//!
//! The noise comes from a Xoshiro256++ generator seeded from a `u64`; [`Sensor::reset`]
//! reseeds it, so runs with the same seed are bit-identical and runs that differ only in the
//! controller see the same noise.

use nalgebra::SVector;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::engine::Sensor;
use crate::error::{ensure_non_negative, ensure_positive, ExoError, Result};

/// Quantised, noisy encoders with velocities differentiated from the counts.
///
/// All memory is inline (fixed-size vectors, the generator's 256-bit state), so measuring
/// never allocates.
#[derive(Debug, Clone, PartialEq)]
pub struct EncoderSensor<const NX: usize> {
    quantum: SVector<f64, NX>,
    noise_std: SVector<f64, NX>,
    velocity_from: [Option<usize>; NX],
    seed: u64,
    rng: Xoshiro256PlusPlus,
    /// `t` of the previous measurement; `None` until the first one, so that it can use the
    /// true velocity instead of differencing against nothing.
    previous_t: Option<f64>,
    /// Quantised (noise-free) values of the previous measurement: the other end of each
    /// backward difference.
    previous: SVector<f64, NX>,
    /// Last derived value of each derived component, held when no time has passed.
    derived: SVector<f64, NX>,
}

/// Rounds to the nearest multiple of `quantum`: nearest rather than truncated, so the error is
/// zero-mean (at most `quantum / 2`) instead of a constant half-count bias.
#[inline]
fn quantise(value: f64, quantum: f64) -> f64 {
    if quantum > 0.0 {
        (value / quantum).round() * quantum
    } else {
        value
    }
}

impl<const NX: usize> EncoderSensor<NX> {
    /// A sensor with per-component quantum, noise and derivation.
    ///
    /// - `quantum[i]`: resolution of component `i` (0 = exact), for an encoder angle
    ///   `2 * pi / counts_per_rev`.
    /// - `noise_std[i]`: standard deviation of the additive Gaussian noise (0 = none). It
    ///   stands for what the counts do not see (mounting play, link flex, timing jitter), so it
    ///   is added after quantisation and does not enter the differences.
    /// - `velocity_from[i] = Some(j)`: component `i` is not measured but computed as
    ///   `(qj(t) - qj(t_prev)) / (t - t_prev)` from the quantised, noise-free `j`, as a drive
    ///   without a tachometer does; `j` must be measured itself, so there is no chain to
    ///   order. The first measurement after construction or [`Sensor::reset`] has no previous
    ///   sample and uses the true value of `i` instead (a simulation starting mid-motion would
    ///   otherwise begin with a spurious zero-velocity kick). When no time has passed
    ///   (`t <= t_prev`) the previous derived value is held rather than dividing by zero. The
    ///   derived value then goes through `quantum[i]` and `noise_std[i]` like any other.
    /// - `seed`: seeds the noise generator.
    ///
    /// One standard normal is drawn per component per measurement whatever its `noise_std`,
    /// so changing one component's noise level does not change the noise on the others.
    ///
    /// # Errors
    /// `quantum` or `noise_std` not finite or negative; `velocity_from` naming an index out
    /// of range, its own component or a derived component.
    pub fn new(
        quantum: SVector<f64, NX>,
        noise_std: SVector<f64, NX>,
        velocity_from: [Option<usize>; NX],
        seed: u64,
    ) -> Result<Self> {
        for &q in quantum.iter() {
            ensure_non_negative("quantum", q)?;
        }
        for &s in noise_std.iter() {
            ensure_non_negative("noise_std", s)?;
        }
        for (i, from) in velocity_from.iter().enumerate() {
            if let Some(j) = *from {
                match velocity_from.get(j) {
                    None => {
                        return Err(ExoError::invalid(
                            "velocity_from",
                            "index out of range of the state",
                        ))
                    }
                    Some(_) if j == i => {
                        return Err(ExoError::invalid(
                            "velocity_from",
                            "a component cannot be derived from itself",
                        ))
                    }
                    Some(Some(_)) => {
                        return Err(ExoError::invalid(
                            "velocity_from",
                            "must name a measured component, not a derived one",
                        ))
                    }
                    Some(None) => {}
                }
            }
        }
        Ok(Self {
            quantum,
            noise_std,
            velocity_from,
            seed,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            previous_t: None,
            previous: SVector::zeros(),
            derived: SVector::zeros(),
        })
    }

    /// The seed [`Sensor::reset`] returns the generator to, for recording alongside a run.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

impl EncoderSensor<8> {
    /// The encoders of the SEA leg, state `[q_e (2), q_e' (2), q_m (2), q_m' (2)]`.
    ///
    /// Angles (0, 1, 4, 5) are quantised to `2 * pi / counts_per_rev` with noise of
    /// `angle_noise_std` rad; velocities (2, 3, 6, 7) are backward differences of the
    /// quantised angles (no further quantum or noise), as the paper's drive has no velocity
    /// sensor. `q_m` is the motor angle referred to the joint, so one `counts_per_rev` (in
    /// joint revolutions, gear ratio included) serves both encoders.
    ///
    /// # Errors
    /// `counts_per_rev` not finite and positive; `angle_noise_std` not finite and
    /// non-negative.
    pub fn sea_leg(counts_per_rev: f64, angle_noise_std: f64, seed: u64) -> Result<Self> {
        ensure_positive("counts_per_rev", counts_per_rev)?;
        ensure_non_negative("angle_noise_std", angle_noise_std)?;
        let q = core::f64::consts::TAU / counts_per_rev;
        let s = angle_noise_std;
        Self::new(
            SVector::<f64, 8>::from([q, q, 0.0, 0.0, q, q, 0.0, 0.0]),
            SVector::<f64, 8>::from([s, s, 0.0, 0.0, s, s, 0.0, 0.0]),
            [None, None, Some(0), Some(1), None, None, Some(4), Some(5)],
            seed,
        )
    }
}

impl<const NX: usize> Sensor<NX, NX> for EncoderSensor<NX> {
    fn measure(&mut self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        // `None` on the first sample; NaN or non-positive when no time has passed.
        let dt = self.previous_t.map(|t_prev| t - t_prev);
        let mut clean = SVector::<f64, NX>::zeros();
        // Measured components first: the derived ones difference them.
        for i in 0..NX {
            if self.velocity_from[i].is_none() {
                clean[i] = quantise(x[i], self.quantum[i]);
            }
        }
        for i in 0..NX {
            if let Some(j) = self.velocity_from[i] {
                let raw = match dt {
                    None => x[i],
                    Some(h) if h > 0.0 => (clean[j] - self.previous[j]) / h,
                    Some(_) => self.derived[i],
                };
                self.derived[i] = raw;
                clean[i] = quantise(raw, self.quantum[i]);
            }
        }
        // Always advance the memory, so that a time that steps backwards (a rerun without
        // reset) costs one held sample instead of stalling the differences.
        self.previous = clean;
        self.previous_t = Some(t);
        let mut y = clean;
        for i in 0..NX {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            y[i] += self.noise_std[i] * z;
        }
        y
    }

    fn reset(&mut self) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        self.previous_t = None;
        self.previous = SVector::zeros();
        self.derived = SVector::zeros();
    }
}
