"""One :func:`exoctl.simulate` and :func:`exoctl.simulate_batch` for every plant (issue 16):
paper 001's SeaLeg with its laws, any SerialArm under M1/M2/M3, any SeaChain under a ChainLaw.

Each pair through ``simulate`` is its dedicated entry point's run bit for bit (the SeaLeg's is
the core's ``_core.simulate``; the arm's ``simulate_arm``; the chain's ``simulate_chain``); a
mixed batch is the runs one by one on 1 and 2 threads; a keyword that does not apply to the
plant, or a law of another kind or joint count, is refused naming the argument."""

from __future__ import annotations

import os
import signal
import threading
import time
import warnings
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import exoctl
import exoctl.data
from exoctl import _core
from exoctl.controllers import ArmPdGravity, CtSmc, PdGravity, PrescribedPerformance

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"

LEG = exoctl.SeaLeg()
GAIT = exoctl.GaitReference()

PENDULUM = exoctl.SerialArm.from_dh(
    [
        {
            "a": 0.0,
            "alpha": 0.0,
            "d": 0.0,
            "mass": 1.0,
            "com": [0.5, 0.0, 0.0],
            "inertia": [0.01, 0.0, 0.0, 0.01, 0.0, 0.01],
        }
    ],
    gravity=[0.0, -9.81, 0.0],
)
PENDULUM_REF = {"period": 2.0, "offset": 0.2, "cos": 0.3, "sin": 0.1}

PANDA = exoctl.SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")
PANDA_HOME = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
PANDA_REF = {"period": 4.0, "offset": PANDA_HOME, "cos": 0.2, "sin": 0.1}

KNEE = exoctl.SeaChain(
    exoctl.SerialArm.from_urdf(exoctl.data.knee_exo_urdf(), base="thigh_cuff", tip="foot"),
    stiffness=300.0,
    motor_inertia=0.02,
    motor_damping=1.0,
    torque_limit=60.0,
)
KNEE_SWING = {"period": 2.0, "offset": [-0.6], "cos": [[0.0]], "sin": [[0.4]]}

PANDA_CHAIN = exoctl.SeaChain(
    exoctl.SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link7"),
    stiffness=4000.0,
    motor_inertia=0.01,
    motor_damping=5.0,
    torque_limit=87.0,
)
PANDA_CHAIN_REF = {
    "period": 4.0,
    "offset": [0.0, 0.3, 0.0, -1.5, 0.0, 1.8, 0.4],
    "cos": [np.zeros(7)],
    "sin": [np.full(7, 0.1)],
}


def _panda_chain_pd() -> exoctl.ChainLaw:
    kp, kd = [400.0] * 4 + [100.0] * 3, [20.0] * 4 + [2.0] * 3
    return exoctl.ChainLaw.pd_gravity(PANDA_CHAIN, kp=kp, kd=kd, motor_damping=10.0)


def assert_same_run(a: Any, b: Any) -> None:
    """Every field of two results equal bit for bit (arrays with ``array_equal``)."""
    assert type(a) is type(b)
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        elif isinstance(x, _core.PpcStatus):
            for name in ("bound_samples", "first_bound_time", "fallback_time", "samples"):
                assert getattr(x, name) == getattr(y, name), f"{f.name}.{name}"
        elif f.name != "reference":  # the same object (SeaLeg results)
            assert x == y, f.name


def quietly(call: Any, *args: Any, **kwargs: Any) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", exoctl.RunStatusWarning)
        return call(*args, **kwargs)


# --- each pair equals its dedicated entry point ---------------------------------------------


def test_a_sea_leg_run_is_the_core_run() -> None:
    res = exoctl.simulate(LEG, PdGravity.paper(), GAIT, 1.0, dt=1e-3, control_period=2e-3)
    core = _core.simulate(
        plant=LEG, controller=PdGravity.paper(), reference=GAIT, duration=1.0, dt=1e-3,
        control_period=2e-3, log_every=1, continuous=False, jacobian_every=1,
        inner_loop="sampled",
    )  # fmt: skip
    assert isinstance(res, exoctl.SimulationResult) and res.status == "completed"
    for name in ("t", "x", "xc", "u"):
        assert np.array_equal(getattr(res, name), getattr(core, name)), name


ARM_PAIRS = {
    "pendulum-pd": (PENDULUM, lambda: ArmPdGravity(model=PENDULUM), PENDULUM_REF, {}),
    "pendulum-ppc-shifted": (
        PENDULUM,
        lambda: PrescribedPerformance("shifted", model=PENDULUM),
        PENDULUM_REF,
        {"q0": [0.4], "qd0": [0.1]},
    ),
    "paper-arm-m3-eq44": (exoctl.SerialArm(), exoctl.controllers.m3, None, {"log_every": 5}),
    "panda-m3-light": (
        PANDA,
        lambda: PrescribedPerformance(model=PANDA.scaled(0.8)),
        PANDA_REF,
        {"u_limit": 80.0},
    ),
}


@pytest.mark.parametrize("name", sorted(ARM_PAIRS))
def test_an_arm_run_is_simulate_arm_bit_for_bit(name: str) -> None:
    plant, law, reference, extra = ARM_PAIRS[name]
    res = exoctl.simulate(plant, law(), reference, 1.5, **extra)
    settings = {"reference": reference} if reference is not None else {}
    alone = exoctl.simulate_arm(plant, law(), duration=1.5, **settings, **extra)
    assert isinstance(res, exoctl.ArmResult) and res.status == "completed"
    assert_same_run(res, alone)


def test_an_arm_x0_is_q0_then_qd0() -> None:
    law = PrescribedPerformance(model=PANDA.scaled(0.8))
    q0, qd0 = PANDA_HOME + 0.05, np.full(7, 0.1)
    res = exoctl.simulate(PANDA, law, PANDA_REF, 0.5, x0=np.concatenate([q0, qd0]))
    alone = exoctl.simulate_arm(PANDA, law, reference=PANDA_REF, duration=0.5, q0=q0, qd0=qd0)
    assert_same_run(res, alone)
    assert np.array_equal(res.q[0], q0) and np.array_equal(res.qd[0], qd0)


CHAIN_PAIRS = {
    "knee-pd": (KNEE, lambda: exoctl.ChainLaw.pd_gravity(KNEE, kp=150.0, kd=8.0), {}),
    "knee-pid": (
        KNEE,
        lambda: exoctl.ChainLaw.pid(KNEE, kp=150.0, ki=100.0, kd=8.0),
        {"q0": [-0.5], "u_limit": 50.0},
    ),
    "panda7-pd": (PANDA_CHAIN, _panda_chain_pd, {"log_every": 10, "u_limit": [80.0] * 7}),
}


@pytest.mark.parametrize("name", sorted(CHAIN_PAIRS))
def test_a_chain_run_is_simulate_chain_bit_for_bit(name: str) -> None:
    plant, law, extra = CHAIN_PAIRS[name]
    reference = KNEE_SWING if plant is KNEE else PANDA_CHAIN_REF
    res = quietly(exoctl.simulate, plant, law(), reference, 1.0, **extra)
    alone = quietly(exoctl.simulate_chain, plant, law(), reference=reference, duration=1.0, **extra)
    assert isinstance(res, exoctl.ChainResult)
    assert_same_run(res, alone)
    assert res.q.shape[1] == plant.dof


def test_a_chain_x0_is_the_link_state_with_the_motors_wound() -> None:
    law = exoctl.ChainLaw.pd_gravity(KNEE, kp=150.0, kd=8.0)
    res = exoctl.simulate(KNEE, law, KNEE_SWING, 0.5, x0=[-0.55, 0.2])
    alone = exoctl.simulate_chain(
        KNEE, law, reference=KNEE_SWING, duration=0.5, q0=[-0.55], qd0=[0.2]
    )
    assert_same_run(res, alone)


def test_the_defaults_of_leg_keywords_are_accepted_on_an_arm() -> None:
    """Left at their defaults, or set to what the arm's loop does, they change nothing."""
    law = ArmPdGravity(model=PENDULUM)
    plain = exoctl.simulate(PENDULUM, law, PENDULUM_REF, 0.5)
    same = exoctl.simulate(
        PENDULUM, law, PENDULUM_REF, 0.5, control_period=1e-3, integrator="rk4",
        continuous=False, jacobian_every=1, condition="ideal",
    )  # fmt: skip
    assert_same_run(plain, same)


def test_a_status_warning_names_simulate() -> None:
    with pytest.warns(exoctl.RunStatusWarning, match=r"^simulate: run"):
        res = exoctl.simulate(PANDA, ArmPdGravity(model=PANDA), PANDA_REF, 1.0)
    assert res.status != "completed"


# --- batches of mixed runs ------------------------------------------------------------------


def _mixed_runs() -> list[dict[str, Any]]:
    return [
        dict(plant=LEG, controller=PdGravity.paper(), reference=GAIT, duration=1.0),
        dict(plant=PANDA, controller=PrescribedPerformance(model=PANDA.scaled(0.8)),
             reference=PANDA_REF, duration=1.0, log_every=2),
        dict(plant=KNEE, controller=exoctl.ChainLaw.pid(KNEE, kp=150.0, ki=100.0, kd=8.0),
             reference=KNEE_SWING, duration=1.0),
        dict(plant=LEG, controller=CtSmc.paper(), reference=GAIT, duration=0.2, dt=1e-4,
             continuous=True),
        dict(plant=PENDULUM, controller=ArmPdGravity(model=PENDULUM), reference=PENDULUM_REF,
             duration=1.0, x0=[0.3, 0.0]),
        dict(plant=PANDA_CHAIN, controller=_panda_chain_pd(), reference=PANDA_CHAIN_REF,
             duration=0.5, log_every=10),
        dict(plant=exoctl.SerialArm(), controller=exoctl.controllers.m1(), reference=None,
             duration=1.0),
    ]  # fmt: skip


@pytest.mark.parametrize("threads", [1, 2])
def test_a_mixed_batch_is_the_runs_one_by_one(threads: int) -> None:
    runs = _mixed_runs()
    alone = [quietly(exoctl.simulate, **run) for run in runs]
    batch = quietly(exoctl.simulate_batch, runs, threads=threads)
    assert [type(r).__name__ for r in batch] == [
        "SimulationResult", "ArmResult7", "ChainResult1", "SimulationResult", "ArmResult1",
        "ChainResult7", "ArmResult",
    ]  # fmt: skip
    for one, other in zip(alone, batch, strict=True):
        assert_same_run(one, other)


def test_a_batch_of_sea_leg_runs_is_unchanged() -> None:
    runs = [dict(plant=LEG, controller=c.paper(), reference=GAIT, duration=0.5) for c in
            (PdGravity, exoctl.controllers.Pid)]  # fmt: skip
    batch = exoctl.simulate_batch(runs, threads=2)
    core = _core.simulate_batch([dict(r, dt=1e-3, control_period=1e-3) for r in runs], threads=1)
    for res, out in zip(batch, core, strict=True):
        assert np.array_equal(res.x, out.x) and np.array_equal(res.u, out.u)


def test_batch_status_warnings_are_labelled_in_order() -> None:
    runs = [
        dict(plant=PENDULUM, controller=ArmPdGravity(model=PENDULUM), reference=PENDULUM_REF,
             duration=0.5),
        dict(plant=PANDA, controller=ArmPdGravity(model=PANDA), reference=PANDA_REF,
             duration=1.0),
    ]  # fmt: skip
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        exoctl.simulate_batch(runs, threads=2)
    messages = [str(w.message) for w in caught if issubclass(w.category, exoctl.RunStatusWarning)]
    assert messages and all(m.startswith("simulate_batch runs[1]: run") for m in messages)


def test_an_error_inside_a_batch_run_names_the_run() -> None:
    runs = [
        dict(plant=PENDULUM, controller=ArmPdGravity(model=PENDULUM), reference=PENDULUM_REF,
             duration=0.5),
        dict(plant=KNEE, controller=exoctl.ChainLaw.pd_gravity(KNEE, kp=1.0, kd=1.0),
             reference=KNEE_SWING, duration=0.5, u_limit=0.0),
    ]  # fmt: skip
    with pytest.raises(ValueError, match=r"runs\[1\]: .*u_limit"):
        exoctl.simulate_batch(runs, threads=2)


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT to itself")
def test_ctrl_c_stops_a_batch_of_arm_and_chain_runs() -> None:
    long = [
        dict(plant=exoctl.SerialArm(), controller=exoctl.controllers.m1(), reference=None,
             duration=20_000.0, log_every=10**4),
        dict(plant=KNEE, controller=exoctl.ChainLaw.pd_gravity(KNEE, kp=150.0, kd=8.0),
             reference=KNEE_SWING, duration=20_000.0, log_every=10**4),
    ] * 2  # fmt: skip
    delay = 0.3
    timer = threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            quietly(exoctl.simulate_batch, long, threads=2)
    finally:
        timer.cancel()
    late = time.perf_counter() - start - delay
    # As tests/test_interrupt.py: a fraction of a second after the signal (loaded machine).
    assert late < 0.75, f"stopped {late:.3f} s after SIGINT"
    # The next batch is unaffected: no interrupt request left behind.
    after = [dict(run, duration=0.2, log_every=1) for run in long[:2]]
    after = exoctl.simulate_batch(after, threads=2)
    assert [r.status for r in after] == ["completed", "completed"]
    assert [r.t[-1] for r in after] == pytest.approx([0.2, 0.2])


# --- refusals name the argument -------------------------------------------------------------

LEG_ONLY = {
    "control_period": 2e-3,
    "integrator": "ros2",
    "continuous": True,
    "jacobian_every": 2,
    "condition": "nonideal",
    "inner_loop": "continuous",
    "checks": {"tracking_bound": 1.0},
}


@pytest.mark.parametrize("keyword", sorted(LEG_ONLY))
@pytest.mark.parametrize("plant", ["arm", "chain"])
def test_leg_keywords_are_refused_on_an_arm_or_a_chain(plant: str, keyword: str) -> None:
    if plant == "arm":
        args: tuple[Any, ...] = (PENDULUM, ArmPdGravity(model=PENDULUM), PENDULUM_REF, 0.5)
        kind = "SerialArm"
    else:
        args = (KNEE, exoctl.ChainLaw.pd_gravity(KNEE, kp=1.0, kd=1.0), KNEE_SWING, 0.5)
        kind = "SeaChain"
    with pytest.raises(TypeError, match=rf"^{keyword}: does not apply to a {kind} run"):
        exoctl.simulate(*args, **{keyword: LEG_ONLY[keyword]})
    run = dict(zip(("plant", "controller", "reference", "duration"), args, strict=True))
    with pytest.raises(TypeError, match=rf"^runs\[1\]: {keyword}: does not apply"):
        exoctl.simulate_batch([dict(run), dict(run, **{keyword: LEG_ONLY[keyword]})])


def _chain_pd(chain: exoctl.SeaChain) -> exoctl.ChainLaw:
    return exoctl.ChainLaw.pd_gravity(chain, kp=1.0, kd=1.0)


def _two_joint_chain() -> exoctl.SeaChain:
    return exoctl.SeaChain(
        exoctl.SerialArm.from_dh([ARM2_ROW, ARM2_ROW]),
        stiffness=500.0,
        motor_inertia=0.05,
        torque_limit=50.0,
    )


ARM2_ROW = {"a": 0.3, "alpha": 0.0, "d": 0.0, "mass": 1.0, "com": [0.1, 0, 0],
            "inertia": [0.01, 0, 0, 0.01, 0, 0.01]}  # fmt: skip
ARM3 = exoctl.SerialArm.from_dh([ARM2_ROW] * 3)

MISMATCHES: dict[str, tuple[Any, Any, Any, type[Exception], str]] = {
    "chain law on an arm": (
        PENDULUM, lambda: _chain_pd(KNEE), PENDULUM_REF, TypeError,
        r"^controller: a ChainLaw does not run on an exoctl\.SerialArm; use .*ArmPdGravity.*"
        r"exoctl\.SeaChain\(arm",
    ),
    "arm law on a chain": (
        KNEE, lambda: ArmPdGravity(model=KNEE.arm), KNEE_SWING, TypeError,
        r"^controller: a ArmPdGravity does not run on an exoctl\.SeaChain; use an "
        r"exoctl\.ChainLaw.*rigid arm",
    ),
    "paper 001 law on an arm": (
        PENDULUM, PdGravity.paper, PENDULUM_REF, TypeError,
        r"^controller: a PdGravity does not run on an exoctl\.SerialArm",
    ),
    "paper 001 law on a chain": (
        KNEE, PdGravity.paper, KNEE_SWING, TypeError,
        r"^controller: a PdGravity does not run on an exoctl\.SeaChain",
    ),
    "arm law on a leg": (
        LEG, lambda: ArmPdGravity(model=PENDULUM), GAIT, TypeError,
        r"^controller: a ArmPdGravity runs on an exoctl\.SerialArm, not on a SeaLeg; .*PdGravity",
    ),
    "chain law on a leg": (
        LEG, lambda: _chain_pd(KNEE), GAIT, TypeError,
        r"^controller: a ChainLaw runs on an exoctl\.SeaChain, not on a SeaLeg",
    ),
    "3-joint chain law on a 2-joint chain": (
        _two_joint_chain(), lambda: _chain_pd(exoctl.SeaChain(ARM3, stiffness=500.0,
                                                              motor_inertia=0.05,
                                                              torque_limit=50.0)),
        {"period": 2.0, "offset": [0.0, 0.0], "sin": [0.1, 0.1]}, ValueError,
        r"^controller: a 3-joint ChainLaw on a 2-joint SeaChain; build the law on the plant "
        r"\(ChainLaw\.pd_gravity\(chain, \.\.\.\)\) for 2 joints",
    ),
    "4-joint law on a 7-joint arm": (
        PANDA, exoctl.controllers.m3, PANDA_REF, ValueError,
        r"^controller: a 4-joint PrescribedPerformance on a 7-joint SerialArm; build the law "
        r"on the plant \(PrescribedPerformance\(model=arm\)\) for 7 joints",
    ),
    "not a plant": (
        "leg", PdGravity.paper, GAIT, TypeError,
        r"^plant: expected an exoctl\.SeaLeg, SerialArm or SeaChain, got str",
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(MISMATCHES))
def test_mismatched_pairs_are_refused_saying_what_fits(case: str) -> None:
    plant, law, reference, error, message = MISMATCHES[case]
    with pytest.raises(error, match=message):
        exoctl.simulate(plant, law(), reference, 0.5)


ARM_ARGS = (PENDULUM, ArmPdGravity(model=PENDULUM), PENDULUM_REF, 0.5)
CHAIN_ARGS = (KNEE, _chain_pd(KNEE), KNEE_SWING, 0.5)
LEG_ARGS = (LEG, PdGravity.paper(), GAIT, 0.5)

BAD_STATES: dict[str, tuple[tuple[Any, ...], dict[str, Any], type[Exception], str]] = {
    "q0 on a leg": (LEG_ARGS, {"q0": [0.0, 0.0]}, TypeError, r"^q0: does not apply to a SeaLeg"),
    "qd0 on a leg": (LEG_ARGS, {"qd0": [0.0, 0.0]}, TypeError, r"^qd0: does not apply"),
    "x0 and q0": (ARM_ARGS, {"x0": [0.0, 0.0], "q0": [0.0]}, TypeError, r"^x0: .*not both"),
    "x0 too long on an arm": (
        ARM_ARGS, {"x0": [0.0, 0.0, 0.0]}, ValueError,
        r"^x0: expected \[q0, qd0\], 2 values for a 1-joint SerialArm, got shape \(3,\)",
    ),
    "full chain state as x0": (
        CHAIN_ARGS, {"x0": np.zeros(4)}, ValueError,
        r"^x0: expected \[q0, qd0\], 2 values for a 1-joint SeaChain.*state_on",
    ),
    "x0 not numbers": (ARM_ARGS, {"x0": ["a", "b"]}, TypeError, r"^x0: expected 2 real numbers"),
    "chain without reference": (
        (KNEE, _chain_pd(KNEE), None, 0.5), {}, TypeError, r"^reference: required for a SeaChain",
    ),
    "duration on an arm": ((PENDULUM, ARM_ARGS[1], PENDULUM_REF, "1"), {}, TypeError,
                           r"^duration: expected a real number"),
    "dt on a chain": (CHAIN_ARGS, {"dt": -1.0}, ValueError, r"^dt: must be strictly positive"),
    "log_every on an arm": (ARM_ARGS, {"log_every": 0}, ValueError,
                            r"^log_every: must be at least"),
    "unknown keyword": (ARM_ARGS, {"q_0": [0.0]}, TypeError, r"q_0"),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(BAD_STATES))
def test_bad_arguments_name_the_argument(case: str) -> None:
    args, kwargs, error, message = BAD_STATES[case]
    with pytest.raises(error, match=message):
        exoctl.simulate(*args, **kwargs)


def test_batch_refusals_name_the_run() -> None:
    good = dict(zip(("plant", "controller", "reference", "duration"), ARM_ARGS, strict=True))
    with pytest.raises(TypeError, match=r"^runs\[2\]: controller: a ChainLaw does not run"):
        exoctl.simulate_batch([good, good, dict(good, controller=_chain_pd(KNEE))])
    with pytest.raises(ValueError, match=r"^runs\[0\]: x0: expected \[q0, qd0\]"):
        exoctl.simulate_batch([dict(good, x0=[0.0])])
    with pytest.raises(TypeError, match=r"^runs\[1\]: expected a dict"):
        exoctl.simulate_batch([good, [good]])  # type: ignore[list-item]
