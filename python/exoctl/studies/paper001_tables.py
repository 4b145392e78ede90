"""Paper 001, Tables 5-7: the five controllers under the three conditions, side by side.

Every run states how it was simulated (integrator, step, continuous law or sampling period),
and the tables are produced for each simulation setting studied, not one hand-picked:

- ``continuous``: the law integrated with the plant (ROS2, dt = 1e-4 s): the faithful
  continuous-time reading of the paper's equations with Table 4's gains;
- ``sampled_1khz``: the law sampled at 1 kHz with zero-order hold (RK4, dt = 1e-3 s), as a
  fast embedded loop would run it;
- Table 7 (``hardware_like``): sampled at 21 Hz through seeded encoders on the non-ideal plant
  (RK4, dt = 1/2100 s).

Writes to ``<out>/paper001/``: ``table5_<setting>.csv/.md``, ``table6_<setting>.csv/.md``,
``table7_hardware_like.csv/.md`` (ours, paper, ratio per controller, joint and metric),
``fig5_ideal_<setting>.png``, ``fig6_nonideal_<setting>.png``, ``fig7_hardware_like.png``,
``stability.md`` (closed-loop eigenvalues of each law with Table 4's gains) and
``TABLES_REPORT.md`` (which of the paper's claims hold, under which setting).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from exoctl import GaitReference, SeaLeg, linearize, simulate_batch
from exoctl.controllers import ALL
from exoctl.metrics import METRIC_NAMES
from exoctl.simulation import JOINTS, SimulationResult
from exoctl.studies._report import markdown_table as _markdown
from exoctl.studies.paper001 import compare_with_paper, paper_rows

__all__ = [
    "SETTINGS",
    "TABLES",
    "TableStudy",
    "claims",
    "claims_report",
    "run_tables",
    "stability_table",
]

#: Simulation settings for the simulated tables (5, 6).
SETTINGS: dict[str, dict[str, Any]] = {
    # dt = 1e-5: CT-ST-SMC's non-smooth loop is not converged at 1e-4 or 2e-5 (its hip MSEp
    # falls from 0.13 to 1e-2 to 6e-9 rad^2); logged at 10 kHz.
    "continuous": {"dt": 1e-5, "integrator": "ros2", "continuous": True, "log_every": 10},
    "sampled_1khz": {"dt": 1e-3},
}

#: Table 7's setting: 21 Hz through encoders; dt divides 1/21 s.
HARDWARE = {"dt": 1.0 / 2100.0}

TABLES = {"ideal": "table5", "nonideal": "table6", "hardware_like": "table7"}


@dataclass
class TableStudy:
    """Runs, metrics and comparisons of the tables study."""

    results: dict[tuple[str, str, str], SimulationResult] = field(default_factory=dict)
    comparisons: dict[tuple[str, str], pd.DataFrame] = field(default_factory=dict)
    stability: pd.DataFrame | None = None
    files: list[Path] = field(default_factory=list)

    def metrics(self, condition: str, setting: str) -> dict[str, pd.DataFrame]:
        """Our metrics per controller for one condition and setting."""
        return {
            c: r.metrics()
            for (cond, s, c), r in self.results.items()
            if cond == condition and s == setting
        }


def stability_table(leg: SeaLeg, reference: GaitReference) -> pd.DataFrame:
    """Local stability of each law with Table 4's gains on the Table 2 leg: the continuous-time
    closed loop (plant + law states; largest real part over four instants of the gait, and the
    fastest pole, which sets the stiffness), and the loop sampled at 1 kHz and at 21 Hz
    (spectral radius of the one-period map; > 1 is unstable)."""
    rows = []
    instants = [float(t) for t in np.linspace(0.0, reference.period, 4, endpoint=False)]
    for name, cls in ALL.items():
        law = cls.paper()
        cont = [linearize(leg, law, reference, t=t) for t in instants]
        worst = max(cont, key=lambda lin: lin.max_real)
        row = {
            "controller": name,
            "max_real": worst.max_real,
            "frequency_hz": worst.dominant_frequency_hz,
            "largest_abs_eigenvalue": float(np.max(np.abs(worst.eigenvalues))),
            "stable": worst.stable,
        }
        # dt divides the period (linearize refuses a period that is not a multiple of dt):
        # at 21 Hz, 476 RK4 steps of 1.0004e-4 s rather than a rounded 1e-4.
        for label, period, dt in (("1khz", 1e-3, 1e-5), ("21hz", 1.0 / 21.0, 1.0 / 21.0 / 476)):
            radius = max(
                linearize(leg, law, reference, t=t, control_period=period, dt=dt).spectral_radius
                for t in instants
            )
            row[f"radius_{label}"] = radius
            row[f"stable_{label}"] = radius < 1.0
        rows.append(row)
    return pd.DataFrame.from_records(rows)


def _wide(comparison: pd.DataFrame) -> pd.DataFrame:
    """One row per (controller, joint), ``ours / paper`` per metric."""
    df = comparison.copy()
    df["cell"] = [f"{o:.3g} / {p:.3g}" for o, p in zip(df["ours"], df["paper"], strict=True)]
    wide = df.pivot_table(
        index=["controller", "joint"], columns="metric", values="cell", aggfunc="first"
    )
    order = [(c, j) for c in ALL for j in JOINTS]
    return wide.reindex(order)[list(METRIC_NAMES)].reset_index()


def _figure(study: TableStudy, condition: str, setting: str, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 7))
    axes = fig.subplots(2, 1, sharex=True)
    any_res = study.results[(condition, setting, "pd_gravity")]
    first = True
    for name in ALL:
        res = study.results[(condition, setting, name)]
        for j, joint in enumerate(JOINTS):
            if first:
                axes[j].plot(res.t, np.degrees(res.q_ref[:, j]), "k--", lw=1.5, label="reference")
            axes[j].plot(res.t, np.degrees(res.q[:, j]), lw=0.9, label=name)
            axes[j].set_ylabel(f"{joint} [deg]")
        first = False
    for j, ax in enumerate(axes):
        ax.grid(True, alpha=0.3)
        # Diverging runs wind far past the range of motion; keep the reference readable.
        ref = np.degrees(any_res.q_ref[:, j])
        span = max(float(np.ptp(ref)), 10.0)
        ax.set_ylim(float(ref.min()) - span, float(ref.max()) + span)
    axes[0].legend(fontsize=8, ncol=3)
    axes[1].set_xlabel("time [s]")
    settings = sorted({study.results[(condition, setting, n)].setting for n in ALL})
    fig.suptitle(f"Paper 001, {condition}: " + "\n".join(settings), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def run_tables(
    out: str | Path = "out", duration: float | None = None, progress: bool = True
) -> TableStudy:
    """Run the five controllers under the three conditions and write Tables 5-7."""
    out_dir = Path(out) / "paper001"
    out_dir.mkdir(parents=True, exist_ok=True)
    leg = SeaLeg.paper()
    reference = GaitReference.paper()
    T = reference.period if duration is None else float(duration)
    study = TableStudy()
    jobs = [(cond, s, kw) for cond in ("ideal", "nonideal") for s, kw in SETTINGS.items()]
    jobs.append(("hardware_like", "hardware_like", HARDWARE))
    keys = [(cond, s, name) for cond, s, _ in jobs for name in ALL]
    runs = [
        {
            "plant": leg,
            "controller": ALL[name].paper(),
            "reference": reference,
            "duration": T,
            "condition": cond,
            **kwargs,
        }
        for cond, s, kwargs in jobs
        for name in ALL
    ]
    # All runs at once, in parallel in Rust; results do not depend on the thread count.
    with tqdm(total=1, desc="paper 001 tables (batch)", disable=not progress) as bar:
        for key, res in zip(keys, simulate_batch(runs), strict=True):
            study.results[key] = res
        bar.update()
    for condition, setting, _ in jobs:
        comparisons = []
        for name in ALL:
            res = study.results[(condition, setting, name)]
            cmp = compare_with_paper(res.metrics(), paper_rows(TABLES[condition], name))
            cmp.insert(0, "controller", name)
            cmp.insert(1, "setting", res.setting)
            comparisons.append(cmp)
        table = pd.concat(comparisons, ignore_index=True)
        study.comparisons[(condition, setting)] = table
        stem = TABLES[condition] + ("" if condition == "hardware_like" else f"_{setting}")
        if condition == "hardware_like":
            stem = "table7_hardware_like"
        csv = out_dir / f"{stem}.csv"
        md = out_dir / f"{stem}.md"
        table.to_csv(csv, index=False)
        md.write_text(
            f"# Paper 001 {TABLES[condition].capitalize()} ({condition}), ours / paper\n\n"
            "Settings: "
            + "; ".join(sorted(set(table["setting"])))
            + f". Metrics over {T:g} s from a state on the reference; each cell is"
            " ours / paper (the CSV has the ratio and each row's setting).\n\n"
            + _markdown(_wide(table))
        )
        fig_name = {
            "ideal": f"fig5_ideal_{setting}.png",
            "nonideal": f"fig6_nonideal_{setting}.png",
            "hardware_like": "fig7_hardware_like.png",
        }[condition]
        _figure(study, condition, setting, out_dir / fig_name)
        study.files += [csv, md, out_dir / fig_name]
    study.stability = stability_table(leg, reference)
    stab = out_dir / "stability.md"
    stab.write_text(
        "# Paper 001: closed-loop stability with Table 4's gains (Table 2 leg)\n\n"
        "Continuous-time Jacobian of plant + law states at four instants of the gait (the least"
        " stable instant per law; `largest_abs_eigenvalue` is the stiffness the integrator must"
        " handle),"
        " and the spectral radius of the loop sampled at 1 kHz and 21 Hz (zero-order hold;"
        " > 1 is unstable). CT-ST-SMC's linearisation is not meaningful at s = 0 (sgn,"
        " |s|^(1/2)).\n\n" + _markdown(study.stability)
    )
    study.files.append(stab)
    report = out_dir / "TABLES_REPORT.md"
    report.write_text(claims_report(study))
    study.files.append(report)
    return study


def _value(study: TableStudy, condition: str, setting: str, ctl: str, joint: str, m: str) -> float:
    return float(study.results[(condition, setting, ctl)].metrics().loc[joint, m])


def claims(study: TableStudy, setting: str) -> dict[str, bool]:
    """The paper's qualitative claims (section 3-4) evaluated on our runs."""

    def v(condition: str, ctl: str, joint: str, metric: str) -> float:
        s = "hardware_like" if condition == "hardware_like" else setting
        return _value(study, condition, s, ctl, joint, metric)

    def best(condition: str, joint: str, metric: str, largest: bool = False) -> str:
        ranked = sorted(ALL, key=lambda c: abs(v(condition, c, joint, metric)))
        return ranked[-1] if largest else ranked[0]

    def paper_hip_torque(ctl: str) -> float:
        return float(paper_rows("table5", ctl).loc["hip", "peak_torque"])

    def sign_flips(ctl: str) -> float:
        """Fraction of consecutive logged samples, in the second half of the ideal run, at
        which a joint's torque command changes sign (chattering)."""
        res = study.results[("ideal", setting, ctl)]
        u = res.u[len(res.u) // 2 :]
        flips = np.sign(u[1:]) * np.sign(u[:-1]) < 0
        return float(np.max(np.mean(flips, axis=0)))

    def ratio(ctl: str, joint: str) -> float:
        return v("nonideal", ctl, joint, "mse_pos") / v("ideal", ctl, joint, "mse_pos")

    return {
        "ideal: CT-ST-SMC has the lowest hip MSEp": best("ideal", "hip", "mse_pos") == "ct_stsmc",
        "nonideal: PD+G knee MSEp grows > 10x": ratio("pd_gravity", "knee") > 10,
        "nonideal: BS-ST-SMC MSEp changes < 2x at both joints": all(
            0.5 < ratio("bs_stsmc", j) < 2 for j in JOINTS
        ),
        "CT-SMC has the largest knee jerk index (both conditions)": all(
            best(c, "knee", "jerk_index", largest=True) == "ct_smc" for c in ("ideal", "nonideal")
        ),
        "CT-ST-SMC and BS-ST-SMC torques are continuous (sign flips < 1 % of samples)": all(
            sign_flips(c) < 0.01 for c in ("ct_stsmc", "bs_stsmc")
        ),
        "SMC-family controllers reach 50 N m": all(
            v("ideal", c, j, "peak_torque") >= 49.99
            for c in ("ct_smc", "ct_stsmc", "bs_stsmc")
            for j in JOINTS
        ),
        "PD+G and PID hip peak torques within 2x of the paper": all(
            0.5 <= v("ideal", c, "hip", "peak_torque") / paper_hip_torque(c) <= 2.0
            for c in ("pd_gravity", "pid")
        ),
        "hardware-like: BS-ST-SMC lowest MSEp at both joints": all(
            best("hardware_like", j, "mse_pos") == "bs_stsmc" for j in JOINTS
        ),
        "hardware-like: BS-ST-SMC lowest knee phase lag": best(
            "hardware_like", "knee", "phase_lag_deg"
        )
        == "bs_stsmc",
        "hardware-like: PID phase lag > 10 deg at both joints": all(
            abs(v("hardware_like", "pid", j, "phase_lag_deg")) > 10 for j in JOINTS
        ),
    }


def claims_report(study: TableStudy) -> str:
    lines = ["# Paper 001: the paper's claims under our simulation\n"]
    for setting in SETTINGS:
        any_res = study.results[("ideal", setting, "pd_gravity")]
        lines.append(f"\n## Setting `{setting}`: {any_res.setting}\n")
        for claim, holds in claims(study, setting).items():
            lines.append(f"- {'HOLDS' if holds else 'does not hold'}: {claim}")
        lines.append("")
    if study.stability is not None:
        lines.append("\n## Stability with Table 4's gains\n")
        lines.append(_markdown(study.stability))
    lines.append(
        "\nWhy claims fail where they do is discussed in docs/assumptions.md (A7, A8, B1-B7):"
        " PD+G and PID are unstable as published; every law is unstable sampled at 1 kHz or"
        " 21 Hz with Table 4's gains (spectral radii above); in continuous time CT-SMC and"
        " BS-ST-SMC track almost perfectly (far better than Table 5) and CT-ST-SMC's non-smooth"
        " loop only converges as dt -> 0 (B4); model mismatch enters the cascades through the"
        " predicted link acceleration, amplified by k/phi and by the slow motor-loop pole"
        " -Kp/Kv of Table 4's gains (B2).\n"
    )
    return "\n".join(lines)
