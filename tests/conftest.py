"""Shared fixtures for the pytest suite."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import matplotlib
import pytest

matplotlib.use("Agg")

import exoctl  # noqa: E402


@pytest.fixture(scope="session")
def leg() -> exoctl.SeaLeg:
    return exoctl.SeaLeg()


@pytest.fixture(scope="session")
def gait() -> exoctl.GaitReference:
    return exoctl.GaitReference()


def _longest_pause_while(run: Callable[[], object]) -> tuple[float, float]:
    """Run ``run`` on a worker thread while this thread ticks (sleeping 1 ms per tick);
    return ``(the run's wall time, the longest gap between two ticks)``.

    While a call holds the GIL no tick can happen, so the longest gap spans the whole call;
    while it releases the GIL the gaps stay near 1 ms. Both are measured on the same clock in
    the same process, so the comparison does not depend on how fast or loaded the machine is.
    """
    started, done = threading.Event(), threading.Event()
    span = [0.0, 0.0]

    def work() -> None:
        started.set()
        span[0] = time.perf_counter()
        run()
        span[1] = time.perf_counter()
        done.set()

    worker = threading.Thread(target=work)
    last = time.perf_counter()
    longest = 0.0
    worker.start()
    started.wait()
    while not done.is_set():
        time.sleep(1e-3)
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    worker.join()
    return span[1] - span[0], longest


@pytest.fixture
def assert_releases_the_gil() -> Callable[[Callable[[], object]], None]:
    """``assert_releases_the_gil(run)``: the main thread keeps running during ``run``."""

    def check(run: Callable[[], object]) -> None:
        wall, longest = _longest_pause_while(run)
        # A run too short to tell is a broken test, not a pass.
        assert wall > 0.2, f"the run took {wall:.3f} s: too short to tell"
        # Held GIL: one pause as long as the run. Released: pauses of ~1 ms, or a scheduler
        # hiccup on a loaded machine, far below half the run.
        assert longest < 0.5 * wall, f"main thread paused {longest:.3f} s of a {wall:.3f} s run"

    return check
