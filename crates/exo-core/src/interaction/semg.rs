//! Surface EMG: a synthetic 8-channel signal and its processing (paper 002, eq. (40)-(43)).
//!
//! ```text
//! mu_0(t) = 1/N sum_i |sEMG_i(t)|                       (40), N = 8 channels
//! mu(t) = 1/D sum_{k=0}^{D-1} mu_0(t - k)               (41), moving average over D samples
//! mu_f = LPF_2.5Hz(mu),  mu_bar = min(mu_f / mu_max, 1) (the envelope, normalised)
//! p = (1 - exp(-varphi mu_bar)) / (1 + exp(-varphi mu_bar))                          (42)
//! K_x = p (K_max - K_min) + K_min                                                     (43)
//! ```
//!
//! The low-pass filter is a second-order Butterworth (bilinear transform, cut-off 2.5 Hz by
//! default); the paper gives only the cut-off (F6). The processing is a streaming state
//! machine ([`EmgProcessor`]) with its moving-average window inline (at most
//! [`MAX_WINDOW`] samples): one sample in, one envelope value out, no allocation, so the
//! same code runs in the control loop and over a recorded log ([`EmgProcessor::process`]).
//!
//! The synthetic signal ([`EmgSynth`]) is the usual amplitude-modulated Gaussian noise model:
//! channel `i` is `g_i (b + c(t)) n_i(t) + s w_i(t)` with `n, w` independent standard normal
//! samples (seeded), channel gains `g_i` (seeded, uniform in [0.5, 1.5]), a resting level `b`
//! and sensor noise `s`, so its rectified mean follows the co-contraction `c(t)`.

use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{ensure_non_negative, ensure_positive, ExoError, Result};

/// Channels of the armband (the paper's MYO: 8).
pub const CHANNELS: usize = 8;
/// Largest moving-average window `D`, samples.
pub const MAX_WINDOW: usize = 1024;

/// Settings of the processing (40)-(42).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmgSettings {
    /// Sampling rate, Hz.
    pub rate: f64,
    /// Moving-average window `D` of (41), samples (1 to [`MAX_WINDOW`]).
    pub window: usize,
    /// Cut-off of the low-pass filter, Hz (the paper: 2.5), below `rate / 2`.
    pub cutoff: f64,
    /// Normalisation `mu_max` of (42) (the envelope at maximal contraction).
    pub mu_max: f64,
}

impl EmgSettings {
    /// `rate` Hz, a 100 ms window, 2.5 Hz cut-off, `mu_max`.
    pub fn paper(rate: f64, mu_max: f64) -> Self {
        Self {
            rate,
            window: ((0.1 * rate).round() as usize).clamp(1, MAX_WINDOW),
            cutoff: 2.5,
            mu_max,
        }
    }

    fn validate(&self) -> Result<()> {
        ensure_positive("rate", self.rate)?;
        ensure_positive("cutoff", self.cutoff)?;
        ensure_positive("mu_max", self.mu_max)?;
        if self.window == 0 || self.window > MAX_WINDOW {
            return Err(ExoError::invalid(
                "window",
                "must be between 1 and 1024 samples",
            ));
        }
        if self.cutoff >= 0.5 * self.rate {
            return Err(ExoError::invalid(
                "cutoff",
                "must be below half the sampling rate",
            ));
        }
        Ok(())
    }
}

/// The streaming processor of (40)-(41) and the low-pass filter.
#[derive(Debug, Clone, PartialEq)]
pub struct EmgProcessor {
    settings: EmgSettings,
    ring: [f64; MAX_WINDOW],
    head: usize,
    filled: usize,
    sum: f64,
    // Butterworth biquad: b0, b1, b2, a1, a2 and the two past inputs / outputs.
    b: [f64; 3],
    a: [f64; 2],
    xs: [f64; 2],
    ys: [f64; 2],
    primed: bool,
}

impl EmgProcessor {
    /// A processor with the given settings.
    pub fn new(settings: EmgSettings) -> Result<Self> {
        settings.validate()?;
        let k = (core::f64::consts::PI * settings.cutoff / settings.rate).tan();
        let s2 = core::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + s2 * k + k * k);
        let b0 = k * k * norm;
        Ok(Self {
            settings,
            ring: [0.0; MAX_WINDOW],
            head: 0,
            filled: 0,
            sum: 0.0,
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - s2 * k + k * k) * norm],
            xs: [0.0; 2],
            ys: [0.0; 2],
            primed: false,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &EmgSettings {
        &self.settings
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.ring = [0.0; MAX_WINDOW];
        self.head = 0;
        self.filled = 0;
        self.sum = 0.0;
        self.xs = [0.0; 2];
        self.ys = [0.0; 2];
        self.primed = false;
    }

    /// One sample of the 8 channels in; the envelope `mu_f` out (not normalised). The moving
    /// average uses the samples seen so far until the window is full; the filter starts in
    /// steady state on its first input. A non-finite sample is skipped (the last envelope is
    /// returned).
    #[inline]
    pub fn push(&mut self, sample: &SVector<f64, CHANNELS>) -> f64 {
        if !sample.iter().all(|v| v.is_finite()) {
            return self.ys[0];
        }
        // (40)
        let mu0 = sample.iter().map(|v| v.abs()).sum::<f64>() / CHANNELS as f64;
        // (41)
        let d = self.settings.window;
        if self.filled == d {
            self.sum -= self.ring[self.head];
        } else {
            self.filled += 1;
        }
        self.ring[self.head] = mu0;
        self.sum += mu0;
        self.head = (self.head + 1) % d;
        let mu = self.sum / self.filled as f64;
        // Low-pass
        if !self.primed {
            self.xs = [mu; 2];
            self.ys = [mu; 2];
            self.primed = true;
        }
        let y = self.b[0] * mu + self.b[1] * self.xs[0] + self.b[2] * self.xs[1]
            - self.a[0] * self.ys[0]
            - self.a[1] * self.ys[1];
        self.xs = [mu, self.xs[0]];
        self.ys = [y, self.ys[0]];
        y
    }

    /// The normalised envelope `mu_bar = mu_f / mu_max`, clipped to [0, 1] (42).
    #[inline]
    pub fn normalise(&self, mu_f: f64) -> f64 {
        (mu_f / self.settings.mu_max).clamp(0.0, 1.0)
    }

    /// Processes a recorded log (rows of 8 channels, row-major) into `out` (one envelope
    /// value `mu_f` per row). The processor's state carries over between calls.
    pub fn process(&mut self, samples: &[f64], out: &mut [f64]) -> Result<()> {
        if samples.len() % CHANNELS != 0 {
            return Err(ExoError::invalid("emg", "must have 8 channels per sample"));
        }
        let rows = samples.len() / CHANNELS;
        crate::error::ensure_len("out", out.len(), rows)?;
        crate::error::ensure_finite("emg", samples)?;
        for (row, o) in samples.chunks_exact(CHANNELS).zip(out.iter_mut()) {
            *o = self.push(&SVector::<f64, CHANNELS>::from_column_slice(row));
        }
        Ok(())
    }
}

/// The mapping (42)-(43) from the normalised envelope to the admittance stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessMap {
    /// `varphi` of (42).
    pub varphi: f64,
    /// `K_min` of (43), N/m.
    pub k_min: f64,
    /// `K_max` of (43), N/m.
    pub k_max: f64,
}

impl StiffnessMap {
    /// Checks the map.
    pub fn new(varphi: f64, k_min: f64, k_max: f64) -> Result<Self> {
        ensure_positive("varphi", varphi)?;
        ensure_non_negative("k_min", k_min)?;
        ensure_non_negative("k_max", k_max)?;
        if k_max < k_min {
            return Err(ExoError::invalid("k_max", "must not be below k_min"));
        }
        Ok(Self {
            varphi,
            k_min,
            k_max,
        })
    }

    /// The index `p` of (42) for `mu_bar` in [0, 1].
    #[inline]
    pub fn index(&self, mu_bar: f64) -> f64 {
        let e = (-self.varphi * mu_bar.clamp(0.0, 1.0)).exp();
        (1.0 - e) / (1.0 + e)
    }

    /// `K_x` of (43).
    #[inline]
    pub fn stiffness(&self, mu_bar: f64) -> f64 {
        self.index(mu_bar) * (self.k_max - self.k_min) + self.k_min
    }
}

/// Synthetic 8-channel sEMG whose amplitude follows a co-contraction level.
#[derive(Debug, Clone, PartialEq)]
pub struct EmgSynth {
    gains: SVector<f64, CHANNELS>,
    rest: f64,
    sensor_noise: f64,
    seed: u64,
    rng: Xoshiro256PlusPlus,
}

impl EmgSynth {
    /// Channel gains from `seed` (uniform in [0.5, 1.5], in units of the signal), resting
    /// level `rest` (added to the co-contraction) and additive sensor noise `sensor_noise`.
    pub fn new(rest: f64, sensor_noise: f64, seed: u64) -> Result<Self> {
        ensure_non_negative("rest", rest)?;
        ensure_non_negative("sensor_noise", sensor_noise)?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5E_4D_67);
        let gains = SVector::<f64, CHANNELS>::from_fn(|_, _| rng.random_range(0.5..1.5));
        Ok(Self {
            gains,
            rest,
            sensor_noise,
            seed,
            rng,
        })
    }

    /// The channel gains.
    pub fn gains(&self) -> &SVector<f64, CHANNELS> {
        &self.gains
    }

    /// The expected value of (40) at co-contraction `c`: channel `i` is zero-mean Gaussian of
    /// standard deviation `s_i = sqrt(g_i^2 (b + c)^2 + s^2)`, so `E|x_i| = s_i sqrt(2/pi)`.
    pub fn expected_mean_abs(&self, c: f64) -> f64 {
        let amp = self.rest + c.max(0.0);
        let k = (2.0 / core::f64::consts::PI).sqrt();
        self.gains
            .iter()
            .map(|g| (g * g * amp * amp + self.sensor_noise * self.sensor_noise).sqrt() * k)
            .sum::<f64>()
            / CHANNELS as f64
    }

    /// Restarts the noise.
    pub fn reset(&mut self) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(self.seed ^ 0x5E_4D_67);
        let _ = SVector::<f64, CHANNELS>::from_fn(|_, _| self.rng.random_range(0.5..1.5));
    }

    /// One sample of the 8 channels at co-contraction `c`.
    #[inline]
    pub fn sample(&mut self, c: f64) -> SVector<f64, CHANNELS> {
        let amp = self.rest + c.max(0.0);
        SVector::<f64, CHANNELS>::from_fn(|i, _| {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let w: f64 = StandardNormal.sample(&mut self.rng);
            self.gains[i] * amp * n + self.sensor_noise * w
        })
    }
}
