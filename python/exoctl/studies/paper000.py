"""Paper 000, part 1: the hybrid FES + motor exoskeleton in sit-to-stand with the MPC
allocation (sections 2, 3.1, 3.4 and 4; Figs. 1-3).

Run ``python -m exoctl paper000 --out out`` (or the README's main command). Writes, in
``<out>/paper000/``:

- ``hip_optimisation.md``: the hip's Bezier coefficients chosen for minimum control effort
  (scipy's Nelder-Mead driving the Rust simulation), effort before and after;
- ``fig1_knee_torques.png``, ``fig2_fatigue.png``, ``fig3_angles.png``: the paper's Figs. 1-3
  over repeated trials with fatigue carried across them;
- ``trials.csv`` / ``.md``: per trial, the fatigue, the FES share, torques, tracking error;
- ``weight_sweep.csv`` / ``.md`` / ``.png``: the FES share against ``w`` and ``U`` of eq. (49);
- ``regularisation.md``: what the stimulation penalties change;
- ``solvers.md``: SQP, frozen-fatigue QP and the Table 1 gradient method on the same trial;
- ``REPORT.md``: the claims, what holds and what does not.

The paper's figures are pictures without data, so the comparison is qualitative: Fig. 1 shows
the knee FES torque allocated by the MPC over time, Fig. 2 a falling normalised fatigue, Fig.
3 desired and actual knee and hip angles that coincide. Every choice is in
``docs/assumptions.md`` (section E).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from numpy.typing import NDArray

from exoctl.allocation import AllocationSettings
from exoctl.hybrid import (
    HybridSitToStand,
    TrialResult,
    TrialTiming,
    run_trials,
    simulate_sit_to_stand,
)
from exoctl.studies._report import markdown_table, verdict, write_table

__all__ = [
    "DEFAULT_HIP",
    "HipOptimisation",
    "Paper000Study",
    "control_effort",
    "optimise_hip",
    "rise_share",
    "run_study",
]

#: The default hip profile before optimisation (the Rust core's ``DEFAULT_HIP``).
DEFAULT_HIP = np.array([np.pi / 2 + np.deg2rad(40), np.pi / 2 + np.deg2rad(40), 1.8, 1.0, 0.2, 0])


def control_effort(res: TrialResult) -> float:
    """``integral of (tau_knee^2 + tau_hip^2) dt`` of the total actuation (FES + motor)."""
    total = res.fes_torque + res.motor_torque
    return float(np.trapezoid(np.sum(total**2, axis=1), res.t))


@dataclass(frozen=True)
class HipOptimisation:
    """Hip coefficients before and after the effort optimisation."""

    initial: NDArray[np.float64]
    optimised: NDArray[np.float64]
    effort_before: float
    effort_after: float
    evaluations: int
    message: str


def optimise_hip(
    plant: HybridSitToStand | None = None,
    *,
    initial: NDArray[np.float64] | None = None,
    max_evaluations: int = 300,
    timing: TrialTiming | None = None,
) -> HipOptimisation:
    """Choose the hip's interior Bezier coefficients (eq. (7)) for minimum control effort.

    The end coefficients stay fixed (seat-off hip angle, standing); the four interior ones are
    searched by Nelder-Mead within the hip's passive range, each evaluation a full closed-loop
    trial in the Rust core with the motor alone (the effort of the total actuation does not
    depend on how it is split between FES and motor).
    """
    from scipy.optimize import minimize

    plant = plant if plant is not None else HybridSitToStand()
    x0 = np.array(DEFAULT_HIP if initial is None else initial, dtype=np.float64)
    timing = timing or TrialTiming()

    def effort(interior: NDArray[np.float64]) -> float:
        hip = np.concatenate([[x0[0]], interior, [x0[-1]]])
        res = simulate_sit_to_stand(plant, hip=hip, motor_only=True, timing=timing, log_every=5)
        if res.status != "completed":
            return 1e12
        return control_effort(res)

    before = effort(x0[1:-1])
    out = minimize(
        effort,
        x0[1:-1],
        method="Nelder-Mead",
        bounds=[(-0.2, 2.4)] * 4,
        options={"maxfev": max_evaluations, "xatol": 1e-3, "fatol": 1e-3 * before},
    )
    best = np.concatenate([[x0[0]], out.x, [x0[-1]]])
    return HipOptimisation(
        initial=x0,
        optimised=best,
        effort_before=before,
        effort_after=float(out.fun),
        evaluations=int(out.nfev),
        message=str(out.message),
    )


def rise_share(res: TrialResult, joint: int = 0) -> float:
    """Mean FES share of the actuation at ``joint`` during the rise (NaN samples ignored)."""
    tm = res.timing
    mask = (res.t >= tm.start) & (res.t <= tm.start + tm.rise)
    return float(np.nanmean(res.fes_share[mask, joint]))


def _concatenated(results: list[TrialResult], rest: float) -> list[tuple[float, TrialResult]]:
    offset, out = 0.0, []
    for r in results:
        out.append((offset, r))
        offset += r.t[-1] + rest
    return out


#: The FES share is drawn only where the knee's total actuation exceeds this fraction of its
#: peak: near zero demand the ratio ``tau_F / (tau_F + tau_M)`` jumps between 0 and 1 on
#: fractions of a N m and says nothing.
SHARE_MIN_FRACTION = 0.1


def _legend_outside(ax: Any, **kw: Any) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _fig1(results: list[TrialResult], rest: float, path: Path) -> Path:
    fig = Figure(figsize=(12, 6))
    ax, ax2 = fig.subplots(2, 1, sharex=True)
    peak = max(float(np.max(np.abs(r.fes_torque[:, 0] + r.motor_torque[:, 0]))) for r in results)
    for i, (offset, r) in enumerate(_concatenated(results, rest)):
        label = i == 0
        for torque, color, ls, lw, name in (
            (r.fes_torque, "tab:orange", "-", 1.4, "knee FES torque"),
            (r.motor_torque, "tab:blue", "--", 1.2, "knee motor torque"),
        ):
            ax.plot(
                r.t + offset, torque[:, 0], color=color, ls=ls, lw=lw, label=name if label else None
            )
        share = r.fes_share[:, 0].copy()
        total = np.abs(r.fes_torque[:, 0] + r.motor_torque[:, 0])
        share[total < SHARE_MIN_FRACTION * peak] = np.nan
        ax2.plot(
            r.t + offset,
            share,
            color="tab:green",
            lw=1.0,
            label=f"FES share where |demand| > {SHARE_MIN_FRACTION:.0%} of its peak"
            if label
            else None,
        )
        ax2.plot(
            r.t[r.t <= r.timing.start + r.timing.rise][-1:] + offset,
            [rise_share(r, 0)],
            "kD",
            ms=5,
            label="mean share during the rise (trials.md)" if label else None,
        )
    ax.set_ylabel("torque [N m]")
    ax.grid(True, alpha=0.3)
    _legend_outside(ax)
    ax.set_title(
        f"Paper 000, Fig. 1: knee FES and motor torque allocated by the MPC ({len(results)} "
        f"trials, {rest:g} s seated rest between them, fatigue carried over)",
        fontsize=10,
    )
    ax2.set_ylabel("FES share of knee torque [-]")
    ax2.set_xlabel("time [s] (trials concatenated; the gaps are the seated rests)")
    ax2.set_ylim(0, 1)
    ax2.grid(True, alpha=0.3)
    _legend_outside(ax2, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _fig2(results: list[TrialResult], rest: float, path: Path) -> Path:
    from exoctl.hybrid import MUSCLES

    fig = Figure(figsize=(12, 5.5))
    axes = fig.subplots(2, 1, sharex=True)
    styles = (("tab:blue", "-"), ("tab:orange", "--"), ("tab:red", "-"), ("tab:purple", "--"))
    mu_min = min(results[0].plant.params()["mu_min"])
    for i, (offset, r) in enumerate(_concatenated(results, rest)):
        for m in range(4):
            color, ls = styles[m]
            axes[m // 2].plot(
                r.t + offset,
                r.fatigue[:, m],
                color=color,
                ls=ls,
                lw=1.3,
                label=MUSCLES[m] if i == 0 else None,
            )
    for ax, joint in zip(axes, ("knee", "hip"), strict=True):
        ax.axhline(mu_min, color="k", ls=":", lw=0.8, label="mu_min")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel(f"{joint}: fatigue mu [-]")
        ax.grid(True, alpha=0.3)
        _legend_outside(ax)
    axes[1].set_xlabel("time [s] (trials concatenated; the gaps are the seated rests)")
    axes[0].set_title(
        f"Paper 000, Fig. 2: normalised muscle fatigue over {len(results)} sit-to-stand / "
        f"stand-to-sit trials ({rest:g} s seated rest between them)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _fig3(res: TrialResult, path: Path) -> Path:
    fig = Figure(figsize=(11, 5))
    ax, ax2 = fig.subplots(2, 1, sharex=True)
    for j, (name, color) in enumerate((("knee theta_1", "tab:blue"), ("hip theta_2", "tab:red"))):
        ax.plot(res.t, np.rad2deg(res.desired[:, j]), color=color, ls="--", label=f"{name} desired")
        ax.plot(
            res.t, np.rad2deg(res.theta[:, j]), color=color, alpha=0.6, lw=3, label=f"{name} actual"
        )
        ax2.plot(res.t, np.rad2deg(res.tracking_error[:, j]), color=color, label=name)
    ax.set_ylabel("angle (deg)")
    ax.legend(ncol=2)
    ax.set_title("Fig. 3: joint angles, sit-to-stand then stand-to-sit (first trial)")
    ax2.set_ylabel("error (deg)")
    ax2.set_xlabel("time (s)")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


@dataclass
class Paper000Study:
    """What the study produced."""

    hip: HipOptimisation
    trials: pd.DataFrame
    sweep: pd.DataFrame
    regularisation: pd.DataFrame
    solvers: pd.DataFrame
    claims: dict[str, bool]
    files: list[Path] = field(default_factory=list)


def _trial_rows(results: list[TrialResult]) -> pd.DataFrame:
    rows = []
    for i, r in enumerate(results):
        a = r.allocations
        rms = r.rms_error()
        rows.append(
            {
                "trial": i + 1,
                "knee_extensor_mu_start": r.fatigue[0, 0],
                "knee_extensor_mu_end": r.fatigue[-1, 0],
                "knee_fes_share_rise": rise_share(r, 0),
                "hip_fes_share_rise": rise_share(r, 1),
                "peak_knee_fes_nm": float(np.max(r.fes_torque[:, 0])),
                "peak_knee_motor_nm": float(np.max(np.abs(r.motor_torque[:, 0]))),
                "knee_motor_effort": float(np.trapezoid(r.motor_torque[:, 0] ** 2, r.t)),
                "rms_knee_deg": float(np.rad2deg(rms[0])),
                "rms_hip_deg": float(np.rad2deg(rms[1])),
                "allocations": int(len(a.t)),
                "fallbacks": int(sum(f for _, f in r.counters)),
            }
        )
    return pd.DataFrame(rows)


def _check_claims(results: list[TrialResult], table: pd.DataFrame) -> dict[str, bool]:
    plant = results[0].plant.params()
    mu_min = min(plant["mu_min"])
    limit = np.array(plant["motor_limit"])
    stand_ok = True
    for r in results:
        tm = r.timing
        standing = (r.t > tm.start + tm.rise + 0.3) & (r.t < tm.start + tm.rise + tm.stand)
        stand_ok &= bool(np.all(np.abs(r.theta[standing]) < np.deg2rad(1.0)))
    share = table["knee_fes_share_rise"].to_numpy()
    effort = table["knee_motor_effort"].to_numpy()
    return {
        "fes share falls trial to trial as fatigue grows": bool(np.all(np.diff(share) < 0)),
        "motor takes over (knee motor effort rises trial to trial)": bool(
            np.all(np.diff(effort) > 0)
        ),
        "fatigue stays within [mu_min, 1]": all(
            bool(np.all((r.fatigue >= mu_min - 1e-12) & (r.fatigue <= 1 + 1e-12))) for r in results
        ),
        "stimulation within [0, 1]": all(
            bool(np.all((r.stimulation >= 0) & (r.stimulation <= 1))) for r in results
        ),
        "motor torque within its limit": all(
            bool(np.all(np.abs(r.motor_torque) <= limit + 1e-9)) for r in results
        ),
        "sit-to-stand reaches standing (within 1 deg)": stand_ok,
        "no allocation fell back": int(table["fallbacks"].sum()) == 0,
    }


def _sweep(plant: HybridSitToStand, hip: NDArray[np.float64], quick: bool) -> pd.DataFrame:
    rows = []
    ws = [0.25, 1.0, 4.0] if quick else [0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0]
    us = [0.1] if quick else [0.01, 0.1, 0.5]
    for u_offset in us:
        for w in ws:
            res = simulate_sit_to_stand(
                plant,
                hip=hip,
                allocation=AllocationSettings(w=w, u_offset=u_offset),
                log_every=5,
            )
            rows.append(
                {
                    "w": w,
                    "U": u_offset,
                    "predicted_share_fresh": (1 + u_offset) / (1 + u_offset + w),
                    "knee_fes_share_rise": rise_share(res, 0),
                    "hip_fes_share_rise": rise_share(res, 1),
                    "knee_extensor_mu_end": float(res.fatigue[-1, 0]),
                }
            )
    return pd.DataFrame(rows)


def _sweep_figure(sweep: pd.DataFrame, path: Path) -> Path:
    fig = Figure(figsize=(9, 4.5))
    ax = fig.subplots()
    markers = ("o", "s", "^", "D")
    for i, (u_offset, g) in enumerate(sweep.groupby("U")):
        ax.semilogx(
            g["w"],
            g["knee_fes_share_rise"],
            marker=markers[i % 4],
            ls="-",
            color=f"C{i}",
            label=f"U = {u_offset:g}: simulated (knee, rise)",
        )
        ax.semilogx(
            g["w"],
            g["predicted_share_fresh"],
            marker=markers[i % 4],
            mfc="none",
            ls=":",
            color=f"C{i}",
            label=f"U = {u_offset:g}: fresh-muscle prediction (1 + U) / (1 + U + w)",
        )
    from matplotlib.ticker import NullFormatter

    # Ticks at the swept values, labelled plainly (log-axis minor labels overlap).
    ws = sorted(float(v) for v in sweep["w"].unique())
    ax.set_xticks(ws, [f"{v:g}" for v in ws])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("w of eq. (49) [-]")
    ax.set_ylabel("FES share of knee actuation, rise [-]")
    ax.set_ylim(0, 1)
    ax.grid(True, which="both", alpha=0.3)
    _legend_outside(ax, fontsize=8)
    ax.set_title(
        "Paper 000: FES share against the weight w / (mu + U) of eq. (49) (one trial each)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _total_variation(res: TrialResult) -> float:
    a = res.allocations
    knee = np.asarray(a.joint) == 0
    return float(np.sum(np.abs(np.diff(np.asarray(a.extensor)[knee]))))


def _regularisation(plant: HybridSitToStand, hip: NDArray[np.float64]) -> pd.DataFrame:
    rows = []
    for label, eps_u, eps_du in (
        ("none", 0.0, 0.0),
        ("default", 1e-3, 1e-3),
        ("10x", 1e-2, 1e-2),
    ):
        res = simulate_sit_to_stand(
            plant,
            hip=hip,
            allocation=AllocationSettings(stimulation_penalty=eps_u, rate_penalty=eps_du),
            log_every=5,
        )
        a = res.allocations
        rows.append(
            {
                "penalties": label,
                "stimulation_penalty": eps_u,
                "rate_penalty": eps_du,
                "knee_stimulation_total_variation": _total_variation(res),
                "knee_fes_share_rise": rise_share(res, 0),
                "sum_of_costs": float(np.sum(a.cost)),
                "median_qps": float(np.median(a.iterations)),
                "fallbacks": int(sum(f for _, f in res.counters)),
            }
        )
    return pd.DataFrame(rows)


def _solvers(plant: HybridSitToStand, hip: NDArray[np.float64]) -> pd.DataFrame:
    runs = {}
    for label, settings in (
        ("Clarabel SQP", AllocationSettings()),
        ("Clarabel frozen-fatigue QP", AllocationSettings(formulation="frozen")),
        ("Table 1 gradient", AllocationSettings(solver="gradient")),
    ):
        runs[label] = simulate_sit_to_stand(plant, hip=hip, allocation=settings, log_every=5)
    ref = runs["Clarabel SQP"].allocations
    rows = []
    for label, res in runs.items():
        a = res.allocations
        rows.append(
            {
                "solver": label,
                "sum_of_costs": float(np.sum(a.cost)),
                "max_stimulation_difference_vs_sqp": float(
                    np.max(np.abs(np.asarray(a.extensor) - np.asarray(ref.extensor)))
                ),
                "median_us_in_loop": float(np.median(a.micros)),
                "p99_us_in_loop": float(np.percentile(a.micros, 99)),
                "mean_iterations": float(np.mean(a.iterations)),
                "rms_knee_deg": float(np.rad2deg(res.rms_error()[0])),
                "fallbacks": int(sum(f for _, f in res.counters)),
            }
        )
    return pd.DataFrame(rows)


def run_study(
    out: Path,
    *,
    trials: int = 10,
    rest: float = 10.0,
    quick: bool = False,
    progress: bool = True,
    log: Callable[[str], Any] | None = None,
) -> Paper000Study:
    """Run the paper-000 study and write its files under ``out / "paper000"``."""
    folder = Path(out) / "paper000"
    folder.mkdir(parents=True, exist_ok=True)
    say = log or (lambda _msg: None)
    plant = HybridSitToStand()
    say("optimising the hip virtual constraint")
    hip = optimise_hip(plant, max_evaluations=40 if quick else 300)
    files: list[Path] = []
    hip_md = folder / "hip_optimisation.md"
    hip_md.write_text(
        "# Hip virtual constraint for minimum control effort\n\n"
        "Effort: integral of (tau_knee^2 + tau_hip^2) dt over one trial (motor only), "
        "Nelder-Mead over the 4 interior Bezier coefficients (rad), ends fixed.\n\n"
        f"| | coefficients | effort (N^2 m^2 s) |\n|---|---|---|\n"
        f"| before | {np.array2string(hip.initial, precision=3)} | {hip.effort_before:.5g} |\n"
        f"| after | {np.array2string(hip.optimised, precision=3)} | {hip.effort_after:.5g} |\n\n"
        f"{hip.evaluations} simulations; change "
        f"{100 * (hip.effort_after / hip.effort_before - 1):+.1f} %; scipy: {hip.message}\n"
    )
    files.append(hip_md)

    say(f"running {trials} trials with fatigue carried across them")
    results = run_trials(trials, plant=plant, rest=rest, hip=hip.optimised, progress=progress)
    table = _trial_rows(results)
    files += write_table(table, folder / "trials")
    files.append(_fig1(results, rest, folder / "fig1_knee_torques.png"))
    files.append(_fig2(results, rest, folder / "fig2_fatigue.png"))
    files.append(_fig3(results[0], folder / "fig3_angles.png"))
    claims = _check_claims(results, table)

    say("sweeping w and U")
    sweep = _sweep(plant, hip.optimised, quick)
    files += write_table(sweep, folder / "weight_sweep")
    files.append(_sweep_figure(sweep, folder / "weight_sweep.png"))
    say("stimulation penalties")
    reg = _regularisation(plant, hip.optimised)
    files += write_table(reg, folder / "regularisation")
    say("solvers on the same trial")
    solvers = _solvers(plant, hip.optimised)
    files += write_table(solvers, folder / "solvers")

    report = folder / "REPORT.md"
    lines = [
        "# Paper 000, part 1: hybrid FES + motor sit-to-stand with the MPC allocation",
        "",
        f"{trials} trials (rise 3 s, stand 2 s, sit 3 s) from seat-off, {rest:g} s seated rest "
        "between them (fatigue recovers, activation decays), the computed-torque baseline on "
        "the virtual-constraint outputs (natural frequency 10 rad/s), the Clarabel SQP "
        "allocation at both joints every 50 ms over a 1 s horizon, RK4 at 1 ms.",
        "",
        "## Claims",
        "",
        "| claim | verdict |",
        "|---|---|",
        *[f"| {k} | {verdict(v)} |" for k, v in claims.items()],
        "",
        "## Per trial",
        "",
        markdown_table(table, ".4g"),
        "",
        "## FES share against w and U (eq. (49))",
        "",
        markdown_table(sweep, ".3g"),
        "",
        "The simulated share sits below the fresh-muscle prediction (1 + U) / (1 + U + w): the "
        "activation lags the stimulation (the motor covers the transients), the torque-angle "
        "relationship lowers the FES leverage away from its optimum, and the muscle fatigues "
        "during the rise.",
        "",
        "## Stimulation penalties",
        "",
        markdown_table(reg, ".4g"),
        "",
        "## Solvers on the same trial",
        "",
        markdown_table(solvers, ".4g"),
        "",
        "In-loop times are wall times inside the simulation (noisy); `cargo bench -p exo-core "
        "--bench allocation` measures the allocation alone.",
        "",
        f"Hip optimisation: effort {hip.effort_before:.4g} -> {hip.effort_after:.4g} "
        f"({hip.evaluations} simulations); see hip_optimisation.md.",
        "",
        "The paper's Figs. 1-3 are pictures without data: compare fig1-fig3 here with them "
        "qualitatively (the knee FES torque falls and the motor takes over as fatigue grows).",
    ]
    report.write_text("\n".join(lines) + "\n")
    files.append(report)
    return Paper000Study(
        hip=hip,
        trials=table,
        sweep=sweep,
        regularisation=reg,
        solvers=solvers,
        claims=claims,
        files=files,
    )


def quick_study(out: Path) -> Paper000Study:
    """The study at a small size (tests, notebooks)."""
    return run_study(out, trials=3, rest=5.0, quick=True, progress=False)
