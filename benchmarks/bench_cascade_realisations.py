"""Time per 6.2 s gait cycle of each cascaded law and realisation of ``q_m^des'``,
``q_m^des''`` at the continuous-time setting the tables use (RK4, dt = 5e-6 s, inside the
range the convergence study checked), and of the sampled 1 kHz explicit and implicit laws.

Usage: ``python benchmarks/bench_cascade_realisations.py [--fraction 0.1] [--repeat 1]``;
``--fraction`` simulates that share of a cycle and scales the time up (the loop's cost per
step is constant), so that a shared machine is not held for minutes. Prints the machine's load
average next to the numbers.
"""

from __future__ import annotations

import argparse
import os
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--fraction", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    duration = 6.2 * args.fraction
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} cores")
    print(f"{'case':32s} {'s per 6.2 s cycle':>18s}  status")
    for name, cls, kwargs, continuous in CASES:
        law = cls(**kwargs) if kwargs else cls.paper()
        best = float("inf")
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
            best = min(best, time.perf_counter() - t0)
            status = res.status
        print(f"{name:32s} {best / args.fraction:18.2f}  {status}")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
