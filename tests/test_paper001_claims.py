"""Paper 001's claims (sections 3-4) under our simulation of Tables 5-7.

The study runs the five controllers with Table 4's gains under the three conditions, with the
laws integrated in continuous time (ROS2, dt = 1e-4 s) for Tables 5 and 6 and sampled at
21 Hz through encoders for Table 7. A claim that does not hold is an expected failure with its
reason (strict: if it starts to hold, the test says so). docs/assumptions.md has the evidence.
"""

from __future__ import annotations

import pytest

from exoctl.studies import paper001_tables

SETTING = "continuous"


@pytest.fixture(scope="module")
def claims(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bool]:
    study = paper001_tables.run_tables(tmp_path_factory.mktemp("tables"), progress=False)
    for f in study.files:
        assert f.exists() and f.stat().st_size > 0
    return paper001_tables.claims(study, SETTING)


def check(claims: dict[str, bool], name: str) -> None:
    assert name in claims, sorted(claims)
    assert claims[name], name


def test_pd_gravity_knee_degrades_under_nonideal_conditions(claims) -> None:
    # paper: about 144x; ours about 120x
    check(claims, "nonideal: PD+G knee MSEp grows > 10x")


@pytest.mark.xfail(
    strict=True,
    reason="in continuous time CT-SMC (hip MSEp 4e-22) and BS-ST-SMC (5e-13) track better "
    "than CT-ST-SMC (1.7e-9 at dt = 1e-5 s, still falling with dt: its non-smooth loop is not "
    "converged, docs/assumptions.md B4); Table 5's ranking needs whatever floor limited the "
    "paper's CT-SMC and BS-ST-SMC to ~1e-6.",
)
def test_ct_stsmc_has_the_lowest_ideal_hip_mse(claims) -> None:
    check(claims, "ideal: CT-ST-SMC has the lowest hip MSEp")


@pytest.mark.xfail(
    strict=True,
    reason="in continuous time the ideal BS-ST-SMC error is ~1e-14 rad^2, so any model "
    "mismatch multiplies it by orders of magnitude; the paper's near-constant MSEp needs its "
    "(unreported) sampling and filtering floor (docs/assumptions.md B5).",
)
def test_bs_stsmc_is_insensitive_to_the_nonideal_plant(claims) -> None:
    check(claims, "nonideal: BS-ST-SMC MSEp changes < 2x at both joints")


@pytest.mark.xfail(
    strict=True,
    reason="with the boundary layer (phi = 0.01 rad/s) CT-SMC's command is smooth in "
    "continuous time; the chattering CT-ST-SMC and the unstable PID have larger jerk indexes.",
)
def test_ct_smc_has_the_largest_knee_jerk(claims) -> None:
    check(claims, "CT-SMC has the largest knee jerk index (both conditions)")


@pytest.mark.xfail(
    strict=True,
    reason="BS-ST-SMC tracks to 1e-15 rad^2 in continuous time, but its hip torque "
    "alternates sample to sample (0.54 / 1.72 N m at dt = 1e-5 s, also at 5e-6): numerical "
    "chatter of the integrated super-twisting motor loop, whose |s|^(1/2) term is not Lipschitz "
    "at s = 0, so the setting cannot decide the claim; CT-ST-SMC's torque flips on under 1 % "
    "of samples (docs/assumptions.md B4).",
)
def test_super_twisting_torques_are_continuous(claims) -> None:
    check(claims, "CT-ST-SMC and BS-ST-SMC torques are continuous (sign flips < 1 % of samples)")


@pytest.mark.xfail(
    strict=True,
    reason="in continuous time, started on the reference, CT-SMC and BS-ST-SMC need far less "
    "than 50 N m (peaks 2.4 and 14.3 N m); only CT-ST-SMC, not converged at dt = 1e-5 s, "
    "saturates.",
)
def test_smc_family_reaches_the_torque_limit(claims) -> None:
    check(claims, "SMC-family controllers reach 50 N m")


@pytest.mark.xfail(
    strict=True,
    reason="PD+G's hip peak is 2.4 N m on the hanging leg (8.2 with unmapped clinical angles, "
    "docs/assumptions.md A1); PID is unstable as published (+2.4 rad/s at 17 Hz) and "
    "saturates at 50 N m against the paper's 14.6.",
)
def test_classical_hip_peak_torques_match_within_2x(claims) -> None:
    check(claims, "PD+G and PID hip peak torques within 2x of the paper")


@pytest.mark.xfail(
    strict=True,
    reason="at 21 Hz the link stage of every law is unstable with Table 4's gains, even with "
    "the cascades' motor loop run in continuous time as a fast drive would (e.g. BS-ST-SMC's "
    "hip Lambda T = 96.5 / 21 = 4.6, CT-SMC's 142.5 / 21 = 6.8, far beyond a discrete loop's "
    "stable range); all five saturate (docs/assumptions.md B6).",
)
def test_bs_stsmc_is_best_on_hardware(claims) -> None:
    check(claims, "hardware-like: BS-ST-SMC lowest MSEp at both joints")


@pytest.mark.xfail(
    strict=True,
    reason="same as above: every law saturates at 21 Hz with Table 4's gains.",
)
def test_bs_stsmc_has_the_lowest_hardware_knee_lag(claims) -> None:
    check(claims, "hardware-like: BS-ST-SMC lowest knee phase lag")


@pytest.mark.xfail(
    strict=True,
    reason="at 21 Hz PID diverges into saturation, so its phase lag is not a meaningful "
    "delay (the hip lag is about 8 deg, the knee's 15).",
)
def test_pid_lags_more_than_10_degrees_on_hardware(claims) -> None:
    check(claims, "hardware-like: PID phase lag > 10 deg at both joints")
