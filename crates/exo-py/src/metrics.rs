//! `exoctl._core` metric functions over 1-D arrays (the same code the simulations use).

use exo_core::metrics;
use pyo3::prelude::*;

use crate::convert::{positive, vector};
use crate::errors::BindResult;

/// `metric(a, b)` of two equally long signals named `na` and `nb`.
fn two(
    metric: fn(&[f64], &[f64]) -> exo_core::Result<f64>,
    (na, a): (&str, &Bound<'_, PyAny>),
    (nb, b): (&str, &Bound<'_, PyAny>),
) -> BindResult<f64> {
    Ok(metric(
        vector(na, a)?.as_slice(),
        vector(nb, b)?.as_slice(),
    )?)
}

/// Mean squared error between two equally long signals.
#[pyfunction]
pub fn mse(reference: &Bound<'_, PyAny>, actual: &Bound<'_, PyAny>) -> BindResult<f64> {
    two(metrics::mse, ("reference", reference), ("actual", actual))
}

/// Largest absolute error.
#[pyfunction]
pub fn peak_error(reference: &Bound<'_, PyAny>, actual: &Bound<'_, PyAny>) -> BindResult<f64> {
    two(
        metrics::peak_error,
        ("reference", reference),
        ("actual", actual),
    )
}

/// Jerk index, integral of the squared third derivative, for a signal sampled every ``dt``.
#[pyfunction]
pub fn jerk_index(dt: f64, q: &Bound<'_, PyAny>) -> BindResult<f64> {
    let q = vector("q", q)?;
    Ok(metrics::jerk_index(positive("dt", dt)?, q.as_slice())?)
}

/// Largest absolute torque.
#[pyfunction]
pub fn peak_torque(tau: &Bound<'_, PyAny>) -> BindResult<f64> {
    let tau = vector("tau", tau)?;
    Ok(metrics::peak_torque(tau.as_slice())?)
}

/// Largest absolute mechanical power ``|tau * omega|``.
#[pyfunction]
pub fn peak_power(tau: &Bound<'_, PyAny>, omega: &Bound<'_, PyAny>) -> BindResult<f64> {
    two(metrics::peak_power, ("tau", tau), ("omega", omega))
}

/// Phase lag of ``actual`` behind ``reference`` in degrees of a cycle of length ``period``.
#[pyfunction]
#[pyo3(signature = (dt, reference, actual, period, max_lag = None))]
pub fn phase_lag_deg(
    dt: f64,
    reference: &Bound<'_, PyAny>,
    actual: &Bound<'_, PyAny>,
    period: f64,
    max_lag: Option<f64>,
) -> BindResult<f64> {
    let r = vector("reference", reference)?;
    let a = vector("actual", actual)?;
    Ok(metrics::phase_lag_deg(
        positive("dt", dt)?,
        r.as_slice(),
        a.as_slice(),
        positive("period", period)?,
        max_lag.map(|m| positive("max_lag", m)).transpose()?,
    )?)
}
