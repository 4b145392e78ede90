"""``SerialArm``'s dynamics methods at the Python boundary: a float64 NumPy vector takes a
fast path (read entry by entry), every other input the general conversion. Both give the same
numbers, and every bad input is still refused naming its argument; the mass matrix from the
composite-rigid-body algorithm equals the one assembled from inverse-dynamics columns
(``M e_j = ID(q, 0, e_j) - G(q)``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from exoctl import NonFiniteError, SerialArm

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"


def panda() -> SerialArm:
    return SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")


def calls(arm: SerialArm) -> dict[str, tuple[Callable[..., Any], tuple[str, ...]]]:
    """Each dynamics method and the names of its vector arguments, in order."""
    return {
        "mass_matrix": (arm.mass_matrix, ("q",)),
        "coriolis": (arm.coriolis, ("q", "qd")),
        "gravity": (arm.gravity, ("q",)),
        "inverse_dynamics": (arm.inverse_dynamics, ("q", "qd", "qdd")),
        "forward_dynamics": (arm.forward_dynamics, ("q", "qd", "tau")),
    }


def test_every_input_form_gives_the_same_numbers() -> None:
    arm = panda()
    rng = np.random.default_rng(5)
    for method, names in calls(arm).values():
        args = [rng.uniform(-2, 2, 7) for _ in names]
        want = method(*args)
        assert isinstance(want, np.ndarray) and want.flags.c_contiguous
        # Lists, float32 and int arrays (the general path), strided views and read-only
        # arrays (the fast path), all the same numbers.
        strided = [np.repeat(a, 2)[::2] for a in args]
        assert not strided[0].flags.c_contiguous
        frozen = [a.copy() for a in args]
        for a in frozen:
            a.flags.writeable = False
        for form in (strided, frozen, [a.tolist() for a in args]):
            np.testing.assert_array_equal(method(*form), want)
        as32 = [a.astype(np.float32) for a in args]
        np.testing.assert_array_equal(method(*as32), method(*[a.astype(float) for a in as32]))
        ints = [np.arange(7) - 3 for _ in names]
        np.testing.assert_array_equal(method(*ints), method(*[a.astype(float) for a in ints]))


def test_bad_vectors_are_refused_naming_the_argument() -> None:
    arm = panda()
    for method, names in calls(arm).values():
        good = [np.full(7, 0.1) for _ in names]
        for k, name in enumerate(names):
            for bad, error in (
                (np.full(6, 0.1), ValueError),
                (np.full((7, 1), 0.1), TypeError),
                (np.array([0.1] * 6 + [np.nan]), NonFiniteError),
                (np.array([0.1] * 6 + [np.inf]), NonFiniteError),
                (np.full(7, 0.1 + 0.1j), TypeError),
                ("q", TypeError),
            ):
                args = list(good)
                args[k] = bad
                with pytest.raises(error, match=name):
                    method(*args)


def test_the_mass_matrix_equals_the_inverse_dynamics_columns() -> None:
    rng = np.random.default_rng(9)
    dh = SerialArm.from_dh(
        [
            {
                "a": 0.1 * k,
                "alpha": (-1) ** k * np.pi / 2,
                "d": 0.2,
                "mass": 1.0 + k,
                "com": [0.02, -0.01, 0.1],
                "inertia": [0.03, 0.001, 0.0, 0.02, -0.002, 0.01],
            }
            for k in range(4)
        ],
        convention="standard",
    )
    pendulum = SerialArm.from_urdf(FIXTURES / "double_pendulum.urdf", base="base_link", tip="link2")
    for arm in (panda(), pendulum, dh):
        n = arm.dof
        zero = np.zeros(n)
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, n)
            m = arm.mass_matrix(q)
            g = arm.gravity(q)
            columns = np.column_stack([arm.inverse_dynamics(q, zero, e) - g for e in np.eye(n)])
            np.testing.assert_allclose(m, columns, rtol=0, atol=1e-12 * np.abs(m).max())
            np.testing.assert_array_equal(m, m.T)
