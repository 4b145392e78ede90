"""Issue 14's listed cases as regression tests: sizes checked against settable limits before
anything is reserved, bounded loops, honest run status, one error style at the boundary."""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest

import exoctl
from exoctl import _core
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc, PdGravity

LEG = exoctl.SeaLeg()
REF = exoctl.GaitReference()


def _too_large(match: str, f, *args, **kwargs) -> str:
    with pytest.raises(ValueError, match=match) as info:
        f(*args, **kwargs)
    msg = str(info.value)
    assert "asks for" in msg and "limit" in msg, msg
    return msg


# ---------------------------------------------------------------- aborts: sizes before reserving


def test_simulate_log_beyond_the_byte_limit_is_refused_naming_log_every():
    msg = _too_large("log_every", exoctl.simulate, LEG, PdGravity.paper(), REF, 1e6, dt=1e-3)
    assert "88000000088 bytes" in msg and "set_limits(max_bytes" in msg
    _too_large("log_every", exoctl.simulate, LEG, PdGravity.paper(), REF, 0.1, dt=1e-9)


def test_a_long_run_with_a_decimated_log_fits():
    res = exoctl.simulate(LEG, PdGravity.paper(), REF, 20.0, dt=1e-3, log_every=100)
    assert res.steps == 20_000 and len(res.t) == 201


def test_other_runs_refuse_oversized_logs():
    _too_large("log_every", exoctl.simulate_arm, exoctl.controllers.m1(), duration=0.1, dt=1e-9)
    _too_large(
        "duration|log_every",
        exoctl.simulate_sit_to_stand,
        timing=exoctl.hybrid.TrialTiming(rise=1e6),
    )
    _too_large("log_every", exoctl.simulate_hri, "C1", duration=1e6)


def test_step_limit_bounds_the_loop_even_with_a_decimated_log():
    _too_large(
        "duration", exoctl.simulate, LEG, PdGravity.paper(), REF, 1e7, dt=1e-3, log_every=10**9
    )


@pytest.mark.parametrize(
    "kwargs",
    [dict(particles=10**9), dict(iterations=10**12), dict(particles=2**62), dict(cycles=2**40)],
)
def test_pso_budget_is_refused_before_allocating(kwargs):
    _too_large("particles", exoctl.tune.pso, PdGravity, progress=False, **kwargs)


def test_mpc_horizon_and_nn_ilc_nodes_are_bounded():
    _too_large("horizon", exoctl.allocation.MpcAllocator, horizon=10_000)
    for nodes in (10**4, 10**9, 2**62):
        _too_large("omega_nodes", exoctl.hybrid.NnIlc, omega_nodes=nodes)


def test_limits_are_settable_and_restored():
    before = exoctl.get_limits()
    assert before == exoctl.default_limits()
    try:
        exoctl.set_limits(max_bytes=1000)
        _too_large("log_every", exoctl.simulate, LEG, PdGravity.paper(), REF, 1.0)
        exoctl.set_limits(max_bytes=before["max_bytes"], max_nodes=20_000)
        assert exoctl.get_limits()["max_nodes"] == 20_000
    finally:
        exoctl.set_limits(**before)
    assert exoctl.get_limits() == before
    with pytest.raises(ValueError, match="unknown limit"):
        exoctl.set_limits(max_memory=1)
    with pytest.raises(ValueError, match="max_bytes"):
        exoctl.set_limits(max_bytes=0)
    with pytest.raises(TypeError, match="max_bytes"):
        exoctl.set_limits(max_bytes=1.5)


def test_one_bad_run_in_a_batch_is_refused_before_any_run():
    good = dict(plant=LEG, controller=PdGravity.paper(), reference=REF, duration=0.1)
    bad = dict(good, duration=1e6)
    with pytest.raises(ValueError, match=r"runs\[1\].*log_every"):
        exoctl.simulate_batch([good, bad, good])
    assert len(exoctl.simulate_batch([good, good])) == 2


# ---------------------------------------------------------------- hangs: bounded loops


@pytest.mark.parametrize("threads", [10**5, 2**40, -1, 0])
def test_threads_are_bounded(threads):
    run = dict(plant=LEG, controller=PdGravity.paper(), reference=REF, duration=0.01)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="threads"):
        exoctl.simulate_batch([run], threads=threads)
    with pytest.raises(ValueError, match="threads"):
        exoctl.tune.pso(
            PdGravity, particles=2, iterations=1, cycles=1, progress=False, threads=threads
        )
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize("duration", [1e6, 1e12, 1e308])
def test_seated_rest_is_bounded_and_recovers(duration):
    exo = exoctl.HybridSitToStand()
    t0 = time.perf_counter()
    a, mu = exo.rest([0.5] * 4, [0.5] * 4, duration)
    assert time.perf_counter() - t0 < 1.0
    np.testing.assert_allclose(a, 0.0, atol=1e-12)
    np.testing.assert_allclose(mu, 1.0, atol=1e-12)


def test_seated_rest_matches_fine_steps_over_a_short_rest():
    """Over a rest shorter than 40 activation time constants the rest is still stepped at
    1 ms; a rest of 60 s (coarse tail) matches 1 ms steps of the exact held-activation step
    to the model's accuracy."""
    exo = exoctl.HybridSitToStand()
    a0, mu0 = [0.8, 0.2, 0.5, 0.0], [0.6, 0.7, 0.9, 0.95]
    a, mu = exo.rest(a0, mu0, 60.0)
    # 60 s as 60 one-second rests: every call's fine phase covers the whole second.
    a2, mu2 = np.array(a0), np.array(mu0)
    for _ in range(60):
        a2, mu2 = exo.rest(a2, mu2, 1.0)
    np.testing.assert_allclose(mu, mu2, rtol=0, atol=1e-6)
    np.testing.assert_allclose(a, a2, rtol=0, atol=1e-9)


def test_run_trials_with_a_huge_rest_is_bounded():
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", exoctl.RunStatusWarning)
        runs = exoctl.hybrid.run_trials(2, rest=1e12, dt=2e-3, progress=False)
    assert len(runs) == 2
    assert time.perf_counter() - t0 < 60.0
    np.testing.assert_allclose(runs[1].fatigue[0], 1.0, atol=1e-9)


def test_linearize_bounds_and_refuses_a_period_not_a_multiple_of_dt():
    with pytest.raises(ValueError, match="control_period.*asks for"):
        exoctl.linearize(LEG, CtSmc.paper(), REF, control_period=1e12)
    with pytest.raises(ValueError, match="control_period.*asks for"):
        exoctl.linearize(LEG, CtSmc.paper(), REF, control_period=1.0, dt=1e-9)
    with pytest.raises(ValueError, match="control_period.*multiple of dt"):
        exoctl.linearize(LEG, CtSmc.paper(), REF, control_period=1.5e-3, dt=1e-3)


# ---------------------------------------------------------------- silent wrong answers


def test_an_unstable_rk4_step_leaves_the_envelope_and_warns():
    with pytest.warns(exoctl.RunStatusWarning, match="left_envelope"):
        res = exoctl.simulate(LEG, PdGravity.paper(), REF, 0.3, dt=0.02)
    assert res.status == "left_envelope"
    assert res.status_at is not None and 0.0 <= res.status_at <= 0.3
    assert np.abs(res.q).max() > 10.0  # what the status reports is really there
    with pytest.warns(exoctl.RunStatusWarning):
        res.metrics()


def test_a_good_run_is_completed_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error", exoctl.RunStatusWarning)
        res = exoctl.simulate(LEG, PdGravity.paper(), REF, 6.2, dt=1e-3)
        res.metrics()
    assert res.status == "completed" and res.events == {} and res.status_at is None


def test_hardware_like_bs_st_smc_says_lost_tracking():
    """Issue 13's example: completed with a knee peak error of 3.5 rad before."""
    with pytest.warns(exoctl.RunStatusWarning):
        res = exoctl.simulate(
            LEG, BacksteppingSuperTwisting.paper(), REF, 6.2, dt=1 / 2100, condition="hardware_like"
        )
    assert res.status != "completed"
    assert "lost_tracking" in res.events
    t = res.events["lost_tracking"]
    i = int(np.searchsorted(res.t, t))
    assert np.abs(res.error[i]).max() > 0.5
    assert np.abs(res.error[:i]).max() <= 0.5


def test_a_condition_is_checked_even_when_an_equal_one_was_built_before():
    """Conditions build their core object once (a cache keyed by value); the check at
    construction does not use it: ``seed=True`` equals ``seed=1`` as a key, and is refused."""
    from exoctl.conditions import Condition

    good = Condition("custom", seed=1, counts_per_rev=4096.0)
    exoctl.simulate(LEG, PdGravity.paper(), REF, 0.1, condition=good)
    for bad in ({"seed": True}, {"seed": 1.0}):
        with pytest.raises(TypeError, match="seed"):
            Condition("custom", counts_per_rev=4096.0, **bad)


def test_run_checks_are_settable():
    run = dict(plant=LEG, controller=PdGravity.paper(), reference=REF, duration=0.3, dt=0.02)
    with pytest.warns(exoctl.RunStatusWarning):
        tight = exoctl.simulate(**run, checks={"max_angle": 1e9, "max_velocity": 1e9})
    assert "left_envelope" not in tight.events
    with pytest.warns(exoctl.RunStatusWarning, match="lost_tracking"):
        exoctl.simulate(LEG, PdGravity.paper(), REF, 1.0, checks={"tracking_bound": 1e-6})
    for bad in ({"saturation_share": 2.0}, {"tracking_bound": -1.0}, {"colour": 1.0}):
        with pytest.raises(ValueError, match="checks"):
            exoctl.simulate(LEG, PdGravity.paper(), REF, 0.1, checks=bad)


@pytest.mark.parametrize(
    "mode",
    [
        {},
        {"log_every": 3},
        {"continuous": True, "control_period": None},
        {"inner_loop": "continuous"},
    ],
    ids=["sampled", "log_every", "continuous", "two_rate"],
)
@pytest.mark.parametrize("kind", ["angle", "velocity"])
def test_left_envelope_is_flagged_at_the_first_logged_row_beyond_its_bound(mode, kind):
    """The envelope is checked on every logged row (as the rows are recorded, or over the log
    of a two-rate run): the flag's time is the first row whose plant angle (q_e, q_m) or
    velocity (q_e', q_m') exceeds the bound, computed here from the log."""
    law = CtSmc.paper() if mode else PdGravity.paper()
    run = dict(plant=LEG, controller=law, reference=REF, duration=1.0, dt=1e-3, **mode)
    free = exoctl.simulate(**run, checks={"tracking_bound": float("inf")})
    cols = [0, 1, 4, 5] if kind == "angle" else [2, 3, 6, 7]
    peak = np.abs(free.x[:, cols]).max(axis=1)
    bound = float(np.quantile(peak, 0.5))  # crossed mid-run
    first = free.t[np.argmax(peak > bound)]
    key = "max_angle" if kind == "angle" else "max_velocity"
    with pytest.warns(exoctl.RunStatusWarning, match="left_envelope"):
        res = exoctl.simulate(**run, checks={"tracking_bound": float("inf"), key: bound})
    assert res.events["left_envelope"] == first
    np.testing.assert_array_equal(res.x, free.x)


def test_pso_with_a_nan_objective_is_an_error_and_never_leaves_the_box():
    with pytest.raises(ValueError, match="objective.*no finite cost"):
        exoctl.tune.pso(
            PdGravity,
            lower=100.0,
            upper=200.0,
            objective=lambda g: float("nan"),
            particles=4,
            iterations=2,
            cycles=1,
            progress=False,
        )
    calls = iter(range(10**6))
    best = exoctl.tune.pso(
        PdGravity,
        lower=100.0,
        upper=200.0,
        objective=lambda g: float("nan") if next(calls) % 2 else float(np.sum(g)),
        particles=4,
        iterations=3,
        cycles=2,
        progress=False,
    )
    flat = np.concatenate(list(best.gains.values()))
    assert np.all((flat >= 100.0) & (flat <= 200.0)), flat
    assert np.isfinite(best.best_cost)


def test_complex_input_is_a_type_error_naming_the_argument():
    with pytest.raises(TypeError, match="x0.*complex"):
        exoctl.simulate(LEG, PdGravity.paper(), REF, 0.1, x0=np.zeros(8, dtype=complex))
    with pytest.raises(TypeError, match="y.*complex"):
        PdGravity.paper().step(0.0, [1j] * 8, [[0, 0], [0, 0]])
    with pytest.raises(TypeError, match="x.*complex"):
        LEG.derivative(np.zeros(8, dtype=complex), [0.0, 0.0])
    with pytest.raises(TypeError, match="upper"):
        exoctl.tune.pso(PdGravity, upper=[1 + 1j] * 4, progress=False)


def test_a_non_finite_internal_holds_the_last_finite_command():
    c = CtSmc.paper()
    ref = [[0.1, 0.2], [0.0, 0.0]]
    good = c.step(0.0, LEG.state_on([0.1, 0.2]), ref)
    assert c.step_status == "ok" and np.all(np.isfinite(good))
    held = c.step(1e-3, [1e200] * 8, ref)
    assert c.step_status == "held" and c.held_steps == 1
    np.testing.assert_array_equal(held, good)
    c.step(2e-3, LEG.state_on([0.1, 0.2]), ref)
    assert c.step_status == "ok" and c.held_steps == 1
    c.reset()
    assert c.held_steps == 0
    first = CtSmc.paper()
    np.testing.assert_array_equal(first.step(0.0, [1e200] * 8, ref), [0.0, 0.0])
    assert first.step_status == "held"


def test_a_time_jump_never_makes_the_states_non_finite():
    b = BacksteppingSuperTwisting.paper()
    ref = [[0.1, 0.1], [0.0, 0.0]]
    b.step(0.0, [0.0] * 8, ref)
    for t in (1e300, 1.7e308):
        u = b.step(t, [0.0] * 8, ref)
        assert np.all(np.isfinite(b.state)) and np.all(np.isfinite(u))


def test_one_t_rule_for_every_plant():
    for plant, x, u in (
        (LEG, np.zeros(8), np.zeros(2)),
        (exoctl.HybridSitToStand(), np.zeros(12), np.zeros(6)),
        (exoctl.SerialArm(), np.zeros(8), np.zeros(4)),
    ):
        for t in (float("nan"), float("inf")):
            with pytest.raises(ValueError, match="t: must be finite"):
                plant.derivative(x, u, t=t)


# ---------------------------------------------------------------- consistency of errors


@pytest.mark.parametrize(
    "call",
    [
        lambda: exoctl.tune.pso(PdGravity, seed=-1, progress=False),
        lambda: exoctl.simulate(LEG, PdGravity.paper(), REF, 0.1, log_every=-1),
        lambda: exoctl.simulate(LEG, PdGravity.paper(), REF, 0.1, log_every=2**80),
        lambda: exoctl.simulate_hri("C1", log_every=0),
        lambda: exoctl.simulate_batch(
            [dict(plant=LEG, controller=PdGravity.paper(), reference=REF, duration=0.1)], threads=-1
        ),
    ],
)
def test_out_of_range_integers_are_value_errors_naming_the_argument(call):
    with pytest.raises(ValueError, match=r"^(seed|log_every|threads):"):
        call()


def test_wrong_types_name_their_argument():
    with pytest.raises(TypeError, match="seed"):
        exoctl.tune.pso(PdGravity, seed="a", progress=False)
    with pytest.raises(ValueError, match="upper"):
        exoctl.tune.pso(PdGravity, upper=[1.0] * 5, progress=False)
    with pytest.raises(TypeError, match="timing"):
        exoctl.simulate_sit_to_stand(timing=[0.5, 3.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="settings"):
        exoctl.allocation.MpcAllocator(settings=[3])


def test_allocation_settings_as_a_dict():
    alloc = exoctl.allocation.MpcAllocator(settings={"horizon": 3})
    assert alloc.horizon == 3
    with pytest.raises(TypeError, match="allocation"):
        exoctl.simulate_sit_to_stand(allocation={"horizont": 3})


def test_hri_duration_must_be_a_multiple_of_dt():
    with pytest.raises(ValueError, match="duration"):
        exoctl.simulate_hri("C1", duration=0.10005, dt=1e-3)


def test_a_start_below_the_fatigue_floor_is_refused():
    with pytest.raises(ValueError, match="fatigue.*mu_min"):
        exoctl.simulate_sit_to_stand(fatigue=0.0)
    with pytest.raises(ValueError, match="fatigue.*mu_min"):
        exoctl.HybridSitToStand().rest([0.0] * 4, [0.0] * 4, 1.0)


def test_core_limits_are_exposed():
    assert set(_core.default_limits()) == {
        "max_bytes",
        "max_steps",
        "max_threads",
        "max_evaluations",
        "max_nodes",
        "max_horizon",
    }
