"""The seven tracking metrics of paper 001, as plain functions over numpy arrays.

They run the same Rust code as :meth:`exoctl.SimulationResult.metrics`, so they apply equally
to logs recorded on hardware. Per joint:

- :func:`mse`: mean of ``(reference - actual)**2`` (positions: MSEp, rad^2; velocities: MSEv).
- :func:`peak_error`: ``max |reference - actual|``.
- :func:`jerk_index`: eq. (51), ``integral (d^3 q/dt^3)^2 dt``; third derivative by five-point
  finite differences (exact for polynomials up to degree four), trapezoidal integral. A noisy
  log differentiated three times gives a large index: low-pass filter it first.
- :func:`peak_torque`: ``max |tau|``.
- :func:`peak_power`: ``max |tau * omega|`` with ``omega`` the motor velocity.
- :func:`phase_lag`: delay of ``actual`` behind ``reference`` maximising their cross-correlation,
  refined to a fraction of a sample by a parabola through the peak, in degrees of the cycle.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exoctl import _core
from exoctl._core import InvalidArgumentError
from exoctl._validate import array_1d, positive, same_length, uniform_step

__all__ = [
    "jerk_index",
    "mse",
    "peak_error",
    "peak_power",
    "peak_torque",
    "phase_lag",
    "tracking_metrics",
]

METRIC_NAMES = (
    "mse_pos",
    "mse_vel",
    "peak_error",
    "jerk_index",
    "peak_torque",
    "peak_power",
    "phase_lag_deg",
)


def mse(reference: Any, actual: Any) -> float:
    """Mean squared error between two equally long 1-D signals."""
    r = array_1d("reference", reference)
    a = array_1d("actual", actual)
    same_length(("reference", "actual"), r, a)
    return float(_core.mse(r, a))


def peak_error(reference: Any, actual: Any) -> float:
    """Largest absolute error between two equally long 1-D signals."""
    r = array_1d("reference", reference)
    a = array_1d("actual", actual)
    same_length(("reference", "actual"), r, a)
    return float(_core.peak_error(r, a))


def jerk_index(t: Any, q: Any) -> float:
    """Jerk index ``integral (q''')^2 dt`` of ``q`` sampled at uniform times ``t``."""
    tt = array_1d("t", t, min_len=5)
    qq = array_1d("q", q, min_len=5)
    same_length(("t", "q"), tt, qq)
    return float(_core.jerk_index(uniform_step("t", tt), qq))


def peak_torque(tau: Any) -> float:
    """Largest absolute torque."""
    return float(_core.peak_torque(array_1d("tau", tau)))


def peak_power(tau: Any, omega: Any) -> float:
    """Largest absolute mechanical power ``|tau * omega|`` (omega: the motor velocity)."""
    tq = array_1d("tau", tau)
    w = array_1d("omega", omega)
    same_length(("tau", "omega"), tq, w)
    return float(_core.peak_power(tq, w))


def phase_lag(
    t: Any, reference: Any, actual: Any, period: float, max_lag: float | None = None
) -> float:
    """Phase lag of ``actual`` behind ``reference`` in degrees of a cycle of ``period`` s.

    Lags are searched within ``+-max_lag`` seconds (default: a quarter period). Positive when
    ``actual`` lags.
    """
    tt = array_1d("t", t, min_len=3)
    r = array_1d("reference", reference, min_len=3)
    a = array_1d("actual", actual, min_len=3)
    same_length(("t", "reference"), tt, r)
    same_length(("reference", "actual"), r, a)
    period = positive("period", period)
    if max_lag is not None:
        max_lag = positive("max_lag", max_lag)
    return float(_core.phase_lag_deg(uniform_step("t", tt), r, a, period, max_lag))


def tracking_metrics(
    t: Any,
    q_ref: Any,
    q: Any,
    qd_ref: Any,
    qd: Any,
    tau: Any,
    omega: Any,
    period: float,
) -> dict[str, float]:
    """All seven metrics of one joint, keyed as in :data:`METRIC_NAMES`.

    Each input is checked under its own name; values so large that a metric overflows
    float64 are refused (``ValueError``) rather than reported as infinity."""
    arrays = {"t": t, "q_ref": q_ref, "q": q, "qd_ref": qd_ref, "qd": qd, "tau": tau}
    arrays["omega"] = omega
    checked = {
        name: array_1d(name, v, min_len=5 if name in ("t", "q") else 1)
        for name, v in arrays.items()
    }
    t, q_ref, q, qd_ref, qd, tau, omega = checked.values()
    for name, ref in (("q", "q_ref"), ("qd", "qd_ref"), ("tau", "t"), ("omega", "t")):
        same_length(("t" if ref == "t" else ref, name), checked[ref], checked[name])
    out = {
        "mse_pos": mse(q_ref, q),
        "mse_vel": mse(qd_ref, qd),
        "peak_error": peak_error(q_ref, q),
        "jerk_index": jerk_index(t, q),
        "peak_torque": peak_torque(tau),
        "peak_power": peak_power(tau, omega),
        "phase_lag_deg": phase_lag(t, q_ref, q, period),
    }
    overflow = [k for k, v in out.items() if not np.isfinite(v)]
    if overflow:
        raise InvalidArgumentError(
            f"q: values too large, the metrics {', '.join(overflow)} overflow float64"
        )
    return out
