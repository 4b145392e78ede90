"""Paper 002, section IV.B: human-robot interaction under C1 (admittance with zero stiffness),
C2 (force-based variable admittance, its ref. [21]) and C3 (the proposed neuroadaptive
admittance control: intention estimate (38), sEMG stiffness (42)-(43), part 1's M3 inside).

Entry point: :func:`run_study` (``out_dir``, ``quick``). Writes, in ``<out>/paper002/hri/``:

- ``table1_position_error.csv/.md``, ``table2_interaction_force.csv/.md``: MaxE, ME, AE, SD
  per axis and controller for subject S1's first trial, next to the paper's Tables I-II;
- ``table3_position_norm.csv/.md``, ``table4_force_norm.csv/.md``: the average norms per
  subject (mean over trials) next to the paper's Tables III-IV;
- ``fig15_effort.csv/.md`` and ``fig15_effort.png``: the human effort J of eq. (45);
- ``fig12_trajectories.png``, ``fig13_position_errors.png``, ``fig14_forces.png``,
  ``fig_stiffness.png`` (C3's sEMG stiffness against the subject's arm stiffness);
- ``claims.md``: for every subject, C3 < C2 < C1 in position error, force and effort;
- ``tremor.md``: tremor transmission, the 8-12 Hz band of the hand velocity and the force
  (the paper: C2's force-adapted damping makes the robot sensitive to tremor, C3 is not);
- ``sensitivity.md``: C3 with (36)'s Moore-Penrose term on (the paper's full law) and with
  other intention gains ``rho``;
- ``subjects.md``: the six simulated subjects' seeded parameters;
- ``REPORT.md``: the summary.

Set-up (``docs/assumptions.md`` F): the 4-joint arm of part 1 from ``q0 = [0, 0.2, 0,
-2.0]``; the figure eight of section IV.B (8 cm amplitudes) centred at the start point in the
horizontal plane, one 20 s period; RK4 and control at 1 ms; inner loop M3 with the nominal
model at 0.8 of the true masses.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import signal  # noqa: E402

from exoctl.data import paper002_hri_table  # noqa: E402
from exoctl.hri import STRATEGIES, HriResult, simulate_hri_batch  # noqa: E402
from exoctl.studies._report import (  # noqa: E402
    as_verdict,
    count_verdicts,
    markdown_table,
    ratio,
)

if TYPE_CHECKING:
    from exoctl._core import _HriRunSettings

__all__ = [
    "SUBJECT_SEED",
    "Trials",
    "claims",
    "run_study",
    "run_trials",
    "subjects",
    "tremor_transmission",
]

#: Seed of the subjects' parameter draws.
SUBJECT_SEED = 2026
#: Trials per subject and controller (the paper: five).
TRIALS = 5
METRICS = ("MaxE", "ME", "AE", "SD")


def subjects(n: int = 6, seed: int = SUBJECT_SEED) -> list[dict[str, Any]]:
    """``n`` simulated subjects, parameters drawn uniformly (seeded): relaxed hand stiffness
    ``k_h0`` in [250, 450] N/m, co-contraction gain ``k_gain`` in [1.5, 2.5], co-contraction
    ``c_lo`` in [0.1, 0.25] on the straight parts and ``c_hi`` in [0.5, 0.8] in the turns,
    tremor ``tremor_rms`` in [0.15, 0.45] N; each with its own noise seed."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        out.append(
            {
                "k_h0": float(rng.uniform(250.0, 450.0)),
                "k_gain": float(rng.uniform(1.5, 2.5)),
                "c_lo": float(rng.uniform(0.1, 0.25)),
                "c_hi": float(rng.uniform(0.5, 0.8)),
                "tremor_rms": float(rng.uniform(0.15, 0.45)),
                "seed": 1000 * (i + 1),
            }
        )
    return out


@dataclass(frozen=True)
class Trials:
    """Every run: ``results[(subject index, strategy, trial)]``."""

    results: dict[tuple[int, str, int], HriResult]
    subjects: list[dict[str, Any]]
    trials: int

    def per_subject(self, quantity: str) -> pd.DataFrame:
        """Mean over trials of ``error`` (cm), ``force`` (N) or ``effort`` (J): rows C1-C3,
        columns S1..S6."""
        fn = {
            "error": HriResult.average_error_norm,
            "force": HriResult.average_force_norm,
            "effort": HriResult.effort,
        }[quantity]
        data = {
            f"S{i + 1}": [
                float(np.mean([fn(self.results[(i, s, k)]) for k in range(self.trials)]))
                for s in STRATEGIES
            ]
            for i in range(len(self.subjects))
        }
        return pd.DataFrame(data, index=list(STRATEGIES))


def run_trials(
    n_subjects: int = 6,
    trials: int = TRIALS,
    duration: float | None = None,
    params: dict[str, float] | None = None,
    strategies: tuple[str, ...] = STRATEGIES,
) -> Trials:
    """All subjects x controllers x trials through the parallel batch API. Trial ``k`` of a
    subject reseeds its tremor and sEMG (``seed + k``); the controllers of one trial see the
    same subject."""
    subs = subjects(n_subjects)
    keys: list[tuple[int, str, int]] = []
    runs: list[_HriRunSettings] = []
    for i, sub in enumerate(subs):
        for k in range(trials):
            for s in strategies:
                keys.append((i, s, k))
                run: _HriRunSettings = {
                    "strategy": s,
                    "subject": {**sub, "seed": sub["seed"] + k},
                    "duration": duration,
                }
                if params:
                    run["params"] = params
                runs.append(run)
    res = simulate_hri_batch(runs, log_every=1)
    return Trials(dict(zip(keys, res, strict=True)), subs, trials)


def _side_by_side(
    ours: HriResult, paper: pd.DataFrame, key: str, strategy: str, unit: str
) -> list[dict]:
    m = ours.metrics()[key]
    rows = []
    for ax in ("x", "y"):
        prow = paper[(paper.controller == strategy) & (paper.axis == ax)].iloc[0]
        row: dict[str, Any] = {"controller": strategy, "axis": ax}
        for name, col in zip(
            METRICS, ("max_error", "mean_error", "abs_error", "std_dev"), strict=True
        ):
            o, pv = float(m[ax][name]), float(prow[col])
            row[f"{name} ours [{unit}]"] = o
            row[f"{name} paper [{unit}]"] = pv
            row[f"{name} ratio"] = ratio(o, pv)
        rows.append(row)
    return rows


def _per_subject_table(ours: pd.DataFrame, paper: pd.DataFrame, unit: str) -> pd.DataFrame:
    """Long table: controller, subject, ours, paper, ours / paper."""
    rows = []
    for s in STRATEGIES:
        for col in ours.columns:
            o, pv = float(ours.loc[s, col]), float(paper.loc[s, col])
            rows.append(
                {
                    "controller": s,
                    "subject": col,
                    f"ours [{unit}]": o,
                    f"paper [{unit}]": pv,
                    "ratio": ratio(o, pv),
                }
            )
    return pd.DataFrame(rows)


def _paper_per_subject(quantity: str) -> pd.DataFrame:
    t = paper002_hri_table("table3_4")
    t = t[t.quantity == quantity].set_index("controller")
    return t[[f"S{i}" for i in range(1, 7)]]


#: How close our C2/C3 ratio must come to the paper's, per subject, for "C3 about halves C2"
#: (Tables III-IV: C2/C3 is 1.45-2.52 for the position error, 1.47-2.06 for the force).
RATIO_TOLERANCE = 0.25


def claims(tr: Trials) -> pd.DataFrame:
    """For every subject and quantity: does C3 < C2 < C1 hold (means over trials)? And, for
    the two quantities the paper tabulates, is C2/C3 the paper's ratio within
    ``RATIO_TOLERANCE`` on every subject (the paper's "about half")?"""
    rows = []
    for q, paper_q, label in (
        ("error", "avg_norm_position_error_cm", "position error"),
        ("force", "avg_norm_interaction_force_n", "interaction force"),
    ):
        df = tr.per_subject(q)
        paper = _paper_per_subject(paper_q)
        ours_ratio = df.loc["C2"] / df.loc["C3"]
        paper_ratio = paper.loc["C2"] / paper.loc["C3"]
        rel = (ours_ratio / paper_ratio - 1.0).abs()
        rows.append(
            {
                "claim": f"{label}: C2/C3 as in Tables III-IV (within "
                f"{RATIO_TOLERANCE:.0%}), every subject",
                "holds": bool((rel <= RATIO_TOLERANCE).all()),
                "C1": float("nan"),
                "C2": float(ours_ratio.min()),
                "C3": float(ours_ratio.max()),
                "evidence": f"C2/C3 ours {ours_ratio.min():.3f}-{ours_ratio.max():.3f}, paper "
                f"{paper_ratio.min():.3f}-{paper_ratio.max():.3f} (columns C2, C3: our "
                "smallest and largest ratio)",
            }
        )
    for q, label in (
        ("error", "position error"),
        ("force", "interaction force"),
        ("effort", "effort J"),
    ):
        df = tr.per_subject(q)
        for col in df.columns:
            c1, c2, c3 = (float(df.loc[s, col]) for s in STRATEGIES)
            rows.append(
                {
                    "claim": f"{label}: C3 < C2 < C1, {col}",
                    "holds": bool(c3 < c2 < c1),
                    "C1": c1,
                    "C2": c2,
                    "C3": c3,
                    "evidence": f"C2/C3 = {c2 / c3:.3f}",
                }
            )
    return pd.DataFrame(rows)


def tremor_transmission(tr: Trials) -> pd.DataFrame:
    """Per controller, the RMS of the hand velocity (mm/s) and of the force (N) in the tremor
    band (4th-order Butterworth band-pass 8-12 Hz, zero-phase), mean over subjects and trials.
    """
    rows = []
    for s in STRATEGIES:
        runs = [r for (_, st, _), r in tr.results.items() if st == s]
        if not runs:
            continue
        fs = 1.0 / float(np.mean(np.diff(runs[0].t)))
        sos = signal.butter(4, [8.0, 12.0], btype="bandpass", fs=fs, output="sos")

        def band_rms(a: np.ndarray, sos: np.ndarray = sos) -> float:
            b = signal.sosfiltfilt(sos, a, axis=0)
            return float(np.sqrt(np.mean(np.sum(b**2, axis=1))))

        rows.append(
            {
                "controller": s,
                "hand_speed_mm_s": float(np.mean([band_rms(r.v) * 1e3 for r in runs])),
                "force_n": float(np.mean([band_rms(r.force) for r in runs])),
            }
        )
    return pd.DataFrame(rows)


#: Colour, dash pattern and marker of each controller, so overlapping curves can be told apart.
_STYLE = {
    "C1": {"color": "tab:red", "ls": "-", "marker": "o"},
    "C2": {"color": "tab:orange", "ls": "--", "marker": "s"},
    "C3": {"color": "tab:blue", "ls": "-.", "marker": "^"},
}


def _setting(run: HriResult) -> str:
    """The setting of a figure's runs, for its title."""
    return (
        f"S1, trial 1; figure eight, 8 cm amplitudes, {float(run.t[-1]):.0f} s; RK4 and "
        "control at 1 ms"
    )


def _legend_outside(ax: Any, **kw: Any) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kw)


def _fig_runs(tr: Trials, out: Path) -> list[Path]:
    runs = {s: tr.results[(0, s, 0)] for s in STRATEGIES if (0, s, 0) in tr.results}
    files = []
    first = next(iter(runs.values()))
    setting = _setting(first)
    every = max(1, len(first.t) // 40)
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(11, 5))
    # Where the controllers differ most: the zoom window of the right panel.
    xs = np.stack([r.x[:, :2] for r in runs.values()])
    spread = np.max(np.linalg.norm(xs - xs.mean(axis=0), axis=2), axis=0)
    centre = xs.mean(axis=0)[int(np.argmax(spread))] * 100
    for a in (ax, zoom):
        a.plot(
            first.x_d[:, 0] * 100,
            first.x_d[:, 1] * 100,
            color="k",
            ls=":",
            lw=2.0,
            label="intention x_d",
        )
        for k, (s, r) in enumerate(runs.items()):
            st = _STYLE[s]
            a.plot(
                r.x[:, 0] * 100,
                r.x[:, 1] * 100,
                color=st["color"],
                ls=st["ls"],
                marker=st["marker"],
                ms=4,
                markevery=(k * every // 3, every),  # staggered
                lw=1.2,
                label=s,
            )
        a.set_xlabel("x [cm]")
        a.set_ylabel("y [cm]")
        a.set_aspect("equal")
        a.grid(True, alpha=0.3)
    half = max(0.5, 4 * float(spread.max()) * 100)
    zoom.set_xlim(centre[0] - half, centre[0] + half)
    zoom.set_ylim(centre[1] - half, centre[1] + half)
    zoom.set_title(f"zoom where they differ most ({2 * half:.1f} cm wide)", fontsize=9)
    ax.indicate_inset_zoom(zoom, edgecolor="0.3")
    ax.set_title("whole path", fontsize=9)
    _legend_outside(zoom)
    fig.suptitle(f"Paper 002, Fig. 12: motion trajectories of C1, C2, C3 ({setting})", fontsize=10)
    files.append(out / "fig12_trajectories.png")
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)
    for name, title, get, unit in (
        (
            "fig13_position_errors.png",
            "Fig. 13: position errors",
            lambda r: r.position_error * 100,
            "cm",
        ),
        ("fig14_forces.png", "Fig. 14: interaction forces", lambda r: r.force, "N"),
    ):
        fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
        for k, (s, r) in enumerate(runs.items()):
            v = get(r)
            st = _STYLE[s]
            for i, a in enumerate(axes):
                a.plot(
                    r.t,
                    v[:, i],
                    color=st["color"],
                    ls=st["ls"],
                    marker=st["marker"],
                    ms=3,
                    markevery=(k * every // 3, every),  # staggered
                    label=s,
                    lw=0.9,
                )
        for i, a in enumerate(axes):
            a.set_ylabel(f"{'xy'[i]} [{unit}]")
            a.grid(True, alpha=0.3)
        _legend_outside(axes[0])
        axes[0].set_title(f"Paper 002, {title} ({setting})", fontsize=10)
        axes[1].set_xlabel("t [s]")
        files.append(out / name)
        fig.savefig(files[-1], dpi=120, bbox_inches="tight")
        plt.close(fig)
    if "C3" in runs:
        r = runs["C3"]
        fig, ax = plt.subplots(figsize=(10, 3.8))
        h1 = ax.plot(r.t, r.k_h, color="k", ls="--", lw=1.5, label="subject's hand stiffness K_h")
        h2 = ax.plot(
            r.t, r.k_x, color="tab:blue", ls="-", lw=1.2, label="C3's K_x from sEMG, eq. (43)"
        )
        ax.set_xlabel("t [s]")
        ax.set_ylabel("stiffness [N/m]")
        ax2 = ax.twinx()
        h3 = ax2.plot(
            r.t,
            r.mu_bar,
            color="tab:green",
            ls=":",
            lw=1.0,
            label="normalised sEMG envelope mu_bar (right axis)",
        )
        ax2.set_ylabel("mu_bar [-]")
        handles = [*h1, *h2, *h3]
        ax.legend(
            handles=handles,
            loc="upper left",
            bbox_to_anchor=(1.08, 1.0),
            borderaxespad=0.0,
        )
        ax.grid(True, alpha=0.3)
        ax.set_title(
            f"Paper 002: C3's stiffness estimate against the subject's ({setting})", fontsize=10
        )
        files.append(out / "fig_stiffness.png")
        fig.savefig(files[-1], dpi=120, bbox_inches="tight")
        plt.close(fig)
    return files


def _fig_effort(effort: pd.DataFrame, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    mean = effort.mean(axis=1)
    sd = effort.std(axis=1, ddof=1) if effort.shape[1] > 1 else mean * 0.0
    ax.bar(
        list(effort.index), mean, yerr=sd, color=["tab:red", "tab:orange", "tab:blue"][: len(mean)]
    )
    for bar, hatch in zip(ax.patches, ("", "//", ".."), strict=False):
        bar.set_hatch(hatch)
        bar.set_edgecolor("k")
    ax.set_ylabel("J [J]")
    ax.set_title(
        "Paper 002, Fig. 15: human effort, eq. (45)\n(mean +- SD over the subjects)", fontsize=10
    )
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def sensitivity(n_subjects: int, trials: int, duration: float | None) -> pd.DataFrame:
    """C3's average norms over the subjects for (36)'s Moore-Penrose term on (weight 1, the
    paper's full law) and for other intention gains ``rho``, next to C1/C2 at the defaults."""
    rows = []
    base = run_trials(n_subjects, trials, duration)
    for s in STRATEGIES:
        rows.append({"setting": f"{s} (defaults)", **_avg(base, s)})
    for label, params in (
        ("C3, Moore-Penrose term on (mp_weight = 1)", {"mp_weight": 1.0}),
        ("C3, damping B = 30 N s/m", {"c3_damping": 30.0}),
        ("C3, damping B = 200 N s/m", {"c3_damping": 200.0}),
        ("C3, rho = 0.01", {"rho": 0.01}),
        ("C3, rho = 0.04", {"rho": 0.04}),
        ("C3, K_x from sEMG off (K_min = K_max = 200)", {"k_max": 200.0}),
    ):
        tr = run_trials(n_subjects, trials, duration, params=params, strategies=("C3",))
        rows.append({"setting": label, **_avg(tr, "C3")})
    return pd.DataFrame(rows)


def _avg(tr: Trials, s: str) -> dict[str, float]:
    vals = [r for (i, st, k), r in tr.results.items() if st == s]
    return {
        "error_cm": float(np.mean([r.average_error_norm() for r in vals])),
        "force_n": float(np.mean([r.average_force_norm() for r in vals])),
        "effort_j": float(np.mean([r.effort() for r in vals])),
        "peak_torque_nm": float(np.max([np.max(np.abs(r.tau)) for r in vals])),
        "bound_samples": int(np.sum([r.bound_samples for r in vals])),
    }


def run_study(out_dir: Path, quick: bool, progress: bool = True) -> None:
    """Run the section IV.B experiment and write the tables, figures and report (see the
    module docstring). ``quick``: one trial per subject and 10 s runs (half the figure
    eight) instead of five 20 s trials."""
    out = Path(out_dir) / "paper002" / "hri"
    out.mkdir(parents=True, exist_ok=True)
    trials = 1 if quick else TRIALS
    duration = 10.0 if quick else None
    tr = run_trials(6, trials, duration)

    t1 = pd.DataFrame(
        [
            row
            for s in STRATEGIES
            for row in _side_by_side(
                tr.results[(0, s, 0)], paper002_hri_table("table1"), "position_cm", s, "cm"
            )
        ]
    )
    t2 = pd.DataFrame(
        [
            row
            for s in STRATEGIES
            for row in _side_by_side(
                tr.results[(0, s, 0)], paper002_hri_table("table2"), "force_n", s, "N"
            )
        ]
    )
    tables = {}
    for name, df in (("table1_position_error", t1), ("table2_interaction_force", t2)):
        df.to_csv(out / f"{name}.csv", index=False)
        (out / f"{name}.md").write_text(markdown_table(df, ".4f"))
        tables[name] = df
    per: dict[str, pd.DataFrame] = {}
    for q, name, paper_q, unit in (
        ("error", "table3_position_norm", "avg_norm_position_error_cm", "cm"),
        ("force", "table4_force_norm", "avg_norm_interaction_force_n", "N"),
    ):
        df = _per_subject_table(tr.per_subject(q), _paper_per_subject(paper_q), unit)
        df.to_csv(out / f"{name}.csv", index=False)
        (out / f"{name}.md").write_text(markdown_table(df, ".4f"))
        per[name] = df
    effort = tr.per_subject("effort")
    eff = effort.reset_index(names="controller")
    eff.to_csv(out / "fig15_effort.csv", index=False)
    (out / "fig15_effort.md").write_text(
        "Human effort J of eq. (45), J (mean over trials). The paper gives Fig. 15 as a bar "
        "chart only (C3 lowest); no numbers to compare.\n\n" + markdown_table(eff, ".4f")
    )
    _fig_effort(effort, out / "fig15_effort.png")
    _fig_runs(tr, out)
    cl = claims(tr)
    claims_table = pd.DataFrame(
        {
            "claim": cl["claim"],
            "verdict": [as_verdict(h) for h in cl["holds"]],
            "C1": cl["C1"],
            "C2": cl["C2"],
            "C3": cl["C3"],
        }
    )
    claims_md = markdown_table(claims_table, ".4f")
    (out / "claims.md").write_text(
        "Means over the trials; position error in cm, interaction force in N, effort J of "
        "eq. (45) in J.\n\n" + claims_md
    )
    trem = tremor_transmission(tr)
    (out / "tremor.md").write_text(
        "Tremor transmission: RMS in the 8-12 Hz band of the hand velocity and of the "
        "interaction force, mean over subjects and trials.\n\n" + markdown_table(trem, ".4g")
    )
    sens = sensitivity(6, 1, 10.0 if quick else None)
    (out / "sensitivity.md").write_text(
        "Average norms over the six subjects (one trial each). `bound_samples`: samples at "
        "which M3's error reached its performance bound.\n\n" + markdown_table(sens, ".4g")
    )
    subs = pd.DataFrame([{"subject": f"S{i + 1}", **s} for i, s in enumerate(tr.subjects)])
    (out / "subjects.md").write_text(
        f"Simulated subjects, drawn with numpy's default_rng({SUBJECT_SEED}); trial k uses "
        "noise seed `seed + k`.\n\n" + markdown_table(subs, ".4g")
    )
    held = count_verdicts(claims_md)["holds"]
    diverged = [k for k, r in tr.results.items() if r.diverged_at is not None]
    report = [
        "# Paper 002, section IV.B: human-robot interaction (C1, C2, C3)",
        "",
        f"Six simulated subjects x three controllers x {trials} trial(s), "
        f"{'10 s (quick)' if quick else 'one 20 s figure eight'} each; see "
        "docs/assumptions.md, F. Diverged runs: " + (str(diverged) if diverged else "none") + ".",
        "",
        f"## Claims ({held} of {len(cl)} hold)",
        "",
        "Means over the trials; position error in cm, force in N, effort in J.",
        "",
        claims_md,
    ]
    for title, df in (
        ("Table I, position error (cm), S1 trial 1", tables["table1_position_error"]),
        ("Table II, interaction force (N), S1 trial 1", tables["table2_interaction_force"]),
        ("Table III, average norm of the position error (cm)", per["table3_position_norm"]),
        ("Table IV, average norm of the interaction force (N)", per["table4_force_norm"]),
        ("Fig. 15, human effort J (J)", eff),
    ):
        report += [f"## {title}", "", markdown_table(df, ".4f")]
    report += ["## Tremor transmission (8-12 Hz)", "", markdown_table(trem, ".4g")]
    report += ["## Sensitivity", "", markdown_table(sens, ".4g")]
    (out / "REPORT.md").write_text("\n".join(report))
