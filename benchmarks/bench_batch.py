"""Batch throughput: the 15 runs of paper 001's reproduction (five controllers x three
conditions, one 6.2 s gait cycle each) through ``exoctl.simulate_batch``.

Tables 5 and 6 run the laws in continuous time (ROS2, dt = 1e-4 s, 62,000 steps per run);
Table 7 runs at 21 Hz through encoders (dt = 1/2100 s). Reported: wall seconds for the 15 runs
on 1 thread and on every core, closed-loop steps per second, and the speed-up; medians over
``--repeats`` (machines are noisy). A cross-check asserts that the results are bit-identical
across thread counts.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np
from _common import write_report

import exoctl
from exoctl.controllers import ALL
from exoctl.studies.paper001_tables import HARDWARE, SETTINGS


def reproduction_runs() -> list[dict]:
    leg = exoctl.SeaLeg()
    ref = exoctl.GaitReference()
    runs = []
    for condition, kwargs in (
        ("ideal", SETTINGS["continuous"]),
        ("nonideal", SETTINGS["continuous"]),
        ("hardware_like", HARDWARE),
    ):
        for cls in ALL.values():
            runs.append(
                {
                    "plant": leg,
                    "controller": cls.paper(),
                    "reference": ref,
                    "duration": ref.period,
                    "condition": condition,
                    **kwargs,
                }
            )
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    args = parser.parse_args()
    runs = reproduction_runs()
    steps = sum(round(r["duration"] / r["dt"]) for r in runs)
    cores = os.cpu_count() or 1
    reference = exoctl.simulate_batch(runs, threads=1)
    rows = []
    for threads in sorted({1, cores}):
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            results = exoctl.simulate_batch(runs, threads=threads)
            times.append(time.perf_counter() - t0)
        for a, b in zip(results, reference, strict=True):
            assert np.array_equal(a.x, b.x), "results depend on the thread count"
        median = statistics.median(times)
        rows.append((threads, median, steps / median))
    base = rows[0][1]
    lines = [
        f"# Batch: the {len(runs)} runs of paper 001's reproduction ({steps:,} closed-loop steps)",
        "",
        "| threads | median wall [s] | steps/s | speed-up |",
        "|---:|---:|---:|---:|",
    ]
    lines += [f"| {t} | {w:.3f} | {s:,.0f} | {base / w:.2f}x |" for t, w, s in rows]
    lines.append("")
    lines.append(f"Medians of {args.repeats} repeats; results bit-identical across thread counts.")
    write_report(args.out, "batch.md", lines)


if __name__ == "__main__":
    main()
