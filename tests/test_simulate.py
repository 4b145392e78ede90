"""The closed-loop engine through Python: results, sampling, determinism, the GIL."""

from __future__ import annotations

import numpy as np

import exoctl
from exoctl.controllers import PdGravity


def test_result_shapes_and_start_on_reference(leg, gait) -> None:
    res = exoctl.simulate(leg, PdGravity.paper(), gait, duration=1.0, dt=1e-3)
    assert res.status == "completed" and not res.diverged
    assert res.t.shape == (1001,) and res.x.shape == (1001, 8)
    assert res.u.shape == (1001, 2) and res.r.shape == (1001, 10)
    np.testing.assert_allclose(res.q[0], gait.sample(0.0)["q"])
    np.testing.assert_allclose(res.q_ref, gait.sample(res.t)["q"], atol=1e-12)
    assert res.saturated_samples == 0 and res.control_samples == 1001


def test_zero_order_hold_at_21_hz(leg, gait) -> None:
    # 21 Hz is not a multiple of 1 ms; use dt = 1/2100 s (100 steps per control period).
    dt = 1.0 / 2100.0
    res = exoctl.simulate(
        leg, PdGravity.paper(), gait, duration=2100 * dt, dt=dt, control_period=100 * dt
    )
    assert res.control_samples == 22  # t = 0, 1/21, ..., 1 s
    u = res.u[:, 0]
    assert np.all(u[1:100] == u[0]) and u[100] != u[99]


def test_runs_are_bit_identical_and_do_not_touch_the_controller(leg, gait) -> None:
    from exoctl.controllers import Pid

    c = PdGravity.paper()
    a = exoctl.simulate(leg, c, gait, duration=2.0)
    b = exoctl.simulate(leg, c, gait, duration=2.0)
    np.testing.assert_array_equal(a.x, b.x)
    # A law with an internal state, moved away from its initial state by device steps: a run
    # neither uses nor changes that state (it starts from the law's initial state).
    used = Pid(kp=[50.0, 5.0], ki=[5.0, 1.0], kd=[0.3, 0.0])
    r = gait.sample(0.0)
    ref = np.vstack([r["q"], r["qd"], r["qdd"], r["qddd"], r["qdddd"]])
    for k in range(20):
        used.step(k * 1e-3, leg.state_on(r["q"] + [0.05, -0.05]), ref)
    state = used.state.copy()
    gains = {k: np.array(v) for k, v in used.gains.items()}
    assert np.any(state != 0)
    fresh = Pid(kp=[50.0, 5.0], ki=[5.0, 1.0], kd=[0.3, 0.0])
    np.testing.assert_array_equal(
        exoctl.simulate(leg, used, gait, duration=0.5).x,
        exoctl.simulate(leg, fresh, gait, duration=0.5).x,
    )
    np.testing.assert_array_equal(used.state, state)
    for k, v in used.gains.items():
        np.testing.assert_array_equal(v, gains[k])


def test_parallel_threads_give_identical_results(leg, gait) -> None:
    from concurrent.futures import ThreadPoolExecutor

    serial = exoctl.simulate(leg, PdGravity.paper(), gait, duration=3.0).x
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(
            pool.map(
                lambda _: exoctl.simulate(leg, PdGravity.paper(), gait, duration=3.0).x, range(4)
            )
        )
    for r in results:
        np.testing.assert_array_equal(r, serial)


def test_the_gil_is_released_during_a_run(leg, gait, assert_releases_the_gil) -> None:
    # One call of 3e6 steps (about 1.3 s here, 0.9 s on a quick machine) with the damped
    # PD+G of the linearisation test below, so that the long run stays on the gait.
    damped = PdGravity(kp=[209.4915, 8.9701], kd=[0.3, 0.0])
    assert_releases_the_gil(
        lambda: exoctl.simulate(leg, damped, gait, duration=3000.0, dt=1e-3, log_every=1000)
    )


def test_divergence_is_reported_not_raised(gait) -> None:
    # A huge gain on a soft spring: the explicit loop blows up; the run stops and says when.
    leg = exoctl.SeaLeg(j=1e-6)
    res = exoctl.simulate(
        leg, PdGravity(kp=1e4, kd=10.0, model=leg), gait, duration=1.0, u_limit=1e9
    )
    assert res.diverged and res.diverged_at is not None
    assert np.all(np.isfinite(res.x))
    assert res.t[-1] < res.diverged_at


def test_window_and_plot(tmp_path, leg, gait) -> None:
    res = exoctl.simulate(leg, PdGravity.paper(), gait, duration=2.0)
    w = res.window(0.5, 1.5)
    assert w.t[0] == 0.5 and np.isclose(w.t[-1], 1.5)
    res.plot(tmp_path / "p.png", title="t")
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_linearize_finds_the_published_instability(leg, gait) -> None:
    lin = exoctl.linearize(leg, PdGravity.paper(), gait)
    # The issue's own measurement: +0.50 +- 117j rad/s.
    assert lin.max_real > 0.3 and not lin.stable
    assert abs(abs(lin.eigenvalues[0].imag) - 117.0) < 3.0
    damped = exoctl.linearize(leg, PdGravity(kp=[209.4915, 8.9701], kd=[0.3, 0.0]), gait)
    assert damped.stable


def _runs(leg, gait) -> list[dict]:
    from exoctl.controllers import ALL

    return [
        {
            "plant": leg,
            "controller": cls.paper(),
            "reference": gait,
            "duration": 0.5,
            "dt": 1e-4,
            "continuous": True,
            "condition": cond,
        }
        for cond in ("ideal", "nonideal")
        for cls in ALL.values()
    ]


def test_batch_is_parallel_deterministic_and_equals_single_runs(leg, gait) -> None:
    runs = _runs(leg, gait)
    one = exoctl.simulate_batch(runs, threads=1)
    two = exoctl.simulate_batch(runs, threads=2)
    single = [exoctl.simulate(**r) for r in runs]
    for a, b, c in zip(one, two, single, strict=True):
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.x, c.x)
        assert a.setting == c.setting and a.condition == c.condition


def test_batch_rejects_bad_runs(leg, gait) -> None:
    import pytest

    with pytest.raises(TypeError, match="runs"):
        exoctl.simulate_batch("not a list")
    with pytest.raises(TypeError, match=r"runs\[0\]"):
        exoctl.simulate_batch([{"plant": leg, "controller": PdGravity.paper(), "duration": 1}])
    with pytest.raises(ValueError, match="duration"):
        exoctl.simulate_batch(
            [{"plant": leg, "controller": PdGravity.paper(), "reference": gait, "duration": -1}]
        )
    with pytest.raises(ValueError, match="threads"):
        exoctl.simulate_batch(_runs(leg, gait)[:1], threads=0)
