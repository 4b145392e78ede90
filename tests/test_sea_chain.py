"""exoctl.SeaChain: series elastic actuators on any SerialArm (paper 001's eq. (1) for 1 to 7
joints). Paper 001's SeaLeg is the chain on its two links; a URDF arm takes springs too; bad
input names the argument."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import exoctl
import exoctl.data
import exoctl.tune

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"


def _leg_as_dh_arm(p: exoctl.SeaLegParams) -> exoctl.SerialArm:
    """Paper 001's two links as a planar modified-DH arm: joint axes z, gravity along -y, so
    that q1 is the thigh's angle from the horizontal as in eq. (4)."""
    links = [
        {
            "a": a,
            "alpha": 0.0,
            "d": 0.0,
            "mass": m,
            "com": (lc, 0.0, 0.0),
            "inertia": np.diag([i, i, i]),
        }
        for a, m, lc, i in ((0.0, p.m1, p.lc1, p.i1), (p.l1, p.m2, p.lc2, p.i2))
    ]
    return exoctl.SerialArm.from_dh(links, gravity=(0.0, -9.81, 0.0), tool=(p.l2, 0.0, 0.0))


def _leg_chain(leg: exoctl.SeaLeg) -> exoctl.SeaChain:
    p = leg.params
    return exoctl.SeaChain(
        _leg_as_dh_arm(p),
        stiffness=p.k,
        motor_inertia=p.j,
        motor_damping=p.b,
        link_damping=p.link_damping,
        torque_limit=p.tau_rated,
    )


def test_the_paper_leg_is_the_chain_on_its_two_links() -> None:
    leg = exoctl.SeaLeg(link_damping=(0.3, 0.2))
    chain = _leg_chain(leg)
    assert (chain.dof, chain.state_dim) == (2, 8)
    rng = np.random.default_rng(7)
    for _ in range(25):
        x = rng.uniform(-2.0, 2.0, 8)
        tau = rng.uniform(-30.0, 30.0, 2)
        np.testing.assert_allclose(
            chain.derivative(x, tau), leg.derivative(x, tau), rtol=1e-10, atol=1e-10
        )
        np.testing.assert_allclose(chain.energy(x), leg.energy(x), rtol=1e-12)
        np.testing.assert_allclose(chain.spring_torque(x), leg.spring_torque(x), rtol=1e-14)
    q = np.array([0.3, -0.5])
    np.testing.assert_allclose(chain.state_on(q), leg.state_on(q), rtol=1e-12)


def test_a_urdf_arm_behind_springs_rests_on_its_state_on() -> None:
    arm = exoctl.SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link7")
    chain = exoctl.SeaChain(
        arm, stiffness=3000.0, motor_inertia=0.05, motor_damping=2.0, torque_limit=87.0
    )
    assert (chain.dof, chain.state_dim) == (7, 28)
    assert chain.arm.joint_names == arm.joint_names
    for name, value in (("stiffness", 3000.0), ("motor_damping", 2.0), ("link_damping", 0.0)):
        np.testing.assert_array_equal(chain.actuators[name], np.full(7, value))
    q = np.linspace(-0.8, 0.8, 7)
    x = chain.state_on(q)
    np.testing.assert_allclose(x[14:21] - q, arm.gravity(q) / 3000.0, rtol=1e-9, atol=1e-15)
    # The motors hold the springs' reaction: nothing moves.
    rates = chain.derivative(x, chain.spring_torque(x))
    assert np.abs(rates).max() < 1e-9
    np.testing.assert_allclose(chain.link_acceleration(x), np.zeros(7), atol=1e-9)


def test_per_joint_actuators_and_broadcast_scalars() -> None:
    arm = exoctl.SerialArm.from_urdf(
        FIXTURES / "double_pendulum.urdf", base="base_link", tip="link2"
    )
    a = exoctl.SeaChain(arm, stiffness=[100.0, 50.0], motor_inertia=0.01, torque_limit=[10.0, 5.0])
    np.testing.assert_array_equal(a.actuators["stiffness"], [100.0, 50.0])
    np.testing.assert_array_equal(a.actuators["motor_inertia"], [0.01, 0.01])
    b = exoctl.SeaChain(
        arm, stiffness=[100.0, 50.0], motor_inertia=[0.01, 0.01], torque_limit=[10.0, 5.0]
    )
    x = np.array([0.1, 0.2, 0.3, -0.1, 0.15, 0.25, 0.0, 0.1])
    np.testing.assert_array_equal(a.derivative(x, [1.0, -1.0]), b.derivative(x, [1.0, -1.0]))
    assert "2 joints" in repr(a)


@pytest.mark.parametrize(
    ("kwargs", "error", "named"),
    [
        ({"stiffness": [1.0, 2.0, 3.0]}, ValueError, "stiffness"),
        ({"stiffness": 0.0}, ValueError, "stiffness"),
        ({"motor_inertia": -1.0}, ValueError, "motor_inertia"),
        ({"motor_damping": float("nan")}, ValueError, "motor_damping"),
        ({"link_damping": -0.1}, ValueError, "link_damping"),
        ({"torque_limit": [1.0, 1j]}, TypeError, "torque_limit"),
    ],
)
def test_bad_actuators_name_the_argument(
    kwargs: dict[str, object], error: type[Exception], named: str
) -> None:
    arm = exoctl.SerialArm.from_urdf(
        FIXTURES / "double_pendulum.urdf", base="base_link", tip="link2"
    )
    settings: dict[str, object] = {"stiffness": 100.0, "motor_inertia": 0.01, "torque_limit": 10.0}
    settings.update(kwargs)
    with pytest.raises(error, match=named):
        exoctl.SeaChain(arm, **settings)  # type: ignore[arg-type]


def test_bad_arguments_name_the_argument() -> None:
    arm = exoctl.SerialArm.from_urdf(
        FIXTURES / "double_pendulum.urdf", base="base_link", tip="link2"
    )
    chain = exoctl.SeaChain(arm, stiffness=100.0, motor_inertia=0.01, torque_limit=10.0)
    with pytest.raises(TypeError, match="arm"):
        exoctl.SeaChain(exoctl.SeaLeg(), stiffness=1.0, motor_inertia=1.0, torque_limit=1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="x"):
        chain.derivative(np.zeros(7), np.zeros(2))
    with pytest.raises(ValueError, match="tau"):
        chain.derivative(np.zeros(8), np.zeros(3))
    with pytest.raises(ValueError, match="x"):
        chain.energy([0.0] * 7 + [float("inf")])
    with pytest.raises(ValueError, match="qd"):
        chain.state_on([0.0, 0.0], [0.0])


def _knee_chain() -> exoctl.SeaChain:
    arm = exoctl.SerialArm.from_urdf(exoctl.data.knee_exo_urdf(), base="thigh_cuff", tip="foot")
    return exoctl.SeaChain(
        arm, stiffness=300.0, motor_inertia=0.02, motor_damping=1.0, torque_limit=60.0
    )


def test_the_shipped_knee_exoskeleton_urdf() -> None:
    chain = _knee_chain()
    arm = chain.arm
    assert (arm.dof, arm.joint_names) == (1, ["knee"])
    limits = arm.joint_limits
    assert limits is not None
    np.testing.assert_array_equal(limits["position"], [[-2.1, 0.05]])
    np.testing.assert_array_equal(limits["effort"], [60.0])
    # The foot plate is folded into the shank: hanging straight down only the foot's centre
    # of mass, 0.05 m ahead of the ankle, has a lever; at 90 degrees of flexion the whole
    # moment acts (3.8 kg at 0.19 m, 1 kg at 0.43 + 0.03 m below the knee).
    np.testing.assert_allclose(arm.gravity([0.0]), [-9.81 * 1.0 * 0.05], rtol=1e-12)
    moment = 9.81 * (3.8 * 0.19 + 1.0 * (0.43 + 0.03))
    np.testing.assert_allclose(arm.gravity([-np.pi / 2]), [-moment], rtol=1e-12)


def _device_loop(
    law: exoctl.ChainLaw,
    chain: exoctl.SeaChain,
    seconds: float,
    x0: NDArray[np.float64] | None = None,
) -> float:
    """Steps ``law`` at 1 kHz on ``chain`` (RK4 with the torque held over each period), as a
    device would, from ``x0`` (default: the springs holding the reference's start), and
    returns the RMSE over the second half, rad."""
    dt = 1e-3

    def reference(t: float) -> NDArray[np.float64]:
        w = 2.0 * np.pi * 0.5
        s, c = np.sin(w * t), np.cos(w * t)
        return np.array([[-0.6 + 0.4 * s], [0.4 * w * c], [-0.4 * w * w * s]])

    x = chain.state_on(reference(0.0)[0], reference(0.0)[1]) if x0 is None else x0
    errors = []
    n = round(seconds / dt)
    for k in range(n):
        t = k * dt
        r = reference(t)
        tau = law.step(t, x, r)
        assert np.all(np.abs(tau) <= 60.0)
        if k >= n // 2:
            errors.append(x[0] - r[0, 0])
        k1 = chain.derivative(x, tau)
        k2 = chain.derivative(x + 0.5 * dt * k1, tau)
        k3 = chain.derivative(x + 0.5 * dt * k2, tau)
        k4 = chain.derivative(x + dt * k3, tau)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return float(np.sqrt(np.mean(np.square(errors))))


def test_chain_laws_in_a_device_loop_track_the_knee() -> None:
    chain = _knee_chain()
    pd = exoctl.ChainLaw.pd_gravity(chain, kp=150.0, kd=8.0, motor_damping=2.0)
    pid = exoctl.ChainLaw.pid(chain, kp=150.0, ki=100.0, kd=8.0)
    assert (pd.kind, pid.kind, pd.dof) == ("pd_gravity", "pid", 1)
    np.testing.assert_array_equal(pd.gains["tau_max"], [60.0])
    rmse = {law.kind: _device_loop(law, chain, 4.0) for law in (pd, pid)}
    # A 0.4 rad, 0.5 Hz swing: measured 0.010 rad (PD+G) and 0.012 rad (PID) RMSE.
    assert rmse["pd_gravity"] < 0.02, rmse
    assert rmse["pid"] < 0.02, rmse
    # Stepping is deterministic: reset and the same calls give the same torques.
    y = chain.state_on([-0.5])
    pid.reset()
    first = pid.step(0.0, y, [[-0.4]])
    pid.step(0.01, y, [[-0.4]])
    pid.reset()
    np.testing.assert_array_equal(pid.step(0.0, y, [[-0.4]]), first)


def test_chain_law_refusals_name_the_argument() -> None:
    chain = _knee_chain()
    with pytest.raises(ValueError, match="kp"):
        exoctl.ChainLaw.pd_gravity(chain, kp=[1.0, 2.0], kd=1.0)
    with pytest.raises(ValueError, match="kd"):
        exoctl.ChainLaw.pd_gravity(chain, kp=1.0, kd=-1.0)
    with pytest.raises(ValueError, match="tau_max"):
        exoctl.ChainLaw.pid(chain, kp=1.0, ki=1.0, kd=1.0, tau_max=0.0)
    with pytest.raises(TypeError, match="chain"):
        exoctl.ChainLaw.pid(exoctl.SeaLeg(), kp=1.0, ki=1.0, kd=1.0)  # type: ignore[arg-type]
    law = exoctl.ChainLaw.pid(chain, kp=1.0, ki=1.0, kd=1.0)
    with pytest.raises(ValueError, match="y"):
        law.step(0.0, np.zeros(3), [[0.0]])
    with pytest.raises(ValueError, match="reference"):
        law.step(0.0, np.zeros(4), [[0.0, 1.0]])
    with pytest.raises(ValueError, match="t"):
        law.step(float("nan"), np.zeros(4), [[0.0]])


_KNEE_SWING = {"period": 2.0, "offset": [-0.6], "cos": [[0.0]], "sin": [[0.4]]}


def test_simulate_chain_runs_the_device_loop_in_rust() -> None:
    """The Rust run of the knee under PD+G is the Python device loop's run: the same law
    sampled at 1 kHz, RK4 with the torque held (the two agree to rounding)."""
    chain = _knee_chain()
    law = exoctl.ChainLaw.pd_gravity(chain, kp=150.0, kd=8.0, motor_damping=2.0)
    result = exoctl.simulate_chain(chain, law, reference=_KNEE_SWING, duration=4.0)
    assert result.status == "completed"
    assert result.q.shape == (4001, 1) and result.states.shape == (4001, 4)
    assert result.state_labels == ("q1", "qd1", "qm1", "qdm1")
    np.testing.assert_array_equal(result.u_limit, [60.0])
    # The device loop's RMSE is over its samples k = 2000 ... 3999.
    rmse = float(np.sqrt(np.mean(result.error[2000:4000, 0] ** 2)))
    law.reset()
    python_rmse = _device_loop(law, chain, 4.0)
    assert abs(rmse - python_rmse) < 1e-12 * python_rmse, (rmse, python_rmse)


def test_a_chain_run_that_leaves_the_joint_limits_says_so() -> None:
    """The knee URDF allows 0.05 rad of hyperextension: a swing to +0.3 rad is reported."""
    chain = _knee_chain()
    law = exoctl.ChainLaw.pd_gravity(chain, kp=150.0, kd=8.0, motor_damping=2.0)
    beyond = {"period": 2.0, "offset": [-0.1], "cos": [[0.0]], "sin": [[0.4]]}
    with pytest.warns(exoctl.RunStatusWarning, match="left_envelope"):
        result = exoctl.simulate_chain(chain, law, reference=beyond, duration=2.0)
    assert result.status == "left_envelope"
    assert result.status_at is not None and 0.0 < result.status_at < 1.0


def test_simulate_chain_on_a_seven_joint_urdf_arm() -> None:
    arm = exoctl.SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link7")
    chain = exoctl.SeaChain(
        arm, stiffness=4000.0, motor_inertia=0.01, motor_damping=5.0, torque_limit=87.0
    )
    # Per joint: the wrist's links are light and its URDF effort is 12 N m.
    kp, kd = [400.0] * 4 + [100.0] * 3, [20.0] * 4 + [2.0] * 3
    law = exoctl.ChainLaw.pd_gravity(chain, kp=kp, kd=kd, motor_damping=10.0)
    q_mid = np.array([0.0, 0.3, 0.0, -1.5, 0.0, 1.8, 0.4])
    reference = {"period": 4.0, "offset": q_mid, "cos": [np.zeros(7)], "sin": [np.full(7, 0.1)]}
    result = exoctl.simulate_chain(chain, law, reference=reference, duration=2.0, log_every=10)
    assert result.status == "completed", result.events
    assert result.q.shape == (201, 7)
    np.testing.assert_array_equal(result.u_limit, [87.0] * 4 + [12.0] * 3)
    # Measured 0.0046 rad (the worst joint over the second second of a 0.1 rad swing).
    assert float(result.rmse(t_from=1.0).max()) < 0.01


def test_simulate_chain_refusals_name_the_argument() -> None:
    chain = _knee_chain()
    law = exoctl.ChainLaw.pid(chain, kp=1.0, ki=1.0, kd=1.0)
    run = exoctl.simulate_chain
    with pytest.raises(ValueError, match="reference"):
        run(chain, law, reference={"perod": 2.0, "offset": [0.0]}, duration=1.0)
    with pytest.raises(ValueError, match="reference.offset"):
        run(chain, law, reference={**_KNEE_SWING, "offset": [0.0, 0.0]}, duration=1.0)
    with pytest.raises(ValueError, match="reference"):
        run(chain, law, reference=exoctl.GaitReference(), duration=1.0)
    with pytest.raises(TypeError, match="reference"):
        run(chain, law, reference=[1.0], duration=1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="dt"):
        run(chain, law, reference=_KNEE_SWING, duration=1.0, dt=-1.0)
    with pytest.raises(ValueError, match="duration"):
        run(chain, law, reference=_KNEE_SWING, duration=float("nan"))
    with pytest.raises(ValueError, match="u_limit"):
        run(chain, law, reference=_KNEE_SWING, duration=1.0, u_limit=0.0)
    with pytest.raises(ValueError, match="q0"):
        run(chain, law, reference=_KNEE_SWING, duration=1.0, q0=[0.0, 0.0])
    two = exoctl.SeaChain(
        exoctl.SerialArm.from_urdf(
            FIXTURES / "double_pendulum.urdf", base="base_link", tip="link2"
        ),
        stiffness=100.0,
        motor_inertia=0.01,
        torque_limit=10.0,
    )
    with pytest.raises(ValueError, match="controller"):
        run(
            two,
            law,
            reference={
                **_KNEE_SWING,
                "offset": [0.0, 0.0],
                "sin": [[0.1, 0.1]],
                "cos": [[0.0, 0.0]],
            },
            duration=1.0,
        )
    with pytest.raises(ValueError, match="log_every"):
        run(chain, law, reference=_KNEE_SWING, duration=1.0, log_every=0)


def _knee_cost(gains: NDArray[np.float64]) -> float:
    """RMSE of the knee's swing over the second half of a 4 s run, plus a penalty for a run
    that did not complete (the objective a user writes for their own device)."""
    chain = _knee_chain()
    kp, kd, md = (float(v) for v in gains)
    law = exoctl.ChainLaw.pd_gravity(chain, kp=kp, kd=kd, motor_damping=md)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", exoctl.RunStatusWarning)
        result = exoctl.simulate_chain(
            chain, law, reference=_KNEE_SWING, duration=4.0, log_every=10
        )
    if result.status != "completed":
        return 10.0
    return float(result.rmse(t_from=2.0)[0])


def test_minimize_tunes_a_chain_law_and_is_reproducible() -> None:
    settings = {"particles": 12, "iterations": 8, "cycles": 1, "progress": False}
    lower, upper = [10.0, 0.0, 0.0], [290.0, 20.0, 10.0]
    names = ["kp", "kd", "motor_damping"]
    found = exoctl.tune.minimize(_knee_cost, lower, upper, names=names, **settings)  # type: ignore[arg-type]
    assert set(found.named) == set(names)
    assert found.evaluations == 12 * 8
    # Better than the hand-tuned gains of the device-loop test (0.010 rad).
    assert found.best_cost < _knee_cost(np.array([150.0, 8.0, 2.0]))
    assert np.all(np.diff(found.history) <= 0.0)
    threaded = exoctl.tune.minimize(_knee_cost, lower, upper, names=names, threads=2, **settings)  # type: ignore[arg-type]
    np.testing.assert_array_equal(threaded.best, found.best)
    assert threaded.best_cost == found.best_cost


def test_minimize_refusals_name_the_argument() -> None:
    with pytest.raises(TypeError, match="objective"):
        exoctl.tune.minimize(3.0, 0.0, 1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="names"):
        exoctl.tune.minimize(_knee_cost, [0.0] * 3, [1.0] * 3, names=["a"])
    with pytest.raises(ValueError, match="upper"):
        exoctl.tune.minimize(_knee_cost, [0.0] * 3, [1.0] * 2)
    with pytest.raises(ValueError, match="particles"):
        exoctl.tune.minimize(_knee_cost, 0.0, 1.0, dims=3, particles=0)
    with pytest.raises(ValueError, match="objective"):
        exoctl.tune.minimize(
            lambda x: float("nan"),
            0.0,
            1.0,
            dims=2,
            particles=2,
            iterations=1,
            cycles=1,
            progress=False,
        )


def test_chain_and_arm_runs_take_a_spline_of_their_joints() -> None:
    """A spline through the knee's swing drives the chain as the Fourier swing does (the
    reference differs only by the fit), and a recorded 3-joint log drives a 3-joint arm."""
    import exoctl.references as references

    chain = _knee_chain()
    law = exoctl.ChainLaw.pd_gravity(chain, kp=150.0, kd=8.0, motor_damping=2.0)
    t = np.linspace(0.0, 2.0, 201)
    q = (-0.6 + 0.4 * np.sin(np.pi * t))[:, None]
    q[-1] = q[0]  # one period exactly
    swing = references.spline(t, q, bc="periodic", extrapolate="periodic")
    by_spline = exoctl.simulate_chain(chain, law, reference=swing, duration=4.0)
    by_fourier = exoctl.simulate_chain(chain, law, reference=_KNEE_SWING, duration=4.0)
    assert by_spline.status == "completed"
    assert np.abs(by_spline.q - by_fourier.q).max() < 1e-6
    arm = exoctl.SerialArm.from_dh(
        [
            {
                "a": a,
                "alpha": 0.0,
                "d": 0.0,
                "mass": 1.0,
                "com": [0.1, 0, 0],
                "inertia": np.eye(3) * 0.01,
            }
            for a in (0.0, 0.25, 0.25)
        ]
    )
    t_log = np.linspace(0.0, 3.0, 301)
    q_log = 0.2 * np.sin(np.outer(t_log, [1.0, 1.5, 2.0]))
    rec = references.recorded(t_log, q_log)
    pd = exoctl.controllers.ArmPdGravity(model=arm, kp=100.0, kd=5.0)  # light links: kd low
    run = exoctl.simulate_arm(arm, pd, reference=rec, duration=3.0)
    assert run.status == "completed"
    # Measured 1.5e-3 rad (the worst joint after 1 s).
    assert float(run.rmse(t_from=1.0).max()) < 5e-3
    with pytest.raises(ValueError, match="reference"):
        exoctl.simulate_chain(chain, law, reference=rec, duration=1.0)


# Paper 001's cascaded laws on chains (ChainLaw.ct_smc, .ct_super_twisting,
# .backstepping_super_twisting): the leg's laws on the leg, any chain otherwise.

_CASCADES: dict[str, Any] = {
    "ct_smc": exoctl.controllers.CtSmc,
    "ct_super_twisting": exoctl.controllers.CtSuperTwisting,
    "backstepping_super_twisting": exoctl.controllers.BacksteppingSuperTwisting,
}


def _chain_cascade(kind: str, chain: exoctl.SeaChain, **settings: object) -> exoctl.ChainLaw:
    build = getattr(exoctl.ChainLaw, kind)
    law: exoctl.ChainLaw = build(chain, **settings)
    return law


@pytest.mark.parametrize("kind", sorted(_CASCADES))
@pytest.mark.parametrize(
    "realisation",
    [
        {"motor_reference": "filter", "bandwidth": 2.0e4},
        {"motor_reference": "levant", "reference_order": 2, "lipschitz": 1.0e4},
    ],
)
def test_the_chain_cascades_are_the_leg_laws_on_the_leg(
    kind: str, realisation: dict[str, object]
) -> None:
    """Table 4's gains on the leg's two links as a DH arm: the chain law's device-loop steps
    equal the leg law's (same realisation) to rounding, along a run of samples."""
    leg_law = _CASCADES[kind](**_CASCADES[kind].paper().gains | realisation)
    gains = dict(_CASCADES[kind].paper().gains)
    if "phi" in gains:
        gains["phi"] = float(gains["phi"][0])
    chain_law = _chain_cascade(
        kind, _leg_chain(exoctl.SeaLeg()), tau_max=50.0, **gains, **realisation
    )
    assert chain_law.kind == kind
    assert chain_law.motor_reference is not None
    assert chain_law.motor_reference.kind == realisation["motor_reference"]
    rng = np.random.default_rng(3)
    for k in range(30):
        t = 1e-3 * k
        q_ref = np.array([0.3 * np.sin(2 * t), -0.6 + 0.2 * np.cos(3 * t)])
        r = np.array(
            [
                q_ref,
                [0.6 * np.cos(2 * t), -0.6 * np.sin(3 * t)],
                [-1.2 * np.sin(2 * t), -1.8 * np.cos(3 * t)],
            ]
        )
        y = np.concatenate([q_ref, r[1], q_ref, r[1]]) + rng.normal(0.0, 0.005, 8)
        np.testing.assert_allclose(
            chain_law.step(t, y, r), leg_law.step(t, y, r), rtol=1e-9, atol=1e-9
        )


_KNEE_CASCADES: dict[str, dict[str, object]] = {
    # The knee: J = 0.02 kg m^2, K = 300 N m/rad; motor loops with a double pole at 300 rad/s.
    "ct_smc": {"k": 2.0, "lambda_": 20.0, "phi": 0.05, "kp_motor": 1800.0, "kv_motor": 12.0},
    "ct_super_twisting": {
        "k1": 2.0,
        "k2": 20.0,
        "lambda_": 20.0,
        "kp_motor": 1800.0,
        "kv_motor": 12.0,
    },
    "backstepping_super_twisting": {"kd": 2.0, "lambda_": 20.0, "k1": 50.0, "k2": 100.0},
}


@pytest.mark.parametrize("kind", sorted(_KNEE_CASCADES))
def test_the_cascades_track_the_knee_in_simulate_chain(kind: str) -> None:
    chain = _knee_chain()
    law = _chain_cascade(kind, chain, **_KNEE_CASCADES[kind])
    run = exoctl.simulate_chain(chain, law, reference=_KNEE_SWING, duration=4.0)
    assert run.status == "completed", run.events
    half = len(run.t) // 2
    rmse = float(np.sqrt(np.mean(np.square(run.error[half:]))))
    # Measured at 1 kHz with the default filter (1000 rad/s): CT-SMC 1.7e-3, CT-ST-SMC 1.2e-5,
    # BS-ST-SMC 8.8e-3 rad; PD+G on the same swing: 0.010 rad (above).
    bound = {"ct_smc": 5e-3, "ct_super_twisting": 1e-4, "backstepping_super_twisting": 0.02}[kind]
    assert rmse < bound, rmse
    # The run starts with the motor on the realised virtual reference, at rest (the filter
    # starts in steady state), not moving with the link as the gravity hold would.
    assert run.qdm[0, 0] == 0.0 and run.qd[0, 0] != 0.0
    # The same law stepped from Python from the run's start tracks as well.
    again = _chain_cascade(kind, chain, **_KNEE_CASCADES[kind])
    assert _device_loop(again, chain, 4.0, x0=run.states[0]) < bound


def test_implicit_super_twisting_and_levant_on_a_chain() -> None:
    chain = _knee_chain()
    for kind in ("ct_super_twisting", "backstepping_super_twisting"):
        law = _chain_cascade(
            kind, chain, **_KNEE_CASCADES[kind], discretisation="implicit", period=1e-3
        )
        assert law.discretisation == "implicit"
        run = exoctl.simulate_chain(chain, law, reference=_KNEE_SWING, duration=2.0)
        assert run.status == "completed", (kind, run.events)
    law = _chain_cascade(
        "ct_smc",
        chain,
        **_KNEE_CASCADES["ct_smc"],
        motor_reference="levant",
        reference_order=2,
        lipschitz=1e3,
    )
    assert law.motor_reference is not None and law.motor_reference.lipschitz == 1e3
    run = exoctl.simulate_chain(chain, law, reference=_KNEE_SWING, duration=2.0)
    assert run.status == "completed", run.events


def test_chain_cascade_refusals_name_the_argument() -> None:
    chain = _knee_chain()
    ct = _KNEE_CASCADES["ct_smc"]
    with pytest.raises(ValueError, match="motor_reference"):
        _chain_cascade("ct_smc", chain, **ct, motor_reference="analytic")
    with pytest.raises(ValueError, match="motor_reference"):
        _chain_cascade("ct_smc", chain, **ct, motor_reference="spline")
    with pytest.raises(ValueError, match="bandwidth"):
        _chain_cascade("ct_smc", chain, **ct, bandwidth=-1.0)
    with pytest.raises(ValueError, match="reference_order"):
        _chain_cascade("ct_smc", chain, **ct, motor_reference="levant", reference_order=9)
    with pytest.raises(ValueError, match="lipschitz"):
        _chain_cascade("ct_smc", chain, **ct, motor_reference="filter", lipschitz=1.0)
    with pytest.raises(ValueError, match="^k: expected shape"):
        _chain_cascade("ct_smc", chain, **{**ct, "k": [1.0, 2.0]})
    # The core names the gain "lambda"; the error names the keyword the caller passed.
    with pytest.raises(ValueError, match="^lambda_:"):
        _chain_cascade("ct_smc", chain, **{**ct, "lambda_": -1.0})
    with pytest.raises(ValueError, match="phi"):
        _chain_cascade("ct_smc", chain, **{**ct, "phi": 0.0})
    with pytest.raises(ValueError, match="kv_motor"):
        _chain_cascade("ct_smc", chain, **{**ct, "kv_motor": float("nan")})
    st = _KNEE_CASCADES["ct_super_twisting"]
    with pytest.raises(ValueError, match="period"):
        _chain_cascade("ct_super_twisting", chain, **st, discretisation="implicit", period=0.0)
    with pytest.raises(ValueError, match="period"):
        _chain_cascade("ct_super_twisting", chain, **st, period=1e-3)
    with pytest.raises(ValueError, match="discretisation"):
        _chain_cascade("ct_super_twisting", chain, **st, discretisation="trapezoidal")
    with pytest.raises(TypeError, match="discretisation"):
        _chain_cascade("ct_smc", chain, **ct, discretisation="implicit")
    with pytest.raises(TypeError, match="tau_max"):
        _chain_cascade(
            "backstepping_super_twisting",
            chain,
            **_KNEE_CASCADES["backstepping_super_twisting"],
            tau_max="big",
        )
