"""exoctl.metrics on analytic signals with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from exoctl import metrics

DT = 1e-3


def test_known_offset_gives_known_mse_and_peak_error() -> None:
    t = np.arange(0, 2, DT)
    ref = np.sin(2 * t)
    assert metrics.mse(ref, ref + 0.03) == pytest.approx(9e-4, rel=1e-12)
    assert metrics.peak_error(ref, ref - 0.03) == pytest.approx(0.03, rel=1e-12)


@pytest.mark.parametrize("delay", [0.0, 0.0123, 0.0871, -0.0466, 0.25])
def test_known_delay_gives_known_phase_lag(delay: float) -> None:
    period = 6.2
    t = np.arange(0, period, DT)

    def shape(tt: np.ndarray) -> np.ndarray:
        w = 2 * np.pi / period
        return 0.3 * np.sin(w * tt) + 0.1 * np.cos(2 * w * tt + 0.4)

    lag = metrics.phase_lag(t, shape(t), shape(t - delay), period)
    assert lag == pytest.approx(360 * delay / period, abs=0.1)
    # sub-sample refinement: much better than one sample (0.058 deg)
    assert lag == pytest.approx(360 * delay / period, abs=0.01)


def test_known_polynomial_gives_known_jerk_index() -> None:
    t = np.arange(0, 3 + DT / 2, DT)
    T = t[-1]
    # q = t^3 / 6: jerk 1, index T
    # (rounding: third differences amplify float error by 1/dt^3, about 1e-8 here)
    assert metrics.jerk_index(t, t**3 / 6) == pytest.approx(T, rel=1e-7)
    # q = t^4: jerk 24 t, index 192 T^3
    assert metrics.jerk_index(t, t**4) == pytest.approx(192 * T**3, rel=1e-5)
    # q = a t^2 + b t + c: no jerk
    assert metrics.jerk_index(t, 3 * t**2 - t + 1) == pytest.approx(0.0, abs=1e-6)


def test_torque_and_power() -> None:
    tau = np.array([0.5, -7.0, 3.0])
    omega = np.array([10.0, 0.1, -2.0])
    assert metrics.peak_torque(tau) == 7.0
    assert metrics.peak_power(tau, omega) == 6.0


def test_tracking_metrics_bundle_matches_individual_functions() -> None:
    t = np.arange(0, 6.2, DT)
    q_ref = np.sin(t)
    q = np.sin(t - 0.01) + 0.001
    out = metrics.tracking_metrics(t, q_ref, q, np.cos(t), np.cos(t - 0.01), q, q, 6.2)
    assert set(out) == set(metrics.METRIC_NAMES)
    assert out["mse_pos"] == metrics.mse(q_ref, q)
    assert out["phase_lag_deg"] == pytest.approx(360 * 0.01 / 6.2, abs=0.01)


def test_result_metrics_use_the_same_functions(leg, gait) -> None:
    import exoctl

    res = exoctl.simulate(leg, exoctl.controllers.PdGravity.paper(), gait, duration=1.0)
    table = res.metrics()
    assert list(table.index) == ["hip", "knee"]
    assert table.loc["knee", "mse_pos"] == metrics.mse(res.q_ref[:, 1], res.q[:, 1])
    assert table.loc["hip", "jerk_index"] == metrics.jerk_index(res.t, res.q[:, 0])
    assert table.loc["hip", "peak_power"] == metrics.peak_power(res.u[:, 0], res.qdm[:, 0])
