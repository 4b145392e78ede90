"""Bad input raises ValueError/TypeError naming the argument; nothing panics."""

from __future__ import annotations

import numpy as np
import pytest

import exoctl
from exoctl import metrics
from exoctl.controllers import PdGravity


def sim(leg, gait, **kw):
    args = {"duration": 0.1, "dt": 1e-3}
    args.update(kw)
    return exoctl.simulate(leg, PdGravity.paper(), gait, **args)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"duration": 0.0}, "duration"),
        ({"duration": -1.0}, "duration"),
        ({"duration": float("inf")}, "duration"),
        ({"control_period": 1.5e-3}, "control_period"),
        ({"control_period": 0.0}, "control_period"),
        ({"duration": 0.1005}, "duration"),
        ({"x0": np.zeros(7)}, "x0"),
        ({"x0": np.full(8, np.nan)}, "x0"),
        ({"u_limit": -1.0}, "u_limit"),
        ({"u_limit": [1.0, 2.0, 3.0]}, "u_limit"),
        ({"log_every": 0}, "log_every"),
    ],
)
def test_simulate_rejects_bad_arguments(leg, gait, kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        sim(leg, gait, **kwargs)


def test_simulate_rejects_wrong_types(leg, gait) -> None:
    with pytest.raises(TypeError, match="plant"):
        exoctl.simulate("leg", PdGravity.paper(), gait, duration=0.1)
    with pytest.raises(TypeError, match="controller"):
        exoctl.simulate(leg, object(), gait, duration=0.1)
    with pytest.raises(TypeError, match="reference"):
        exoctl.simulate(leg, PdGravity.paper(), [0, 1], duration=0.1)
    with pytest.raises(TypeError, match="duration"):
        exoctl.simulate(leg, PdGravity.paper(), gait, duration="1")
    with pytest.raises(TypeError, match="log_every"):
        sim(leg, gait, log_every=1.5)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"m1": -1.0}, "m1"),
        ({"j": 0.0}, "j"),
        ({"k": [1.0, float("nan")]}, "k"),
        ({"k": [1.0, 2.0, 3.0]}, "k"),
        ({"l1": 0.0}, "l1"),
        ({"tau_rated": 0.0}, "tau_rated"),
        ({"mass": 3.0}, "mass"),
        ({"human": {"thigh_mass": -1.0}}, "thigh_mass"),
        ({"human": {"calf": 1.0}}, "human"),
    ],
)
def test_sea_leg_rejects_bad_parameters(kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        exoctl.SeaLeg(**kwargs)


def test_sea_leg_methods_check_shapes(leg) -> None:
    with pytest.raises(ValueError, match="q"):
        leg.mass_matrix([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="qd"):
        leg.coriolis_matrix([0.1, 0.2], [np.inf, 0.0])
    with pytest.raises(ValueError, match="x"):
        leg.derivative(np.zeros(6), [0.0, 0.0])
    with pytest.raises(ValueError, match="tau"):
        leg.derivative(np.zeros(8), [0.0, np.nan])
    with pytest.raises(TypeError, match="q"):
        leg.gravity("hip")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"period": 0.0}, "period"),
        ({"period": -6.2}, "period"),
        ({"harmonics": 0}, "harmonics"),
        ({"harmonics": 40}, "harmonics"),
        ({"convention": "sideways"}, "convention"),
        ({"amplitude_scale": float("nan")}, "amplitude_scale"),
    ],
)
def test_gait_reference_rejects_bad_arguments(kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        exoctl.GaitReference(**kwargs)


def test_fourier_reference_checks_shapes() -> None:
    with pytest.raises(ValueError, match="cos"):
        exoctl.GaitReference.fourier(1.0, [0, 0], np.zeros((3, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="sin"):
        exoctl.GaitReference.fourier(1.0, [0, 0], np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="t"):
        exoctl.GaitReference().sample([0.0, np.nan])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"kp": -1.0, "kd": 0.0}, "kp"),
        ({"kp": [1.0, 2.0, 3.0], "kd": 0.0}, "kp"),
        ({"kp": 1.0, "kd": np.nan}, "kd"),
        ({"kp": 1.0, "kd": 0.0, "tau_max": 0.0}, "tau_max"),
        ({"kp": 1.0, "kd": 0.0, "motor_damping": -0.1}, "motor_damping"),
    ],
)
def test_pd_gravity_rejects_bad_gains(kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        PdGravity(**kwargs)


def test_controller_step_checks_inputs() -> None:
    c = PdGravity.paper()
    with pytest.raises(ValueError, match="y"):
        c.step(0.0, np.zeros(4), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="reference"):
        c.step(0.0, np.zeros(8), np.zeros((6, 2)))
    with pytest.raises(ValueError, match="t"):
        c.step(np.nan, np.zeros(8), np.zeros((2, 2)))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: metrics.mse([1.0, 2.0], [1.0]), "actual"),
        (lambda: metrics.mse([], []), "reference"),
        (lambda: metrics.mse([[1.0, 2.0]], [[1.0, 2.0]]), "reference"),
        (lambda: metrics.peak_error([1.0, np.nan], [1.0, 2.0]), "reference"),
        (lambda: metrics.jerk_index([0, 1, 2, 3, 4], [0, 1, 2, 3]), "q"),
        (lambda: metrics.jerk_index([0, 1, 2, 2.5, 4], [0, 1, 2, 3, 4]), "t"),
        (lambda: metrics.jerk_index([0, 1, 1, 2, 3], [0, 1, 2, 3, 4]), "t"),
        (lambda: metrics.phase_lag([0, 1, 2], [0, 1, 0], [0, 1, 0], period=0.0), "period"),
        (lambda: metrics.phase_lag([0, 1, 2], [0, 1, 0], [0, 1, 0], 1.0, max_lag=-1), "max_lag"),
        (lambda: metrics.peak_power([1.0, 2.0], [1.0]), "omega"),
        (lambda: metrics.peak_torque([np.inf]), "tau"),
    ],
)
def test_metrics_reject_bad_input(call, name) -> None:
    with pytest.raises(ValueError, match=name):
        call()


def test_errors_are_value_errors_with_a_library_type() -> None:
    assert issubclass(exoctl.InvalidArgumentError, ValueError)
    with pytest.raises(exoctl.InvalidArgumentError):
        exoctl.SeaLeg(m1=-1.0)
