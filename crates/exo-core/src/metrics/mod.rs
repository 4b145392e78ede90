//! The seven tracking metrics of paper 001 (section 3, Tables 5-7), per joint.
//!
//! Every function works on any [`Signal`]: a plain slice, or a strided [`Column`] of a
//! row-major log, so metrics of a simulation are computed without copying and without
//! allocating. The same functions back `exoctl.metrics` in Python, for logs recorded on
//! hardware.
//!
//! How each is computed:
//! - `mse`: mean over all samples of `(reference - actual)^2` (position: rad^2; velocity:
//!   rad^2/s^2).
//! - `peak_error`: `max |reference - actual|`.
//! - `jerk_index`: eq. (51), `integral_0^T (d^3 q / dt^3)^2 dt`. The third derivative is taken
//!   at every sample with five-point finite-difference stencils (central inside, one-sided at
//!   the two first and two last samples; all exact for polynomials up to degree four), and the
//!   integral by the trapezoidal rule. Differentiating a noisy log three times amplifies noise
//!   by about `1 / dt^3`: filter hardware logs first.
//! - `peak_torque`: `max |tau|`.
//! - `peak_power`: `max |tau * omega|`, the actuator's mechanical power with `omega` the motor
//!   velocity `q_m'` (the torque `tau` acts on the motor side of the spring).
//! - `phase_lag_deg`: the delay of `actual` behind `reference` that maximises their
//!   cross-correlation (means removed, each lag's correlation coefficient over the overlap), refined to a
//!   fraction of a sample by fitting a parabola through the peak and its two neighbours, and
//!   expressed in degrees of the gait cycle, `360 * delay / period`. Positive when `actual`
//!   lags. The search scans about 256 lags over the window, then every lag around the best
//!   (smooth signals have one broad correlation peak; a long, finely sampled log would
//!   otherwise cost one pass per lag).

use crate::error::{ensure_positive, ExoError, Result};

/// A read-only sequence of samples.
pub trait Signal {
    /// Number of samples.
    fn len(&self) -> usize;
    /// Sample `i` (`i < len()`).
    fn at(&self, i: usize) -> f64;
    /// True when there are no samples.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Signal for [f64] {
    #[inline]
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    #[inline]
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

/// Column `column` of a row-major table with `width` columns, restricted to rows
/// `first_row .. first_row + rows`.
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    data: &'a [f64],
    width: usize,
    column: usize,
    first_row: usize,
    rows: usize,
}

impl<'a> Column<'a> {
    /// A view of one column; fails if the rows do not fit in `data`.
    pub fn new(
        data: &'a [f64],
        width: usize,
        column: usize,
        first_row: usize,
        rows: usize,
    ) -> Result<Self> {
        if width == 0 || column >= width {
            return Err(ExoError::invalid(
                "column",
                "must be less than the table width",
            ));
        }
        let end = first_row
            .checked_add(rows)
            .and_then(|r| r.checked_mul(width))
            .ok_or(ExoError::invalid("rows", "overflow"))?;
        if end > data.len() {
            return Err(ExoError::ShapeMismatch {
                name: "data",
                expected: end,
                got: data.len(),
            });
        }
        Ok(Self {
            data,
            width,
            column,
            first_row,
            rows,
        })
    }
}

impl Signal for Column<'_> {
    #[inline]
    fn len(&self) -> usize {
        self.rows
    }
    #[inline]
    fn at(&self, i: usize) -> f64 {
        self.data[(self.first_row + i) * self.width + self.column]
    }
}

fn check_pair<A: Signal + ?Sized, B: Signal + ?Sized>(reference: &A, actual: &B) -> Result<()> {
    if reference.is_empty() {
        return Err(ExoError::invalid("reference", "must not be empty"));
    }
    if reference.len() != actual.len() {
        return Err(ExoError::ShapeMismatch {
            name: "actual",
            expected: reference.len(),
            got: actual.len(),
        });
    }
    Ok(())
}

/// Mean squared error between `reference` and `actual`.
pub fn mse<A: Signal + ?Sized, B: Signal + ?Sized>(reference: &A, actual: &B) -> Result<f64> {
    check_pair(reference, actual)?;
    let mut acc = MeanSquare::default();
    for i in 0..reference.len() {
        acc.push(reference.at(i) - actual.at(i));
    }
    Ok(acc.mean())
}

/// The mean square of errors fed one at a time ([`mse`]'s sum, in the same order): a run's
/// MSE computed as it goes, without storing the run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MeanSquare {
    sum: f64,
    n: usize,
}

impl MeanSquare {
    /// Adds the error `e`.
    #[inline]
    pub fn push(&mut self, e: f64) {
        self.sum += e * e;
        self.n += 1;
    }

    /// The errors added so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True before the first error.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The mean so far (NaN before the first error).
    pub fn mean(&self) -> f64 {
        self.sum / self.n as f64
    }
}

/// Largest absolute error.
pub fn peak_error<A: Signal + ?Sized, B: Signal + ?Sized>(
    reference: &A,
    actual: &B,
) -> Result<f64> {
    check_pair(reference, actual)?;
    Ok((0..reference.len())
        .map(|i| (reference.at(i) - actual.at(i)).abs())
        .fold(0.0, f64::max))
}

/// Largest absolute value (peak torque when applied to a torque signal).
pub fn peak_abs<A: Signal + ?Sized>(signal: &A) -> Result<f64> {
    if signal.is_empty() {
        return Err(ExoError::invalid("signal", "must not be empty"));
    }
    Ok((0..signal.len())
        .map(|i| signal.at(i).abs())
        .fold(0.0, f64::max))
}

/// Peak torque `max |tau|`.
pub fn peak_torque<A: Signal + ?Sized>(tau: &A) -> Result<f64> {
    peak_abs(tau)
}

/// Peak mechanical power `max |tau * omega|`.
pub fn peak_power<A: Signal + ?Sized, B: Signal + ?Sized>(tau: &A, omega: &B) -> Result<f64> {
    check_pair(tau, omega)?;
    Ok((0..tau.len())
        .map(|i| (tau.at(i) * omega.at(i)).abs())
        .fold(0.0, f64::max))
}

/// Jerk index, eq. (51): `integral (q''')^2 dt` for `q` sampled every `dt` (>= 5 samples).
pub fn jerk_index<A: Signal + ?Sized>(dt: f64, q: &A) -> Result<f64> {
    let mut acc = JerkIndex::new(dt)?;
    for i in 0..q.len() {
        acc.push(q.at(i));
    }
    acc.finish()
}

/// [`jerk_index`] of a signal fed one sample at a time (the module docs' stencils and
/// trapezoidal rule, the same operations in the same order): a run's jerk index computed as
/// it goes, holding only the last five samples.
///
/// The third derivative at sample `i` needs samples `i - 2 ..= i + 2` inside (it is taken
/// when sample `i + 2` arrives), the first five at the two first samples and the last five at
/// the two last ones (taken by [`JerkIndex::finish`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkIndex {
    dt: f64,
    inv_2h3: f64,
    window: [f64; 5],
    n: usize,
    taken: usize,
    previous: f64,
    integral: f64,
}

impl JerkIndex {
    /// An empty accumulator for samples `dt` apart (> 0).
    pub fn new(dt: f64) -> Result<Self> {
        ensure_positive("dt", dt)?;
        Ok(Self {
            dt,
            inv_2h3: 0.5 / (dt * dt * dt),
            window: [0.0; 5],
            n: 0,
            taken: 0,
            previous: 0.0,
            integral: 0.0,
        })
    }

    /// Adds the next sample.
    #[inline]
    pub fn push(&mut self, q: f64) {
        self.window.copy_within(1.., 0);
        self.window[4] = q;
        self.n += 1;
        let p = self.window;
        if self.n == 5 {
            // Samples 0..5: the one-sided stencils of samples 0 and 1.
            self.take(-5.0 * p[0] + 18.0 * p[1] - 24.0 * p[2] + 14.0 * p[3] - 3.0 * p[4]);
            self.take(-3.0 * p[0] + 10.0 * p[1] - 12.0 * p[2] + 6.0 * p[3] - p[4]);
        }
        if self.n >= 5 {
            // The central stencil of sample n - 3, whose last neighbour just arrived.
            self.take(-p[0] + 2.0 * p[1] - 2.0 * p[3] + p[4]);
        }
    }

    /// The integrand at the next sample from its stencil's weighted sum, integrated by the
    /// trapezoidal rule from the second sample on.
    #[inline]
    fn take(&mut self, weighted: f64) {
        let current = (weighted * self.inv_2h3).powi(2);
        if self.taken > 0 {
            self.integral += 0.5 * (self.previous + current) * self.dt;
        }
        self.previous = current;
        self.taken += 1;
    }

    /// The jerk index of the samples so far (an error naming `q` for fewer than 5).
    pub fn finish(mut self) -> Result<f64> {
        if self.n < 5 {
            return Err(ExoError::invalid("q", "needs at least 5 samples"));
        }
        // The last five samples: the one-sided stencils of samples n - 2 and n - 1.
        let p = self.window;
        self.take(p[0] - 6.0 * p[1] + 12.0 * p[2] - 10.0 * p[3] + 3.0 * p[4]);
        self.take(3.0 * p[0] - 14.0 * p[1] + 24.0 * p[2] - 18.0 * p[3] + 5.0 * p[4]);
        Ok(self.integral)
    }
}

fn mean<A: Signal + ?Sized>(s: &A) -> f64 {
    (0..s.len()).map(|i| s.at(i)).sum::<f64>() / s.len() as f64
}

/// Correlation coefficient of the mean-removed signals over their overlap at integer lag
/// `lag` (actual shifted later). Normalising by the overlap's own energy (not by its length)
/// keeps the estimate at most 1, reached at the true delay, whatever the overlap.
fn correlation<A: Signal + ?Sized, B: Signal + ?Sized>(
    r: &A,
    a: &B,
    mr: f64,
    ma: f64,
    lag: isize,
) -> f64 {
    let n = r.len() as isize;
    let (start, end) = if lag >= 0 { (0, n - lag) } else { (-lag, n) };
    let (mut cross, mut rr, mut aa) = (0.0, 0.0, 0.0);
    for i in start..end {
        let x = r.at(i as usize) - mr;
        let y = a.at((i + lag) as usize) - ma;
        cross += x * y;
        rr += x * x;
        aa += y * y;
    }
    let norm = (rr * aa).sqrt();
    if norm > 0.0 {
        cross / norm
    } else {
        0.0
    }
}

/// Phase lag of `actual` behind `reference`, degrees of a cycle of length `period`, for signals
/// sampled every `dt`. Lags are searched within `+-max_lag` seconds (`None`: a quarter period,
/// at most half the record).
pub fn phase_lag_deg<A: Signal + ?Sized, B: Signal + ?Sized>(
    dt: f64,
    reference: &A,
    actual: &B,
    period: f64,
    max_lag: Option<f64>,
) -> Result<f64> {
    ensure_positive("dt", dt)?;
    ensure_positive("period", period)?;
    check_pair(reference, actual)?;
    let n = reference.len();
    if n < 3 {
        return Err(ExoError::invalid("reference", "needs at least 3 samples"));
    }
    let max_lag_s = match max_lag {
        Some(m) => {
            ensure_positive("max_lag", m)?;
            m
        }
        None => 0.25 * period,
    };
    let max_steps = ((max_lag_s / dt).round() as usize).min((n - 1) / 2).max(1) as isize;
    let mr = mean(reference);
    let ma = mean(actual);
    // Coarse-to-fine: the correlation of smooth signals varies slowly with the lag, so scan
    // about 256 lags over the window first, then every lag around the best coarse one. This
    // keeps the cost near 256 + 2 * stride correlations instead of 2 * max_steps + 1.
    let stride = ((2 * max_steps as usize) / 256).max(1) as isize;
    let (mut best_lag, mut best) = (0isize, f64::NEG_INFINITY);
    let mut lag = -max_steps;
    while lag <= max_steps {
        let c = correlation(reference, actual, mr, ma, lag);
        if c > best {
            best = c;
            best_lag = lag;
        }
        lag += stride;
    }
    if stride > 1 {
        let centre = best_lag;
        for lag in (centre - stride).max(-max_steps)..=(centre + stride).min(max_steps) {
            let c = correlation(reference, actual, mr, ma, lag);
            if c > best {
                best = c;
                best_lag = lag;
            }
        }
    }
    let mut refined = best_lag as f64;
    if best_lag.abs() < max_steps {
        let below = correlation(reference, actual, mr, ma, best_lag - 1);
        let above = correlation(reference, actual, mr, ma, best_lag + 1);
        let curvature = below - 2.0 * best + above;
        if curvature < 0.0 {
            refined += 0.5 * (below - above) / curvature;
        }
    }
    Ok(360.0 * refined * dt / period)
}
