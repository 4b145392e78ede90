"""Every long run stops on Ctrl-C within a fraction of a second with KeyboardInterrupt.

The signal is sent from a thread (as a terminal would deliver it to the main thread) while the
run is in Rust with the GIL released; the run's worker thread sees the interrupt request
between chunks of steps."""

from __future__ import annotations

import os
import signal
import threading
import time
import warnings
from collections.abc import Callable
from typing import Any

import pytest

import exoctl
from exoctl.controllers import CtSmc, PdGravity

pytestmark = pytest.mark.skipif(os.name != "posix", reason="sends SIGINT to itself")

LEG = exoctl.SeaLeg()
REF = exoctl.GaitReference()
DELAY = 0.3
# A fraction of a second after the signal; generous for a loaded CI machine.
GRACE = 0.75


def _interrupted_after(call: Callable[[], Any]) -> float:
    timer = threading.Timer(DELAY, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", exoctl.RunStatusWarning)
            with pytest.raises(KeyboardInterrupt):
                call()
    finally:
        timer.cancel()
    return time.perf_counter() - start - DELAY


def _short_runs(n: int) -> None:
    for _ in range(n):
        exoctl.simulate(LEG, CtSmc.paper(), REF, 10.0, dt=1e-3)


LONG_RUNS = {
    "simulate": lambda: exoctl.simulate(
        LEG, PdGravity.paper(), REF, 5000.0, dt=1e-4, log_every=10**5
    ),
    "simulate_continuous": lambda: exoctl.simulate(
        LEG, CtSmc.paper(), REF, 62.0, dt=1e-4, continuous=True, log_every=1000
    ),
    "simulate_batch": lambda: exoctl.simulate_batch(
        [
            dict(
                plant=LEG,
                controller=PdGravity.paper(),
                reference=REF,
                duration=2000.0,
                dt=1e-4,
                log_every=10**5,
            )
        ]
        * 4
    ),
    "pso": lambda: exoctl.tune.pso(
        PdGravity, particles=8, iterations=100, cycles=4, progress=False
    ),
    "simulate_hri": lambda: exoctl.simulate_hri("C1", duration=20_000.0, log_every=10**4),
    "simulate_sit_to_stand": lambda: exoctl.simulate_sit_to_stand(
        timing=exoctl.hybrid.TrialTiming(rise=3000.0), log_every=1000
    ),
    "run_trials": lambda: exoctl.hybrid.run_trials(50, progress=False),
    "run_learning": lambda: exoctl.hybrid.run_learning(exoctl.hybrid.NnIlc(), 50),
    # Runs of at most 10,000 explicit steps run on the calling thread (no worker): a loop of
    # them must stop on Ctrl-C too, as the next one starts. Bounded (about 5 s, results not
    # kept), so that a lost signal fails the test instead of filling the memory.
    "simulate_short_runs": lambda: _short_runs(2000),
    "simulate_arm": lambda: exoctl.simulate_arm(
        exoctl.controllers.m1(), duration=20_000.0, dt=1e-3, log_every=10**4
    ),
}


@pytest.mark.parametrize("name", sorted(LONG_RUNS))
def test_ctrl_c_stops_a_long_run(name):
    late = _interrupted_after(LONG_RUNS[name])
    assert late < GRACE, f"{name} stopped {late:.3f} s after SIGINT"


def test_the_next_run_after_an_interrupt_is_unaffected():
    _interrupted_after(LONG_RUNS["simulate"])
    res = exoctl.simulate(LEG, PdGravity.paper(), REF, 1.0)
    assert res.status == "completed" and res.steps == 1000
