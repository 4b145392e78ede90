"""Paper 001, PD+G (eq. (5), Table 4 gains) on the Table 2 leg against Table 5's PD+G rows.

Our simulation: Winter gait over a 6.2 s cycle, RK4 at 1 ms, controller every step, metrics
over the first gait cycle from a state on the reference (the loop is unstable as published,
so only the first cycles are comparable; see docs/assumptions.md).
"""

from __future__ import annotations

import numpy as np
import pytest

import exoctl
from exoctl.controllers import PdGravity
from exoctl.studies import paper001


@pytest.fixture(scope="module")
def first_cycle() -> tuple:
    leg = exoctl.SeaLeg()
    ref = exoctl.GaitReference.paper()
    res = exoctl.simulate(leg, PdGravity.paper(), ref, duration=ref.period, dt=1e-3)
    ours = res.metrics()
    paper = paper001.paper_rows("table5", "pd_gravity")
    return ours, paper


@pytest.mark.parametrize("joint", ["hip", "knee"])
@pytest.mark.parametrize("metric", ["mse_pos", "peak_error", "peak_torque"])
def test_same_order_of_magnitude_as_table5(first_cycle, joint: str, metric: str) -> None:
    ours, paper = first_cycle
    ratio = ours.loc[joint, metric] / paper.loc[joint, metric]
    assert 0.1 <= ratio <= 10.0, f"{joint} {metric}: ours / paper = {ratio:.3g}"


def test_unmapped_clinical_angles_reproduce_the_hip_torque() -> None:
    """Table 5's PD+G hip peak torque (8.16 N m) is above what gravity on a hanging Table 2 leg
    can demand; with clinical angles fed to eq. (4) unmapped it is matched within 20 %."""
    leg = exoctl.SeaLeg()
    hanging = exoctl.simulate(leg, PdGravity.paper(), exoctl.GaitReference(), duration=6.2)
    clinical = exoctl.simulate(
        leg, PdGravity.paper(), exoctl.GaitReference(convention="clinical"), duration=6.2
    )
    max_gravity_hanging = max(
        abs(leg.gravity(q)[0]) for q in exoctl.GaitReference().sample(hanging.t)["q"]
    )
    assert max_gravity_hanging < 0.5 * 8.1618
    assert clinical.metrics().loc["hip", "peak_torque"] == pytest.approx(8.1618, rel=0.2)


def test_table4_gains_are_linearly_unstable_and_grow(leg, gait) -> None:
    """Check of the issue's measurement: a pair near +0.50 +- 117j rad/s (18.6 Hz)."""
    eig = paper001.eigen_scan(leg, PdGravity.paper(), gait, points=6)
    assert (eig["max_real"] > 0.4).all() and (eig["max_real"] < 0.7).all()
    assert np.allclose(eig["frequency_hz"], 18.6, atol=0.3)
    run = exoctl.simulate(leg, PdGravity.paper(), gait, duration=6 * 6.2)
    first = run.window(0, 6.2).qdm[:, 0]
    last = run.window(5 * 6.2, 6 * 6.2).qdm[:, 0]
    assert np.abs(last).max() > 100 * np.abs(first).max()


def test_stable_kd_range_contains_the_damping_bound(leg, gait) -> None:
    lo, hi = paper001.stable_kd_range(leg, gait, 209.4915, 0.0, 8.9701)
    # the estimate: hip Kd < B1 m11 / J1 ~ 0.56; Table 4 has 0.8808, outside
    assert lo < 0.1 and 0.4 < hi < 0.6
    assert not (lo <= 0.8808 <= hi)


def test_motor_damping_option_stabilises_the_published_gains(leg, gait) -> None:
    c = PdGravity(kp=[209.4915, 8.9701], kd=[0.8808, 0.0], motor_damping=0.05)
    assert exoctl.linearize(leg, c, gait).stable
    run = exoctl.simulate(leg, c, gait, duration=6 * 6.2)
    per_cycle = [np.mean(run.window(k * 6.2, (k + 1) * 6.2).error[:, 0] ** 2) for k in range(6)]
    assert max(per_cycle) < 2 * per_cycle[0]


def test_study_writes_its_files(tmp_path) -> None:
    study = paper001.run_pd_gravity(tmp_path, cycles=3, progress=False)
    for f in study.files:
        assert f.exists() and f.stat().st_size > 0
    assert "Table 5" in (tmp_path / "paper001" / "REPORT.md").read_text()
