"""PSO for PD+G against numba's bare loop, in one process (issue 17, row 2).

The paper's swarm for PD+G (``tune.pso``, 150 particles, seed 42; ``--iterations`` x
``--cycles``, default the full budget 50 x 4 = 30,000 simulations of 12.4 s at 1 ms) on
``--threads`` threads, its wall time per simulation, and the same 12,400 steps run by the numba
kernel of ``bench_closed_loop.py`` (the bare loop: no objective, output arrays preallocated),
the median of ``--repeats`` runs before and after the swarm. The ratio is the swarm's time per
simulation over numba's time per loop: at most 0.5 on 2 threads is issue 17's target (one
core's simulation plus objective as fast as numba's bare loop, both cores used).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_closed_loop import loop_data, run_numba  # noqa: E402

import exoctl  # noqa: E402
from exoctl import controllers, tune  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=15, help="numba runs before and after")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    d = loop_data(exoctl.SeaLeg(), controllers.PdGravity.paper(), exoctl.GaitReference())
    p = d.packed()
    run_numba(d, 1e-3, p)  # compiles

    def numba_median() -> float:
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            run_numba(d, 12.4, p)
            times.append(time.perf_counter() - t0)
        return statistics.median(times)

    before = numba_median()
    t0 = time.perf_counter()
    r = tune.pso(
        controllers.PdGravity,
        particles=150,
        iterations=args.iterations,
        cycles=args.cycles,
        seed=42,
        progress=False,
        threads=args.threads,
    )
    wall = time.perf_counter() - t0
    after = numba_median()
    numba = 0.5 * (before + after)
    per = wall / r.evaluations
    print(f"exoctl {exoctl.__file__}")
    print(
        f"PSO PD+G {args.iterations} x {args.cycles}, {args.threads} thread(s): "
        f"{r.evaluations} simulations in {wall:.2f} s, {per * 1e3:.3f} ms each; "
        f"numba's bare 12,400-step loop {numba * 1e3:.3f} ms (before {before * 1e3:.3f}, "
        f"after {after * 1e3:.3f}); ratio {per / numba:.3f}; best cost {r.best_cost!r}"
    )


if __name__ == "__main__":
    main()
