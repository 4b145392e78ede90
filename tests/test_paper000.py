"""Paper 000, part 1: the hybrid plant, the MPC allocation against an independent solver, the
boundary checks, and the sit-to-stand claims (fatigue, shares, limits, standing)."""

from __future__ import annotations

import numpy as np
import pytest

import exoctl
from exoctl import InvalidArgumentError
from exoctl.allocation import AllocationSettings, MpcAllocator
from exoctl.hybrid import HybridSitToStand, TrialTiming, run_trials, simulate_sit_to_stand

H = 20
#: How far the MPC's FES share may sit from eq. (49)'s closed form (the penalties, the lag).
#: A regression value: the gap measured at commit 9c6d4c8 is +0.042 at fresh muscle, +0.033
#: at mu = 0.7 and +0.004 at mu = 0.4; a wrong weight moves it by more (w = 2 would give 0.35
#: at fresh muscle instead of 0.52).
SHARE_TOLERANCE = 0.05


@pytest.fixture(scope="module")
def exo() -> HybridSitToStand:
    return HybridSitToStand()


def knee_problem(exo: HybridSitToStand, fatigue: float = 0.8) -> dict:
    """A knee demand rising 60 -> 110 N m with the muscles' gains along a rise."""
    p = exo.params()
    k = np.arange(1, H + 1)
    theta = -1.57 + 1.2 * k / H
    gains = []
    for m in range(2):
        z = (theta - p["optimal_angle"][m]) / p["angle_width"][m]
        fv = 0.54 * np.arctan(5.69 * (-p["direction"][m] * 0.3 / p["max_speed"][m]) + 0.51) + 0.745
        gains.append(p["peak_torque"][m] * np.exp(-(z**2)) * fv)
    return {
        "demand": 60 + 50 * k / H,
        "gains": np.array(gains),
        "activation": [0.3, 0.0],
        "fatigue": [fatigue, fatigue],
        "previous": [0.3, 0.0],
    }


# --- the plant ------------------------------------------------------------------------------


def test_plant_parameters_round_trip_and_override(exo) -> None:
    p = exo.params()
    assert p["masses"] == [12.59, 44.57] and p["mu_min"] == [0.2] * 4
    heavier = exo.replace(masses=[15.0, 50.0], t_fatigue=20.0)
    assert heavier.params()["masses"] == [15.0, 50.0]
    assert heavier.params()["t_fatigue"] == [20.0] * 4
    assert exo.params()["masses"] == [12.59, 44.57]


def test_static_inverse_dynamics_is_gravity_away_from_the_joint_limits(exo) -> None:
    q = np.array([-1.0, 1.0])
    tau = exo.inverse_dynamics(q, [0, 0], [0, 0])
    np.testing.assert_allclose(tau, exo.gravity_torque(q), atol=1e-6)
    # Seat-off, trunk 40 deg forward: about 130 N m at the (lumped) knees. Regression band
    # set at commit 7e3d4b0 around the value measured then and now (129.5 N m).
    tau = exo.inverse_dynamics(exo.seat_off(), [0, 0], [0, 0])
    assert 120 < tau[0] < 140


def test_fes_torque_shapes_and_signs(exo) -> None:
    x = exo.state(exo.seat_off(), activation=1.0)
    single = exo.fes_torque(x)
    many = exo.fes_torque(np.tile(x, (3, 1)))
    assert single.shape == (2,) and many.shape == (3, 2)
    np.testing.assert_array_equal(many[1], single)
    # One muscle at a time (order: knee extensor, knee flexor, hip extensor, hip flexor): its
    # joint gets direction * mu * a * peak * exp(-z^2) * f_v(theta'), the other joint nothing.
    p = exo.params()
    q, qd = np.array([-1.0, 1.2]), np.array([0.4, -0.7])
    for m in range(4):
        joint = m // 2
        x = exo.state(q, qd, activation=0.0, fatigue=0.8)
        x[4 + m] = 0.6  # activation of muscle m; fatigue 0.8 on every muscle
        z = (q[joint] - p["optimal_angle"][m]) / p["angle_width"][m]
        v = -p["direction"][m] * qd[joint] / p["max_speed"][m]
        fv = 0.54 * np.arctan(5.69 * v + 0.51) + 0.745
        want = p["direction"][m] * 0.8 * 0.6 * p["peak_torque"][m] * np.exp(-(z**2)) * fv
        tau = exo.fes_torque(x)
        assert tau[joint] == pytest.approx(want, rel=1e-12)
        assert tau[1 - joint] == 0.0
        assert np.sign(tau[joint]) == p["direction"][m] != 0
    # Each joint's extensor and flexor pull opposite ways.
    d = np.asarray(p["direction"])
    assert d[0] == -d[1] and d[2] == -d[3]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"masses": [1.0]}, "masses"),
        ({"peak_torque": [1.0, np.nan, 1.0, 1.0]}, "peak_torque"),
        ({"mu_min": 1.5}, "muscles"),
        ({"wings": 2}, "wings"),
        ({"t_fatigue": -1.0}, "muscles"),
    ],
)
def test_bad_plant_overrides_name_the_argument(kwargs, name) -> None:
    with pytest.raises(InvalidArgumentError, match=name):
        HybridSitToStand(**kwargs)


def test_rest_recovers_fatigue(exo) -> None:
    a, mu = exo.rest([1.0, 0, 1.0, 0], [0.5, 1.0, 0.5, 1.0], 50.0)
    assert np.all(a < 1e-6)
    # mu' = (1 - mu) / T_rec at zero activation: 1 - 0.5 e^-1 after T_rec.
    np.testing.assert_allclose(mu[0], 1 - 0.5 * np.exp(-1.0), rtol=1e-3)
    with pytest.raises(InvalidArgumentError, match="duration"):
        exo.rest([0] * 4, [1] * 4, -1.0)


# --- the allocation -------------------------------------------------------------------------


def test_qp_agrees_with_an_independent_solver(exo) -> None:
    """The QP Clarabel solved, re-solved by OSQP to tight tolerances. This checks the solver
    on the exported matrices, not the formulation (the same wrong matrices would agree too);
    the formulation is checked against the exact cost in the test below."""
    import osqp
    import scipy.sparse as sp

    # Clarabel at a tight tolerance, so that the agreement measures the formulation.
    alloc = MpcAllocator(exo, "knee", horizon=H, qp_tolerance=1e-10)
    alloc.step(**knee_problem(exo))
    alloc.step(**knee_problem(exo))  # the second QP of a warm-started SQP
    d = alloc.qp_data()
    assert d is not None
    P, q, A, b, neq = d.P, d.q, d.A, d.b, d.equalities
    lower = np.concatenate([b[:neq], np.full(len(b) - neq, -np.inf)])
    solver = osqp.OSQP()
    solver.setup(
        sp.csc_matrix(np.triu(P)),
        q,
        sp.csc_matrix(A),
        lower,
        b,
        eps_abs=1e-10,
        eps_rel=1e-10,
        max_iter=200_000,
        polishing=True,
        verbose=False,
    )
    res = solver.solve(raise_error=False)
    assert res.info.status_val in (1, 2), res.info.status
    x_clarabel = d.x
    obj = lambda x: 0.5 * x @ P @ x + q @ x  # noqa: E731
    assert abs(obj(res.x) - obj(x_clarabel)) < 1e-6 * max(1.0, abs(obj(res.x)))
    np.testing.assert_allclose(x_clarabel, res.x, atol=1e-5)


def test_the_qp_plan_minimises_the_exact_cost(exo) -> None:
    """A check of the formulation, not of the solver (the OSQP test above re-solves the same
    matrices, so a wrongly built QP would pass it): the SQP's plan is a minimiser of the exact
    cost ``J`` of eq. (49), evaluated by ``cost`` from the plan by the muscle model, without
    the QP. No random feasible plan near it does better, and ``step`` reports that ``J``."""
    problem = knee_problem(exo)
    alloc = MpcAllocator(
        exo, "knee", horizon=H, tolerance=1e-9, max_iterations=20, qp_tolerance=1e-10
    )
    out = alloc.step(**problem)
    assert out.status == "solved"
    plan = alloc.plan()
    j_star = alloc.cost(plan, **problem)
    assert out.cost == pytest.approx(j_star, rel=1e-9)
    rng = np.random.default_rng(1)
    worse = []
    for _ in range(30):
        d = rng.standard_normal(plan.shape)
        for eps in (1e-2, 1e-3):
            u = np.clip(plan + eps * d, 0.0, 1.0)
            worse.append(alloc.cost(u, **problem) - j_star)
    assert min(worse) > -1e-9 * j_star, min(worse)
    # And the cost is not flat there: a move of 1e-2 costs something measurable.
    assert max(worse) > 1e-6 * j_star


def test_sqp_gradient_and_frozen_reach_the_same_cost(exo) -> None:
    problem = knee_problem(exo)
    costs = {}
    for label, kw in {
        "sqp": {"tolerance": 1e-8, "max_iterations": 10, "qp_tolerance": 1e-9},
        "frozen": {"formulation": "frozen", "qp_tolerance": 1e-9},
        "gradient": {"solver": "gradient", "max_iterations": 5000, "tolerance": 1e-13},
    }.items():
        out = MpcAllocator(exo, "knee", horizon=H, **kw).step(**problem)
        assert out.status != "fallback"
        costs[label] = out.cost
    assert abs(costs["gradient"] - costs["sqp"]) < 1e-6 * costs["sqp"]
    # Frozen fatigue ignores that stimulating now fatigues the muscle later: a little worse.
    assert costs["sqp"] <= costs["frozen"] < costs["sqp"] * (1 + 1e-4)


def _stimulation_gap(a, b) -> float:
    """Largest difference of the applied stimulations of two trials' allocation logs."""
    return max(
        float(np.max(np.abs(np.asarray(getattr(a, c)) - np.asarray(getattr(b, c)))))
        for c in ("extensor", "flexor")
    )


@pytest.mark.parametrize("formulation", ["sqp", "frozen"])
def test_interior_solver_gives_clarabels_answer_on_the_trial(exo, formulation) -> None:
    """exoctl's interior-point method on the same QPs as Clarabel, along the paper's
    sit-to-stand trial (closed loop, every allocation of both joints). Solved tightly, the two
    agree (measured: stimulation within 2.2e-5 / 1.7e-5, joint state within 8.6e-6 / 6.1e-6,
    SQP / frozen). At the default tolerance 1e-6 the stimulation is not pinned down better
    than a few 1e-3 where it is weakly determined (measured: Clarabel 3.7e-3 / 2.9e-3 from the
    tight answer, the interior method 3.7e-5 / 2.8e-3): the interior method must be about as
    close as Clarabel."""
    runs = {
        (solver, tol): simulate_sit_to_stand(
            exo,
            allocation=AllocationSettings(solver=solver, formulation=formulation, qp_tolerance=tol),
        )
        for solver in ("clarabel", "interior")
        for tol in (1e-6, 1e-10)
    }
    tight = runs[("clarabel", 1e-10)]
    assert len(tight.allocations) > 100
    assert _stimulation_gap(runs[("interior", 1e-10)].allocations, tight.allocations) < 1e-4
    assert np.max(np.abs(runs[("interior", 1e-10)].x - tight.x)) < 1e-4
    clarabel = _stimulation_gap(runs[("clarabel", 1e-6)].allocations, tight.allocations)
    interior = _stimulation_gap(runs[("interior", 1e-6)].allocations, tight.allocations)
    assert interior < 2 * clarabel, (interior, clarabel)
    # The trial's summed allocation cost: both within 1e-5 relative of the tight one.
    best = float(np.sum(tight.allocations.cost))
    for solver in ("clarabel", "interior"):
        total = float(np.sum(runs[(solver, 1e-6)].allocations.cost))
        assert abs(total - best) < 1e-5 * best, (solver, total, best)
    for run in runs.values():
        assert all(f == 0 for _, f in run.counters)


def test_share_falls_with_fatigue_and_matches_the_weight_at_fresh_muscle(exo) -> None:
    shares = []
    for f in (1.0, 0.7, 0.4):
        alloc = MpcAllocator(exo, "knee", horizon=H)
        problem = knee_problem(exo, f)
        for _ in range(6):
            out = alloc.step(**problem)
            problem["activation"] = out.stimulation
            problem["previous"] = out.stimulation
        shares.append(out.share)
    assert shares[0] > shares[1] > shares[2]
    # Eq. (49) with the motor taking the rest: minimising m^2 + w / (mu + U) f^2 subject to
    # m + f = demand gives the FES share f / demand = (mu + U) / (mu + U + w), 1.1 / 2.1 at
    # fresh muscle (w = 1, U = 0.1). The small stimulation and rate penalties, the
    # activation lag and the fatigue predicted over the horizon move it a little.
    w, u_offset = 1.0, 0.1
    expected = [(f + u_offset) / (f + u_offset + w) for f in (1.0, 0.7, 0.4)]
    np.testing.assert_allclose(shares, expected, atol=SHARE_TOLERANCE)


@pytest.mark.parametrize(
    ("kwargs", "name", "exc"),
    [
        ({"horizon": 0}, "horizon", InvalidArgumentError),
        ({"horizon": 2.5}, "horizon", TypeError),
        ({"step": -0.1}, "step", InvalidArgumentError),
        ({"solver": "cvx"}, "solver", InvalidArgumentError),
        ({"formulation": "exact"}, "formulation", InvalidArgumentError),
        ({"w": float("nan")}, "w", InvalidArgumentError),
        ({"slack": 0.0}, "weights", InvalidArgumentError),
        ({"stimulation_bounds": (0.8, 0.2)}, "stimulation_bounds", InvalidArgumentError),
        ({"stimulation_bounds": (0.0, 1.5)}, "stimulation_bounds", InvalidArgumentError),
    ],
)
def test_bad_allocator_settings(exo, kwargs, name, exc) -> None:
    with pytest.raises(exc, match=name):
        MpcAllocator(exo, "knee", **kwargs)


def test_stimulation_bounds_are_respected_by_every_solver(exo) -> None:
    problem = knee_problem(exo, 0.5)
    problem["demand"] = np.full(H, 250.0)
    for kw in ({}, {"formulation": "frozen"}, {"solver": "gradient"}):
        alloc = MpcAllocator(exo, "knee", horizon=H, stimulation_bounds=(0.05, 0.6), **kw)
        out = alloc.step(**problem)
        plan = alloc.plan()
        assert out.status != "fallback"
        assert np.all(plan >= 0.05 - 1e-9) and np.all(plan <= 0.6 + 1e-9)
        assert np.isclose(plan[0].max(), 0.6, atol=1e-6)  # the extensor saturates at the cap


def test_unknown_joint(exo) -> None:
    with pytest.raises(InvalidArgumentError, match="joint"):
        MpcAllocator(exo, "ankle")


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"demand": np.ones(H - 1)}, "demand"),
        ({"gains": np.ones((3, H))}, "gains"),
        ({"gains": np.full((2, H), np.nan)}, "gains"),
        ({"fatigue": [1.2, 1.0]}, "fatigue"),
        ({"activation": [0.1, -0.1]}, "activation"),
        ({"demand": np.full(H, np.inf)}, "demand"),
    ],
)
def test_bad_allocation_input(exo, change, name) -> None:
    alloc = MpcAllocator(exo, "knee", horizon=H)
    problem = {**knee_problem(exo), **change}
    with pytest.raises(InvalidArgumentError, match=name):
        alloc.step(**problem)


def test_a_failed_solve_returns_the_fallback_and_says_so(exo) -> None:
    alloc = MpcAllocator(exo, "knee", horizon=H, qp_max_iterations=1)
    out = alloc.step(**knee_problem(exo))
    assert out.status == "fallback"
    np.testing.assert_array_equal(out.stimulation, knee_problem(exo)["previous"])
    assert alloc.counters() == (1, 1)


def test_fallback_is_never_needed_on_hard_problems_and_counts(exo) -> None:
    # Demand beyond motor limit plus fatigued FES: the slack keeps the QP feasible.
    alloc = MpcAllocator(exo, "knee", horizon=H)
    problem = knee_problem(exo, 0.2)
    problem["demand"] = np.full(H, 300.0)
    out = alloc.step(**problem)
    assert out.status == "solved" and out.motor_torque > 150
    assert alloc.counters() == (1, 0)


# --- sit-to-stand ---------------------------------------------------------------------------


def test_trial_is_deterministic_and_releases_the_gil(exo, assert_releases_the_gil) -> None:
    a = simulate_sit_to_stand(exo)
    b = simulate_sit_to_stand(exo)
    np.testing.assert_array_equal(a.x, b.x)
    # One call, not several: a held GIL pauses the main thread for one call at a time, so a
    # list of short calls would pass the check even if each held it. Standing 40 s makes the
    # one trial about 47 s simulated (about 1.3 s of wall time here).
    frozen = AllocationSettings(formulation="frozen")
    long_stand = TrialTiming(stand=40.0)
    assert_releases_the_gil(
        lambda: simulate_sit_to_stand(exo, allocation=frozen, timing=long_stand, log_every=100)
    )


def test_bad_trial_arguments(exo) -> None:
    with pytest.raises(InvalidArgumentError, match="hip"):
        simulate_sit_to_stand(exo, hip=[1.0, 2.0])
    with pytest.raises(InvalidArgumentError, match="fes_joints"):
        simulate_sit_to_stand(exo, fes_joints=("ankle",))
    with pytest.raises(InvalidArgumentError, match="dt"):
        simulate_sit_to_stand(exo, dt=0.0)
    with pytest.raises(InvalidArgumentError, match="fatigue"):
        simulate_sit_to_stand(exo, fatigue=1.5)
    with pytest.raises(InvalidArgumentError, match="trials"):
        run_trials(0)


def test_motor_only_trial_uses_no_stimulation(exo) -> None:
    res = simulate_sit_to_stand(exo, motor_only=True)
    assert np.all(res.stimulation == 0) and len(res.allocations.t) == 0
    assert np.max(np.abs(res.tracking_error)) < 1e-3


def test_sit_to_stand_claims_over_repeated_trials(exo) -> None:
    results = run_trials(4, plant=exo, rest=10.0)
    plant = exo.params()
    limit = np.array(plant["motor_limit"])
    shares = []
    for r in results:
        assert r.status == "completed" and r.rejected == 0
        assert all(f == 0 for _, f in r.counters)
        assert np.all((r.fatigue >= 0.2) & (r.fatigue <= 1.0))
        assert np.all((r.stimulation >= 0) & (r.stimulation <= 1))
        assert np.all(np.abs(r.motor_torque) <= limit)
        tm = r.timing
        standing = (r.t > tm.start + tm.rise + 0.3) & (r.t < tm.start + tm.rise + tm.stand)
        assert np.all(np.abs(r.theta[standing]) < np.deg2rad(1.0))
        rise = (r.t >= tm.start) & (r.t <= tm.start + tm.rise)
        shares.append(np.nanmean(r.fes_share[rise, 0]))
    # As fatigue grows, the FES share falls and the motor takes over.
    assert np.all(np.diff(shares) < 0), shares
    assert results[-1].fatigue[0, 0] < results[0].fatigue[0, 0]


def test_quick_study_writes_its_files(tmp_path) -> None:
    from exoctl.studies import paper000

    study = paper000.quick_study(tmp_path)
    for f in study.files:
        assert f.exists() and f.stat().st_size > 0
    assert all(study.claims.values()), study.claims

    # Nelder-Mead's best value cannot exceed its start by construction: re-simulate both hip
    # curves independently, with the FES + motor allocation instead of the motor alone and
    # every sample logged, and compare the effort of the total actuation.
    def effort(hip: np.ndarray) -> float:
        res = simulate_sit_to_stand(HybridSitToStand(), hip=hip)
        assert res.status == "completed"
        return paper000.control_effort(res)

    before, after = effort(study.hip.initial), effort(study.hip.optimised)
    assert after < before, (before, after)
    # The split between FES and motor barely changes the total (the docstring's premise).
    assert after == pytest.approx(study.hip.effort_after, rel=0.02)
    assert before == pytest.approx(study.hip.effort_before, rel=0.02)
    assert (tmp_path / "paper000" / "fig1_knee_torques.png").exists()


def test_top_level_exports() -> None:
    assert exoctl.HybridSitToStand is HybridSitToStand
    assert callable(exoctl.simulate_sit_to_stand)
