"""The command line (``python -m exoctl``): ``paper001 --quick`` run for real, checking every
file it writes; ``reproduce``, ``paper000`` and ``paper002`` checked for which studies they run
with which settings and what they print and list (their studies' quick runs are tested in
test_paper000.py, test_paper002_claims.py and test_paper002_hri_claims.py; a real
``--quick`` run of these takes minutes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from exoctl import __main__ as cli


def test_paper001_quick_writes_every_file(tmp_path: Path, capsys) -> None:
    assert cli.main(["paper001", "--quick", "--no-progress", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    out = tmp_path / "paper001"
    written = sorted(out.iterdir())
    assert written, printed
    for f in written:
        assert f.is_file() and f.stat().st_size > 0, f
    names = {f.name for f in written}
    # The summary says how many files went where.
    assert f"{out}/: {len(written)} files" in printed, printed
    for name in (
        "REPORT.md",
        "TABLES_REPORT.md",
        "stability.md",
        "pd_gravity_table5.csv",
        "table5_continuous.csv",
        "table6_sampled_1khz.csv",
        "table7_hardware_like.csv",
        "fig7_hardware_like.png",
    ):
        assert name in names, name
    # The summary names both reports with their verdict counts (the text stays in the files).
    for report in ("REPORT.md", "TABLES_REPORT.md"):
        assert f"{out / report}: " in printed, report
        assert (out / report).read_text()[:40] not in printed, report


def _fake_studies(monkeypatch: pytest.MonkeyPatch, calls: list) -> None:
    """Each study records how it was called and writes its report and one file."""
    from exoctl.studies import (
        paper000,
        paper000_ilc,
        paper001,
        paper001_tables,
        paper002,
        paper002_hri,
    )

    def writer(name: str, folder: str, report: str, result=None):
        def run(out, *args, **kwargs):
            calls.append((name, kwargs))
            d = Path(out) / folder
            d.mkdir(parents=True, exist_ok=True)
            (d / report).write_text(f"# {name} report\n")
            f = d / f"{name}.csv"
            f.write_text("x\n1\n")
            return SimpleNamespace(files=[f])

        return run

    monkeypatch.setattr(paper000, "run_study", writer("paper000", "paper000", "REPORT.md"))
    monkeypatch.setattr(paper000_ilc, "run_study", writer("ilc", "paper000", "ILC_REPORT.md"))
    monkeypatch.setattr(paper002, "run_study", writer("paper002", "paper002", "REPORT.md"))
    monkeypatch.setattr(
        paper002_hri, "run_study", writer("hri", str(Path("paper002") / "hri"), "REPORT.md")
    )
    monkeypatch.setattr(paper001, "run_pd_gravity", writer("pd", "paper001", "REPORT.md"))
    monkeypatch.setattr(
        paper001_tables, "run_tables", writer("tables", "paper001", "TABLES_REPORT.md")
    )


@pytest.mark.parametrize(
    ("command", "studies"),
    [
        ("paper000", ["paper000", "ilc"]),
        ("paper002", ["paper002", "hri"]),
        ("paper001", ["pd", "tables"]),
        ("reproduce", ["paper000", "ilc", "paper002", "hri", "pd", "tables"]),
    ],
)
@pytest.mark.parametrize("quick", [False, True])
def test_each_command_runs_its_studies(
    command: str, studies: list[str], quick: bool, tmp_path: Path, monkeypatch, capsys
) -> None:
    calls: list = []
    _fake_studies(monkeypatch, calls)
    argv = [command, "--no-progress", "--out", str(tmp_path)] + (["--quick"] if quick else [])
    assert cli.main(argv) == 0
    assert [name for name, _ in calls] == studies
    kwargs = dict(calls)
    for name in studies:
        assert kwargs[name].get("progress") is False, name
    if quick:
        expected = {
            "paper000": {"quick": True, "trials": cli.QUICK_TRIALS},
            "ilc": {"quick": True, "iterations": cli.QUICK_ILC_ITERATIONS},
            "paper002": {"quick": True},
            "hri": {"quick": True},
            "pd": {"cycles": cli.QUICK_CYCLES},
            "tables": {"duration": cli.QUICK_DURATION},
        }
    else:
        expected = {"paper002": {"quick": False}, "hri": {"quick": False}}
    for name in studies:
        for key, value in expected.get(name, {}).items():
            assert kwargs[name][key] == value, (name, key)
        if not quick:
            assert not kwargs[name].get("quick", False), name
    printed = capsys.readouterr().out
    # One progress line pair per study and a summary naming each report; the reports' text
    # stays in the files.
    assert printed.count("] done in ") == len(studies)
    assert " report\n" not in printed
    for name in studies:
        assert any(f.name == f"{name}.csv" for f in tmp_path.rglob("*.csv")), name
    summary = printed.split("Written under")[1]
    for folder in {p.parent for p in tmp_path.rglob("*.csv")}:
        assert f"{folder}/: " in summary, folder


def test_module_entry_point_and_bad_arguments() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "exoctl", "--help"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0
    for command in ("reproduce", "paper000", "paper001", "paper002", "tune"):
        assert command in done.stdout
    with pytest.raises(SystemExit) as err:
        cli.main(["tune", "--quick"])
    assert err.value.code == 2
    with pytest.raises(SystemExit):
        cli.main(["paper004"])
