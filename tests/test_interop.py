"""exoctl next to python-control and MuJoCo (``exoctl.interop``, issue 16).

python-control: a linearised loop as a ``StateSpace`` whose poles, frequency response, margins
and DC gain are checked against plain NumPy on the same ``A, B, C, D``.

MuJoCo: the MJCF generated from an arm's DH table and the URDF compiled by MuJoCo give the
same ``M(q)`` and ``C(q, qd) qd + g(q)`` as ``exoctl.SerialArm`` at random states (1e-8
relative: that validates the generated model), and M1 driven through ``step(t, y, reference)``
on the MuJoCo model tracks the same trajectory as exoctl's own ``simulate_arm``. Both loops are
explicit RK4 at 1 ms with the torque held over the step, so the only difference is rounding in
two implementations of the rigid-body dynamics (about 1e-14 per evaluation); over 20,000 steps
of a stable loop it stays below 1e-9 rad (measured: 9e-13 rad over 20 s).

Both tools are in the ``test`` extra; each part skips cleanly where its tool is missing.
"""

from __future__ import annotations

import math
import runpy
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import exoctl
from exoctl import SerialArm
from exoctl.arm import Q0_PAPER, simulate_arm
from exoctl.controllers import PdGravity, m1

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "urdf"
STABLE_GAINS: dict[str, Any] = {
    "kp": [209.4915, 8.9701],
    "kd": [0.3, 0.0],
}  # test_simulate's damped PD+G


def assert_relative(got: Any, want: Any, tol: float) -> None:
    """Equal to ``tol`` relative to the largest entry (at least 1)."""
    want = np.asarray(want, dtype=float)
    scale = max(1.0, float(np.abs(want).max()))
    np.testing.assert_allclose(got, want, rtol=0.0, atol=tol * scale)


# --- python-control ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def stable_loop() -> exoctl.Linearization:
    lin = exoctl.linearize(exoctl.SeaLeg(), PdGravity(**STABLE_GAINS), exoctl.GaitReference())
    assert lin.stable  # a margin and a DC gain need a stable loop
    return lin


def test_statespace_poles_are_the_eigenvalues_of_a(stable_loop: exoctl.Linearization) -> None:
    ct = pytest.importorskip("control")
    sys_ = stable_loop.to_statespace()
    assert isinstance(sys_, ct.StateSpace) and ct.isctime(sys_)
    assert (sys_.nstates, sys_.ninputs, sys_.noutputs) == (8, 2, 8)
    np.testing.assert_array_equal(sys_.A, stable_loop.jacobian)
    poles = np.sort_complex(sys_.poles())
    want = np.sort_complex(np.linalg.eigvals(stable_loop.jacobian))
    np.testing.assert_allclose(poles, want, rtol=1e-9, atol=1e-9)
    # B is the motor-torque input of paper 001's eq. (1): 1 / J on the motor accelerations.
    b = stable_loop.input_matrix
    assert b is not None
    j = exoctl.SeaLeg().params.j
    np.testing.assert_allclose(b[6:, :], np.diag([1.0 / j[0], 1.0 / j[1]]), rtol=1e-12)
    assert not np.any(b[:6])


def test_statespace_bode_margin_and_dc_gain(stable_loop: exoctl.Linearization) -> None:
    ct = pytest.importorskip("control")
    a, b = stable_loop.jacobian, stable_loop.input_matrix
    assert b is not None
    c = np.eye(8)[:2]  # the link angles
    d = np.array([[0.0, 0.0], [0.0, 1e-3]])
    sys_ = stable_loop.to_statespace(C=c, D=d)
    # Frequency response (what a Bode plot draws) against C (jwI - A)^-1 B + D.
    omega = np.array([0.1, 1.0, 10.0, 100.0, 1000.0])
    response = ct.frequency_response(sys_, omega)
    for k, w in enumerate(omega):
        want = c @ np.linalg.solve(1j * w * np.eye(8) - a, b) + d
        np.testing.assert_allclose(np.asarray(response.complex)[:, :, k], want, rtol=1e-9)
    mag = np.asarray(ct.frequency_response(sys_[0, 0], omega).magnitude).ravel()
    np.testing.assert_allclose(mag, np.abs(np.asarray(response.complex)[0, 0]), rtol=1e-9)
    # A margin: the hip channel scaled so that it crosses 0 dB; at the crossover |G| = 1.
    hip = sys_[0, 0] * (1.0 / float(np.max(mag)) * 10.0)
    gm, pm, wcg, wcp = ct.margin(hip)
    assert np.isfinite(pm) and wcp > 0
    assert abs(abs(complex(hip(1j * wcp))) - 1.0) < 1e-6
    # DC gain -C A^-1 B + D. The knee-to-hip entry is zero up to round-off (6e-19 against
    # entries of 1e-1), where python-control's solve and NumPy's differ in the third digit; an
    # absolute floor at 1e-12 of the largest entry keeps the check relative for the others.
    want = -c @ np.linalg.solve(a, b) + d
    np.testing.assert_allclose(
        ct.dcgain(sys_), want, rtol=1e-9, atol=1e-12 * float(np.abs(want).max())
    )


def test_sampled_loop_is_a_discrete_statespace_given_b() -> None:
    ct = pytest.importorskip("control")
    lin = exoctl.linearize(
        exoctl.SeaLeg(),
        PdGravity(**STABLE_GAINS),
        exoctl.GaitReference(),
        control_period=1e-3,
        dt=1e-4,
    )
    assert lin.input_matrix is None
    with pytest.raises(ValueError, match="^B: a sampled loop"):
        lin.to_statespace()
    b = np.zeros((8, 1))
    b[6, 0] = 1.0
    sys_ = lin.to_statespace(B=b, C=np.eye(8)[:1])
    assert ct.isdtime(sys_, strict=True) and sys_.dt == pytest.approx(1e-3)
    np.testing.assert_allclose(
        np.sort_complex(sys_.poles()), np.sort_complex(lin.eigenvalues), rtol=1e-9, atol=1e-12
    )


def test_statespace_refusals_name_the_argument(stable_loop: exoctl.Linearization) -> None:
    pytest.importorskip("control")
    with pytest.raises(ValueError, match=r"^B: expected a \(8 x any\) matrix"):
        stable_loop.to_statespace(B=np.ones((7, 2)))
    with pytest.raises(ValueError, match="^C: must be finite"):
        stable_loop.to_statespace(C=np.full((1, 8), np.nan))
    with pytest.raises(ValueError, match=r"^C: expected a \(any x 8\) matrix"):
        stable_loop.to_statespace(C=np.ones(8))
    with pytest.raises(ValueError, match=r"^D: expected a \(8 x 2\) matrix"):
        stable_loop.to_statespace(D=np.ones((2, 2)))
    with pytest.raises(TypeError, match="^B: expected a matrix"):
        stable_loop.to_statespace(B=[["x"] * 2] * 8)


def test_missing_python_control_names_the_extra(
    stable_loop: exoctl.Linearization, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(ImportError, match=r"'control'.*exoctl\[interop\]"):
        stable_loop.to_statespace()


# --- MuJoCo -----------------------------------------------------------------------------


def _random_states(n: int, dof: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-math.pi, math.pi, dof), rng.uniform(-3.0, 3.0, dof)) for _ in range(n)]


def check_dynamics(model: Any, arm: SerialArm, seed: int, tol: float = 1e-8) -> None:
    from exoctl.interop import mujoco as xm

    assert model.nv == arm.dof
    for q, qd in _random_states(20, arm.dof, seed):
        mass, bias = xm.dynamics(model, q, qd)
        assert_relative(mass, arm.mass_matrix(q), tol)
        assert_relative(bias, arm.coriolis(q, qd) + arm.gravity(q), tol)


def dh_arm() -> SerialArm:
    """Three links with every DH parameter non-zero (offsets too) and a tilted gravity."""
    rows = [
        {"a": 0.0, "alpha": 0.0, "d": 0.2, "offset": 0.3, "mass": 2.0},
        {"a": 0.1, "alpha": -1.2, "d": 0.05, "offset": -0.7, "mass": 1.5},
        {"a": 0.35, "alpha": 0.9, "d": -0.04, "offset": 1.1, "mass": 0.8},
    ]
    links: list[dict[str, Any]] = []
    for k, row in enumerate(rows):
        inertia = np.diag([0.02, 0.03, 0.04]) * (k + 1) + 0.002 * np.array(
            [[0, 1, -1], [1, 0, 0.5], [-1, 0.5, 0]]
        )
        links.append({**row, "com": [0.05 * k, -0.02, 0.1], "inertia": inertia})
    return SerialArm.from_dh(links, convention="modified", gravity=[1.0, -2.0, -9.5])


@pytest.mark.parametrize("name", ["panda4", "mass_scale_0.8", "dh_three_links"])
def test_generated_mjcf_has_the_arms_dynamics(name: str) -> None:
    pytest.importorskip("mujoco")
    from exoctl.interop import mujoco as xm

    arm = {"panda4": SerialArm(), "mass_scale_0.8": SerialArm(0.8), "dh_three_links": dh_arm()}[
        name
    ]
    text = xm.mjcf(arm)
    assert text.count("<joint ") == arm.dof and 'integrator="RK4"' in text
    check_dynamics(xm.model_from_arm(arm), arm, seed=len(name))


@pytest.mark.parametrize(
    ("urdf", "base", "tip", "floor"),
    [
        ("panda.urdf", "panda_link0", "panda_link8", {}),
        ("double_pendulum.urdf", "base_link", "link2", {}),
        # The hip's massless virtual links need MuJoCo's mass floor (min_mass, min_inertia).
        ("human.urdf", "middle_pelvis", "left_foot", {"min_mass": 1e-12, "min_inertia": 1e-14}),
    ],
)
def test_urdf_in_mujoco_has_the_arms_dynamics(
    urdf: str, base: str, tip: str, floor: dict[str, float]
) -> None:
    pytest.importorskip("mujoco")
    from exoctl.interop import mujoco as xm

    arm = SerialArm.from_urdf(FIXTURES / urdf, base=base, tip=tip)
    model = xm.model_from_urdf(FIXTURES / urdf, arm, base=base, **floor)
    check_dynamics(model, arm, seed=arm.dof)


EQ44: dict[str, Any] = {
    "period": 2.0 * math.pi,
    "offset": Q0_PAPER,
    "cos": (0.3, 0.0, -0.3, 0.3),
    "sin": (0.1, 0.1, 0.1, 0.0),
}


def test_m1_in_a_mujoco_device_loop_tracks_like_simulate_arm() -> None:
    pytest.importorskip("mujoco")
    from exoctl.interop import mujoco as xm

    arm = SerialArm()
    model = xm.model_from_arm(arm, timestep=1e-3)
    run = xm.run_device_loop(
        model,
        m1(),
        lambda t: xm.fourier_rows(t, **EQ44),
        duration=20.0,
        q0=Q0_PAPER,
        u_limit=85.0,
    )
    own = simulate_arm(m1(), plant=arm, duration=20.0, dt=1e-3)
    assert own.status == "completed" and run.t.shape == own.t.shape == (20001,)
    np.testing.assert_allclose(run.t, own.t, rtol=0.0, atol=1e-9)
    # The reference the device loop computed is the run's eq. (44).
    np.testing.assert_allclose(
        [xm.fourier_rows(t, **EQ44)[0] for t in own.t[::500]], own.q_ref[::500], atol=1e-12
    )
    assert np.max(np.abs(run.q - own.q)) < 1e-9  # rad (see the module docstring)
    assert np.max(np.abs(run.qd - own.qd)) < 1e-8  # rad/s
    assert np.max(np.abs(run.u[:-1] - own.u[:-1])) < 1e-7  # N m (kp 135, kd 62 times the gaps)
    rmse = np.sqrt(np.mean((run.q - own.q_ref) ** 2, axis=0))
    np.testing.assert_allclose(rmse, own.rmse(), rtol=1e-6)
    assert np.all(run.step_seconds > 0)


class _NumpyPdGravity:
    """PD + gravity compensation written in NumPy, the gravity from an exoctl arm: a stand-in
    for a law of any joint count (paper 002's M1 takes 4 joints on this branch)."""

    def __init__(self, arm: SerialArm, kp: np.ndarray, kd: np.ndarray) -> None:
        self.arm, self.kp, self.kd, self.n = arm, kp, kd, arm.dof

    def step(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        n = self.n
        return -self.kp * (y[:n] - r[0]) - self.kd * (y[n:] - r[1]) + self.arm.gravity(y[:n])


def test_panda7_from_its_urdf_in_a_mujoco_device_loop_matches_rk4_of_the_arm() -> None:
    """The 7-joint Panda compiled by MuJoCo from its URDF, driven at 1 kHz, against explicit
    RK4 (Python) of ``SerialArm.derivative`` with the same held torques: the same scheme, so
    again only rounding separates them (measured: 7e-14 rad over 2 s)."""
    pytest.importorskip("mujoco")
    from exoctl.interop import mujoco as xm

    arm = SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")
    model = xm.model_from_urdf(FIXTURES / "panda.urdf", arm, base="panda_link0")
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])
    inertia = np.diag(arm.mass_matrix(q0))  # 20 rad/s, critically damped, per joint
    kp, kd = inertia * 20.0**2, 2.0 * inertia * 20.0
    wave = {"period": 2.0, "offset": q0, "cos": np.zeros(7), "sin": np.full(7, 0.2)}

    def ref(t: float) -> np.ndarray:
        return xm.fourier_rows(t, **wave)

    run = xm.run_device_loop(model, _NumpyPdGravity(arm, kp, kd), ref, duration=2.0, q0=q0)
    law, dt = _NumpyPdGravity(arm, kp, kd), 1e-3
    x, q = np.concatenate([q0, np.zeros(7)]), [q0]
    for k in range(2000):
        tau = law.step(k * dt, x, ref(k * dt))
        k1 = arm.derivative(x, tau)
        k2 = arm.derivative(x + 0.5 * dt * k1, tau)
        k3 = arm.derivative(x + 0.5 * dt * k2, tau)
        k4 = arm.derivative(x + dt * k3, tau)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        q.append(x[:7])
    assert np.max(np.abs(run.q - np.array(q))) < 1e-9
    error = run.q - np.array([ref(t)[0] for t in run.t])
    assert np.all(np.sqrt(np.mean(error**2, axis=0)) < 0.05)  # rad (measured at most 0.02)


def test_the_mujoco_example_runs() -> None:
    pytest.importorskip("mujoco")
    example = runpy.run_path(str(ROOT / "examples" / "mujoco_device_loop.py"))
    result = example["compare"](duration=1.0)
    assert result["max_dq"] < 1e-9


def test_mujoco_refusals_name_the_argument(tmp_path: Path) -> None:
    pytest.importorskip("mujoco")
    from exoctl.interop import mujoco as xm

    panda = SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")
    with pytest.raises(ValueError, match="^arm: its joints are placements"):
        xm.mjcf(panda)
    with pytest.raises(TypeError, match="^arm: expected an exoctl.SerialArm"):
        xm.mjcf("panda")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^timestep"):
        xm.mjcf(SerialArm(), timestep=-1e-3)
    with pytest.raises(ValueError, match="^arm: not read from a URDF"):
        xm.model_from_urdf(FIXTURES / "panda.urdf", SerialArm(), base="panda_link0")
    with pytest.raises(ValueError, match="^base: no link 'nowhere'"):
        xm.model_from_urdf(FIXTURES / "panda.urdf", panda, base="nowhere")
    with pytest.raises(ValueError, match="^urdf: cannot read"):
        xm.model_from_urdf(tmp_path / "missing.urdf", panda, base="panda_link0")
    with pytest.raises(ValueError, match="^arm: joints .* are not in the URDF"):
        pendulum = FIXTURES / "double_pendulum.urdf"
        xm.model_from_urdf(pendulum, panda, base="base_link")
    with pytest.raises(ValueError, match="^min_mass"):
        xm.model_from_urdf(FIXTURES / "panda.urdf", panda, base="panda_link0", min_mass=-1.0)
    model = xm.model_from_arm(SerialArm())
    with pytest.raises(ValueError, match=r"^q: expected shape \(4,\)"):
        xm.dynamics(model, np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="^qd: must be finite"):
        xm.dynamics(model, np.zeros(4), [0.0, np.nan, 0.0, 0.0])
    ref = lambda t: xm.fourier_rows(t, **EQ44)  # noqa: E731
    with pytest.raises(ValueError, match="^q0"):
        xm.run_device_loop(model, m1(), ref, duration=1.0, q0=[0.0, 0.0])
    with pytest.raises(ValueError, match="^duration"):
        xm.run_device_loop(model, m1(), ref, duration=0.0, q0=Q0_PAPER)
    with pytest.raises(ValueError, match="^u_limit"):
        xm.run_device_loop(model, m1(), ref, duration=1.0, q0=Q0_PAPER, u_limit=-5.0)


def test_missing_mujoco_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from exoctl.interop import mujoco as xm

    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(ImportError, match=r"'mujoco'.*exoctl\[interop\]"):
        xm.model_from_arm(SerialArm())
