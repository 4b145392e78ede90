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


# Calls through the keyword sets the stub writes once (TypedDicts under ``Unpack``): mypy sees
# every keyword by name, so each call marked ``# wrong`` (and only those) must be refused.
_KEYWORD_CALLS = """
import exoctl
from exoctl import _core
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc

CtSmc(tau_max=40.0, motor_reference="filter", bandwidth=2e4, reference_order=2)
CtSmc(period=1e-3)  # wrong: only the super-twisting laws take a discretisation
BacksteppingSuperTwisting(discretisation="implicit", period=1e-3, lipschitz=None)
exoctl.simulate_hri("C1", dt=1e-3, subject={"seed": 3}, nominal_scale=0.8)
exoctl.simulate_hri("C1", subjct={})  # wrong: misspelt
exoctl.simulate_hri_batch([{"strategy": "C3", "duration": 1.0}])
exoctl.simulate_hri_batch([{"duration": 1.0}])  # wrong: strategy is required
exoctl.simulate_arm(exoctl.controllers.m1(), duration=1.0, reference={"period": 5.0})
exoctl.simulate_arm(exoctl.controllers.m1(), reference={"perod": 5.0})  # wrong: misspelt
leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
_core.simulate(leg, None, ref, 1.0, 1e-3, sensor={"counts_per_rev": 4096.0}, t0=0.5)
_core.simulate(leg, None, ref, 1.0, 1e-3, sensor={"seed": 1})  # wrong: counts_per_rev missing
_core.simulate_batch([{"plant": leg, "controller": None, "reference": ref, "duration": 1.0}])
_core.simulate_batch([{"plant": leg, "controller": None, "reference": ref}])  # wrong: duration
_core.NnIlc(lambda1=1.0, hip=[0.0] * 6, dt=1e-3).run_trial(activation=0.1, log_every=2)
_core.NnIlc(lamda1=1.0)  # wrong: misspelt
_core.simulate_sit_to_stand(motor_only=True, omega=8.0, fatigue=1.0, settle=0.5)
_core.simulate_sit_to_stand(fes_joints=("knee",))  # wrong: the Python wrapper's keyword
"""


def test_keyword_sets_are_checked_by_name(tmp_path: Path) -> None:
    snippet = tmp_path / "keyword_calls.py"
    snippet.write_text(_KEYWORD_CALLS)
    proc = run("mypy", "--no-error-summary", str(snippet))
    refused = {int(line.split(":")[1]) for line in proc.stdout.splitlines() if ": error:" in line}
    wrong = {i for i, line in enumerate(_KEYWORD_CALLS.splitlines(), 1) if "# wrong" in line}
    assert refused == wrong, proc.stdout + proc.stderr
