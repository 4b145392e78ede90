"""Paper 002, section IV.A: trajectory tracking of a 4-joint arm by M1 (PD + G0), M2 (classic
prescribed performance with a shift function, its ref. [48]) and M3 (the proposed
predefined-time prescribed performance control with an RBF network).

Entry point: :func:`run_study` (``out_dir``, ``quick``). Writes, in ``<out>/paper002/``:

- ``fig5_joint1.png`` ... ``fig8_joint4.png``: tracking and error against the performance
  bounds (M3's ``-+I(rho)``, M2's shifted band), per joint (the paper's Figs. 5-8);
- ``fig9_torque_m3.png``: M3's torques against the 85 N m limit (Fig. 9);
- ``fig10_rmse.png``, ``rmse.csv``, ``rmse.md``: steady-state RMSE per joint and method
  (Fig. 10);
- ``claims.md``: each claim of section IV.A, whether it holds here, with the numbers;
- ``sensitivity.csv`` / ``.md``: M2 vs M3 over the model-error level, the network size and the
  M2 form (the margin between them is small and depends on all three);
- ``initial_errors.csv`` / ``.md``: seeded random initial errors of growing size: the largest
  size for which M3 stays inside its bound under the 85 N m limit, and beyond it, that every
  failure is detected and reported by the controller;
- ``step_size.md``: the steady-state RMSE at RK4 steps of 1, 0.5 and 0.25 ms (the controller
  sampled every step), relative to the finest, and whether the M3 < M2 ordering survives;
- ``REPORT.md``: the summary.

Set-up (section IV.A and ``docs/assumptions.md`` D): the true arm is ``SerialArm()`` (Panda
joints 1-4, Gaz et al. 2019); the controllers' nominal model scales every mass and inertia by
``NOMINAL_SCALE`` (eq. (2)'s model uncertainty); explicit RK4 at 1 ms with the controller
sampled every step; 20 s runs; steady state is ``t >= STEADY_FROM``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from exoctl import SerialArm
from exoctl.arm import Q0_PAPER, ArmResult, simulate_arm
from exoctl.controllers import m1, m2, m3
from exoctl.studies._report import as_verdict, count_verdicts, markdown_table, verdict

__all__ = [
    "DURATION",
    "METHODS",
    "NOMINAL_SCALE",
    "STEADY_FROM",
    "Tracking",
    "bounds_of",
    "initial_error_sweep",
    "run_study",
    "run_tracking",
    "sensitivity",
]

#: Masses and inertias of the controllers' nominal model relative to the true arm.
NOMINAL_SCALE = 0.8
#: Steady state starts here, s (the predefined time T = 3 s plus 2 s).
STEADY_FROM = 5.0
#: Relative change of the steady-state RMSE when the 1 ms step is cut to 0.25 ms, largest over
#: methods and joints: the numerical error of an RMSE here. Measured by ``step_size_check``
#: (1.313e-3 at commit 9c6d4c8, rounded up; ``tests/test_paper002_claims.py`` re-measures it
#: and checks that this value still bounds it). An RMSE difference below it is a tie.
RMSE_NUMERICAL_ERROR = 1.4e-3
#: Run length, s.
DURATION = 20.0
#: Method names as the paper writes them.
METHODS = ("M1", "M2", "M3")
#: Torque limit of the tested joints, N m (section IV.A).
TAU_LIMIT = 85.0
JOINTS = ("joint 1", "joint 2", "joint 3", "joint 4")


@dataclass(frozen=True)
class Tracking:
    """The three runs of one setting, and the bounds each was held to."""

    results: dict[str, ArmResult]
    #: (n, 4) lower and upper error bounds: M3's eq. (18) (used for M1 too: "the specific
    #: performance range" the paper draws), and M2's shifted band.
    bounds: dict[str, tuple[np.ndarray, np.ndarray]]
    nominal_scale: float
    nodes: int

    def rmse(self, t_from: float = STEADY_FROM) -> pd.DataFrame:
        """Steady-state RMSE per method (rows) and joint (columns), rad."""
        return pd.DataFrame(
            {m: r.rmse(t_from) for m, r in self.results.items()}, index=list(JOINTS)
        ).T.rename_axis("method")

    def outside(self, method: str, bound_of: str | None = None) -> np.ndarray:
        """(n, 4) True where ``method``'s error is at or outside the bounds of ``bound_of``
        (default: its own; M1 is measured against M3's)."""
        key = bound_of or ("M3" if method == "M1" else method)
        lo, hi = self.bounds[key]
        e = self.results[method].error
        return np.asarray((e <= lo) | (e >= hi))


def bounds_of(controller: Any, result: ArmResult) -> tuple[np.ndarray, np.ndarray]:
    """(n, 4) lower and upper bounds of a prescribed-performance controller along a run."""
    lo = np.empty_like(result.q)
    hi = np.empty_like(result.q)
    for i in range(4):
        lo[:, i], hi[:, i] = controller.error_bounds(result.t, float(result.initial_error[i]))
    return lo, hi


def run_tracking(
    *,
    nominal_scale: float = NOMINAL_SCALE,
    nodes: int = 7,
    use_network: bool = True,
    m2_options: dict[str, Any] | None = None,
    duration: float = DURATION,
    q0: Any = Q0_PAPER,
    dt: float = 1e-3,
) -> Tracking:
    """M1, M2 and M3 from ``q0`` on eq. (44)'s trajectory, 85 N m limit."""
    nominal = SerialArm(mass_scale=nominal_scale)
    c2 = m2(nominal, nodes=nodes, use_network=use_network, **(m2_options or {}))
    c3 = m3(nominal, nodes=nodes, use_network=use_network)
    results = {
        "M1": simulate_arm(m1(nominal), duration=duration, q0=q0, dt=dt, u_limit=TAU_LIMIT),
        "M2": simulate_arm(c2, duration=duration, q0=q0, dt=dt, u_limit=TAU_LIMIT),
        "M3": simulate_arm(c3, duration=duration, q0=q0, dt=dt, u_limit=TAU_LIMIT),
    }
    bounds = {"M2": bounds_of(c2, results["M2"]), "M3": bounds_of(c3, results["M3"])}
    return Tracking(results=results, bounds=bounds, nominal_scale=nominal_scale, nodes=nodes)


#: M2 variants of the sensitivity study: the shift time and the initial width of (11).
M2_FORMS: dict[str, dict[str, float]] = {
    "shift T_s=3, rho0=1": {"t_shift": 3.0, "rho0": 1.0},
    "shift T_s=1, rho0=1": {"t_shift": 1.0, "rho0": 1.0},
    "shift T_s=3, rho0=0.5": {"t_shift": 3.0, "rho0": 0.5},
}


def sensitivity(
    *,
    scales: tuple[float, ...] = (1.0, 0.9, 0.8, 0.6, 1.2),
    node_counts: tuple[int | None, ...] = (None, 3, 7, 15),
    duration: float = DURATION,
    progress: bool = False,
) -> pd.DataFrame:
    """M2 vs M3 steady-state RMSE over model error, network size (None: no network) and the
    M2 form. One row per setting and joint."""
    rows = []
    settings = [
        (s, n, f)
        for s in scales
        for n in node_counts
        for f in M2_FORMS
        if (n == 7 or s == NOMINAL_SCALE) and (f == next(iter(M2_FORMS)) or n == 7)
    ]
    for scale, nodes, form in tqdm(settings, disable=not progress, desc="sensitivity"):
        tr = run_tracking(
            nominal_scale=scale,
            nodes=nodes or 7,
            use_network=nodes is not None,
            m2_options=M2_FORMS[form],
            duration=duration,
        )
        rmse = tr.rmse()
        for j, joint in enumerate(JOINTS):
            r1, r2, r3 = (rmse.loc[m, joint] for m in METHODS)
            rows.append(
                {
                    "nominal_scale": scale,
                    "nodes": nodes if nodes is not None else 0,
                    "m2_form": form,
                    "joint": j + 1,
                    "rmse_m1": r1,
                    "rmse_m2": r2,
                    "rmse_m3": r3,
                    "m3_over_m2": r3 / r2,
                    "m3_lt_m2_lt_m1": bool(r3 < r2 < r1),
                }
            )
    return pd.DataFrame(rows)


def initial_error_sweep(
    *,
    sizes: tuple[float, ...] = tuple(np.round(np.arange(0.1, 1.61, 0.1), 2)),
    seeds: int = 10,
    duration: float = 6.0,
    nominal_scale: float = NOMINAL_SCALE,
    progress: bool = False,
) -> pd.DataFrame:
    """M3 from ``q_c(0) + size * d`` with seeded random directions ``d`` (uniform in
    ``[-1, 1]^4``, scaled to max-norm 1: ``size`` is the largest joint error, rad). One row
    per run: whether the error stayed inside the bound (from the log), whether the
    controller reported a bound event, and the peak torque; ``final_abs_error_fallback`` is
    the same run with ``on_bound="fallback"`` (PD + G0 takes over at the event)."""
    rng = np.random.default_rng(2026)
    dirs = rng.uniform(-1.0, 1.0, size=(seeds, 4))
    dirs /= np.abs(dirs).max(axis=1, keepdims=True)
    q_c0 = np.array([0.3, 0.3, -0.3, 1.87])  # eq. (44) at t = 0
    nominal = SerialArm(mass_scale=nominal_scale)
    rows = []
    for size in tqdm(sizes, disable=not progress, desc="initial errors"):
        for k, d in enumerate(dirs):
            c = m3(nominal)
            res = simulate_arm(c, q0=q_c0 + size * d, duration=duration, u_limit=TAU_LIMIT)
            lo, hi = bounds_of(c, res)
            outside = (res.error <= lo) | (res.error >= hi)
            st = res.ppc_status
            first_outside = float(res.t[np.argmax(outside.any(axis=1))]) if outside.any() else None
            safe = simulate_arm(
                m3(nominal, on_bound="fallback"),
                q0=q_c0 + size * d,
                duration=duration,
                u_limit=TAU_LIMIT,
            )
            rows.append(
                {
                    "size": float(size),
                    "seed": k,
                    "completed": res.status == "completed",
                    "inside": not bool(outside.any()),
                    "first_outside_t": first_outside,
                    "reported": st is not None and st.bound_samples > 0,
                    "first_bound_t": None if st is None else st.first_bound_time,
                    "first_bound_joint": None if st is None else st.first_bound_joint,
                    "peak_torque": float(res.peak_torque().max()),
                    "final_abs_error": float(np.abs(res.error[-1]).max()),
                    "final_abs_error_fallback": float(np.abs(safe.error[-1]).max()),
                }
            )
    return pd.DataFrame(rows)


def largest_safe_size(sweep: pd.DataFrame) -> float:
    """The largest size at which every seeded run stayed inside with no bound event (and
    every smaller size too)."""
    ok = sweep.groupby("size").apply(lambda g: bool((g["inside"] & ~g["reported"]).all()))
    safe = 0.0
    for size, good in ok.sort_index().items():
        if not good:
            break
        safe = float(size)
    return safe


def step_size_check(dts: tuple[float, ...] = (1e-3, 5e-4, 2.5e-4)) -> pd.DataFrame:
    """Steady-state RMSE per method and joint at each step ``dt`` (controller sampled every
    step), relative to the finest step, and whether RMSE(M3) < RMSE(M2) on every joint."""
    runs = {dt: run_tracking(dt=dt).rmse() for dt in dts}
    finest = runs[min(dts)]
    rows = []
    for dt, rmse in runs.items():
        rel = (rmse / finest - 1.0).abs()
        rows.append(
            {
                "dt_ms": dt * 1e3,
                "max_rel_change_m1": float(rel.loc["M1"].max()),
                "max_rel_change_m2": float(rel.loc["M2"].max()),
                "max_rel_change_m3": float(rel.loc["M3"].max()),
                "m3_lt_m2_all_joints": bool((rmse.loc["M3"] < rmse.loc["M2"]).all()),
            }
        )
    return pd.DataFrame(rows)


#: Line style of each method in the figures: colour, dash pattern and marker (every
#: ``markevery`` samples), so that curves that overlap can still be told apart.
_STYLE = {
    "M1": {"color": "tab:blue", "ls": "-", "marker": "o"},
    "M2": {"color": "tab:orange", "ls": "--", "marker": "s"},
    "M3": {"color": "tab:green", "ls": "-.", "marker": "^"},
}
_SETTING = (
    f"nominal model {NOMINAL_SCALE} x masses, RK4 and control at 1 ms, {TAU_LIMIT:g} N m limit"
)


def _figure_joint(tr: Tracking, j: int, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.5))
    ax_q, ax_e, ax_d = fig.subplots(3, 1, sharex=True, height_ratios=[2, 2, 1])
    r3 = tr.results["M3"]
    every = max(1, len(r3.t) // 25)
    ax_q.plot(r3.t, r3.q_ref[:, j], color="k", ls=":", lw=2.0, label="desired, eq. (44)")
    for k, (m, res) in enumerate(tr.results.items()):
        st = _STYLE[m]
        kw = {"color": st["color"], "ls": st["ls"], "lw": 1.2, "marker": st["marker"], "ms": 4}
        # Markers staggered between the methods, so that overlapping curves show all three.
        ax_q.plot(res.t, res.q[:, j], markevery=(k * every // 3, every), label=m, **kw)
        ax_e.plot(res.t, res.error[:, j], markevery=(k * every // 3, every), label=m, **kw)
    lo3, hi3 = tr.bounds["M3"]
    lo2, hi2 = tr.bounds["M2"]
    ax_e.plot(r3.t, hi3[:, j], color="k", ls="-", lw=0.9, label="M3 bound -+I(rho), eq. (18)")
    ax_e.plot(r3.t, lo3[:, j], color="k", ls="-", lw=0.9)
    ax_e.plot(
        r3.t,
        hi2[:, j],
        color="0.45",
        ls=(0, (1, 1.5)),
        lw=1.2,
        label="M2 bound: shifted band of ref. [48]",
    )
    ax_e.plot(r3.t, lo2[:, j], color="0.45", ls=(0, (1, 1.5)), lw=1.2)
    e0 = abs(float(r3.initial_error[j]))
    lim = max(0.05, 1.3 * e0)
    ax_e.set_ylim(-lim, lim)
    diff = tr.results["M2"].error[:, j] - r3.error[:, j]
    ax_d.plot(r3.t, diff, color="tab:purple", lw=1.0, label="e(M2) - e(M3)")
    ax_d.axhline(0.0, color="k", lw=0.5)
    # Symmetric log scale: the transient (0.1 rad) and the steady state (1e-5 rad) both show.
    ax_d.set_yscale("symlog", linthresh=1e-5)
    ax_q.set_ylabel("q [rad]")
    ax_e.set_ylabel("e = q - q_c [rad]")
    ax_d.set_ylabel("difference [rad]")
    ax_d.set_xlabel("t [s]")
    for ax in (ax_q, ax_e, ax_d):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.suptitle(
        f"Paper 002, Fig. {5 + j}: joint {j + 1} tracking and error of M1, M2, M3 ({_SETTING})",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _figure_torque(tr: Tracking, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4))
    ax = fig.subplots()
    r3 = tr.results["M3"]
    every = max(1, len(r3.t) // 25)
    for j, (ls, marker) in enumerate((("-", "o"), ("--", "s"), ("-.", "^"), (":", "D"))):
        ax.plot(
            r3.t,
            r3.u[:, j],
            ls=ls,
            marker=marker,
            ms=4,
            markevery=(j * every // 4, every),
            lw=1.1,
            label=f"joint {j + 1}",
        )
    ax.axhline(TAU_LIMIT, color="k", ls=(0, (5, 3)), lw=1.0, label=f"+-{TAU_LIMIT:g} N m limit")
    ax.axhline(-TAU_LIMIT, color="k", ls=(0, (5, 3)), lw=1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau [N m]")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"Paper 002, Fig. 9: M3 control torque ({_SETTING})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _figure_rmse(rmse: pd.DataFrame, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    x = np.arange(4)
    for k, m in enumerate(rmse.index):
        ax.bar(
            x + (k - 1) * 0.27,
            rmse.loc[m].to_numpy(),
            width=0.27,
            label=m,
            color=_STYLE[m]["color"],
            hatch=("", "//", "..")[k % 3],
            edgecolor="k",
        )
    ax.set_xticks(x, list(rmse.columns))
    ax.set_yscale("log")
    ax.set_ylabel(f"RMSE, t >= {STEADY_FROM:g} s [rad]")
    ax.legend()
    ax.grid(True, axis="y", which="both", alpha=0.3)
    fig.suptitle(f"Paper 002, Fig. 10: steady-state RMSE ({_SETTING})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def claims(tr: Tracking, sweep: pd.DataFrame) -> pd.DataFrame:
    """Section IV.A's claims, each with our evidence."""
    rmse = tr.rmse()
    rows: list[dict[str, Any]] = []
    for joint in JOINTS:
        r1, r2, r3 = (rmse.loc[m, joint] for m in METHODS)
        rows.append(
            {
                "claim": f"RMSE(M2) < RMSE(M1), {joint}",
                "holds": verdict(
                    None if abs(r2 / r1 - 1.0) <= RMSE_NUMERICAL_ERROR else bool(r2 < r1),
                    "a tie within the step-size effect"
                    if abs(r2 / r1 - 1.0) <= RMSE_NUMERICAL_ERROR
                    else "",
                ),
                "evidence": f"M1 {r1:.3e}, M2 {r2:.3e} rad (M2/M1 = {r2 / r1:.3f})",
            }
        )
        margin = r3 / r2 - 1.0
        tie = abs(margin) <= RMSE_NUMERICAL_ERROR
        rows.append(
            {
                "claim": f"RMSE(M3) < RMSE(M2), {joint}",
                "holds": verdict(
                    None if tie else bool(r3 < r2),
                    f"a tie: M3/M2 - 1 = {margin:+.1e}, within the {RMSE_NUMERICAL_ERROR:.1e} "
                    "step-size effect on the RMSE"
                    if tie
                    else "",
                ),
                "evidence": f"M2 {r2:.4e}, M3 {r3:.4e} rad (M3/M2 = {r3 / r2:.5f})",
            }
        )
    r2t, r3t = (tr.results[m].rmse(0.0) for m in ("M2", "M3"))
    early = {m: tr.results[m].t < 3.0 for m in ("M2", "M3")}
    tr2 = np.sqrt(np.mean(tr.results["M2"].error[early["M2"]] ** 2, axis=0))
    tr3 = np.sqrt(np.mean(tr.results["M3"].error[early["M3"]] ** 2, axis=0))
    rows.append(
        {
            "claim": "M3 outperforms M2 in the transient (RMSE over 0 <= t < T = 3 s), every joint",
            "holds": verdict(bool(np.all(tr3 < tr2))),
            "evidence": "M3/M2 per joint: "
            + ", ".join(f"{a / b:.3f}" for a, b in zip(tr3, tr2, strict=True))
            + "; whole run M3/M2: "
            + ", ".join(f"{a / b:.3f}" for a, b in zip(r3t, r2t, strict=True)),
        }
    )
    out1 = tr.outside("M1")
    rows.append(
        {
            "claim": "M1's maximum error is beyond the performance range",
            "holds": verdict(bool(out1.any())),
            "evidence": f"M1 outside M3's bound at {int(out1.any(axis=1).sum())} samples",
        }
    )
    for m in ("M2", "M3"):
        out = tr.outside(m)
        st = tr.results[m].ppc_status
        events = 0 if st is None else st.bound_samples
        rows.append(
            {
                "claim": f"{m}'s errors stay inside its performance bound",
                "holds": verdict(bool(not out.any() and events == 0)),
                "evidence": f"{int(out.any(axis=1).sum())} samples outside; "
                f"{events} bound events reported",
            }
        )
    r3 = tr.results["M3"]
    late = r3.t >= 3.0
    worst_late = float(np.abs(r3.error[late]).max())
    rows.append(
        {
            "claim": "M3's error is within rho_inf = 0.02 after the predefined time T = 3 s",
            "holds": verdict(worst_late < 0.02),
            "evidence": f"max |e| for t >= 3 s: {worst_late:.3e} rad",
        }
    )
    peaks = {m: float(r.peak_torque().max()) for m, r in tr.results.items()}
    rows.append(
        {
            "claim": "M3's torques stay within 85 N m (unsaturated)",
            "holds": verdict(peaks["M3"] < TAU_LIMIT),
            "evidence": ", ".join(f"peak |tau| {m} {p:.1f} N m" for m, p in peaks.items())
            + f"; M3 saturated samples {tr.results['M3'].saturated_samples}",
        }
    )
    safe = largest_safe_size(sweep)
    silent = int(((~sweep["inside"]) & (~sweep["reported"])).sum())
    beyond = sweep[sweep["size"] > safe]
    rows.append(
        {
            "claim": "M3 handles any (bounded) initial error (global result, Remark 2)",
            "holds": verdict(False),
            "evidence": f"with 85 N m, every seeded initial error up to {safe:.1f} rad "
            f"(max-norm; {safe / 0.02:.0f} x rho_inf) stays inside; beyond it "
            f"{int(beyond['reported'].sum())}/{len(beyond)} runs reach the bound, all reported "
            f"({silent} silent violations)",
        }
    )
    return pd.DataFrame(rows)


def _markdown(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A Markdown table (the index becomes the first column unless it is a plain range)."""
    return markdown_table(df, floatfmt, index=not isinstance(df.index, pd.RangeIndex))


def _rmse_table(rmse: pd.DataFrame) -> pd.DataFrame:
    """The RMSE table with the unit in each joint's header."""
    return rmse.rename(columns=lambda c: f"RMSE {c} [rad]")


def _claims_table(cl: pd.DataFrame) -> pd.DataFrame:
    """The claims with the report's verdict words instead of booleans."""
    return pd.DataFrame(
        {
            "claim": cl["claim"],
            "verdict": [as_verdict(h) for h in cl["holds"]],
            "evidence": cl["evidence"],
        }
    )


def run_study(out_dir: Path, quick: bool, progress: bool = True) -> None:
    """Run the paper-002 tracking study and write its figures and tables (see the module
    docstring). ``quick`` shortens the sweeps (not the 20 s tracking runs, which take about
    0.1 s each)."""
    out = Path(out_dir) / "paper002"
    out.mkdir(parents=True, exist_ok=True)
    tr = run_tracking()
    for j in range(4):
        _figure_joint(tr, j, out / f"fig{5 + j}_joint{j + 1}.png")
    _figure_torque(tr, out / "fig9_torque_m3.png")
    rmse = tr.rmse()
    rmse.to_csv(out / "rmse.csv")
    (out / "rmse.md").write_text(
        f"Steady-state RMSE (t >= {STEADY_FROM:g} s) per joint, rad; nominal model "
        f"{NOMINAL_SCALE} x true masses and inertias. The paper gives Fig. 10 only as a bar "
        "chart (no numbers), so there is no ratio to report.\n\n"
        + _markdown(_rmse_table(rmse), ".4e")
        + "\n"
    )
    _figure_rmse(rmse, out / "fig10_rmse.png")

    if quick:
        sweep = initial_error_sweep(sizes=(0.3, 0.7, 1.5), seeds=3, progress=progress)
        sens = sensitivity(scales=(1.0, 0.8), node_counts=(None, 7), progress=progress)
    else:
        sweep = initial_error_sweep(progress=progress)
        sens = sensitivity(progress=progress)
    sweep.to_csv(out / "initial_errors.csv", index=False)
    summary = (
        sweep.groupby("size")
        .agg(
            runs=("seed", "count"),
            inside=("inside", "sum"),
            reported=("reported", "sum"),
            peak_torque=("peak_torque", "max"),
            worst_final_error=("final_abs_error", "max"),
            worst_final_error_fallback=("final_abs_error_fallback", "max"),
        )
        .reset_index()
    )
    safe = largest_safe_size(sweep)
    (out / "initial_errors.md").write_text(
        "M3 from seeded random initial errors (max-norm = size, rad), 85 N m limit, 6 s runs. "
        f"Largest size with every run inside and no bound event: **{safe:.1f} rad**. "
        "`worst_final_error`: the paper's law after a bound event (clamped, it runs away); "
        "`worst_final_error_fallback`: the same runs with `on_bound='fallback'` (PD + G0 "
        "from the event on).\n\n" + _markdown(summary, ".4g") + "\n"
    )
    sens.to_csv(out / "sensitivity.csv", index=False)
    sens_summary = (
        sens.groupby(["nominal_scale", "nodes", "m2_form"])
        .agg(
            m3_over_m2_min=("m3_over_m2", "min"),
            m3_over_m2_max=("m3_over_m2", "max"),
            joints_ordered=("m3_lt_m2_lt_m1", "sum"),
        )
        .reset_index()
    )
    (out / "sensitivity.md").write_text(
        "RMSE(M3)/RMSE(M2) over the four joints (min, max) and the number of joints for which "
        "RMSE(M3) < RMSE(M2) < RMSE(M1); nodes 0 = no network.\n\n"
        + _markdown(sens_summary, ".4f")
        + "\n"
    )
    steps = step_size_check((1e-3, 5e-4) if quick else (1e-3, 5e-4, 2.5e-4))
    (out / "step_size.md").write_text(
        "Steady-state RMSE relative to the finest RK4 step (controller sampled every step): "
        "largest change over the four joints.\n\n" + _markdown(steps, ".2e") + "\n"
    )
    cl = claims(tr, sweep)
    claims_md = _markdown(_claims_table(cl))
    (out / "claims.md").write_text(claims_md + "\n")
    held = count_verdicts(claims_md)["holds"]
    report = [
        "# Paper 002, section IV.A: trajectory tracking (M1, M2, M3)",
        "",
        f"Set-up: Panda joints 1-4 (Gaz et al. 2019) as the true arm; nominal model "
        f"{NOMINAL_SCALE} x masses and inertias; q0 = {list(Q0_PAPER)}; eq. (44); RK4 at 1 ms; "
        f"85 N m; steady state t >= {STEADY_FROM:g} s. See docs/assumptions.md, D.",
        "",
        f"## Claims ({held} of {len(cl)} hold)",
        "",
        claims_md,
        "",
        "## RMSE",
        "",
        _markdown(_rmse_table(rmse), ".4e"),
        "",
        "## Sensitivity of M3 vs M2",
        "",
        _markdown(sens_summary, ".4f"),
        "",
        "## Step size",
        "",
        _markdown(steps, ".2e"),
        "",
        "## Initial errors",
        "",
        f"Largest seeded initial error M3 keeps inside its bound: {safe:.1f} rad.",
        "",
        _markdown(summary, ".4g"),
        "",
    ]
    (out / "REPORT.md").write_text("\n".join(report))
