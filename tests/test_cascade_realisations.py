"""Realisations of the cascades' motor-reference derivatives and the implicit super-twisting
terms (docs/assumptions.md H): bad settings, what the result records, convergence on a smooth
case, and the implicit form's chattering at 1 kHz."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import exoctl
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc, CtSuperTwisting, Pid
from exoctl.studies.paper001_convergence import converged_at

CASCADES = [CtSmc, CtSuperTwisting, BacksteppingSuperTwisting]


@pytest.mark.parametrize("cls", CASCADES)
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"motor_reference": "filter", "bandwidth": 0.0}, "bandwidth"),
        ({"motor_reference": "filter", "bandwidth": -5.0}, "bandwidth"),
        ({"motor_reference": "filter", "reference_order": 4}, "reference_order"),
        ({"motor_reference": "filter", "reference_order": 0}, "reference_order"),
        ({"motor_reference": "levant", "reference_order": 4}, "reference_order"),
        ({"motor_reference": "levant", "lipschitz": 0.0}, "lipschitz"),
        ({"motor_reference": "levant", "lipschitz": float("nan")}, "lipschitz"),
        ({"motor_reference": "spline"}, "motor_reference"),
        ({"motor_reference": "analytic", "bandwidth": 10.0}, "motor_reference"),
    ],
)
def test_bad_realisation_settings_name_the_argument(
    cls: type, kwargs: dict[str, object], name: str
) -> None:
    with pytest.raises(ValueError, match=name):
        cls(**kwargs)


@pytest.mark.parametrize("cls", [CtSuperTwisting, BacksteppingSuperTwisting])
def test_bad_discretisation_settings_name_the_argument(cls: type) -> None:
    with pytest.raises(ValueError, match="period"):
        cls(discretisation="implicit", period=0.0)
    with pytest.raises(ValueError, match="discretisation"):
        cls(discretisation="trapezoidal")
    with pytest.raises(ValueError, match="period"):
        cls(discretisation="explicit", period=1e-3)


def test_defaults_per_law_and_the_setting_records_them() -> None:
    # motor_reference is a typed MotorReference; (kind, order, bandwidth, lipschitz), None
    # where the kind has no such setting.
    def fields(r):
        return (r.kind, r.order, r.bandwidth, r.lipschitz)

    assert fields(CtSmc.paper().motor_reference) == ("analytic", None, None, None)
    assert fields(BacksteppingSuperTwisting.paper().motor_reference) == (
        "analytic",
        None,
        None,
        None,
    )
    assert fields(CtSuperTwisting.paper().motor_reference) == ("filter", 2, 2e4, None)
    law = CtSuperTwisting(motor_reference="levant", reference_order=3, lipschitz=1e5)
    assert fields(law.motor_reference) == ("levant", 3, None, 1e5)
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    res = exoctl.simulate(leg, CtSuperTwisting.paper(), ref, 0.01, dt=5e-6, continuous=True)
    assert "order-2 command filter at 20000 rad/s" in res.setting
    res = exoctl.simulate(leg, BacksteppingSuperTwisting.paper(), ref, 0.01, dt=1e-3)
    assert "analytic" in res.setting
    imp = BacksteppingSuperTwisting(discretisation="implicit", period=1e-3)
    assert imp.discretisation == "implicit"
    assert "implicit super-twisting" in exoctl.simulate(leg, imp, ref, 0.01, dt=1e-3).setting


def test_the_filter_starts_in_steady_state_on_the_motor_reference() -> None:
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    res = exoctl.simulate(leg, CtSuperTwisting.paper(), ref, 1e-3, dt=5e-6, continuous=True)
    # xc = [z (2), hip filter (4), knee filter (4)]: value = motor angle, derivative 0.
    for j, base in enumerate((2, 6)):
        assert res.xc[0, base] == pytest.approx(res.qm[0, j], abs=1e-12)
        assert res.xc[0, base + 1] == 0.0


def _smooth_runs(law: object, dts: list[float]) -> list[list[float]]:
    """MSEp per joint of ``law`` on the ideal plant tracking one slow harmonic (0.2 rad, 2 s
    period) for 0.05 s in continuous time (RK4), from the consistent start, at each dt."""
    leg = exoctl.SeaLeg()
    ref = exoctl.GaitReference.fourier(2.0, offset=[-1.2, -0.3], cos=[[0.2, 0.1]], sin=[[0.0, 0.1]])
    out = []
    for dt in dts:
        res = exoctl.simulate(
            leg,
            law,
            ref,
            0.05,
            dt=dt,
            continuous=True,
            integrator="rk4",
            log_every=max(1, round(1e-4 / dt)),
        )
        assert res.status == "completed"
        m = res.metrics()
        out.append([float(m.loc[j, "mse_pos"]) for j in ("hip", "knee")])
    return out


DTS = [1e-5, 5e-6, 2.5e-6]


def test_analytic_realisation_converges_to_the_exact_answer() -> None:
    """BS-ST-SMC with analytic jets is exact on the ideal model: from the consistent start the
    exact tracking error is zero: MSEp falls towards it by at least 4x per halving of dt
    (measured: 16x, RK4's order) and sits below the floor."""
    mse = _smooth_runs(BacksteppingSuperTwisting(motor_reference="analytic"), DTS)
    for coarse, fine in zip(mse, mse[1:], strict=False):
        assert all(f < c / 4 for c, f in zip(coarse, fine, strict=True)), mse
    assert converged_at(DTS, mse) == DTS[0], mse
    assert max(max(row) for row in mse) < 1e-15, mse


@pytest.mark.parametrize(
    "kwargs",
    [
        {"motor_reference": "filter", "reference_order": 2},
        {"motor_reference": "filter", "reference_order": 3},
    ],
)
def test_filter_realisations_converge_to_a_lag_floor_that_falls_with_bandwidth(
    kwargs: dict[str, object],
) -> None:
    """The command filter's answer is the exact loop plus the filter's lag: each run converges
    in dt, and doubling the bandwidth lowers the converged MSEp (the lag floor)."""
    floors = []
    for bandwidth in (5e3, 1e4):
        mse = _smooth_runs(BacksteppingSuperTwisting(bandwidth=bandwidth, **kwargs), DTS)
        assert converged_at(DTS, mse) == DTS[0], mse
        floors.append(mse[-1])
    assert all(floors[1][j] < 0.5 * floors[0][j] for j in (0, 1)), floors


@pytest.mark.xfail(
    strict=True,
    reason="measured: Levant (order 2, L=1e6) knee MSEp 5.05e-12, 4.43e-12, 4.74e-12 at dt ="
    " 1e-5, 5e-6, 2.5e-6: a floor set by the differentiator's own chattering, which moves by"
    " 12 % on the first halving (the rule asks < 10 %)",
)
def test_levant_realisation_converges_in_dt() -> None:
    mse = _smooth_runs(
        BacksteppingSuperTwisting(motor_reference="levant", reference_order=2, lipschitz=1e6),
        DTS,
    )
    assert converged_at(DTS, mse) is not None, mse


def test_converged_at_rule() -> None:
    dts = [4.0, 2.0, 1.0, 0.5]
    assert converged_at(dts, [[1.0], [1.05], [1.06], [1.061]]) == 4.0
    assert converged_at(dts, [[1.0], [2.0], [2.05], [2.06]]) == 2.0
    assert converged_at(dts, [[1.0], [2.0], [4.0], [8.0]]) is None
    assert converged_at(dts, [[1e-19], [1e-16], [1e-17], [1e-18]]) == 4.0
    assert converged_at(dts, [[float("nan")], [1.0], [1.0], [1.0]]) == 2.0


def test_implicit_super_twisting_removes_the_knee_chatter_at_1khz() -> None:
    """BS-ST-SMC sampled at 1 kHz: the explicit law's knee torque jumps by tens of N m per
    sample; the implicit terms cut the jumps and the jerk index by an order of magnitude."""
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    runs = {
        "explicit": BacksteppingSuperTwisting.paper(),
        "implicit": BacksteppingSuperTwisting(discretisation="implicit", period=1e-3),
    }
    out = {}
    for name, law in runs.items():
        res = exoctl.simulate(leg, law, ref, 6.2, dt=1e-4, control_period=1e-3)
        u = res.u[len(res.u) // 2 :, 1]
        out[name] = (float(np.max(np.abs(np.diff(u)))), res.metrics().loc["knee", "jerk_index"])
    assert out["implicit"][0] < 0.2 * out["explicit"][0], out
    assert out["implicit"][1] < 0.1 * out["explicit"][1], out


def test_convergence_study_keeps_a_failed_runs_numbers_and_says_it_failed() -> None:
    """A run that completes its time but fails as a control run (here PID in continuous time,
    whose hip motor leaves the velocity envelope at 1.77 s) keeps its MSEp in the convergence
    study, so that convergence is judged on its numbers; the study's ``run`` column says it
    failed. Only a diverged run has no MSEp."""
    from exoctl.studies.paper001_convergence import _continuous, _mse, _outcome

    def run(duration: float) -> exoctl.SimulationResult:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", exoctl.RunStatusWarning)
            return exoctl.simulate(
                exoctl.SeaLeg(),
                Pid.paper(),
                exoctl.GaitReference(),
                duration=duration,
                dt=1e-5,
                continuous=True,
                integrator="rk4",
                condition=_continuous("ideal"),
                log_every=10,
            )

    failed, completed = run(2.0), run(1.0)
    assert (failed.status, completed.status) == ("left_envelope", "completed")
    mse = _mse(failed)
    assert all(np.isfinite(mse)) and all(m > 0 for m in mse), mse
    assert _outcome([failed]) == "failed (left_envelope) at every dt"
    assert _outcome([completed, failed]) == "failed (left_envelope) at some dt"
    assert _outcome([completed]) == "completed"
