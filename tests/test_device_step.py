"""The device loop's ``controller.step(t, y, reference, *, out=None)`` through Python.

C-contiguous float64 arrays are read in place (the fast path); every other array-like takes
the general conversion. Both paths give the same bits, and ``out=`` (a caller-owned result
array) gives the same values as a new array. Every refusal names its argument, and a refused
call leaves the law's state as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from exoctl import ChainLaw, SeaChain, SerialArm
from exoctl.controllers import ALL, ArmPdGravity, PrescribedPerformance


def _dh_arm(n: int) -> SerialArm:
    """An n-joint modified-DH arm (alternating +-90 degree twists), as the benchmark's."""
    return SerialArm.from_dh(
        [
            {
                "a": 0.0 if k == 0 else 0.1,
                "alpha": 0.0 if k == 0 else (np.pi / 2 if k % 2 else -np.pi / 2),
                "d": 0.3,
                "mass": 2.0,
                "com": [0.0, 0.0, 0.15],
                "inertia": [0.02, 0.0, 0.0, 0.02, 0.0, 0.005],
            }
            for k in range(n)
        ]
    )


def _chain(n: int) -> SeaChain:
    return SeaChain(
        _dh_arm(n), stiffness=3000.0, motor_inertia=0.02, motor_damping=5.0, torque_limit=80.0
    )


# (name, factory of a fresh law, joints, state size)
LAWS: list[tuple[str, Callable[[], Any], int, int]] = [
    *[(f"paper001-{name}", cls.paper, 2, 8) for name, cls in ALL.items()],
    *[(f"m1-{n}", lambda n=n: ArmPdGravity(model=_dh_arm(n)), n, 2 * n) for n in (1, 4, 7)],
    *[
        (f"m3-{n}", lambda n=n: PrescribedPerformance("predefined", model=_dh_arm(n)), n, 2 * n)
        for n in (2, 7)
    ],
    *[
        (f"chain-pd-{n}", lambda n=n: ChainLaw.pd_gravity(_chain(n), kp=300.0, kd=5.0), n, 4 * n)
        for n in (1, 3, 7)
    ],
    *[
        (f"chain-pid-{n}", lambda n=n: ChainLaw.pid(_chain(n), kp=300.0, ki=50.0, kd=5.0), n, 4 * n)
        for n in (2, 7)
    ],
]
IDS = [name for name, *_ in LAWS]


def _samples(n: int, nx: int, steps: int = 25) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """States near a sinusoidal reference (the state's second half mirrors the first, as a
    SEA's motor side does its link), with rows q, qd, qdd."""
    rng = np.random.default_rng(5)
    out = []
    for k in range(steps):
        t = 1e-3 * k
        q = 0.3 * np.sin(t + np.arange(n))
        qd = 0.3 * np.cos(t + np.arange(n))
        y = np.resize(np.concatenate([q, qd]), nx) + 1e-3 * rng.standard_normal(nx)
        out.append((t, y, np.stack([q, qd, -q])))
    return out


def _forms(y: np.ndarray, r: np.ndarray) -> list[tuple[Any, Any]]:
    """The same values as the fast path's arrays and as the general path's inputs."""
    y_strided = np.empty(2 * y.size)
    y_strided[::2] = y
    return [
        (y, r),  # C-contiguous float64: read in place
        (y.tolist(), r.tolist()),  # lists
        (y_strided[::2], np.asfortranarray(r)),  # a strided view, a Fortran-ordered array
        (y.astype(">f8"), r.astype(">f8")),  # big-endian float64
        (y.astype(np.float32).astype(np.float64) * 0 + y, r.tolist()),  # a fresh array
    ]


@pytest.mark.parametrize(("name", "make", "n", "nx"), LAWS, ids=IDS)
def test_every_input_form_and_out_give_the_same_bits(
    name: str, make: Callable[[], Any], n: int, nx: int
) -> None:
    samples = _samples(n, nx)
    reference = make()
    expected = [reference.step(t, y, r) for t, y, r in samples]
    assert all(u.shape == (n,) and u.dtype == np.float64 for u in expected)
    assert np.ptp(np.stack(expected)) > 0.0  # the law does something on these samples
    for form in range(len(_forms(*samples[0][1:]))):
        law = make()
        got = [law.step(t, *_forms(y, r)[form]) for t, y, r in samples]
        np.testing.assert_array_equal(np.stack(got), np.stack(expected), err_msg=f"form {form}")
    law, out = make(), np.full(n, np.nan)
    for (t, y, r), u in zip(samples, expected, strict=True):
        res = law.step(t, y, r, out=out)
        assert res is out
        np.testing.assert_array_equal(out, u)
    law = make()  # out= None is the default
    np.testing.assert_array_equal(law.step(*samples[0], out=None), expected[0])


@pytest.mark.parametrize(("name", "make", "n", "nx"), LAWS[5:8], ids=IDS[5:8])
def test_out_may_alias_the_state(name: str, make: Callable[[], Any], n: int, nx: int) -> None:
    """The inputs are copied before ``out`` is written: ``out`` may be a view of ``y``."""
    t, y, r = _samples(n, nx)[3]
    expected = make().step(t, y, r)
    y2 = y.copy()
    res = make().step(t, y2, r, out=y2[:n])
    np.testing.assert_array_equal(res, expected)
    np.testing.assert_array_equal(y2[:n], expected)
    np.testing.assert_array_equal(y2[n:], y[n:])


@pytest.mark.parametrize(("name", "make", "n", "nx"), LAWS, ids=IDS)
def test_refusals_name_the_argument_and_change_nothing(
    name: str, make: Callable[[], Any], n: int, nx: int
) -> None:
    samples = _samples(n, nx)
    t, y, r = samples[2]
    ro = np.zeros(n)
    ro.flags.writeable = False
    bad: list[tuple[dict[str, Any], type[Exception], str]] = [
        ({"out": np.zeros(n, dtype=np.float32)}, TypeError, "out"),
        ({"out": np.zeros(n, dtype=np.int64)}, TypeError, "out"),
        ({"out": [0.0] * n}, TypeError, "out"),
        ({"out": np.zeros((1, n))}, TypeError, "out"),
        ({"out": np.zeros(n + 1)}, ValueError, "out"),
        ({"out": ro}, ValueError, "out"),
        ({"y": np.full(nx, np.nan)}, ValueError, "y"),
        ({"y": np.zeros(nx + 1)}, ValueError, "y"),
        ({"y": np.zeros(nx, dtype=complex)}, TypeError, "y"),
        ({"y": "abc"}, TypeError, "y"),
        ({"reference": np.full((2, n), np.inf)}, ValueError, "reference"),
        ({"reference": np.zeros((2, n + 1))}, ValueError, "reference"),
        ({"reference": np.zeros((6, n))}, ValueError, "reference"),
        ({"reference": np.zeros((0, n))}, ValueError, "reference"),
        ({"reference": np.zeros(n)}, TypeError, "reference"),
        ({"reference": np.zeros((2, n), dtype=complex)}, TypeError, "reference"),
        ({"t": float("nan")}, ValueError, "t"),
        ({"t": 1j}, TypeError, "t"),
        ({"t": "0"}, TypeError, "t"),
    ]
    if n > 1:  # (numpy calls a one-element view contiguous whatever its stride)
        bad.append(({"out": np.zeros(2 * n)[::2]}, ValueError, "out"))
    law, twin = make(), make()
    for k in range(2):  # both past their first call: PID/PPC states and times are live
        law.step(*samples[k])
        twin.step(*samples[k])
    for change, error, arg in bad:
        args = {"t": t, "y": y, "reference": r, **change}
        out = args.pop("out", None)
        with pytest.raises(error, match=rf"^{arg}\b"):
            law.step(args["t"], args["y"], args["reference"], out=out)
    for sample in samples[2:]:  # the refused calls changed nothing
        np.testing.assert_array_equal(law.step(*sample), twin.step(*sample))


def test_time_as_numpy_scalar_or_int_is_the_float() -> None:
    leg_law = ALL["pid"].paper
    t, y, r = _samples(2, 8)[4]
    expected = leg_law().step(t, y, r)
    np.testing.assert_array_equal(leg_law().step(np.float64(t), y, r), expected)
    np.testing.assert_array_equal(leg_law().step(np.float32(0.0), y, r), leg_law().step(0, y, r))
