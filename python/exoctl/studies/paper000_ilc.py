"""Paper 000, part 2: the NN-based iterative learning controller over repeated sit-to-stand
trials (sections 3.2-3.3 and 4; Fig. 4: RMS error 86 % lower at the knee and 57 % at the hip
by iteration 10).

Writes, in ``<out>/paper000/``:

- ``fig4_rms_vs_iteration.png``, ``learning.csv`` / ``.md``: RMS tracking error per iteration,
  knee and hip, the NN-ILC next to the same controller without learning, both on a plant that
  differs from the controller's model (``MISMATCH``), fatigue carried across trials;
- ``learning_sensitivity.csv`` / ``.md`` / ``.png``: the learning curve against the main gains
  (``b_q``, the network rate ``kappa1``, the hidden size) and with the printed sign of eq. (19);
- ``robustness.csv`` / ``.md`` / ``.png``: day-to-day variation (the plant redrawn each
  simulated day, seeded) and a bounded disturbance ``v_d``;
- ``ILC_REPORT.md``: the claims, the paper's figures next to ours.

Every choice is in ``docs/assumptions.md``, section G.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from exoctl.hybrid import HybridSitToStand, NnIlc, rms_per_trial, run_learning
from exoctl.studies._report import markdown_table, verdict, write_table

__all__ = [
    "MISMATCH",
    "PAPER_REDUCTION",
    "IlcStudy",
    "day_plants",
    "learning_curves",
    "mismatched_plant",
    "run_study",
]

#: The paper's Fig. 4: RMS error reduction from iteration 1 to iteration 10.
PAPER_REDUCTION = {"knee": 0.86, "hip": 0.57}

MASS_SCALE = (1.10, 1.15)
PEAK_TORQUE_SCALE = 0.7
T_FATIGUE_SCALE = 0.8
#: How the simulated subject differs from the controller's nominal model: heavier segments
#: (thigh, trunk), weaker muscles that also fatigue faster (docs/assumptions.md, G3).
MISMATCH: dict[str, Any] = {
    "mass_scale": MASS_SCALE,
    "peak_torque_scale": PEAK_TORQUE_SCALE,
    "t_fatigue_scale": T_FATIGUE_SCALE,
}


def mismatched_plant(
    nominal: HybridSitToStand | None = None,
    mass_scale: tuple[float, float] = MASS_SCALE,
    peak_torque_scale: float = PEAK_TORQUE_SCALE,
    t_fatigue_scale: float = T_FATIGUE_SCALE,
    **overrides: Any,
) -> HybridSitToStand:
    """The simulated subject: ``nominal`` with thigh and trunk mass and inertia scaled by
    ``mass_scale``, muscle peak torques by ``peak_torque_scale``, ``T_fat`` by
    ``t_fatigue_scale``."""
    nominal = nominal if nominal is not None else HybridSitToStand()
    p = nominal.params()
    return nominal.replace(
        masses=np.multiply(p["masses"], mass_scale),
        inertias=np.multiply(p["inertias"], mass_scale),
        peak_torque=np.multiply(p["peak_torque"], peak_torque_scale),
        t_fatigue=np.multiply(p["t_fatigue"], t_fatigue_scale),
        **overrides,
    )


def learning_curves(
    plants: HybridSitToStand | list[HybridSitToStand],
    iterations: int,
    *,
    rest: float = 10.0,
    **params: Any,
) -> np.ndarray:
    """(iterations, 2) RMS error per iteration of a fresh NN-ILC with ``params``."""
    controller = NnIlc(**params)
    return rms_per_trial(run_learning(controller, iterations, plants=plants, rest=rest))


def day_plants(days: int, seed: int = 2026) -> list[HybridSitToStand]:
    """One plant per simulated day: the mismatched subject with segment masses redrawn by
    +-5 %, muscle peak torques by +-15 % and ``T_fat`` by +-20 % (uniform, seeded)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(days):
        out.append(
            mismatched_plant(
                mass_scale=(
                    MASS_SCALE[0] * float(rng.uniform(0.95, 1.05)),
                    MASS_SCALE[1] * float(rng.uniform(0.95, 1.05)),
                ),
                peak_torque_scale=PEAK_TORQUE_SCALE * float(rng.uniform(0.85, 1.15)),
                t_fatigue_scale=T_FATIGUE_SCALE * float(rng.uniform(0.8, 1.2)),
            )
        )
    return out


def _reduction(curve: np.ndarray, at: int = 10) -> np.ndarray:
    return 1.0 - curve[at - 1] / curve[0]


@dataclass
class IlcStudy:
    """What the learning study produced."""

    learning: pd.DataFrame
    sensitivity: pd.DataFrame
    robustness: pd.DataFrame
    reduction: dict[str, float]
    claims: dict[str, bool]
    files: list[Path] = field(default_factory=list)


#: (colour, dash pattern, marker) cycled over a figure's variants: no two curves alike.
_STYLES = [
    (c, ls, m)
    for ls, m in (("-", "o"), ("--", "s"), ("-.", "^"), (":", "D"), ("-", "v"))
    for c in ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
]


def _style(i: int, label: str) -> dict[str, Any]:
    """Line keywords of the ``i``-th variant. The default / NN-ILC curve is a broad grey band
    drawn first, so that a variant that coincides with it shows as a thin line on top."""
    if label in ("default", "NN-ILC"):
        return {
            "color": "0.35",
            "ls": "-",
            "marker": "o",
            "lw": 4.0,
            "ms": 8,
            "alpha": 0.5,
            "zorder": 1,
        }
    c, ls, m = _STYLES[(3 * i + i // 2) % len(_STYLES)]
    return {"color": c, "ls": ls, "marker": m, "lw": 1.2, "ms": 4, "mfc": "none"}


def _fig4(curves: dict[str, np.ndarray], path: Path) -> Path:
    fig = Figure(figsize=(11, 4))
    axes = fig.subplots(1, 2, sharey=False)
    for j, (ax, name) in enumerate(zip(axes, ("knee theta_1", "hip theta_2"), strict=True)):
        for i, (label, curve) in enumerate(curves.items()):
            k = np.arange(1, len(curve) + 1)
            ax.semilogy(k, np.rad2deg(curve[:, j]), label=label, **_style(i, label))
        ax.set_title(name)
        ax.set_xlabel("iteration")
        ax.set_ylabel("RMS error [deg]")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.suptitle(
        "Paper 000, Fig. 4: RMS joint-angle error against iterations (subject unlike the "
        "model, fatigue carried over, 10 s rest)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _curves_files(table: pd.DataFrame, stem: Path, title: str) -> list[Path]:
    """The table of learning curves (``stem`` .csv ...) and its figure (``stem``.png)."""
    return [*write_table(table, stem), _curves_figure(table, stem.with_suffix(".png"), title)]


def _curves_figure(table: pd.DataFrame, path: Path, title: str) -> Path:
    fig = Figure(figsize=(12, 4.5))
    axes = fig.subplots(1, 2)
    for j, joint in enumerate(("knee", "hip")):
        for i, (label, g) in enumerate(table.groupby("variant", sort=False)):
            axes[j].semilogy(
                g["iteration"], g[f"rms_{joint}_deg"], label=str(label), **_style(i, str(label))
            )
        axes[j].set_title(joint)
        axes[j].set_xlabel("iteration")
        axes[j].set_ylabel("RMS error [deg]")
        axes[j].grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _outliers(runs: dict[str, list[Any]], factor: float = 3.0) -> list[str]:
    """One sentence per iteration whose RMS error jumps to ``factor`` times the previous
    iteration's (at either joint): what happened in it (largest knee error and when, samples
    with a motor at its limit, whether the knee fell back towards sitting while it should
    stand)."""
    notes = []
    for label, results in runs.items():
        rms = np.rad2deg(rms_per_trial(results))
        jumps = np.any(rms[1:] > factor * rms[:-1], axis=1)
        for k in np.flatnonzero(jumps) + 1:
            r = results[int(k)]
            err = np.rad2deg(np.abs(r.tracking_error[:, 0]))
            i = int(np.argmax(err))
            limit = np.asarray(r.plant.params()["motor_limit"])
            at_limit = float(np.mean(np.any(np.abs(r.motor_torque) >= 0.999 * limit, axis=1)))
            tm = r.timing
            standing = (r.t > tm.start + tm.rise) & (r.t < tm.start + tm.rise + tm.stand)
            lowest = float(np.rad2deg(np.min(r.theta[standing, 0]))) if standing.any() else 0.0
            notes.append(
                f"{label}, iteration {k + 1}: RMS {rms[k, 0]:.1f} / {rms[k, 1]:.1f} deg (knee / "
                f"hip; iteration {k}: {rms[k - 1, 0]:.1f} / {rms[k - 1, 1]:.1f}). The largest knee "
                f"error, {err[i]:.0f} deg, is at t = {r.t[i]:.2f} s; a motor is at its "
                f"{limit.max():g} N m limit in {100 * at_limit:.1f} % of the samples; during "
                f"the stand phase the knee reaches {lowest:.0f} deg (0 is standing, the seated "
                "posture about -90)"
                + (
                    ": the subject collapses back towards the seat after an overshoot at the "
                    "end of the rise that the saturated motors cannot catch, a failure of the "
                    "controller without learning at this disturbance, not a numerical artefact."
                    if lowest < -45.0
                    else "."
                )
            )
    return notes


def _long(curves: dict[str, np.ndarray]) -> pd.DataFrame:
    rows = []
    for label, curve in curves.items():
        for k, (knee, hip) in enumerate(np.rad2deg(curve)):
            rows.append(
                {"variant": label, "iteration": k + 1, "rms_knee_deg": knee, "rms_hip_deg": hip}
            )
    return pd.DataFrame(rows)


def run_study(
    out: Path, *, iterations: int = 12, quick: bool = False, progress: bool = True
) -> IlcStudy:
    """Run the learning study and write its files under ``out / "paper000"``."""
    folder = Path(out) / "paper000"
    folder.mkdir(parents=True, exist_ok=True)
    plant = mismatched_plant()
    files: list[Path] = []

    controller = NnIlc()
    learned = run_learning(controller, iterations, plants=plant, progress=progress)
    baseline_ctl = NnIlc(learning=False)
    base = run_learning(baseline_ctl, iterations, plants=plant, progress=progress)
    curves = {"NN-ILC": rms_per_trial(learned), "no learning (baseline)": rms_per_trial(base)}
    learning = _long(curves)
    files += write_table(learning, folder / "learning")
    files.append(_fig4(curves, folder / "fig4_rms_vs_iteration.png"))
    red = _reduction(curves["NN-ILC"])
    reduction = {"knee": float(red[0]), "hip": float(red[1])}

    n_sens = 6 if quick else 10
    variants: dict[str, dict[str, Any]] = {
        "default": {},
        "b_q 0.5": {"b_q": 0.5},
        "b_q 8": {"b_q": 8.0},
        "xi 2": {"xi": 2.0},
        "kappa1 0.01": {"kappa1": 0.01, "kappa2": 0.002},
        "kappa1 0.2": {"kappa1": 0.2, "kappa2": 0.04},
        "hidden 4": {"hidden": 4},
        "hidden 16": {"hidden": 16},
        "E_b sign as printed": {"eb_sign": "printed"},
        "fixed share 0.5": {"fixed_share": (0.5, 0.5)},
    }
    if quick:
        variants = {k: variants[k] for k in ("default", "xi 2", "E_b sign as printed")}
    sens_curves = {k: learning_curves(plant, n_sens, **v) for k, v in variants.items()}
    sensitivity = _long(sens_curves)
    files += _curves_files(
        sensitivity,
        folder / "learning_sensitivity",
        "Paper 000: the NN-ILC's learning curve against its main gains (mismatched "
        "subject, fatigue carried over; broad grey: the defaults)",
    )

    days = 6 if quick else 10
    day_list = day_plants(days)
    disturbed = mismatched_plant(disturbance_amplitude=5.0, disturbance_frequency=0.4)
    robust_runs = {
        "NN-ILC, plant redrawn each day": run_learning(NnIlc(), days, plants=day_list),
        "baseline, plant redrawn each day": run_learning(
            NnIlc(learning=False), days, plants=day_list
        ),
        "NN-ILC, disturbance 5 N m at 0.4 Hz": run_learning(NnIlc(), days, plants=disturbed),
        "baseline, disturbance 5 N m at 0.4 Hz": run_learning(
            NnIlc(learning=False), days, plants=disturbed
        ),
    }
    robust_curves = {k: rms_per_trial(v) for k, v in robust_runs.items()}
    outliers = _outliers(robust_runs)
    robustness = _long(robust_curves)
    files += _curves_files(
        robustness,
        folder / "robustness",
        "Paper 000: NN-ILC and baseline under day-to-day variation (plant redrawn each "
        "day, seeded) and a bounded disturbance",
    )

    ilc = curves["NN-ILC"]
    # Monotone up to 1 %: fatigue changes the plant a little between trials.
    monotone = bool(np.all(ilc[1:] <= 1.01 * ilc[:-1]))
    claims = {
        "RMS error decreases over the iterations (steps up by at most 1 %)": monotone,
        f"knee RMS at iteration 10 >= 86 % lower than at 1 (ours {100 * red[0]:.0f} %)": bool(
            red[0] >= PAPER_REDUCTION["knee"]
        ),
        f"hip RMS at iteration 10 >= 57 % lower than at 1 (ours {100 * red[1]:.0f} %)": bool(
            red[1] >= PAPER_REDUCTION["hip"]
        ),
        "NN-ILC below the baseline at every iteration": bool(
            np.all(ilc < curves["no learning (baseline)"])
        ),
        "NN-ILC below the baseline on every simulated day": bool(
            np.all(
                robust_curves["NN-ILC, plant redrawn each day"]
                < robust_curves["baseline, plant redrawn each day"]
            )
        ),
        "NN-ILC below the baseline under the disturbance": bool(
            np.all(
                robust_curves["NN-ILC, disturbance 5 N m at 0.4 Hz"]
                < robust_curves["baseline, disturbance 5 N m at 0.4 Hz"]
            )
        ),
    }
    summary = pd.DataFrame(
        [
            {
                "joint": joint,
                "RMS iteration 1 [deg]": float(np.rad2deg(ilc[0, j])),
                "RMS iteration 10 [deg]": float(np.rad2deg(ilc[9, j])),
                "reduction ours [%]": 100 * float(red[j]),
                "reduction paper [%]": 100 * PAPER_REDUCTION[joint],
                "ratio": float(red[j]) / PAPER_REDUCTION[joint],
                "baseline iteration 10 [deg]": float(
                    np.rad2deg(curves["no learning (baseline)"][9, j])
                ),
            }
            for j, joint in enumerate(("knee", "hip"))
        ]
    )
    report = folder / "ILC_REPORT.md"
    report.write_text(
        "\n".join(
            [
                "# Paper 000, part 2: NN-based iterative learning control",
                "",
                f"{iterations} iterations of sit-to-stand and stand-to-sit from the same "
                "seat-off posture on a subject unlike the controller's model "
                f"({MISMATCH}); fatigue carried across trials with a 10 s seated rest; "
                "the MPC allocation of part 1 gives the FES shares.",
                "",
                "## Fig. 4, against the paper",
                "",
                markdown_table(summary, ".3g"),
                "## Claims",
                "",
                "| claim | verdict |",
                "|---|---|",
                *[f"| {k} | {verdict(v)} |" for k, v in claims.items()],
                "",
                "The paper gives none of the controller's gains, sizes or initial weights; the "
                "reductions depend on them (learning_sensitivity.md): read them as a reference, "
                "not as a number we tuned for.",
                "",
                "## Learning curve against the main gains",
                "",
                markdown_table(
                    sensitivity[sensitivity["iteration"] == sensitivity["iteration"].max()],
                    ".3g",
                ),
                "## Robustness",
                "",
                "Iterations whose RMS jumps to over 3x the previous one's, explained:",
                "",
                *([f"- {n}" for n in outliers] or ["- none"]),
                "",
                markdown_table(
                    robustness[robustness["iteration"].isin([1, robustness["iteration"].max()])],
                    ".3g",
                ),
            ]
        )
        + "\n"
    )
    files.append(report)
    return IlcStudy(
        learning=learning,
        sensitivity=sensitivity,
        robustness=robustness,
        reduction=reduction,
        claims=claims,
        files=files,
    )
