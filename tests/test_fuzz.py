"""Property-based fuzzing of the public API (hypothesis), bounded to run in CI in well under
three minutes.

Every call must end in one of the honest outcomes: a ``ValueError``/``TypeError`` whose
message names one of the arguments passed (``value_error``, ``type_error``), or a result
whose status is honest (``result``): no non-finite number in a result that says it
completed, no state beyond the plausible envelope labelled ``"completed"``. Anything else
is a failure class: ``unnamed_error`` (the message names no argument), ``other_error``
(another exception type, e.g. ``OverflowError``, ``AttributeError``, ``PanicException``),
``silent_non_finite``, ``silent_wrong``; a crash (abort, segfault) or a hang shows as the
subprocess's exit code or timeout.

Each target is fuzzed in its own subprocess under a timeout, so that an abort or a hang fails
one test instead of killing the run. ``python tests/test_fuzz.py [N]`` prints the outcome
counts of every target (what the closing note of issue 14 quotes).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import warnings
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

EXAMPLES = int(os.environ.get("EXOCTL_FUZZ_EXAMPLES", "60"))
TIMEOUT = 120.0
BAD_CLASSES = ("unnamed_error", "other_error", "silent_non_finite", "silent_wrong")

# ------------------------------------------------------------------ the fuzzer (subprocess)


def _strategies() -> dict[str, Any]:
    from hypothesis import strategies as st

    nan, inf = float("nan"), float("inf")
    odd = st.sampled_from(
        [nan, inf, -inf, 0.0, -1.0, 1e-300, 1e300, 1e308, 2**62, 10**30, 1j, "a", None, [1.0, 2.0]]
    )
    odd_int = st.sampled_from([0, -1, 2**40, 2**62, 2**64, 10**12, 1.5, "3", True, None])

    def real(lo: float, hi: float) -> Any:
        return st.one_of(st.floats(lo, hi, allow_nan=False), odd)

    def count(lo: int, hi: int) -> Any:
        return st.one_of(st.integers(lo, hi), odd_int)

    def vec(n: int, lo: float = -2.0, hi: float = 2.0) -> Any:
        good = st.lists(st.floats(lo, hi, allow_nan=False), min_size=n, max_size=n)
        wrong = st.lists(st.floats(-1e3, 1e3), min_size=0, max_size=n + 2)
        special = st.sampled_from(
            [[float("nan")] * n, [1e200] * n, np.zeros(n, dtype=complex), "x", None, 3.0]
        )
        return st.one_of(good, good, wrong, special)

    return {"st": st, "real": real, "count": count, "vec": vec, "odd": odd}


def _targets() -> dict[str, tuple[Callable[..., Any], dict[str, Any]]]:
    """name -> (call(**kwargs), strategies of the kwargs)."""
    import exoctl
    from exoctl import controllers, hybrid

    s = _strategies()
    st, real, count, vec = s["st"], s["real"], s["count"], s["vec"]
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    laws = sorted(controllers.ALL)

    def simulate(law: str, **kw: Any) -> Any:
        if not hasattr(exoctl, "set_limits"):  # a build from before issue 14 (the "before" count)
            kw.pop("checks", None)
        return exoctl.simulate(leg, controllers.ALL[law].paper(), ref, **kw)

    def batch(law: str, threads: Any, **kw: Any) -> Any:
        run = dict(plant=leg, controller=controllers.ALL[law].paper(), reference=ref, **kw)
        return exoctl.simulate_batch([run, run], threads=threads)

    def sea_leg(x: Any, tau: Any, t: Any, **params: Any) -> Any:
        return exoctl.SeaLeg(**params).derivative(x, tau, t)

    def step(law: str, t: Any, y: Any, reference: Any, **gains: Any) -> Any:
        c = controllers.ALL[law](**gains)
        return c.step(t, y, reference)

    def linearize(law: str, **kw: Any) -> Any:
        return exoctl.linearize(leg, controllers.ALL[law].paper(), ref, **kw).eigenvalues

    def pso(objective_value: Any, **kw: Any) -> Any:
        return exoctl.tune.pso(
            controllers.PdGravity, objective=lambda g: objective_value, progress=False, **kw
        )

    def hybrid_plant(x: Any, u: Any, t: Any, a: Any, mu: Any, rest: Any) -> Any:
        exo = exoctl.HybridSitToStand()
        return exo.derivative(x, u, t), exo.rest(a, mu, rest)

    short = hybrid.TrialTiming(start=0.02, rise=0.04, stand=0.02, descend=0.04, settle=0.0)

    def sit_to_stand(**kw: Any) -> Any:
        return exoctl.simulate_sit_to_stand(timing=short, **kw)

    def allocator(horizon: Any, demand: Any, **kw: Any) -> Any:
        alloc = exoctl.allocation.MpcAllocator(horizon=horizon, **kw)
        h = alloc.horizon
        # A scalar demand is spread over the horizon; anything else goes to exoctl as drawn,
        # which must refuse it by name (NumPy's own broadcasting error would name nothing).
        plan = np.full(h, demand) if isinstance(demand, (int, float)) else demand
        return alloc.step(plan, np.ones((2, h)), activation=[0.1, 0.0], fatigue=[0.9, 1.0])

    def nn_ilc(**kw: Any) -> Any:
        return hybrid.NnIlc(timing=short, **kw).params()

    def hri(**kw: Any) -> Any:
        return exoctl.simulate_hri("C3", **kw)

    def arm(**kw: Any) -> Any:
        return exoctl.simulate_arm(controllers.m1(), **kw)

    def emg(c: Any, seed: Any, window: Any) -> Any:
        raw = exoctl.hri.synthesize_emg(c, seed=seed)
        return exoctl.process_emg(raw, window=window)

    def metrics(**kw: Any) -> Any:
        return exoctl.metrics.tracking_metrics(t=np.arange(50) * 1e-3, period=1.0, **kw)

    def limits(**kw: Any) -> Any:
        before = exoctl.get_limits()
        try:
            return exoctl.set_limits(**kw)
        finally:
            exoctl.set_limits(**before)

    law = st.sampled_from(laws)
    return {
        "simulate": (
            simulate,
            dict(
                law=law,
                duration=real(1e-3, 0.05),
                dt=st.one_of(st.sampled_from([1e-3, 5e-4, 0.02]), real(1e-4, 0.05)),
                control_period=st.one_of(st.none(), real(1e-3, 0.02)),
                log_every=count(1, 5),
                u_limit=st.one_of(st.none(), real(0.1, 100.0)),
                x0=st.one_of(st.none(), vec(8, -0.5, 0.5)),
                continuous=st.booleans(),
                condition=st.sampled_from(["ideal", "nonideal", "hardware_like", "mars", 3]),
                checks=st.one_of(
                    st.none(),
                    st.dictionaries(
                        st.sampled_from(["tracking_bound", "max_angle", "x"]), real(0.0, 10.0)
                    ),
                ),
            ),
        ),
        "simulate_batch": (
            batch,
            dict(
                law=law,
                threads=st.one_of(st.none(), count(1, 4)),
                duration=real(1e-3, 0.02),
                dt=st.sampled_from([1e-3, 5e-4]),
            ),
        ),
        "SeaLeg.derivative": (
            sea_leg,
            dict(
                x=vec(8),
                tau=vec(2, -50, 50),
                t=real(0.0, 10.0),
                m1=real(0.1, 20.0),
                k=real(10.0, 5000.0),
            ),
        ),
        "controller.step": (
            step,
            dict(
                law=law,
                t=real(0.0, 10.0),
                y=vec(8),
                reference=st.one_of(
                    st.just([[0.1, 0.2], [0.0, 0.0]]), st.lists(vec(2), min_size=0, max_size=6)
                ),
            ),
        ),
        "linearize": (
            linearize,
            dict(
                law=law,
                t=real(0.0, 6.0),
                control_period=st.one_of(st.none(), real(1e-3, 2e-2), st.just(1e12)),
                dt=st.one_of(st.sampled_from([1e-4, 1e-3]), real(1e-9, 1e-3)),
            ),
        ),
        "tune.pso": (
            pso,
            dict(
                objective_value=st.one_of(real(0.0, 10.0), st.just(float("nan"))),
                particles=count(1, 4),
                iterations=count(1, 2),
                cycles=count(1, 2),
                seed=count(0, 100),
                lower=st.one_of(real(0.0, 10.0), vec(8, 0.0, 1.0)),
                upper=st.one_of(real(20.0, 100.0), vec(8, 20.0, 30.0)),
                threads=st.one_of(st.none(), count(1, 2)),
            ),
        ),
        "HybridSitToStand": (
            hybrid_plant,
            dict(
                x=vec(12, 0.0, 1.0),
                u=vec(6, 0.0, 1.0),
                t=real(0.0, 5.0),
                a=vec(4, 0.0, 1.0),
                mu=vec(4, 0.0, 1.0),
                rest=st.one_of(real(0.0, 100.0), st.sampled_from([1e6, 1e12, 1e308])),
            ),
        ),
        "simulate_sit_to_stand": (
            sit_to_stand,
            dict(
                dt=st.one_of(st.sampled_from([1e-3, 2e-3]), real(1e-4, 1e-2)),
                log_every=count(1, 5),
                activation=st.one_of(st.none(), real(0.0, 1.0)),
                fatigue=st.one_of(st.none(), real(0.0, 1.0)),
                motor_only=st.booleans(),
            ),
        ),
        "MpcAllocator": (
            allocator,
            dict(
                horizon=count(1, 30),
                demand=real(-50.0, 50.0),
                solver=st.sampled_from(["clarabel", "interior", "gradient", "cvx"]),
            ),
        ),
        "NnIlc": (
            nn_ilc,
            dict(
                omega_nodes=count(1, 20),
                hidden=count(1, 16),
                dt=st.one_of(st.sampled_from([1e-3]), real(1e-4, 1e-2)),
            ),
        ),
        "simulate_hri": (
            hri,
            dict(
                duration=st.one_of(st.sampled_from([0.01, 0.02]), real(1e-3, 0.03)),
                dt=st.one_of(st.sampled_from([1e-3]), real(1e-4, 1e-2)),
                log_every=count(1, 5),
                params=st.one_of(
                    st.none(),
                    st.dictionaries(st.sampled_from(["emg_noise", "k_min"]), real(0.0, 10.0)),
                ),
            ),
        ),
        "simulate_arm": (
            arm,
            dict(
                duration=real(1e-3, 0.05),
                dt=st.one_of(st.sampled_from([1e-3]), real(1e-4, 1e-2)),
                q0=st.one_of(st.none(), vec(4, -1.0, 1.0)),
                u_limit=real(1.0, 100.0),
                log_every=count(1, 5),
            ),
        ),
        "emg": (
            emg,
            dict(
                c=st.one_of(vec(200, 0.0, 1.0), vec(3, 0.0, 1.0)),
                seed=count(0, 10),
                window=count(1, 50),
            ),
        ),
        "metrics": (
            metrics,
            dict(q=vec(50), q_ref=vec(50), qd=vec(50), qd_ref=vec(50), tau=vec(50), omega=vec(50)),
        ),
        "set_limits": (
            limits,
            dict(max_bytes=count(1, 2**31), max_threads=count(1, 64)),
        ),
    }


def _non_finite(value: Any) -> bool:
    """True when a float array or number anywhere in ``value`` holds NaN or infinity."""
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        return not bool(np.all(np.isfinite(value)))
    if isinstance(value, dict):
        return any(_non_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return any(_non_finite(v) for v in value)
    return False


def _classify(result: Any) -> str:
    items = result if isinstance(result, list) else [result]
    for r in items:
        status = getattr(r, "status", None)
        if status is None:
            if _non_finite(r):
                return "silent_non_finite"
            continue
        if status != "completed":
            continue
        arrays = [getattr(r, k, None) for k in ("x", "u", "q", "qd", "t")]
        if any(_non_finite(a) for a in arrays if a is not None):
            return "silent_non_finite"
        x = getattr(r, "x", None)
        if isinstance(x, np.ndarray) and x.ndim == 2 and x.shape[1] in (8, 12):
            angles = x[:, :2] if x.shape[1] == 12 else x[:, :4]
            if np.abs(angles).max(initial=0.0) > 10.0:
                return "silent_wrong"
    return "result"


def _outcome(call: Callable[..., Any], kwargs: dict[str, Any]) -> str:
    names = [k for k in kwargs] + [
        "runs",
        "plant",
        "controller",
        "reference",
        "timing",
        "allocation",
        "settings",
        "checks",
        "objective",
        "params",
    ]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = call(**kwargs)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        if type(exc).__name__ == "PanicException":
            return "other_error"
        named = any(n in msg for n in names)
        if not named:
            return "unnamed_error"
        return "value_error" if isinstance(exc, ValueError) else "type_error"
    except Exception:
        return "other_error"
    except BaseException as exc:  # PanicException derives from BaseException
        if isinstance(exc, KeyboardInterrupt):
            raise
        return "other_error"
    return _classify(result)


def fuzz(name: str, examples: int) -> dict[str, Any]:
    """Fuzzes one target; returns its outcome counts and a few failing examples."""
    from hypothesis import HealthCheck, given, settings

    call, strategies = _targets()[name]
    counts: Counter[str] = Counter()
    failures: list[str] = []

    @settings(
        max_examples=examples,
        deadline=None,
        database=None,
        derandomize=True,
        suppress_health_check=list(HealthCheck),
    )
    @given(**strategies)
    def run(**kwargs: Any) -> None:
        outcome = _outcome(call, kwargs)
        counts[outcome] += 1
        if outcome in BAD_CLASSES and len(failures) < 5:
            failures.append(f"{outcome}: {kwargs!r}"[:400])

    run()
    return {"counts": dict(counts), "failures": failures}


# ------------------------------------------------------------------ the tests (parent process)

TARGETS = [
    "simulate",
    "simulate_batch",
    "SeaLeg.derivative",
    "controller.step",
    "linearize",
    "tune.pso",
    "HybridSitToStand",
    "simulate_sit_to_stand",
    "MpcAllocator",
    "NnIlc",
    "simulate_hri",
    "simulate_arm",
    "emg",
    "metrics",
    "set_limits",
]


def _run_child(name: str, examples: int, env: dict[str, str] | None = None) -> dict[str, Any]:
    proc = subprocess.run(
        [sys.executable, __file__, "--one", name, str(examples)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
    )
    if proc.returncode != 0:
        return {"crash": proc.returncode, "stderr": proc.stderr[-2000:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("name", TARGETS)
def test_fuzzed_calls_end_honestly(name):
    pytest.importorskip("hypothesis")
    out = _run_child(name, EXAMPLES)
    assert "crash" not in out, f"{name}: the process died ({out.get('crash')}): {out.get('stderr')}"
    bad = {k: v for k, v in out["counts"].items() if k in BAD_CLASSES}
    assert not bad, f"{name}: {bad}\n" + "\n".join(out["failures"])
    assert sum(out["counts"].values()) >= min(EXAMPLES, 10)


def _main(argv: list[str]) -> None:
    if argv[:1] == ["--one"]:
        print(json.dumps(fuzz(argv[1], int(argv[2]))))
        return
    examples = int(argv[0]) if argv else EXAMPLES
    total: Counter[str] = Counter()
    for name in TARGETS:
        try:
            out = _run_child(name, examples, env=dict(os.environ))
        except subprocess.TimeoutExpired:
            out = {"crash": "timeout"}
        if "crash" in out:
            print(f"{name:24s} CRASH {out['crash']}")
            total["crash_or_hang"] += 1
            continue
        print(f"{name:24s} {out['counts']}")
        for f in out["failures"][:2]:
            print("    ", f)
        total.update(out["counts"])
    print("TOTAL", sum(total.values()), dict(total))


if __name__ == "__main__":
    _main(sys.argv[1:])
