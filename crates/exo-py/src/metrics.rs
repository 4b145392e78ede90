//! `exoctl._core` metric functions over 1-D arrays (the same code the simulations use).

use exo_core::metrics;
use pyo3::prelude::*;

use crate::convert::{positive, vector, Arg};
use crate::errors::BindResult;

/// `metric(signals...)` of the 1-D signal arguments, each checked under its own name.
macro_rules! signal_metrics {
    ($($(#[$m:meta])* fn $name:ident($($arg:ident),*);)*) => {$(
        $(#[$m])*
        #[pyfunction]
        pub fn $name($($arg: Arg),*) -> BindResult<f64> {
            Ok(metrics::$name($(vector(stringify!($arg), $arg)?.as_slice()),*)?)
        }
    )*};
}

signal_metrics! {
    /// Mean squared error between two equally long signals.
    fn mse(reference, actual);
    /// Largest absolute error.
    fn peak_error(reference, actual);
    /// Largest absolute torque.
    fn peak_torque(tau);
    /// Largest absolute mechanical power ``|tau * omega|``.
    fn peak_power(tau, omega);
}

/// Jerk index, integral of the squared third derivative, for a signal sampled every ``dt``.
#[pyfunction]
pub fn jerk_index(dt: f64, q: Arg) -> BindResult<f64> {
    let q = vector("q", q)?;
    Ok(metrics::jerk_index(positive("dt", dt)?, q.as_slice())?)
}

/// Phase lag of ``actual`` behind ``reference`` in degrees of a cycle of length ``period``.
#[pyfunction]
#[pyo3(signature = (dt, reference, actual, period, max_lag = None))]
pub fn phase_lag_deg(
    dt: f64,
    reference: Arg,
    actual: Arg,
    period: f64,
    max_lag: Option<f64>,
) -> BindResult<f64> {
    let (r, a) = (vector("reference", reference)?, vector("actual", actual)?);
    let (dt, period) = (positive("dt", dt)?, positive("period", period)?);
    let max_lag = max_lag.map(|m| positive("max_lag", m)).transpose()?;
    Ok(metrics::phase_lag_deg(dt, &r[..], &a[..], period, max_lag)?)
}

/// Registers the metric functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m;;
        mse, peak_error, jerk_index, peak_torque, peak_power, phase_lag_deg)
}
