"""Paper 001, section 3.1: re-tuning the five controllers with the paper's PSO budget.

For each controller: the swarm of :func:`exoctl.tune.pso` (150 x 50 x 4 = 30,000 closed-loop
simulations of one gait cycle after a settling cycle, seed 42), the wall time and the cost per
simulation, the gains found next to Table 4's, and the tuned controller's metrics next to
Table 5's. Optionally the stochastic-variance check (seeds 42..51, relative standard deviation
of the final costs; the paper reports < 1 %).

Writes ``<out>/paper001/tuning.md`` and ``tuning_gains.csv``, ``tuning_metrics.csv``,
``tuning_convergence.png``. Long: minutes per controller (``exoctl tune``; the benchmark script
``benchmarks/bench_pso.py`` runs it with the paper's budget).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exoctl import GaitReference, SeaLeg, simulate, tune
from exoctl.controllers import ALL
from exoctl.data import paper001_table
from exoctl.studies._report import markdown_table as _markdown
from exoctl.studies._report import verdict
from exoctl.studies.paper001 import compare_with_paper, paper_rows

__all__ = ["TuningStudy", "run_tuning", "variance"]

TABLE4_NAMES = {
    "Kp": "kp",
    "Ki": "ki",
    "Kd": "kd",
    "k": "k",
    "Lambda": "lambda_",
    "Kp_motor": "kp_motor",
    "Kv_motor": "kv_motor",
    "k1": "k1",
    "k2": "k2",
    "K1": "k1",
    "K2": "k2",
}


@dataclass
class TuningStudy:
    """Results of :func:`run_tuning`."""

    results: dict[str, tune.PsoResult] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    gains: pd.DataFrame | None = None
    metrics: pd.DataFrame | None = None
    files: list[Path] = field(default_factory=list)


def _evaluate(name: str, controller: Any) -> pd.DataFrame:
    """The tuned controller on the ideal plant, one gait cycle, as Table 5 (continuous time
    for the cascades, ROS2 at 1e-5 s; sampled at 1 ms for PD+G and PID)."""
    leg, ref = SeaLeg(), GaitReference()
    if name in tune.CASCADES:
        res = simulate(leg, controller, ref, ref.period, dt=1e-5, continuous=True, log_every=10)
    else:
        res = simulate(leg, controller, ref, ref.period, dt=1e-3)
    return compare_with_paper(res.metrics(), paper_rows("table5", name))


def _pso(name: str, seed: int, progress: bool, budget: tuple[int, int, int]) -> tune.PsoResult:
    """The paper's swarm on controller ``name`` with ``budget`` = (particles, iterations,
    cycles)."""
    particles, iterations, cycles = budget
    return tune.pso(
        ALL[name],
        particles=particles,
        iterations=iterations,
        cycles=cycles,
        seed=seed,
        progress=progress,
    )


def run_tuning(
    out: str | Path = "out",
    controllers: list[str] | None = None,
    particles: int = 150,
    iterations: int = 50,
    cycles: int = 4,
    seed: int = 42,
    progress: bool = True,
) -> TuningStudy:
    """Tune each controller and write the comparison with Tables 4 and 5."""
    out_dir = Path(out) / "paper001"
    out_dir.mkdir(parents=True, exist_ok=True)
    study = TuningStudy()
    table4 = paper001_table("table4")
    gain_rows, metric_rows = [], []
    for name in controllers or list(ALL):
        t0 = time.perf_counter()
        r = _pso(name, seed, progress, (particles, iterations, cycles))
        study.seconds[name] = time.perf_counter() - t0
        study.results[name] = r
        paper = table4[table4["controller"] == name]
        for _, row in paper.iterrows():
            arg = TABLE4_NAMES[row["gain"]]
            for j, joint in enumerate(("hip", "knee")):
                gain_rows.append(
                    {
                        "controller": name,
                        "gain": row["gain"],
                        "joint": joint,
                        "ours": float(r.gains[arg][j]),
                        "paper": float(row[joint]),
                    }
                )
        cmp = _evaluate(name, r.controller)
        cmp.insert(0, "controller", name)
        metric_rows.append(cmp)
    study.gains = pd.DataFrame.from_records(gain_rows)
    study.metrics = pd.concat(metric_rows, ignore_index=True)
    files = [out_dir / "tuning_gains.csv", out_dir / "tuning_metrics.csv"]
    study.gains.to_csv(files[0], index=False)
    study.metrics.to_csv(files[1], index=False)
    _plot(study, out_dir / "tuning_convergence.png")
    files.append(out_dir / "tuning_convergence.png")
    budget = particles * iterations * cycles
    timing = pd.DataFrame.from_records(
        [
            {
                "controller": n,
                "evaluations": study.results[n].evaluations,
                "wall_s": study.seconds[n],
                "ms_per_simulation": 1e3 * study.seconds[n] / study.results[n].evaluations,
                "best_cost": study.results[n].best_cost,
            }
            for n in study.results
        ]
    )
    report = out_dir / "tuning.md"
    report.write_text(
        f"# Paper 001: PSO re-tuning ({particles} x {iterations} x {cycles} = {budget:,}"
        f" simulations per controller, seed {seed})\n\n"
        "Objective eq. (52) over one gait cycle after a settling cycle (docs/assumptions.md"
        " C1-C3). PD+G and PID sampled at 1 ms (RK4); the cascades in continuous time (ROS2,"
        " dt = 1 ms, Jacobian every 10 steps).\n\n## Time and cost\n\n"
        + _markdown(timing)
        + "\n## Gains found vs Table 4\n\n"
        + _markdown(study.gains)
        + "\n## Tuned controllers vs Table 5 (ideal plant, one gait cycle)\n\n"
        + _markdown(study.metrics)
        + "\n## Claims\n\n- Section 3.1, final costs of ten seeds within 1 % (relative standard "
        "deviation): " + verdict(None, VARIANCE_UNDECIDED) + "\n"
    )
    files.append(report)
    study.files = files
    return study


def _plot(study: TuningStudy, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    for name, r in study.results.items():
        ax.semilogy(np.arange(1, len(r.history) + 1), r.history, label=name)
    ax.set_xlabel("iteration (4 cycles)")
    ax.set_ylabel("best cost, eq. (52)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("Paper 001: PSO convergence per controller")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


#: Why the report cannot decide the paper's variance claim: it needs the full budget.
VARIANCE_UNDECIDED = (
    "benchmark-only: ten runs at the paper's 150 x 50 x 4 budget take about 10 min; "
    "`python benchmarks/bench_pso.py --variance` measures it. At a budget the test suite can "
    "afford no run finds stable PD+G gains in the [0, 5000] box (docs/assumptions.md A7, K1)"
)


def variance(
    controller: str = "pd_gravity",
    seeds: range = range(42, 52),
    progress: bool = False,
    particles: int = 150,
    iterations: int = 50,
    cycles: int = 4,
) -> pd.DataFrame:
    """Final cost per seed and their relative standard deviation (paper: < 1 %)."""
    rows = []
    for s in seeds:
        r = _pso(controller, s, progress, (particles, iterations, cycles))
        rows.append({"seed": s, "best_cost": r.best_cost})
    df = pd.DataFrame.from_records(rows)
    df.attrs["rsd"] = float(df["best_cost"].std(ddof=0) / df["best_cost"].mean())
    return df
