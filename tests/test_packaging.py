"""Packaging: licence files, metadata, the dependency sets, the report vocabulary helpers."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from exoctl.studies import _report

tomllib = pytest.importorskip("tomllib")  # Python 3.11+

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~\[ ;]", requirement.strip(), maxsplit=1)[0].lower()


def test_both_licence_texts_ship() -> None:
    assert "Apache License" in (ROOT / "LICENSE-APACHE").read_text()
    assert "Version 2.0" in (ROOT / "LICENSE-APACHE").read_text()
    assert "Permission is hereby granted" in (ROOT / "LICENSE-MIT").read_text()
    assert "MIT OR Apache-2.0" in (ROOT / "LICENSE").read_text()


def test_metadata() -> None:
    project = PYPROJECT["project"]
    assert project["license"] == {"text": "MIT OR Apache-2.0"}
    assert project["authors"] and {"Repository", "Issues"} <= set(project["urls"])
    classifiers = project["classifiers"]
    assert "License :: OSI Approved :: MIT License" in classifiers
    assert "License :: OSI Approved :: Apache Software License" in classifiers
    # Every Python version the classifiers name is at least requires-python.
    minimum = tuple(int(v) for v in project["requires-python"].lstrip(">=").split("."))
    for c in classifiers:
        m = re.fullmatch(r"Programming Language :: Python :: (\d+)\.(\d+)", c)
        if m:
            assert (int(m[1]), int(m[2])) >= minimum, c


def test_the_run_set_has_no_test_tools_and_requirements_dev_matches() -> None:
    project = PYPROJECT["project"]
    run = {_name(r) for r in project["dependencies"]}
    test = {_name(r) for r in project["optional-dependencies"]["test"]}
    assert not run & {"pytest", "mypy", "ruff", "pin", "dask", "osqp", "clarabel", "numba"}
    lines = (ROOT / "requirements-dev.txt").read_text().splitlines()
    dev = {_name(r) for r in lines if r.strip() and not r.startswith("#")}
    assert dev == run | test | {"maturin"}, sorted(dev ^ (run | test | {"maturin"}))
    assert {"jupyterlab", "ipywidgets"} <= {
        _name(r) for r in project["optional-dependencies"]["notebooks"]
    }


def test_every_study_module_is_listed() -> None:
    from exoctl import studies

    modules = sorted(
        p.stem for p in (ROOT / "python" / "exoctl" / "studies").glob("*.py") if p.stem[0] != "_"
    )
    assert sorted(studies.__all__) == modules


def test_setup_rejects_an_unknown_mode() -> None:
    out = subprocess.run(
        ["bash", str(ROOT / "scripts" / "setup.sh"), "nonsense"], capture_output=True, text=True
    )
    assert out.returncode == 2 and "unknown mode" in out.stderr


def test_verdict_words_and_counting() -> None:
    table = _report.markdown_table(
        __import__("pandas").DataFrame(
            {
                "claim": ["a", "b", "c", "d"],
                "verdict": [
                    _report.verdict(True),
                    _report.verdict(False),
                    _report.as_verdict(None),
                    _report.as_verdict(True, "by 3 %"),
                ],
            }
        )
    )
    assert _report.count_verdicts(table) == {"holds": 2, "does not hold": 1, "undecided": 1}
    assert "undecided (a tie)" in table and "True" not in table
    listed = "- holds: a\n- does not hold: b\n- undecided (a tie): c\n- HOLDS: d\n"
    assert _report.count_verdicts(listed) == {"holds": 1, "does not hold": 1, "undecided": 1}


@pytest.mark.parametrize(
    "a,b,expected", [(0.9997, 1.0, None), (0.5, 1.0, True), (1.0, 0.5, False), (0.0, 0.0, None)]
)
def test_a_ratio_near_one_is_a_tie(a: float, b: float, expected: bool | None) -> None:
    assert _report.tie_or(a, b) is expected


def test_headers_carry_units() -> None:
    assert _report.header("rms_knee_deg") == "rms knee [deg]"
    assert _report.header("peak_torque_nm") == "peak torque [N m]"
    assert _report.header("ours [cm]") == "ours [cm]"
    assert _report.header("w") == "w"


def test_cli_summary_is_short(tmp_path: Path) -> None:
    """The reproduce summary names each folder and each report's verdict counts, in a few
    lines (here on a hand-made report: the studies themselves are tested elsewhere)."""
    from exoctl.__main__ import _Stage, _summary

    folder = tmp_path / "paper000"
    folder.mkdir()
    (folder / "REPORT.md").write_text("| claim | verdict |\n|---|---|\n| x | holds |\n")
    (folder / "fig.png").write_bytes(b"")
    stage = _Stage("demo", lambda out, progress: [], ("paper000/REPORT.md",))
    text = _summary(tmp_path, [stage], [folder / "REPORT.md", folder / "fig.png"], 1.0)
    assert "2 files (1 md, 1 png)" in text and "1 claim: 1 holds" in text
    assert len(text.splitlines()) < 8


@pytest.mark.skipif(sys.platform == "win32", reason="bash script")
def test_reproduce_installs_the_run_set_only() -> None:
    script = (ROOT / "scripts" / "reproduce").read_text()
    assert "source scripts/setup.sh run" in script
