"""The exception hierarchy: one class per kind of error, argument errors under ValueError."""

from __future__ import annotations

import numpy as np
import pytest

import exoctl
from exoctl import _core


@pytest.mark.parametrize(
    "kind",
    [exoctl.ShapeError, exoctl.NonFiniteError, exoctl.OutOfRangeError, exoctl.TooLargeError],
)
def test_argument_errors_are_invalid_argument_errors(kind: type[Exception]) -> None:
    assert issubclass(kind, exoctl.InvalidArgumentError)
    assert issubclass(kind, ValueError)


def test_a_solver_failure_is_not_an_argument_error() -> None:
    assert issubclass(exoctl.SolverError, RuntimeError)
    assert not issubclass(exoctl.SolverError, ValueError)
    assert issubclass(exoctl.TooLargeError, exoctl.OutOfRangeError)


def test_each_kind_is_raised_where_it_belongs() -> None:
    with pytest.raises(exoctl.OutOfRangeError, match="dt"):
        _core.jerk_index(-1.0, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(exoctl.NonFiniteError, match="reference"):
        _core.mse([0.0, np.nan], [0.0, 1.0])
    with pytest.raises(exoctl.ShapeError, match="x"):
        exoctl.SeaLeg().derivative(np.zeros(3), np.zeros(2))
    with pytest.raises(exoctl.TooLargeError, match="duration|steps"):
        exoctl.simulate(
            exoctl.SeaLeg(),
            exoctl.controllers.PdGravity.paper(),
            exoctl.GaitReference(),
            1e12,
            dt=1e-3,
        )


def _unknown_keyword_calls() -> dict[str, object]:
    """One call per keyword table kind (constructor, run function, dict setting), each with
    the keyword ``bogus`` that no table knows."""
    leg, law, ref = exoctl.SeaLeg(), exoctl.controllers.PdGravity.paper(), exoctl.GaitReference()
    arm, m1 = exoctl.SerialArm(), _core.ArmPdGravity()
    return {
        "Swarm": lambda: _core.Swarm([0.0], [1.0], bogus=1),
        "SeaLeg": lambda: exoctl.SeaLeg(bogus=1.0),
        "TestCondition": lambda: _core.TestCondition("ideal", bogus=1),
        "simulate": lambda: _core.simulate(leg, law, ref, 0.01, 1e-3, bogus=1),
        "simulate.checks": lambda: _core.simulate(leg, law, ref, 0.01, 1e-3, checks={"bogus": 1}),
        "simulate_arm": lambda: _core.simulate_arm(arm, m1, bogus=1),
        "emg_stiffness": lambda: _core.emg_stiffness([0.5], bogus=1),
        "simulate_sit_to_stand": lambda: _core.simulate_sit_to_stand(bogus=1),
        "set_limits": lambda: exoctl.set_limits(bogus=1),
    }


@pytest.mark.parametrize("call", sorted(_unknown_keyword_calls()))
def test_an_unknown_keyword_is_one_error_of_both_conventions(call: str) -> None:
    # Python raises TypeError for an unexpected keyword; the library's argument errors are
    # ValueErrors. UnknownKeywordError is both, raised by every keyword table alike.
    assert issubclass(exoctl.UnknownKeywordError, TypeError)
    assert issubclass(exoctl.UnknownKeywordError, exoctl.InvalidArgumentError)
    with pytest.raises(exoctl.UnknownKeywordError, match="bogus.*known: "):
        _unknown_keyword_calls()[call]()


def test_run_status_is_an_enum_that_equals_its_name() -> None:
    s = exoctl.RunStatus.LEFT_ENVELOPE
    assert s == "left_envelope" and s != "completed" and s.value == "left_envelope"
    assert s == exoctl.RunStatus.LEFT_ENVELOPE and s != exoctl.RunStatus.COMPLETED
    assert str(s) == "left_envelope" and repr(s) == "RunStatus.LEFT_ENVELOPE"
    assert {"left_envelope": 1}[s] == 1  # hashes like its name
    assert (s == 3) is False


def test_a_derivative_that_overflows_is_refused_not_returned() -> None:
    # A finite state far outside the model's range: its derivative overflows to inf/NaN.
    with pytest.raises(exoctl.OutOfRangeError, match="x"):
        exoctl.SeaLeg().derivative([1e200] * 8, [0.0, 0.1])
    with pytest.raises(exoctl.OutOfRangeError, match="x"):
        exoctl.HybridSitToStand().derivative([1e200] * 12, [1e200] * 6)
    with pytest.raises(exoctl.NonFiniteError, match="t"):
        exoctl.SeaLeg().derivative(np.zeros(8), np.zeros(2), t=float("inf"))
