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
