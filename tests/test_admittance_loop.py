"""exoctl.AdmittanceLoop: paper 002's admittance (3) and CLIK (5) around M1 or M3 on any arm,
stepped from a device loop: a sensed force moves the task point to the admittance's
equilibrium; the Panda's seven joints under M3 hold still without a force; bad input names the
argument."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

import exoctl
from exoctl.controllers import ArmPdGravity, PrescribedPerformance

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"


def _planar_arm() -> exoctl.SerialArm:
    """Two links in the base X-Y plane (modified DH, joint axes z, gravity -y)."""
    links = [
        {
            "a": a,
            "alpha": 0.0,
            "d": 0.0,
            "mass": m,
            "com": (lc, 0.0, 0.0),
            "inertia": 0.02 * np.eye(3),
        }
        for a, m, lc in ((0.0, 2.0, 0.2), (0.4, 1.5, 0.15))
    ]
    return exoctl.SerialArm.from_dh(links, gravity=(0.0, -9.81, 0.0), tool=(0.35, 0.0, 0.0))


Q0 = np.array([-0.9, 1.2])


def _run(
    loop: exoctl.AdmittanceLoop, arm: exoctl.SerialArm, force: NDArray[np.float64], seconds: float
) -> NDArray[np.float64]:
    """Steps ``loop`` at 1 kHz on ``arm`` (RK4, torque held), starting at rest at Q0; returns
    the final state."""
    h = 1e-3
    x = np.concatenate([Q0, np.zeros(2)])
    for k in range(round(seconds / h)):
        tau = loop.step(k * h, x, force)
        k1 = arm.derivative(x, tau)
        k2 = arm.derivative(x + 0.5 * h * k1, tau)
        k3 = arm.derivative(x + 0.5 * h * k2, tau)
        k4 = arm.derivative(x + h * k3, tau)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def _task_point(arm: exoctl.SerialArm, q: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(arm.forward_kinematics(q)[0][:2])


def test_a_sensed_force_settles_the_task_point_at_the_admittance_equilibrium() -> None:
    arm = _planar_arm()
    pd = ArmPdGravity(model=arm, kp=400.0, kd=40.0, tau_max=80.0)
    loop = exoctl.AdmittanceLoop(
        arm, pd, mass=2.0, damping=40.0, stiffness=200.0, clik_gain=1000.0, q0=Q0
    )
    assert loop.dof == 2
    start = _task_point(arm, Q0)
    np.testing.assert_array_equal(loop.rest_point, start)
    force = np.array([4.0, -2.0])
    x = _run(loop, arm, force, 3.0)
    expected = start + force / 200.0
    np.testing.assert_allclose(loop.x_c, expected, atol=1e-9)
    np.testing.assert_allclose(_task_point(arm, x[:2]), expected, atol=1e-5)
    np.testing.assert_allclose(_task_point(arm, loop.q_c), expected, atol=1e-6)
    loop.reset()
    np.testing.assert_array_equal(loop.x_c, start)


def test_a_rest_point_elsewhere_pulls_the_arm_there() -> None:
    arm = _planar_arm()
    target = _task_point(arm, Q0) + np.array([-0.05, 0.03])
    loop = exoctl.AdmittanceLoop(
        arm,
        ArmPdGravity(model=arm, kp=400.0, kd=40.0),
        mass=2.0,
        damping=40.0,
        stiffness=200.0,
        clik_gain=1000.0,
        q0=Q0,
        rest_point=target,
    )
    x = _run(loop, arm, np.zeros(2), 3.0)
    np.testing.assert_allclose(_task_point(arm, x[:2]), target, atol=1e-5)


def test_the_panda_under_m3_in_an_admittance_loop() -> None:
    arm = exoctl.SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])
    m3 = PrescribedPerformance(model=arm.scaled(0.8))
    loop = exoctl.AdmittanceLoop(arm, m3, mass=1.0, damping=80.0, clik_gain=50.0, q0=q0)
    assert loop.dof == 7
    y = np.concatenate([q0, np.zeros(7)])
    # No force: the commanded point stays where it started and M3 holds the arm (its torque is
    # the gravity of the nominal model plus its feedback, all finite).
    for k in range(20):
        tau = loop.step(k * 1e-3, y, np.zeros(2))
        assert tau.shape == (7,) and np.all(np.isfinite(tau))
    np.testing.assert_allclose(loop.x_c, arm.forward_kinematics(q0)[0][:2], atol=1e-12)


def test_admittance_loop_refusals_name_the_argument() -> None:
    arm = _planar_arm()
    pd = ArmPdGravity(model=arm, kp=400.0, kd=40.0)
    ok = {"mass": 2.0, "damping": 40.0, "clik_gain": 1000.0, "q0": Q0}
    with pytest.raises(ValueError, match="inner"):
        exoctl.AdmittanceLoop(arm, ArmPdGravity(), **ok)  # a 4-joint law on a 2-joint arm
    with pytest.raises(TypeError, match="inner"):
        exoctl.AdmittanceLoop(arm, "pd", **ok)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="q0"):
        exoctl.AdmittanceLoop(arm, pd, **{**ok, "q0": np.zeros(3)})
    with pytest.raises(ValueError, match="stiffness"):
        exoctl.AdmittanceLoop(arm, pd, **ok, stiffness=-1.0)
    with pytest.raises(ValueError, match="mass"):
        exoctl.AdmittanceLoop(arm, pd, **{**ok, "mass": 0.0})
    with pytest.raises(ValueError, match="damping"):
        exoctl.AdmittanceLoop(arm, pd, **{**ok, "damping": [1.0, 2.0, 3.0]})
    with pytest.raises(ValueError, match="period"):
        exoctl.AdmittanceLoop(arm, pd, **ok, period=0.0)
    with pytest.raises(ValueError, match="clik_gain"):
        exoctl.AdmittanceLoop(arm, pd, **{**ok, "clik_gain": float("nan")})
    with pytest.raises(ValueError, match="rest_point"):
        exoctl.AdmittanceLoop(arm, pd, **ok, rest_point=[np.inf, 0.0])
    loop = exoctl.AdmittanceLoop(arm, pd, **ok)
    with pytest.raises(ValueError, match="y"):
        loop.step(0.0, np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="force"):
        loop.step(0.0, np.zeros(4), [np.nan, 0.0])
    with pytest.raises(ValueError, match="t"):
        loop.step(np.inf, np.zeros(4), np.zeros(2))


def test_step_into_a_callers_array_gives_the_same_bits_and_a_refused_out_changes_nothing() -> None:
    arm = _planar_arm()

    def make() -> exoctl.AdmittanceLoop:
        pd = ArmPdGravity(model=arm, kp=400.0, kd=40.0, tau_max=80.0)
        return exoctl.AdmittanceLoop(
            arm, pd, mass=2.0, damping=40.0, stiffness=200.0, clik_gain=1000.0, q0=Q0
        )

    plain, into = make(), make()
    out = np.empty(2)
    y = np.concatenate([Q0, [0.1, -0.2]])
    for k in range(5):
        force = np.array([4.0, -2.0 + k])
        want = plain.step(k * 1e-3, y, force)
        got = into.step(k * 1e-3, y, force, out=out)
        assert got is out
        np.testing.assert_array_equal(out, want)
    before = into.x_c.copy()
    with pytest.raises(ValueError, match="out"):
        into.step(0.005, y, [0.0, 0.0], out=np.empty(3))
    with pytest.raises(TypeError, match="out"):
        into.step(0.005, y, [0.0, 0.0], out=np.empty(2, dtype=np.float32))
    with pytest.raises(ValueError, match="out"):
        into.step(0.005, y, [0.0, 0.0], out=np.empty(4)[::2])
    np.testing.assert_array_equal(into.x_c, before)
    np.testing.assert_array_equal(
        into.step(0.005, y, [1.0, 1.0], out=out), plain.step(0.005, y, [1.0, 1.0])
    )
