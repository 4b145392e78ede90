"""PSO gain tuning (paper 001 section 3.1): determinism, executors, a known optimum, bad input,
and why the paper's stochastic-variance claim is benchmark-only."""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import exoctl
import exoctl.data
from exoctl import metrics, tune
from exoctl.controllers import ArmPdGravity, BacksteppingSuperTwisting, CtSmc, PdGravity

# A box where PD+G is mostly stable (Table 4's hip Kd 0.88 is already unstable, A7), so the
# costs compared are finite.
SMALL = {
    "particles": 12,
    "iterations": 4,
    "cycles": 2,
    "progress": False,
    "upper": [400.0, 40.0, 0.5, 0.5],
}


def same(a: tune.PsoResult, b: tune.PsoResult) -> None:
    assert a.best_cost == b.best_cost
    for k in a.gains:
        np.testing.assert_array_equal(a.gains[k], b.gains[k])
    np.testing.assert_array_equal(a.history, b.history)


def test_result_is_a_ready_controller_and_history_is_monotone() -> None:
    r = tune.pso(PdGravity, **SMALL)
    assert isinstance(r.controller, PdGravity)
    np.testing.assert_array_equal(r.controller.kp, r.gains["kp"])
    assert r.evaluations == 12 * 4 * 2 and len(r.history) == 8
    assert np.all(r.history[1:] <= r.history[:-1])  # the best cost never increases
    best = np.concatenate([r.gains["kp"], r.gains["kd"]])
    assert tune.problem(PdGravity).evaluate(best[None, :])[0] == r.best_cost


def test_identical_on_one_or_two_threads_and_through_an_executor() -> None:
    one = tune.pso(PdGravity, threads=1, **SMALL)
    two = tune.pso(PdGravity, threads=2, **SMALL)
    same(one, two)
    with ThreadPoolExecutor(max_workers=3) as pool:
        same(one, tune.pso(PdGravity, executor=pool, **SMALL))


def test_identical_on_a_local_dask_cluster() -> None:
    distributed = pytest.importorskip("dask.distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        on_dask = tune.pso(PdGravity, executor=client.get_executor(), **SMALL)
    same(tune.pso(PdGravity, **SMALL), on_dask)


def test_finds_a_known_optimum_with_a_user_objective() -> None:
    target = np.array([1200.0, 300.0, 40.0, 2500.0])
    r = tune.pso(
        PdGravity,
        particles=40,
        iterations=30,
        cycles=3,
        progress=False,
        objective=lambda g: float(np.sum(((g - target) / 5000.0) ** 2)),
    )
    got = np.concatenate([r.gains["kp"], r.gains["kd"]])
    np.testing.assert_allclose(got, target, atol=5.0)  # 0.1 % of the box


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"particles": -1}, "particles"),
        ({"iterations": 0}, "iterations"),
        ({"lower": 10.0, "upper": 10.0}, "upper"),
        ({"weights": (1.0, float("nan"), 1.0, 1e4)}, "weights"),
        ({"weights": (1.0, 1.0)}, "weights"),
        ({"dt": 0.0}, "dt"),
        ({"condition": "marsquake"}, "condition"),
        ({"shrink": 1.5}, "shrink"),
    ],
)
def test_bad_settings_raise_value_errors(kwargs, name) -> None:
    with pytest.raises(ValueError, match=name):
        tune.pso(PdGravity, **{**SMALL, **kwargs})


def test_bad_types_raise_type_errors() -> None:
    with pytest.raises(TypeError, match="controller"):
        tune.pso(object, **SMALL)
    with pytest.raises(TypeError, match="executor"):
        tune.pso(PdGravity, executor="dask", **SMALL)
    with pytest.raises(TypeError, match="particles"):
        tune.pso(PdGravity, **{**SMALL, "particles": 1.5})


def test_cascades_are_tuned_in_continuous_time() -> None:
    p = tune.problem(CtSmc)
    table4 = np.concatenate(
        [CtSmc.paper().gains[k] for k in ("k", "lambda_", "kp_motor", "kv_motor")]
    )
    # Regression value (commit c19cfb9): Table 4's CT-SMC costs 0.110 here; a law scored in
    # sampled time instead diverges (cost >= tune.DIVERGED_COST).
    assert p.evaluate(table4[None, :])[0] < 0.5
    assert len(tune.problem(BacksteppingSuperTwisting).gain_names) == 8


def test_a_budget_the_suite_can_afford_cannot_decide_the_variance_claim() -> None:
    """Section 3.1's claim (ten seeds' final costs within 1 %) needs the full 150 x 50 x 4
    budget: the report calls it undecided and ``benchmarks/bench_pso.py --variance`` measures
    it. This is why: at 20 x 10 x 2 a run in the paper's [0, 5000] box ends on diverged gains
    (the hip Kd must stay below 0.515, a 1e-4 sliver of the box, docs/assumptions.md A7), so
    near-equal costs there would say nothing about convergence."""
    r = tune.pso(PdGravity, particles=20, iterations=10, cycles=2, seed=42, progress=False)
    assert r.best_cost >= tune.DIVERGED_COST, r.best_cost


def test_tuning_study_and_cli_write_the_report(tmp_path) -> None:
    from exoctl.__main__ import main
    from exoctl.studies import paper001_tuning

    args = ["tune", "--out", str(tmp_path), "--no-progress", "--particles", "6"]
    args += ["--iterations", "2", "--cycles", "1", "--controllers", "pd_gravity", "ct_smc"]
    assert main(args) == 0
    report = (tmp_path / "paper001" / "tuning.md").read_text()
    assert "Table 4" in report and "Table 5" in report
    assert "deviation): undecided (benchmark-only" in report
    gains = (tmp_path / "paper001" / "tuning_gains.csv").read_text()
    assert gains.count("pd_gravity") == 4 and gains.count("ct_smc") == 8
    v = paper001_tuning.variance(seeds=range(42, 44), particles=6, iterations=2, cycles=1)
    assert len(v) == 2
    costs = v["best_cost"].to_numpy()
    assert v.attrs["rsd"] == pytest.approx(np.std(costs) / np.mean(costs), rel=1e-12)
    # Each seed's cost is a real PSO run: the same seed again gives the same cost.
    again = tune.pso(PdGravity, particles=6, iterations=2, cycles=1, seed=42, progress=False)
    assert costs[0] == again.best_cost


def test_swarm_defaults_have_one_home_the_papers_values() -> None:
    """Section 3.1's swarm (150 particles, 50 iterations, 4 cycles) comes from the core, and
    ``tune.pso``'s signature reads it from there."""
    import inspect

    from exoctl import _core

    d = _core.swarm_defaults()
    assert (d["particles"], d["iterations"], d["cycles"], d["seed"]) == (150, 50, 4, 42)
    params = inspect.signature(tune.pso).parameters
    for name in ("particles", "iterations", "cycles", "seed"):
        assert params[name].default == d[name]
    with pytest.raises(ValueError, match="bogus"):
        _core.Swarm([0.0], [1.0], bogus=1)


# Paper 001's objective, eq. (52), on any plant's run (tune.paper001_cost).


def _eq52_by_hand(run: Any, t_from: float) -> float:
    """Eq. (52) written out in NumPy (the jerk index is exoctl.metrics', eq. (51))."""
    keep = run.t >= t_from - 1e-9
    q, qd = np.atleast_2d(run.q.T).T[keep], np.atleast_2d(run.qd.T).T[keep]
    qr, qdr = np.atleast_2d(run.q_ref.T).T[keep], np.atleast_2d(run.qd_ref.T).T[keep]
    u = np.atleast_2d(run.u.T).T[keep]
    t = run.t[keep]

    def scale(v: float, lo: float, hi: float) -> float:
        return float(np.clip((np.log10(v) - np.log10(lo)) / (np.log10(hi) - np.log10(lo)), 0, 1))

    (p_lo, p_hi), (v_lo, v_hi), (j_lo, j_hi) = tune.DEFAULT_NORMALIZATION
    n = q.shape[1]
    terms = [
        sum(scale(np.mean((qr[:, j] - q[:, j]) ** 2), p_lo, p_hi) for j in range(n)) / n,
        sum(scale(np.mean((qdr[:, j] - qd[:, j]) ** 2), v_lo, v_hi) for j in range(n)) / n,
        sum(scale(metrics.jerk_index(t, q[:, j]), j_lo, j_hi) for j in range(n)) / n,
    ]
    excess = max(float(np.max(np.abs(u))) - 50.0, 0.0)
    w1, w2, w3, w4 = tune.PAPER_WEIGHTS
    return w1 * terms[0] + w2 * terms[1] + w3 * terms[2] + w4 * excess


def test_paper001_cost_of_a_leg_run_is_the_swarms_cost() -> None:
    gains = np.array([209.4915, 8.9701, 0.3, 0.0])  # (kp hip, kp knee, kd hip, kd knee)
    swarm_cost = tune.problem(PdGravity).evaluate(gains[None, :])[0]
    # The swarm's run: one settling cycle and one scored, 1 ms, unsaturated, no motor damping.
    law = PdGravity(kp=gains[:2], kd=gains[2:], motor_damping=[0.0, 0.0], tau_max=1e300)
    run = exoctl.simulate(
        exoctl.SeaLeg(), law, exoctl.GaitReference(), duration=12.4, dt=1e-3, u_limit=1e300
    )
    assert run.status == "completed"
    # Two code paths to the same trajectory (the swarm's unsaturated run, simulate's):
    # measured 9e-14 relative apart.
    assert tune.paper001_cost(run, t_from=6.2) == pytest.approx(swarm_cost, rel=1e-11)
    assert tune.paper001_cost(run, t_from=6.2) == pytest.approx(_eq52_by_hand(run, 6.2), rel=1e-9)


def _three_joint_arm() -> exoctl.SerialArm:
    links = [
        {
            "a": a,
            "alpha": al,
            "d": 0.0,
            "mass": 1.5,
            "com": (0.15, 0.0, 0.0),
            "inertia": 0.01 * np.eye(3),
        }
        for a, al in ((0.0, 0.0), (0.3, 1.2), (0.3, 0.0))
    ]
    return exoctl.SerialArm.from_dh(links, gravity=(0.0, 0.0, -9.81), tool=(0.2, 0.0, 0.0))


KNEE_SWING = {"period": 2.0, "offset": [-0.6], "sin": [[0.4]]}


def _knee_chain(stiffness: float = 300.0, torque_limit: float = 1e6) -> exoctl.SeaChain:
    """The shipped knee exoskeleton behind a spring, with a limit above any torque scored."""
    knee = exoctl.SerialArm.from_urdf(exoctl.data.knee_exo_urdf(), base="thigh_cuff", tip="foot")
    return exoctl.SeaChain(
        knee,
        stiffness=stiffness,
        motor_inertia=0.02,
        motor_damping=1.0,
        torque_limit=torque_limit,
    )


def test_paper001_cost_on_an_arm_and_a_chain_averages_over_their_joints() -> None:
    arm = _three_joint_arm()
    swing = {"period": 2.0, "offset": [0.2, -0.3, 0.5], "sin": 0.2}
    run = exoctl.simulate(
        arm, ArmPdGravity(model=arm, kp=150.0, kd=15.0), swing, duration=2.0, q0=[0.2, -0.3, 0.5]
    )
    assert run.status == "completed" and run.q.shape[1] == 3
    assert tune.paper001_cost(run, t_from=1.0) == pytest.approx(_eq52_by_hand(run, 1.0), rel=1e-9)
    sea = _knee_chain()
    law = exoctl.ChainLaw.pd_gravity(sea, kp=200.0, kd=5.0, motor_damping=3.0)
    chain_run = exoctl.simulate(sea, law, KNEE_SWING, duration=4.0)
    cost = tune.paper001_cost(chain_run, t_from=2.0)
    assert cost == pytest.approx(_eq52_by_hand(chain_run, 2.0), rel=1e-9)
    # The torque penalty: the same run scored against a 5 N m limit pays W4 per N m over it.
    excess = float(np.max(np.abs(chain_run.u[chain_run.t >= 2.0 - 1e-9]))) - 5.0
    assert excess > 0
    assert tune.paper001_cost(chain_run, t_from=2.0, tau_limit=5.0) == pytest.approx(
        cost + 1e4 * excess, rel=1e-12
    )


def test_minimize_tunes_a_chain_on_paper001_cost() -> None:
    sea = _knee_chain()

    def cost(x: np.ndarray) -> float:
        law = exoctl.ChainLaw.pd_gravity(sea, kp=x[0], kd=x[1], motor_damping=x[2])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # failed runs are scored, not reported
            run = exoctl.simulate(sea, law, KNEE_SWING, duration=4.0, log_every=2)
        return tune.paper001_cost(run, t_from=2.0, horizon=4.0)

    start = cost(np.array([100.0, 2.0, 1.0]))
    found = tune.minimize(
        cost, [10, 0, 0], [290, 20, 10], particles=8, iterations=5, cycles=1, progress=False
    )
    assert found.best_cost < start
    assert found.best_cost == pytest.approx(cost(found.best), rel=0, abs=0)


def test_paper001_cost_of_a_diverged_run_and_bad_input() -> None:
    stiff = _knee_chain(stiffness=3e5, torque_limit=1e12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = exoctl.simulate(
            stiff, exoctl.ChainLaw.pd_gravity(stiff, kp=1e5, kd=1e3), KNEE_SWING, duration=4.0
        )
    assert run.status == "diverged" and run.status_at is not None
    want = tune.DIVERGED_COST * (2.0 - run.status_at / 4.0)
    assert tune.paper001_cost(run, horizon=4.0) == want
    assert tune.paper001_cost(run) == 2.0 * tune.DIVERGED_COST
    good = exoctl.simulate(
        exoctl.SeaLeg(), PdGravity.paper(), exoctl.GaitReference(), duration=1.0, dt=1e-3
    )
    with pytest.raises(TypeError, match="run"):
        tune.paper001_cost({"t": [0.0]})
    with pytest.raises(ValueError, match="t_from"):
        tune.paper001_cost(good, t_from=0.999)
    with pytest.raises(ValueError, match="weights"):
        tune.paper001_cost(good, weights=[1.0, 1.0])
    with pytest.raises(ValueError, match="normalization"):
        tune.paper001_cost(good, normalization=[[1.0, 0.5], [1e-10, 1e2], [1.0, 1e12]])
    with pytest.raises(ValueError, match="tau_limit"):
        tune.paper001_cost(good, tau_limit=-1.0)
    with pytest.raises(ValueError, match="horizon"):
        tune.paper001_cost(good, horizon=0.0)
