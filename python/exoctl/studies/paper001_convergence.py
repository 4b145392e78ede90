"""Paper 001: step-size convergence of the continuous-time runs, per law, condition and
realisation of the cascades' ``q_m^des'``, ``q_m^des''`` (docs/assumptions.md H).

Every case is run in continuous time (RK4) at ``dt, dt/2, dt/4, ...``, logged on the same
1e-4 s grid, and its MSEp per joint compared across halvings. A case is *converged* at the
coarsest ``dt`` from which two successive halvings each change MSEp by less than 10 % at both
joints (or both values sit below the numerical floor :data:`FLOOR`); otherwise it is *not
converged* over the steps tried. The full study is long (``python -m exoctl convergence``);
the main job quotes its table.

Writes ``<out>/paper001/convergence.csv``, ``convergence.md`` and ``fig_convergence.png``.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exoctl import GaitReference, RunStatusWarning, SeaLeg, simulate_batch
from exoctl.conditions import Condition, condition_named
from exoctl.controllers import ALL
from exoctl.simulation import JOINTS, SimulationResult
from exoctl.studies._report import markdown_table

__all__ = [
    "CONDITIONS",
    "DTS",
    "FLOOR",
    "REALISATIONS",
    "TOLERANCE",
    "ConvergenceStudy",
    "converged_at",
    "run_convergence",
]

#: Steps tried, s: RK4 needs dt below about 1.1e-5 for the motor loops' poles near -2.5e5.
DTS = (1e-5, 5e-6, 2.5e-6)

#: Relative change of MSEp per halving below which a halving counts as converged.
TOLERANCE = 0.10

#: MSEp below this (rad^2, an RMS error of 3e-8 rad, far below an encoder count) is at the
#: numerical floor: two such values count as converged.
FLOOR = 1e-15

CONDITIONS = ("ideal", "nonideal", "hardware_like")

#: Realisations per cascaded law (keyword arguments of the controller); PD+G and PID have none.
REALISATIONS: dict[str, dict[str, dict[str, Any]]] = {
    "pd_gravity": {"-": {}},
    "pid": {"-": {}},
    "ct_smc": {
        "analytic": {"motor_reference": "analytic"},
        "filter": {"motor_reference": "filter", "reference_order": 2, "bandwidth": 2e4},
    },
    "ct_stsmc": {
        "analytic": {"motor_reference": "analytic"},
        "filter": {"motor_reference": "filter", "reference_order": 2, "bandwidth": 2e4},
        "levant": {"motor_reference": "levant", "reference_order": 2, "lipschitz": 1e6},
    },
    "bs_stsmc": {
        "analytic": {"motor_reference": "analytic"},
        "filter": {"motor_reference": "filter", "reference_order": 2, "bandwidth": 2e4},
        "levant": {"motor_reference": "levant", "reference_order": 2, "lipschitz": 1e6},
    },
}


def _continuous(condition: str) -> Condition:
    """The condition's plant without its sampling and sensor (a continuous-time run)."""
    c = condition_named(condition)
    return Condition(
        name=c.name, mass_scale=c.mass_scale, link_damping=c.link_damping, inner_loop="sampled"
    )


def _controller(name: str, kwargs: dict[str, Any]) -> Any:
    return ALL[name](**kwargs) if kwargs else ALL[name].paper()


def converged_at(
    dts: list[float], mse: list[list[float]], tolerance: float = TOLERANCE, floor: float = FLOOR
) -> float | None:
    """The coarsest ``dt`` from which every later halving changes MSEp by less than
    ``tolerance`` (relative) at every joint, with at least two halvings after it; ``None``
    when no such ``dt`` exists. ``mse[i][j]`` is joint ``j``'s MSEp at ``dts[i]`` (``nan``
    for a run that did not complete)."""

    def close(a: float, b: float) -> bool:
        if not (np.isfinite(a) and np.isfinite(b)):
            return False
        if a < floor and b < floor:
            return True
        return abs(b - a) < tolerance * max(abs(a), abs(b))

    n = len(dts)
    for start in range(n - 2):
        if all(
            close(mse[i][j], mse[i + 1][j]) for i in range(start, n - 1) for j in range(len(mse[i]))
        ):
            return dts[start]
    return None


@dataclass
class ConvergenceStudy:
    """The convergence table (one row per law, condition, realisation) and how long it took."""

    table: pd.DataFrame
    seconds: float
    results: dict[tuple[str, str, str, float], SimulationResult]
    files: list[Path]


def _mse(res: SimulationResult) -> list[float]:
    """MSEp per joint; ``nan`` for a diverged run (its log stops at the last finite row). A
    run that completed its time but failed otherwise (lost tracking, left the envelope,
    saturated) keeps its MSEp: whether the integrator converged is a question about those
    numbers, whether the law works is its status, and the table reports both."""
    if res.status == "diverged":
        return [float("nan")] * len(JOINTS)
    with warnings.catch_warnings():
        # The run's own warning came from simulate_batch; the table reports the status.
        warnings.simplefilter("ignore", RunStatusWarning)
        m = res.metrics()
    return [float(m.loc[j, "mse_pos"]) for j in JOINTS]


def _outcome(series: list[SimulationResult]) -> str:
    """The runs' statuses over the steps: ``completed``, or each failure with the steps it
    occurred at."""
    failed = [r for r in series if r.status != "completed"]
    if not failed:
        return "completed"
    statuses = sorted({r.status for r in failed})
    where = "every dt" if len(failed) == len(series) else "some dt"
    return f"failed ({', '.join(statuses)}) at {where}"


def run_convergence(
    out: str | Path = "out",
    dts: tuple[float, ...] = DTS,
    laws: tuple[str, ...] | None = None,
    conditions: tuple[str, ...] = CONDITIONS,
    duration: float | None = None,
    threads: int | None = None,
) -> ConvergenceStudy:
    """Run the convergence study and write its table and figure.

    Parameters
    ----------
    out : output directory (files go to ``<out>/paper001/``).
    dts : steps, coarsest first, each half the previous one.
    laws : names of :data:`exoctl.controllers.ALL` (default: all five).
    conditions : conditions, all run in continuous time (the hardware-like plant without its
        sampling and encoders: this study is about the integrator, not the device).
    duration : simulated time, s (default: one gait cycle).
    threads : threads of :func:`exoctl.simulate_batch` (default: all cores).
    """
    out_dir = Path(out) / "paper001"
    out_dir.mkdir(parents=True, exist_ok=True)
    leg, reference = SeaLeg.paper(), GaitReference.paper()
    T = reference.period if duration is None else float(duration)
    names = tuple(ALL) if laws is None else laws
    keys: list[tuple[str, str, str, float]] = []
    runs: list[dict[str, Any]] = []
    for name in names:
        for realisation, kwargs in REALISATIONS[name].items():
            for cond in conditions:
                for dt in dts:
                    keys.append((name, cond, realisation, dt))
                    runs.append(
                        {
                            "plant": leg,
                            "controller": _controller(name, kwargs),
                            "reference": reference,
                            "duration": T,
                            "dt": dt,
                            "continuous": True,
                            "integrator": "rk4",
                            "condition": _continuous(cond),
                            "log_every": max(1, round(1e-4 / dt)),
                        }
                    )
    start = time.perf_counter()
    results = dict(zip(keys, simulate_batch(runs, threads=threads), strict=True))
    seconds = time.perf_counter() - start
    rows = []
    for name in names:
        for realisation in REALISATIONS[name]:
            for cond in conditions:
                series = [results[(name, cond, realisation, dt)] for dt in dts]
                mse = [_mse(r) for r in series]
                at = converged_at(list(dts), mse)
                row: dict[str, Any] = {
                    "controller": name,
                    "condition": cond,
                    "realisation": realisation,
                }
                for dt, r, m in zip(dts, series, mse, strict=True):
                    row[f"status dt={dt:g}"] = r.status
                    for j, joint in enumerate(JOINTS):
                        row[f"{joint} MSEp [rad^2] dt={dt:g}"] = m[j]
                row["converged at dt [s]"] = "not converged" if at is None else f"{at:g}"
                row["run"] = _outcome(series)
                rows.append(row)
    table = pd.DataFrame.from_records(rows)
    csv, md, png = (
        out_dir / "convergence.csv",
        out_dir / "convergence.md",
        out_dir / "fig_convergence.png",
    )
    table.to_csv(csv, index=False)
    md.write_text(
        "# Paper 001: step-size convergence in continuous time (RK4)\n\n"
        f"MSEp per joint at dt = {', '.join(f'{d:g}' for d in dts)} s over {T:g} s (logged on"
        " a 1e-4 s grid); converged at the coarsest dt from which two successive halvings"
        f" each change MSEp by less than {TOLERANCE:.0%} at both joints (or both values are"
        f" below {FLOOR:g} rad^2). Convergence is a property of the numbers: a run that"
        " failed as a control run (lost tracking, left the envelope, saturated: column `run`"
        " and the status columns) keeps its MSEp, which then describes a failed run; only a"
        " diverged run has none. The hardware-like rows are that plant in continuous time."
        f" {len(runs)} runs in {seconds:.0f} s (simulate_batch, threads={threads}).\n\n"
        + markdown_table(table, ".3g")
    )
    _figure(table, dts, png)
    return ConvergenceStudy(table, seconds, results, [csv, md, png])


def _figure(table: pd.DataFrame, dts: tuple[float, ...], path: Path) -> None:
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullFormatter

    conditions = list(dict.fromkeys(table["condition"]))
    cases = list(dict.fromkeys(zip(table["controller"], table["realisation"], strict=True)))
    # One legend for every panel: a case's verdict can differ between conditions, so the
    # legend names the conditions where it did not converge, and each failed run's point is
    # ringed in its own panel.
    unconverged: dict[tuple[str, str], list[str]] = {case: [] for case in cases}
    for _, row in table[table["converged at dt [s]"] == "not converged"].iterrows():
        unconverged[(row["controller"], row["realisation"])].append(row["condition"])
    fig = Figure(figsize=(15, 4.2 * len(JOINTS)))
    axes = fig.subplots(len(JOINTS), len(conditions), squeeze=False)
    markers = "osD^vP*Xh<>"
    styles = ["-", "--", ":", "-."]
    # A colour per case (tab20's dark shades, then its light ones), given explicitly: the
    # failure rings are plotted too and would otherwise advance the colour cycle.
    colors = colormaps["tab20"]
    for c, cond in enumerate(conditions):
        sub = table[table["condition"] == cond]
        for j, joint in enumerate(JOINTS):
            ax = axes[j, c]
            for _, row in sub.iterrows():
                case = (row["controller"], row["realisation"])
                k = cases.index(case)
                y = np.maximum(
                    np.asarray([row[f"{joint} MSEp [rad^2] dt={dt:g}"] for dt in dts], float),
                    1e-30,
                )
                label = f"{case[0]} {case[1]}"
                if unconverged[case]:
                    label += f" (not converged: {', '.join(unconverged[case])})"
                ax.loglog(
                    dts,
                    y,
                    color=colors(2 * k if k < 10 else 2 * (k - 10) + 1),
                    linestyle=styles[k % len(styles)],
                    marker=markers[k % len(markers)],
                    label=label,
                )
                failed = [row[f"status dt={dt:g}"] != "completed" for dt in dts]
                ax.loglog(
                    np.asarray(dts)[failed],
                    y[failed],
                    linestyle="none",
                    marker="o",
                    markersize=13,
                    markerfacecolor="none",
                    markeredgecolor="black",
                )
            ax.set_title(f"{cond}, {joint}: continuous time, RK4", fontsize=9)
            # The steps span less than a decade, where matplotlib labels minor ticks too and
            # they overlap: label exactly the steps that were run.
            ax.set_xticks(dts, [f"{dt:g}" for dt in dts])
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel("dt [s]")
            ax.set_ylabel("MSEp [rad^2]")
            ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    ring = Line2D(
        [], [], linestyle="none", marker="o", markersize=11, markerfacecolor="none", color="black"
    )
    fig.legend(
        [*handles, ring],
        [*labels, "run failed (lost tracking, left\nthe envelope or saturated)"],
        loc="center left",
        bbox_to_anchor=(0.75, 0.5),
        fontsize=8,
    )
    fig.suptitle("Paper 001: MSEp against the integration step (missing points: run diverged)")
    fig.tight_layout(rect=(0, 0, 0.74, 0.96))
    fig.savefig(path, dpi=100)
