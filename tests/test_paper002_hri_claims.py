"""Paper 002, section IV.B (Tables I-IV, Fig. 15): for every subject, position error,
interaction force and human effort order C3 < C2 < C1. Six simulated subjects, one full
20 s figure eight each (the study averages five trials)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pytest

from exoctl.hri import STRATEGIES
from exoctl.studies.paper002_hri import Trials, run_study, run_trials, tremor_transmission

SUBJECTS = [f"S{i}" for i in range(1, 7)]


@cache
def trials() -> Trials:
    return run_trials(6, 1)


@pytest.mark.parametrize("quantity", ["error", "force", "effort"])
@pytest.mark.parametrize("subject", SUBJECTS)
def test_c3_below_c2_below_c1(subject: str, quantity: str) -> None:
    df = trials().per_subject(quantity)
    c1, c2, c3 = (float(df.loc[s, subject]) for s in STRATEGIES)
    assert c3 < c2 < c1, f"{quantity} {subject}: C1 {c1:.4f}, C2 {c2:.4f}, C3 {c3:.4f}"


@pytest.mark.xfail(
    strict=True,
    reason="the paper's C3 about halves C2 (Tables III-IV: C2/C3 = 1.45-2.52 for the position "
    "error, 1.47-2.06 for the force over the six subjects); here C3 is better by 4-6 % only "
    "(C2/C3 = 1.055-1.060 and 1.043-1.051, measured at commit 9c6d4c8), so the order holds "
    "but not the size (docs/assumptions.md K)",
)
@pytest.mark.parametrize("quantity", ["error", "force"])
def test_c3_about_halves_c2_as_in_tables_3_and_4(quantity: str) -> None:
    from exoctl.studies.paper002_hri import RATIO_TOLERANCE, _paper_per_subject

    paper_q = {"error": "avg_norm_position_error_cm", "force": "avg_norm_interaction_force_n"}
    df = trials().per_subject(quantity)
    paper = _paper_per_subject(paper_q[quantity])
    ours = df.loc["C2"] / df.loc["C3"]
    expected = paper.loc["C2"] / paper.loc["C3"]
    rel = (ours / expected - 1.0).abs()
    assert (rel <= RATIO_TOLERANCE).all(), f"C2/C3 ours {ours.to_dict()} paper {expected.to_dict()}"


def test_no_run_diverges_or_leaves_the_inner_bound() -> None:
    for key, r in trials().results.items():
        assert r.diverged_at is None, key
        assert r.bound_samples == 0, key
        assert abs(r.tau).max() < 85.0, key


def test_study_writes_its_report(tmp_path: Path) -> None:
    run_study(tmp_path, quick=True, progress=False)
    out = tmp_path / "paper002" / "hri"
    for name in (
        "REPORT.md",
        "claims.md",
        "table1_position_error.csv",
        "table4_force_norm.md",
        "fig12_trajectories.png",
        "fig15_effort.png",
        "fig_stiffness.png",
    ):
        assert (out / name).stat().st_size > 0, name
    report = (out / "REPORT.md").read_text()
    assert "Table I, position error (cm)" in report and "MaxE paper [cm]" in report
    # Table I cell by cell: the paper's columns are the data file's, ours are the metrics of
    # S1's first trial re-simulated here (10 s in the quick study).
    import pandas as pd

    from exoctl.data import paper002_hri_table
    from exoctl.hri import simulate_hri
    from exoctl.studies.paper002_hri import METRICS, subjects

    table = pd.read_csv(out / "table1_position_error.csv")
    paper = paper002_hri_table("table1")
    s1 = subjects(1)[0]
    assert len(table) == 6
    for _, row in table.iterrows():
        prow = paper[(paper.controller == row["controller"]) & (paper.axis == row["axis"])]
        ours = simulate_hri(row["controller"], subject=s1, duration=10.0).metrics()
        columns = ("max_error", "mean_error", "abs_error", "std_dev")
        for name, col in zip(METRICS, columns, strict=True):
            assert row[f"{name} paper [cm]"] == pytest.approx(float(prow[col].iloc[0]), abs=1e-12)
            assert row[f"{name} ours [cm]"] == pytest.approx(
                ours["position_cm"][row["axis"]][name], rel=1e-9
            )
            assert row[f"{name} ratio"] == pytest.approx(
                row[f"{name} ours [cm]"] / row[f"{name} paper [cm]"], rel=1e-12
            )


@pytest.mark.xfail(
    strict=True,
    reason="C3 passes the most tremor to the hand here (8-12 Hz hand speed ~7.7 mm/s against "
    "C2's ~4.1 and C1's ~2.2): the intention estimate x_hat' = rho F_h and the stiffer "
    "admittance feed the tremor force into the commanded motion, while the paper says C3 "
    "tames the tremor sensitivity of C2's force-adapted damping (docs/assumptions.md F9)",
)
def test_c3_transmits_less_tremor_than_c2() -> None:
    df = tremor_transmission(trials()).set_index("controller")
    assert df.loc["C3", "hand_speed_mm_s"] < df.loc["C2", "hand_speed_mm_s"]
