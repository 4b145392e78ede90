"""PSO at the paper's budget (section 3.1): 150 particles x 50 iterations x 4 cycles = 30,000
closed-loop simulations of one gait cycle after a settling cycle, per controller.

Reports, for each of the five controllers, the wall time (target: PD+G under 60 s, each
cascade under 5 minutes on this 2-core machine), the cost per simulation, and, for PD+G, the
ratio to the same evaluation with the plain NumPy loop of the foundation benchmark
(extrapolated from a measured run). Writes the re-tuning report (gains vs Table 4, metrics vs
Table 5) through ``exoctl.studies.paper001_tuning`` and, with ``--variance``, the paper's
stochastic-variance check at the full budget (seeds 42..51 for PD+G: about 10 more minutes).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import write_report  # noqa: E402
from bench_closed_loop import DT, loop_data, run_numpy  # noqa: E402

import exoctl  # noqa: E402
from exoctl.studies import paper001_tuning  # noqa: E402


def numpy_seconds_per_simulation() -> float:
    """The NumPy loop's time for one tuning simulation (12.4 s of PD+G at 1 ms)."""
    d = loop_data(exoctl.SeaLeg(), exoctl.controllers.PdGravity.paper(), exoctl.GaitReference())
    t0 = time.perf_counter()
    run_numpy(d, 1.0)
    per_step = (time.perf_counter() - t0) / round(1.0 / DT)
    return per_step * round(12.4 / DT)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    parser.add_argument("--variance", action="store_true", help="also seeds 42..51 for PD+G")
    parser.add_argument("--controllers", nargs="*", default=None)
    args = parser.parse_args()
    study = paper001_tuning.run_tuning(args.out, controllers=args.controllers, progress=True)
    numpy_sim = numpy_seconds_per_simulation()
    lines = [
        "# PSO at the paper's budget",
        "",
        "| controller | wall [s] | ms/simulation |",
        "|---|---:|---:|",
    ]
    for name, seconds in study.seconds.items():
        per = 1e3 * seconds / study.results[name].evaluations
        lines.append(f"| {name} | {seconds:.1f} | {per:.2f} |")
    if "pd_gravity" in study.seconds:
        ours = study.seconds["pd_gravity"] / study.results["pd_gravity"].evaluations
        lines += [
            "",
            f"NumPy loop: {numpy_sim * 1e3:.0f} ms per PD+G simulation -> the full budget would"
            f" take {numpy_sim * 30000 / 3600:.1f} h; exoctl is {numpy_sim / ours:.0f}x faster"
            " per simulation (2 threads).",
        ]
    if args.variance:
        df = paper001_tuning.variance(progress=False)
        lines += ["", "Variance (PD+G, seeds 42..51, full budget):", df.to_string(index=False)]
        lines.append(f"relative standard deviation: {df.attrs['rsd']:.3%} (paper: < 1 %)")
    write_report(args.out, "pso.md", lines)


if __name__ == "__main__":
    main()
