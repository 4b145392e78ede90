"""Paper 002, section IV.A: the claims of the tracking experiment, in our simulation (see
docs/assumptions.md D and exoctl.studies.paper002). A claim that does not hold here is a strict
xfail with the reason."""

from __future__ import annotations

import numpy as np
import pytest

from exoctl.studies import paper002

JOINTS = range(4)


@pytest.fixture(scope="module")
def tracking() -> paper002.Tracking:
    return paper002.run_tracking()


@pytest.fixture(scope="module")
def sweep():
    return paper002.initial_error_sweep(sizes=(0.3, 0.7, 1.5), seeds=10)


@pytest.fixture(scope="module")
def steps():
    return paper002.step_size_check((1e-3, 2.5e-4))


@pytest.mark.parametrize("joint", JOINTS)
def test_rmse_m2_lt_m1_in_steady_state(tracking, joint) -> None:
    rmse = tracking.rmse().iloc[:, joint]
    # By more than the numerical error of an RMSE (M2/M1 is 0.94 on joint 1, far lower on the
    # others): a decided claim, unlike M3 < M2 below.
    assert rmse["M2"] < rmse["M1"] * (1.0 - paper002.RMSE_NUMERICAL_ERROR), rmse.to_dict()


def test_m3_vs_m2_is_a_tie_within_the_step_size_effect(tracking, steps, sweep) -> None:
    """The paper's RMSE(M3) < RMSE(M2): M3 is lower here on every joint, but by less than
    cutting the step from 1 ms to 0.25 ms moves the RMSE, so the numbers cannot decide it;
    the claims table calls it undecided."""
    rmse = tracking.rmse()
    margin = (rmse.loc["M3"] / rmse.loc["M2"] - 1.0).abs().max()
    coarse = steps.iloc[0]
    effect = max(coarse[f"max_rel_change_m{k}"] for k in (2, 3))
    assert margin < effect, (margin, effect)
    # The constant the report uses bounds the effect measured now.
    assert effect <= paper002.RMSE_NUMERICAL_ERROR
    cl = paper002.claims(tracking, sweep)
    rows = cl[cl["claim"].str.startswith("RMSE(M3) < RMSE(M2)")]
    assert len(rows) == 4 and rows["holds"].str.startswith("undecided (a tie").all(), rows


@pytest.mark.xfail(
    strict=True,
    reason="with an exact nominal model (no eq. (2) uncertainty) M3 is not better than M2: "
    "RMSE(M3)/RMSE(M2) reaches 1.04 on one joint; elsewhere M3 gains about 3e-4 (relative)",
)
def test_rmse_ordering_also_holds_with_an_exact_model() -> None:
    rmse = paper002.run_tracking(nominal_scale=1.0).rmse()
    assert all(rmse.iloc[:, j]["M3"] < rmse.iloc[:, j]["M2"] for j in JOINTS), rmse


def test_m1_leaves_the_performance_bound(tracking) -> None:
    assert tracking.outside("M1").any()
    # Not a transient artefact: M1's joint-4 steady-state error exceeds rho_inf.
    assert tracking.rmse().loc["M1", "joint 4"] > 0.02


@pytest.mark.parametrize("method", ["M2", "M3"])
def test_prescribed_performance_methods_stay_inside_their_bounds(tracking, method) -> None:
    assert not tracking.outside(method).any()
    assert tracking.results[method].ppc_status["bound_samples"] == 0


def test_m3_is_within_rho_inf_after_the_predefined_time(tracking) -> None:
    r = tracking.results["M3"]
    assert np.abs(r.error[r.t >= 3.0]).max() < 0.02


def test_torques_stay_within_85_nm(tracking) -> None:
    for r in tracking.results.values():
        assert r.peak_torque().max() <= 85.0
    # M3 needs far less than the limit and never saturates in the paper's set-up.
    assert tracking.results["M3"].peak_torque().max() < 85.0
    assert tracking.results["M3"].saturated_samples == 0


@pytest.mark.xfail(
    strict=True,
    reason="M3's transient (0 <= t < 3 s) is worse than M2's on joint 2, whose initial error "
    "is zero: M3 excites it while the other joints converge",
)
def test_m3_transient_beats_m2_on_every_joint(tracking) -> None:
    def early(m: str) -> np.ndarray:
        r = tracking.results[m]
        return np.sqrt(np.mean(r.error[r.t < 3.0] ** 2, axis=0))

    assert np.all(early("M3") < early("M2"))


def test_m3_holds_initial_errors_up_to_the_size_the_torque_limit_allows(sweep) -> None:
    small = sweep[sweep["size"] <= 0.7]
    # 0.7 rad is 35 times rho_inf: every seeded direction stays inside with no bound event,
    # and ends within rho_inf.
    assert small["inside"].all() and not small["reported"].any()
    assert small["final_abs_error"].max() < 0.02
    # Regression value (commit f11e5ec): the largest of the swept sizes that stays inside.
    assert paper002.largest_safe_size(sweep) == 0.7


def test_every_bound_violation_is_detected_and_reported(sweep) -> None:
    silent = sweep[~sweep["inside"] & ~sweep["reported"]]
    assert silent.empty, silent
    large = sweep[sweep["size"] == 1.5]
    assert large["reported"].all()
    assert (large["first_bound_t"] > 0.0).all()


@pytest.mark.xfail(
    strict=True,
    reason="Remark 2's 'any initial condition' does not survive the 85 N m limit: the bound "
    "collapses from infinity at an unbounded rate, and at 1.5 rad every seeded run reaches it",
)
def test_any_initial_error_is_accommodated(sweep) -> None:
    assert sweep["inside"].all()


def test_run_study_writes_every_figure_and_table(tmp_path) -> None:
    paper002.run_study(tmp_path, quick=True, progress=False)
    out = tmp_path / "paper002"
    for name in [
        *(f"fig{5 + j}_joint{j + 1}.png" for j in JOINTS),
        "fig9_torque_m3.png",
        "fig10_rmse.png",
        "rmse.csv",
        "rmse.md",
        "claims.md",
        "sensitivity.csv",
        "initial_errors.csv",
        "REPORT.md",
    ]:
        assert (out / name).stat().st_size > 0, name
    assert "M3" in (out / "rmse.md").read_text()


def test_the_fallback_policy_recovers_every_failed_run(sweep) -> None:
    failed = sweep[sweep["reported"]]
    assert not failed.empty
    # The paper's law runs away after the event; PD + G0 from the event on does not.
    # Regression bounds (commit f11e5ec): "runs away" as more than 1 rad, "recovers" as
    # within 0.1 rad (5 rho_inf) at the end of the run.
    assert failed["final_abs_error"].max() > 1.0
    assert failed["final_abs_error_fallback"].max() < 0.1


def test_rk4_at_1_ms_is_adequate(steps) -> None:
    # The loop is not stiff at the paper's set-up: halving the step twice moves the RMSE by
    # about 0.1 %, and the (much smaller) M3 < M2 ordering is the same at every step.
    coarse = steps.iloc[0]
    # Regression bound (commit 751ce56) over the 1.3e-3 measured: "adequate" as below 0.5 %.
    assert max(coarse[f"max_rel_change_m{k}"] for k in (1, 2, 3)) < 5e-3
    assert steps["m3_lt_m2_all_joints"].all()
