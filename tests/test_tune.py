"""PSO gain tuning (paper 001 section 3.1): determinism, executors, a known optimum, bad input,
and why the paper's stochastic-variance claim is benchmark-only."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from exoctl import tune
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc, PdGravity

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
