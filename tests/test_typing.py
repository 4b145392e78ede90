"""The hand-written stub of the extension module matches the runtime (mypy.stubtest), and the
typed Python package passes mypy."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True, check=False
    )


def test_core_stub_matches_the_extension() -> None:
    proc = run("mypy.stubtest", "exoctl._core")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_package_type_checks() -> None:
    proc = run("mypy", "python/exoctl")
    assert proc.returncode == 0, proc.stdout + proc.stderr
