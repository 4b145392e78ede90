"""Time per 6.2 s gait cycle of each cascaded law and realisation of ``q_m^des'``,
``q_m^des''`` at the continuous-time setting the tables use (RK4, dt = 5e-6 s, inside the
range the convergence study checked), and of the sampled 1 kHz explicit and implicit laws.

Usage: ``python benchmarks/bench_cascade_realisations.py [--fraction 0.1] [--repeat 1]
[--cases levant,filter]``; ``--fraction`` simulates that share of a cycle and scales the time
up (the loop's cost per step is constant), so that a shared machine is not held for minutes;
``--cases`` keeps the cases whose name contains one of the comma-separated words (case
insensitive). Prints the best and the median of the repeats, each case's median as a ratio to
the default CT-ST-SMC filter's median measured in the same run (when that case is run), each
case's run status and the time of its first event (a run that did not complete is marked
``FAILED``: its time is not that of a cycle tracked to the end, and the loop may cost another
amount per step once the state has left the envelope), and the machine's load average next to
the numbers; writes the table to ``--out`` (default ``out/bench``) as
``cascade_realisations.md`` and ``cascade_realisations.csv``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import write_report  # noqa: E402

import exoctl  # noqa: E402
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc, CtSuperTwisting  # noqa: E402

FILTER = {"motor_reference": "filter", "reference_order": 2, "bandwidth": 2e4}
LEVANT = {"motor_reference": "levant", "reference_order": 2, "lipschitz": 1e6}
CASES = [
    ("CT-SMC analytic", CtSmc, {"motor_reference": "analytic"}, True),
    ("CT-SMC filter", CtSmc, FILTER, True),
    ("CT-ST-SMC analytic", CtSuperTwisting, {"motor_reference": "analytic"}, True),
    ("CT-ST-SMC filter (default)", CtSuperTwisting, FILTER, True),
    ("CT-ST-SMC levant", CtSuperTwisting, LEVANT, True),
    ("BS-ST-SMC analytic", BacksteppingSuperTwisting, {"motor_reference": "analytic"}, True),
    ("BS-ST-SMC filter", BacksteppingSuperTwisting, FILTER, True),
    # Levant's differentiator in a loop that completes and tracks (CT-ST-SMC's leaves the
    # envelope on every plant): the realisation's cost on a run that is a result.
    ("BS-ST-SMC levant", BacksteppingSuperTwisting, LEVANT, True),
    ("BS-ST-SMC 1 kHz explicit", BacksteppingSuperTwisting, {}, False),
    (
        "BS-ST-SMC 1 kHz implicit",
        BacksteppingSuperTwisting,
        {"discretisation": "implicit", "period": 1e-3},
        False,
    ),
]

#: The case the others are compared with (the tables' default realisation).
BASELINE = "CT-ST-SMC filter (default)"

ROOT = Path(__file__).resolve().parent.parent


@dataclasses.dataclass
class Row:
    """One case's line of the report."""

    case: str
    best_s_per_cycle: float
    median_s_per_cycle: float
    median_over_baseline: float | None
    status: str
    status_at_s: float | None
    first_event: str
    first_event_s: float | None
    failed: bool
    simulated_s: float
    repeats: int


def _outcome(res: exoctl.SimulationResult) -> tuple[str, float | None, str, float | None]:
    """The run's status, when it first held, and its first event with its time (``None`` and
    ``""`` for a run that completed without events)."""
    events = sorted((t, name) for name, t in (res.events or {}).items())
    first_at, first = events[0] if events else (None, "")
    return res.status, res.status_at, first, first_at


def _describe(r: Row) -> str:
    """``status [at s][, first event at s] [FAILED]``."""
    text = r.status if r.status_at_s is None else f"{r.status} at {r.status_at_s:.4g}"
    if r.first_event and r.first_event_s != r.status_at_s:
        text += f", first {r.first_event} at {r.first_event_s:.4g}"
    return text + ("  FAILED" if r.failed else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--fraction", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--cases", default="", help="comma-separated words of case names to keep")
    ap.add_argument(
        "--out", type=Path, default=ROOT / "out" / "bench", help="folder for the report"
    )
    args = ap.parse_args()
    if not 0.0 < args.fraction <= 1.0:
        ap.error("--fraction must be in (0, 1]")
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    words = [w.strip().lower() for w in args.cases.split(",") if w.strip()]
    cases = [c for c in CASES if not words or any(w in c[0].lower() for w in words)]
    if not cases:
        ap.error(f"--cases {args.cases!r} matches none of: {', '.join(c[0] for c in CASES)}")
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    duration = 6.2 * args.fraction
    load_before = os.getloadavg()
    print(f"load average before: {load_before}, {os.cpu_count()} cores")
    print(f"{'case':32s} {'s per 6.2 s cycle: best':>24s} {'median':>7s}  status (s)")
    records: list[Row] = []
    for name, cls, kwargs, continuous in cases:
        law = cls(**kwargs) if kwargs else cls.paper()
        times = []
        outcomes = set()
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            # The status is reported in the table; the warning would only repeat it.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", exoctl.RunStatusWarning)
                if continuous:
                    res = exoctl.simulate(
                        leg,
                        law,
                        ref,
                        duration,
                        dt=5e-6,
                        continuous=True,
                        integrator="rk4",
                        log_every=20,
                    )
                else:
                    res = exoctl.simulate(leg, law, ref, duration, dt=1e-3, control_period=1e-3)
            times.append((time.perf_counter() - t0) / args.fraction)
            outcomes.add(_outcome(res))
        # The runs are deterministic: one outcome (a difference between repeats would show as
        # "a / b" in the status).
        status = " / ".join(sorted({o[0] for o in outcomes}))
        _, status_at, first, first_at = min(outcomes, key=lambda o: o[3] or float("inf"))
        failed = any(o[0] != "completed" for o in outcomes)
        records.append(
            Row(
                case=name,
                best_s_per_cycle=min(times),
                median_s_per_cycle=statistics.median(times),
                median_over_baseline=None,
                status=status,
                status_at_s=status_at,
                first_event=first,
                first_event_s=first_at,
                failed=failed,
                simulated_s=duration,
                repeats=args.repeat,
            )
        )
        r = records[-1]
        print(f"{name:32s} {r.best_s_per_cycle:24.3g} {r.median_s_per_cycle:7.3g}  {_describe(r)}")
    baseline = next((r.median_s_per_cycle for r in records if r.case == BASELINE), None)
    for r in records:
        r.median_over_baseline = None if baseline is None else r.median_s_per_cycle / baseline
    load_after = os.getloadavg()
    print(f"load average after: {load_after}")
    lines = [
        "# Cascade realisations: seconds per 6.2 s cycle (RK4, dt = 5e-6 s; sampled laws: 1 ms)",
        "",
        f"{duration:g} s simulated per run ({args.fraction:g} of a cycle, time scaled up), "
        f"{args.repeat} repeat(s); load average {load_before[0]:.2f} before, "
        f"{load_after[0]:.2f} after, {os.cpu_count()} cores. Ratio: median / median of "
        f"{BASELINE!r}, same run. A run marked **FAILED** did not complete: its time is not "
        "that of a tracked cycle; its status is given with the time it first held, and the "
        "run's first event when that came earlier.",
        "",
        "| case | best s | median s | / baseline | status (s) |",
        "|---|---:|---:|---:|---|",
    ]
    for r in records:
        ratio = "" if r.median_over_baseline is None else f"{r.median_over_baseline:.3g}x"
        status = _describe(r).removesuffix("  FAILED")
        if r.failed:
            status = f"**FAILED**: {status}"
        lines.append(
            f"| {r.case} | {r.best_s_per_cycle:.3g} | {r.median_s_per_cycle:.3g} | {ratio} | "
            f"{status} |"
        )
    print()
    write_report(args.out, "cascade_realisations.md", lines)
    with open(args.out / "cascade_realisations.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=[x.name for x in dataclasses.fields(Row)])
        writer.writeheader()
        writer.writerows(dataclasses.asdict(r) for r in records)
    print(
        f"wrote {args.out / 'cascade_realisations.md'} and {args.out / 'cascade_realisations.csv'}"
    )


if __name__ == "__main__":
    main()
