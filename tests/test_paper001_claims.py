"""Paper 001's claims (sections 3-4) under our simulation of Tables 5-7.

The study runs the five controllers with Table 4's gains under the three conditions, with the
laws integrated in continuous time (RK4, dt = 5e-6 s; each cascade with its default
realisation of q_m^des', q_m^des'': CT-ST-SMC a command filter, CT-SMC and BS-ST-SMC analytic,
docs/assumptions.md H) for Tables 5 and 6 and sampled at 21 Hz through encoders for Table 7.
Each claim has a verdict (holds / does not hold / undecided (reason)); a claim that does not
hold, or that the numbers cannot decide, is a strict expected failure with the measured
reason (if it starts to hold, the test says so). The report shows the verdicts per
realisation side by side (TABLES_REPORT.md).
"""

from __future__ import annotations

import pytest

from exoctl.studies import paper001_tables

SETTING = "continuous"


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> paper001_tables.TableStudy:
    s = paper001_tables.run_tables(tmp_path_factory.mktemp("tables"), progress=False)
    for f in s.files:
        assert f.exists() and f.stat().st_size > 0
    return s


@pytest.fixture(scope="module")
def claims(study: paper001_tables.TableStudy) -> dict[str, str]:
    return paper001_tables.claim_verdicts(study, SETTING)


def check(claims: dict[str, str], name: str) -> None:
    assert name in claims, sorted(claims)
    assert claims[name].startswith("holds"), f"{name}: {claims[name]}"


def test_report_has_inline_tables_and_one_vocabulary(study: paper001_tables.TableStudy) -> None:
    files = {f.name: f for f in study.files}
    text = files["TABLES_REPORT.md"].read_text()
    assert "| mse_pos ours [rad^2] | mse_pos paper [rad^2] | mse_pos ratio |" in text
    assert "## Hardware-like claims (Table 7)" in text
    for word in ("True", "False", "HOLDS"):
        assert word not in text
    for setting in paper001_tables.SETTINGS:
        assert f"`{setting}`" in text


def test_a_tie_is_undecided_not_a_win() -> None:
    """A ranking whose two best values differ by less than TIE is called undecided."""
    assert paper001_tables.TIE == 0.01
    assert paper001_tables._all_of(["holds (a)", "undecided (tie)"]).startswith("undecided")
    assert paper001_tables._all_of(["holds (a)", "does not hold (b)"]).startswith("does not")


def expected_failure(claim: str, reason: str) -> object:
    """A claim that does not hold here, as a strict expected failure with its measured reason."""
    return pytest.param(claim, id=claim, marks=pytest.mark.xfail(strict=True, reason=reason))


#: Each claim of sections 3-4 by its name in ``claim_verdicts``; a claim that does not hold (or
#: that the numbers cannot decide) is a strict expected failure with the measured reason.
CLAIMS = [
    "nonideal: PD+G knee MSEp grows > 10x",  # paper: about 144x; ours 121x (continuous)
    expected_failure(
        "ideal: CT-ST-SMC has the lowest hip MSEp",
        "undecided: in continuous time at a converged setting CT-ST-SMC (command filter, hip"
        " MSEp 7.3e-16 rad^2, knee 2.8e-12), CT-SMC (3.2e-28) and BS-ST-SMC (1.7e-15) all track"
        " near numerical floor (1e-15), so the ranking cannot be decided; with every cascade on the"
        " same filter CT-ST-SMC ranks first (setting continuous_filter), with analytic jets CT-SMC"
        " does (continuous_analytic).",
    ),
    expected_failure(
        "nonideal: BS-ST-SMC MSEp changes < 2x at both joints",
        "in continuous time the ideal BS-ST-SMC error is ~1e-14 rad^2, so any model "
        "mismatch multiplies it by orders of magnitude (3e10x hip, 4e11x knee analytic; 9e3x /"
        " 1.4e3x with the filter): the paper's near-constant MSEp needs its (unreported) sampling"
        " and filtering floor (docs/assumptions.md B5).",
    ),
    expected_failure(
        "CT-SMC has the largest knee jerk index (both conditions)",
        "PID, unstable as published, has by far the largest knee jerk index (4e10 ideal,"
        " 3e10 non-ideal); CT-SMC's boundary-layer command is smooth in continuous time.",
    ),
    expected_failure(
        "CT-ST-SMC and BS-ST-SMC torques are continuous (sign flips < 1 % of samples)",
        "CT-ST-SMC's torque changes sign on 19 % of the logged samples of the ideal run"
        " (command filter; 17 % analytic): its super-twisting term switches around s = 0 at the"
        " numerical floor, where its small torque crosses zero; BS-ST-SMC's flips on 0 %.",
    ),
    expected_failure(
        "SMC-family controllers reach 50 N m",
        "in continuous time, started on the reference, CT-SMC and BS-ST-SMC need far less "
        "than 50 N m (peaks 2.4 and 3.0 N m), CT-ST-SMC with its command filter 34 N m (50 with"
        " analytic jets).",
    ),
    expected_failure(
        "PD+G and PID hip peak torques within 2x of the paper",
        "PD+G's hip peak is 0.30x the paper's on the hanging leg (docs/assumptions.md A1);"
        " PID is unstable as published (+2.4 rad/s at 17 Hz) and peaks at 3.4x the paper's 14.6.",
    ),
    expected_failure(
        "hardware-like: BS-ST-SMC lowest MSEp at both joints",
        "at 21 Hz the link stage of every law is unstable with Table 4's gains, even with "
        "the cascades' motor loop run in continuous time as a fast drive would (e.g. BS-ST-SMC's "
        "hip Lambda T = 96.5 / 21 = 4.6, CT-SMC's 142.5 / 21 = 6.8); CT-SMC has the lowest hip"
        " MSEp (0.053), PD+G the lowest knee (0.14) (docs/assumptions.md B6).",
    ),
    expected_failure(
        "hardware-like: BS-ST-SMC lowest knee phase lag",
        "same as above: every law with Table 4's gains is unstable at 21 Hz; PD+G has the"
        " lowest knee phase lag.",
    ),
    expected_failure(
        "hardware-like: PID phase lag > 10 deg at both joints",
        "at 21 Hz PID diverges into saturation, so its phase lag is not a meaningful "
        "delay (hip -8.4 deg, knee 15.4).",
    ),
]


@pytest.mark.parametrize("name", CLAIMS)
def test_claim_holds(claims: dict[str, str], name: str) -> None:
    check(claims, name)
