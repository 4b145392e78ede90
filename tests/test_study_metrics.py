"""The studies' own metrics on signals whose value is known in closed form: paper 000's
``rise_share`` (mean FES share over the rise) and paper 002's RMSE (``ArmResult.rmse`` and
``Tracking.rmse``)."""

from __future__ import annotations

import numpy as np
import pytest

from exoctl.arm import ArmResult
from exoctl.hybrid import HybridSitToStand, TrialResult, TrialTiming
from exoctl.studies import paper002
from exoctl.studies.paper000 import rise_share

DT = 1e-3


def _trial(fes: np.ndarray, motor: np.ndarray, timing: TrialTiming) -> TrialResult:
    """A trial whose FES and motor torques are given (the FES torque set directly)."""
    n = len(fes)
    u = np.zeros((n, 6))
    u[:, 4:6] = motor
    res = TrialResult(
        t=np.arange(n) * DT,
        x=np.zeros((n, 12)),
        u=u,
        desired=np.zeros((n, 6)),
        allocations={},
        counters=[(0, 0), (0, 0)],
        rejected=0,
        status="completed",
        plant=HybridSitToStand(),
        timing=timing,
    )
    res.__dict__["fes_torque"] = fes  # the cached property, set to a known signal
    return res


def test_rise_share_is_the_mean_share_over_the_rise() -> None:
    timing = TrialTiming(start=0.5, rise=3.0, stand=1.0, descend=1.0, settle=0.5)
    t = np.arange(round(timing.duration / DT) + 1) * DT
    rising = (t >= timing.start - 1e-9) & (t <= timing.start + timing.rise + 1e-9)
    # Share rising linearly 0.25 -> 0.75 over the rise (mean 0.5 on the symmetric grid);
    # 0.9 elsewhere, which must not count.
    share = np.where(rising, 0.25 + 0.5 * (t - timing.start) / timing.rise, 0.9)
    fes = np.column_stack([np.full_like(t, 20.0), np.full_like(t, 10.0)])
    motor = fes * (1.0 / share[:, None] - 1.0)
    # Two samples placed symmetrically where the motor opposes the FES: no share, ignored.
    for tk in (timing.start + 0.5, timing.start + timing.rise - 0.5):
        k = round(tk / DT)
        motor[k] = -3.0 * fes[k]
    res = _trial(fes, motor, timing)
    assert np.isnan(res.fes_share[round((timing.start + 0.5) / DT), 0])
    assert rise_share(res, 0) == pytest.approx(0.5, abs=1e-12)
    assert rise_share(res, 1) == pytest.approx(0.5, abs=1e-12)
    # Shifting the rise shifts the window: a later start sees share 0.9 at first.
    later = _trial(fes, motor, TrialTiming(start=1.5, rise=3.0, stand=1.0, descend=1.0))
    assert rise_share(later, 0) > 0.5


def _arm(t: np.ndarray, error: np.ndarray) -> ArmResult:
    q_ref = np.zeros((len(t), 4))
    return ArmResult(
        t=t,
        q=error,
        qd=np.zeros_like(error),
        u=np.zeros_like(error),
        q_ref=q_ref,
        qd_ref=q_ref,
        status="completed",
        diverged_at=None,
        saturated_samples=0,
        ppc_status=None,
        initial_error=error[0],
    )


def test_rmse_of_known_errors() -> None:
    # Whole periods of a sine sampled uniformly: RMS = A / sqrt(2) exactly; a constant: |c|;
    # a step at 5 s counted only from t_from on.
    t = np.arange(20_000) * DT
    amplitude = np.array([0.2, 0.05, 0.0, 0.0])
    error = amplitude * np.sin(2 * np.pi * 2.0 * t)[:, None]
    error[:, 2] = -0.03
    error[:, 3] = np.where(t < 5.0, 1.0, 0.01)
    r = _arm(t, error)
    whole = r.rmse()
    np.testing.assert_allclose(whole[:3], [0.2 / np.sqrt(2), 0.05 / np.sqrt(2), 0.03], rtol=1e-12)
    np.testing.assert_allclose(whole[3], np.sqrt(0.25 * 1.0 + 0.75 * 1e-4), rtol=1e-12)
    steady = r.rmse(5.0)
    np.testing.assert_allclose(steady[3], 0.01, rtol=1e-12)
    with pytest.raises(ValueError, match="t_from"):
        r.rmse(100.0)
    # Tracking.rmse: one row per method, one column per joint, from STEADY_FROM on.
    tr = paper002.Tracking(
        results={"M1": r, "M2": _arm(t, 0.5 * error)},
        bounds={},
        nominal_scale=1.0,
        nodes=0,
    )
    table = tr.rmse()
    assert list(table.index) == ["M1", "M2"] and list(table.columns) == list(paper002.JOINTS)
    np.testing.assert_allclose(table.loc["M1"], r.rmse(paper002.STEADY_FROM), rtol=1e-15)
    np.testing.assert_allclose(table.loc["M2"], 0.5 * table.loc["M1"], rtol=1e-12)
