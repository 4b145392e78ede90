"""Paper 002's rigid-arm laws on arms of 1 to 7 joints (issue 16): M1 (PD + G0) and M2/M3
(prescribed performance with neural backstepping) built on any :class:`exoctl.SerialArm`,
stepped one sample at a time (the device loop) and run by :func:`exoctl.simulate_arm` on a
Fourier reference of the arm's joints.

The bounds below were measured in this worktree (``python -m pytest tests/test_arm_laws.py``;
the numbers are in ``docs/assumptions.md``, A) and are set a factor of about 3 above what the
law reaches, so that a regression (a wrong gravity term, a network input of the wrong size, a
joint left out of the loop) fails them.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import exoctl
from exoctl import SerialArm, simulate_arm
from exoctl.controllers import ArmPdGravity, PrescribedPerformance

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"

#: A point-mass-like pendulum swinging about z, gravity along -y: 1 kg at 0.5 m.
PENDULUM_ROW: dict[str, Any] = {
    "a": 0.0,
    "alpha": 0.0,
    "d": 0.0,
    "mass": 1.0,
    "com": [0.5, 0.0, 0.0],
    "inertia": [0.01, 0.0, 0.0, 0.01, 0.0, 0.01],
}
PENDULUM_REFERENCE = {"period": 2.0, "offset": 0.2, "cos": 0.3, "sin": 0.1}

#: A Panda pose away from the joint limits, and a reference about it (every joint moves).
PANDA_HOME = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
PANDA_REFERENCE = {"period": 4.0, "offset": PANDA_HOME, "cos": 0.2, "sin": 0.1}
#: PD gains for the Panda sampled at 1 kHz: the distal joints are light (M_77 ~ 0.007 kg m^2),
#: so paper 002's 62 N m s/rad on them is unstable when sampled (see
#: ``test_paper_m1_gains_on_every_panda_joint_are_unstable_when_sampled``).
PANDA_KP = [400.0, 400.0, 400.0, 400.0, 50.0, 50.0, 20.0]
PANDA_KD = [40.0, 40.0, 40.0, 40.0, 4.0, 4.0, 1.5]


def pendulum() -> SerialArm:
    return SerialArm.from_dh([PENDULUM_ROW], gravity=[0.0, -9.81, 0.0])


def panda() -> SerialArm:
    return SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")


def chain(n: int) -> SerialArm:
    """An ``n``-joint arm from a DH table (the pendulum's link, twisted every other joint)."""
    rows = [dict(PENDULUM_ROW, a=0.0 if i == 0 else 0.3, alpha=0.5 * (i % 2)) for i in range(n)]
    return SerialArm.from_dh(rows)


def quiet_run(*args: Any, **kwargs: Any) -> exoctl.ArmResult:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a status warning fails the test
        return simulate_arm(*args, **kwargs)


# --- tracking ------------------------------------------------------------------------------


def test_pendulum_tracks_under_pd_gravity() -> None:
    arm = pendulum()
    res = quiet_run(arm, ArmPdGravity(model=arm), reference=PENDULUM_REFERENCE, duration=6.0)
    assert res.q.shape == (6001, 1) and res.u.shape == (6001, 1)
    assert res.state_labels == ("q1", "qd1") and res.input_labels == ("tau1",)
    assert res.status == "completed" and res.ppc_status is None
    # measured: 2.4e-3 rad
    assert res.rmse(3.0)[0] < 8e-3


@pytest.mark.parametrize("form", ["predefined", "shifted"])
def test_pendulum_tracks_under_prescribed_performance(form: str) -> None:
    arm = pendulum()
    law = PrescribedPerformance(form, model=arm)
    res = quiet_run(arm, law, reference=PENDULUM_REFERENCE, duration=6.0)
    assert res.status == "completed"
    assert res.ppc_status is not None and res.ppc_status.bound_samples == 0
    # measured: 1.0e-6 rad for both forms (rho_inf = 0.02 is the guaranteed bound)
    assert res.rmse(3.0)[0] < 3e-6
    lo, hi = law.error_bounds(res.t, 0.0)
    late = res.t >= 3.0
    assert np.all((res.error[late, 0] > lo[late]) & (res.error[late, 0] < hi[late]))


def test_panda7_tracks_under_pd_gravity_with_per_joint_gains() -> None:
    arm = panda()
    law = ArmPdGravity(model=arm, kp=PANDA_KP, kd=PANDA_KD)
    res = quiet_run(arm, law, reference=PANDA_REFERENCE, duration=5.0)
    assert res.q.shape == (5001, 7) and res.state_labels[-1] == "qd7"
    assert res.status == "completed"
    # measured per joint: 2.0e-3 1.1e-3 2.3e-3 1.9e-4 1.1e-3 1.1e-3 1.6e-4 rad (t >= 3 s)
    assert np.max(res.rmse(3.0)) < 7e-3


def test_panda7_tracks_under_m3_with_a_mismatched_model() -> None:
    arm = panda()
    law = PrescribedPerformance(model=arm.scaled(0.8))  # nominal masses 20 % low
    res = quiet_run(arm, law, reference=PANDA_REFERENCE, duration=5.0)
    assert res.status == "completed"
    assert res.ppc_status is not None and res.ppc_status.bound_samples == 0
    rmse = res.rmse(3.0)
    # measured per joint: 9e-5 4.2e-4 1.7e-4 2.7e-3 2.7e-4 3.0e-3 3.3e-4 rad; the bound
    # guaranteed after T = 3 s is eta artanh(rho_inf) = rho_inf = 0.02 rad on every joint
    assert np.max(rmse) < 9e-3
    assert np.max(np.abs(res.error[res.t >= 3.0])) < 0.02


def test_paper_m1_gains_on_every_panda_joint_are_unstable_when_sampled() -> None:
    """k_d = 62 on a joint of inertia 0.007 kg m^2 sampled at 1 ms: k_d dt / M_77 ~ 9, far past
    the sampled derivative loop's stability limit (docs/assumptions.md A)."""
    arm = panda()
    with pytest.warns(exoctl.RunStatusWarning):
        res = simulate_arm(arm, ArmPdGravity(model=arm), reference=PANDA_REFERENCE, duration=1.0)
    assert res.status in ("lost_tracking", "left_envelope", "diverged")


# --- gains: broadcast and per joint ---------------------------------------------------------


@pytest.mark.parametrize("n", [1, 3, 7])
def test_broadcast_and_per_joint_gains_give_the_same_run(n: int) -> None:
    arm = chain(n)
    ref = {"period": 3.0, "offset": 0.1, "cos": 0.2}
    runs = []
    for law in (
        ArmPdGravity(model=arm, kp=80.0, kd=8.0),
        ArmPdGravity(model=arm, kp=[80.0] * n, kd=np.full(n, 8.0)),
    ):
        assert law.dof == n
        runs.append(simulate_arm(arm, law, reference=ref, duration=1.0))
    assert np.array_equal(runs[0].q, runs[1].q) and np.array_equal(runs[0].u, runs[1].u)
    law = PrescribedPerformance(model=arm, k1=5.0, k2=[20.0] * n)
    m3_runs = [simulate_arm(arm, law, reference=ref, duration=1.0) for _ in range(2)]
    per_joint = PrescribedPerformance(model=arm, k1=[5.0] * n, k2=20.0)
    scalar = simulate_arm(arm, per_joint, reference=ref, duration=1.0)
    assert np.array_equal(m3_runs[0].q, scalar.q) and np.array_equal(m3_runs[0].u, scalar.u)
    assert np.array_equal(m3_runs[0].q, m3_runs[1].q)


def test_defaults_on_another_arm_are_the_papers_values_on_every_joint() -> None:
    law = PrescribedPerformance(model=chain(3))
    g = law.gains
    for key, value in {"k1": 10.0, "k2": 30.0, "r1": 12.0, "r2": 12.0, "h1": 0.01}.items():
        assert np.array_equal(g[key], np.full(3, value)), key
    assert law.nodes == 7 and law.form == "predefined"
    m1 = ArmPdGravity(model=chain(3))
    assert np.array_equal(m1.gains["kp"], np.full(3, 135.0))
    assert np.array_equal(m1.tau_max, np.full(3, 85.0))
    # the 4-joint arm keeps section IV.A's per-joint gains
    assert np.array_equal(PrescribedPerformance().gains["k1"], [10.0, 20.0, 15.0, 10.0])


@pytest.mark.parametrize("nodes", [3, 15])
def test_every_network_size_runs_on_any_arm(nodes: int) -> None:
    arm = chain(2)
    law = PrescribedPerformance(model=arm, nodes=nodes)
    assert law.nodes == nodes
    res = quiet_run(arm, law, reference={"offset": 0.1, "cos": 0.1}, duration=0.5)
    assert res.status == "completed"


# --- the device loop -----------------------------------------------------------------------


@pytest.mark.parametrize("n", range(1, 8))
def test_step_on_any_arm_is_pd_plus_gravity(n: int) -> None:
    arm = chain(n)
    rng = np.random.default_rng(n)
    q, qd, q_ref, qd_ref = rng.uniform(-0.5, 0.5, (4, n))
    kp, kd = rng.uniform(1.0, 5.0, (2, n))
    law = ArmPdGravity(model=arm, kp=kp, kd=kd, tau_max=1e6)
    tau = law.step(0.0, np.concatenate([q, qd]), np.stack([q_ref, qd_ref]))
    expected = -kp * (q - q_ref) - kd * (qd - qd_ref) + arm.gravity(q)
    assert tau.shape == (n,)
    np.testing.assert_allclose(tau, expected, rtol=1e-13, atol=1e-12)
    m3 = PrescribedPerformance(model=arm)
    out = [m3.step(k * 1e-3, np.concatenate([q, qd]), np.stack([q_ref, qd_ref])) for k in range(3)]
    assert all(o.shape == (n,) and np.all(np.isfinite(o)) for o in out)
    assert m3.status.samples == 3
    np.testing.assert_array_equal(m3.initial_error, q - q_ref)
    m3.reset()
    assert m3.status.samples == 0


def test_gait_reference_drives_a_two_joint_arm_as_its_coefficients_do() -> None:
    arm = chain(2)
    gait = exoctl.GaitReference.fourier(3.0, [0.1, -0.2], [[0.2, 0.1]], [[0.0, 0.05]])
    as_dict = {"period": 3.0, "offset": [0.1, -0.2], "cos": [[0.2, 0.1]], "sin": [[0.0, 0.05]]}
    law = ArmPdGravity(model=arm, kp=60.0, kd=6.0)
    a = simulate_arm(arm, law, reference=gait, duration=1.0)
    b = simulate_arm(law, plant=arm, reference=as_dict, duration=1.0)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.q_ref, b.q_ref)
    # q0 defaults to the reference at t = 0 on an arm other than paper 002's
    np.testing.assert_allclose(a.q[0], gait.sample(0.0)["q"], rtol=0, atol=1e-15)


def test_two_harmonics_are_tracked() -> None:
    arm = pendulum()
    ref = {"period": 4.0, "offset": 0.0, "cos": [[0.2], [0.05]], "sin": [[0.0], [0.05]]}
    res = quiet_run(arm, PrescribedPerformance(model=arm), reference=ref, duration=4.0)
    w = 2 * np.pi / 4.0
    t = res.t
    expected = 0.2 * np.cos(w * t) + 0.05 * np.cos(2 * w * t) + 0.05 * np.sin(2 * w * t)
    np.testing.assert_allclose(res.q_ref[:, 0], expected, rtol=0, atol=1e-12)


# --- refusals --------------------------------------------------------------------------------


def test_a_joint_count_mismatch_names_the_argument() -> None:
    three = chain(3)
    ref = {"offset": 0.0}
    with pytest.raises(ValueError, match="^plant: the arm has 3 joints, the controller 4"):
        simulate_arm(three, ArmPdGravity(), reference=ref)
    with pytest.raises(ValueError, match="^plant: the arm has 4 joints, the controller 3"):
        simulate_arm(SerialArm(), ArmPdGravity(model=three), reference=ref)
    with pytest.raises(ValueError, match="^plant: the arm has 7 joints, the controller 3"):
        simulate_arm(panda(), PrescribedPerformance(model=three), reference=ref)
    with pytest.raises(ValueError, match="^plant: required for a 3-joint controller"):
        simulate_arm(ArmPdGravity(model=three), reference=ref)
    with pytest.raises(ValueError, match="^y: expected shape \\(6,\\)"):
        ArmPdGravity(model=three).step(0.0, np.zeros(8), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="^reference: expected shape \\(n, 3\\)"):
        PrescribedPerformance(model=three).step(0.0, np.zeros(6), np.zeros((2, 4)))
    with pytest.raises(ValueError, match="^model: paper 002's arm has 4 joints"):
        exoctl.controllers.m3(model=three)


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda a: ArmPdGravity(model=a, kp=[1.0, 2.0]), "kp"),
        (lambda a: ArmPdGravity(model=a, kd=np.ones(4)), "kd"),
        (lambda a: ArmPdGravity(model=a, kp=-1.0), "kp"),
        (lambda a: PrescribedPerformance(model=a, k1=[1.0, 2.0]), "k1"),
        (lambda a: PrescribedPerformance(model=a, gamma=np.ones(7)), "gamma"),
        (
            lambda a: PrescribedPerformance(model=a, on_bound="fallback", fallback_kp=[1.0]),
            "fallback_kp",
        ),
        (lambda a: PrescribedPerformance(model=a, nodes=5), "nodes"),
    ],
)
def test_wrong_gain_lengths_name_the_gain(make: Any, name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}"):
        make(chain(3))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({}, "reference: required for a 3-joint arm"),
        ({"reference": {"offset": [0.0, 0.0]}}, "reference.offset"),
        ({"reference": {"cos": np.zeros((2, 4))}}, "reference.cos"),
        ({"reference": {"cos": [0.0, 1.0]}}, "reference.cos"),
        ({"reference": {"cos": np.zeros((65, 3))}}, "reference.cos: expected 1 to 64"),
        ({"reference": {"cos": 0.1, "sin": np.zeros((2, 3))}}, "sin"),
        ({"reference": {"period": -1.0}}, "period"),
        ({"reference": {"bogus": 1.0}}, "reference.bogus"),
        ({"reference": {"offset": float("nan")}}, "reference.offset"),
        ({"reference": exoctl.GaitReference()}, "reference: a GaitReference has 2 joints"),
        ({"reference": {"offset": 0.0}, "q0": np.zeros(4)}, "q0"),
        ({"reference": {"offset": 0.0}, "qd0": [0.0, np.nan, 0.0]}, "qd0"),
        ({"reference": {"offset": 0.0}, "u_limit": 0.0}, "u_limit"),
        ({"reference": {"offset": 0.0}, "dt": -1e-3}, "dt"),
        ({"reference": {"offset": 0.0}, "log_every": 0}, "log_every"),
    ],
)
def test_bad_run_arguments_on_another_arm_name_the_argument(kwargs: Any, name: str) -> None:
    arm = chain(3)
    with pytest.raises(ValueError, match=f"^{name}"):
        simulate_arm(arm, ArmPdGravity(model=arm), duration=0.1, **kwargs)


def test_unknown_keyword_on_another_arm_is_refused() -> None:
    arm = chain(2)
    with pytest.raises(exoctl.UnknownKeywordError, match="duraton"):
        simulate_arm(arm, ArmPdGravity(model=arm), reference={}, duraton=1.0)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="plant: given twice"):
        simulate_arm(arm, ArmPdGravity(model=arm), plant=arm)  # type: ignore[call-overload]
