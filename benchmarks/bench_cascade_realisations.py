"""Time per 6.2 s gait cycle of each cascaded law and realisation of ``q_m^des'``,
``q_m^des''`` at the continuous-time setting the tables use (RK4, dt = 5e-6 s, inside the
range the convergence study checked), and of the sampled 1 kHz explicit and implicit laws.

Usage: ``python benchmarks/bench_cascade_realisations.py [--fraction 0.1] [--repeat 1]
[--cases levant,filter]``; ``--fraction`` simulates that share of a cycle and scales the time
up (the loop's cost per step is constant), so that a shared machine is not held for minutes;
``--cases`` keeps the cases whose name contains one of the comma-separated words (case
insensitive). Prints the best and the median of the repeats, each case's median as a ratio to
the default CT-ST-SMC filter's median measured in the same run (when that case is run), and the
machine's load average next to the numbers.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import exoctl
from exoctl.controllers import BacksteppingSuperTwisting, CtSmc, CtSuperTwisting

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--fraction", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--cases", default="", help="comma-separated words of case names to keep")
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
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} cores")
    print(f"{'case':32s} {'s per 6.2 s cycle: best':>24s} {'median':>7s}  status")
    medians: dict[str, float] = {}
    for name, cls, kwargs, continuous in cases:
        law = cls(**kwargs) if kwargs else cls.paper()
        times = []
        status = ""
        for _ in range(args.repeat):
            t0 = time.perf_counter()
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
            status = res.status
        medians[name] = statistics.median(times)
        print(f"{name:32s} {min(times):24.2f} {medians[name]:7.2f}  {status}")
    baseline = medians.get(BASELINE)
    if baseline is not None:
        print(f"median / median of {BASELINE!r}, same run:")
        for name, m in medians.items():
            print(f"  {name:32s} {m / baseline:5.2f}x")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
