"""Paper 001, Tables 5-7: the five controllers under the three conditions, side by side.

Every run states how it was simulated (integrator, step, continuous law or sampling period),
and the tables are produced for each simulation setting studied, not one hand-picked:

- ``continuous``: the law integrated with the plant (RK4, dt = 5e-6 s, inside the converged
  range of the convergence study, :mod:`exoctl.studies.paper001_convergence`), each cascade
  with its default realisation of ``q_m^des'``, ``q_m^des''`` (CT-ST-SMC: command filter;
  CT-SMC, BS-ST-SMC: analytic);
- ``continuous_analytic`` / ``continuous_filter``: the same with every cascade's
  realisation analytic / an order-2 command filter at 2e4 rad/s, so that a reader sees which
  verdicts depend on the realisation;
- ``sampled_1khz``: the law sampled at 1 kHz with zero-order hold (RK4, dt = 1e-3 s), as a
  fast embedded loop would run it; ``sampled_1khz_implicit``: the same with CT-ST-SMC's and
  BS-ST-SMC's super-twisting terms discretised implicitly (backward Euler);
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
from exoctl.studies._report import verdict
from exoctl.studies.paper001 import METRIC_UNITS, compare_with_paper, paper_rows

__all__ = [
    "SETTINGS",
    "TABLES",
    "TableStudy",
    "claim_verdicts",
    "claims",
    "claims_report",
    "run_tables",
    "stability_table",
]

_CONTINUOUS = {"dt": 5e-6, "integrator": "rk4", "continuous": True, "log_every": 20}

#: Simulation settings for the simulated tables (5, 6). Continuous time: RK4 at dt = 5e-6 s
#: (stable for the motor loops' poles near -2.5e5 rad/s, and inside the range the convergence
#: study checked, 1e-5 to 2.5e-6 s), logged at 10 kHz.
SETTINGS: dict[str, dict[str, Any]] = {
    "continuous": _CONTINUOUS,
    "continuous_analytic": _CONTINUOUS,
    "continuous_filter": _CONTINUOUS,
    "sampled_1khz": {"dt": 1e-3},
    "sampled_1khz_implicit": {"dt": 1e-3},
}

#: Controller keyword arguments per setting and cascaded law (PD+G and PID use the preset).
FILTER = {"motor_reference": "filter", "reference_order": 2, "bandwidth": 2e4}
# Sampled at 1 kHz a command filter at 2e4 rad/s would be stepped by forward Euler with
# w h = 20 (unstable beyond 2), so the sampled settings keep the analytic jets throughout.
_ANALYTIC = {"motor_reference": "analytic"}
_IMPLICIT = {"discretisation": "implicit", "period": 1e-3}
VARIANTS: dict[str, dict[str, dict[str, Any]]] = {
    "continuous": {},
    "continuous_analytic": {c: _ANALYTIC for c in ALL if "smc" in c},
    "continuous_filter": {c: FILTER for c in ALL if "smc" in c},
    "sampled_1khz": {"ct_stsmc": _ANALYTIC},
    "sampled_1khz_implicit": {
        "ct_stsmc": {**_ANALYTIC, **_IMPLICIT},
        "bs_stsmc": _IMPLICIT,
    },
}

#: Measured by :func:`exoctl.studies.paper001_convergence.run_convergence` (RK4, dt = 1e-5,
#: 5e-6, 2.5e-6 s, one cycle; ``python -m exoctl convergence``; docs/paper001_convergence.md):
#: the (controller, condition, realisation) cases that did NOT converge; their rows are marked
#: in the tables. BS-ST-SMC on the ideal plant converges towards the exact zero at RK4's order
#: (MSEp /16 per halving) without reaching the 1e-15 floor at both joints; with the filter its
#: hip sits near 1e-14 and still moves by 20 %; Levant's ideal CT-ST-SMC run is lost, and
#: Levant's ideal BS-ST-SMC run tracks but still falls 2-18x per halving (the tables do not
#: run Levant; listed because the study found it).
NOT_CONVERGED: set[tuple[str, str, str]] = {
    ("ct_stsmc", "ideal", "levant"),
    ("bs_stsmc", "ideal", "analytic"),
    ("bs_stsmc", "ideal", "filter"),
    ("bs_stsmc", "ideal", "levant"),
}

#: MSEp below this (rad^2; RMS 3e-8 rad) is at the numerical floor: two such values cannot be
#: ranked (the convergence study's floor).
MSE_FLOOR = 1e-15

#: Two values within this relative margin are a tie: a ranking between them is undecided.
TIE = 0.01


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
            c: _metrics(r)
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
            "stable": "stable" if worst.stable else "unstable",
        }
        # dt divides the period (linearize refuses a period that is not a multiple of dt):
        # at 21 Hz, 476 RK4 steps of 1.0004e-4 s rather than a rounded 1e-4.
        for label, period, dt in (("1khz", 1e-3, 1e-5), ("21hz", 1.0 / 21.0, 1.0 / 21.0 / 476)):
            radius = max(
                linearize(leg, law, reference, t=t, control_period=period, dt=dt).spectral_radius
                for t in instants
            )
            row[f"radius_{label}"] = radius
            row[f"stable_{label}"] = "stable" if radius < 1.0 else "unstable"
        rows.append(row)
    return pd.DataFrame.from_records(rows)


def _controller(setting: str, name: str) -> Any:
    kwargs = VARIANTS[setting].get(name, {})
    return ALL[name](**kwargs) if kwargs else ALL[name].paper()


def _realisation_key(res: SimulationResult) -> str:
    """``analytic`` / ``filter`` / ``levant`` from a result's realisation label."""
    label = res.realisation
    if "filter" in label:
        return "filter"
    if "Levant" in label:
        return "levant"
    return "analytic" if label else "-"


def _converged(res: SimulationResult, name: str) -> str:
    """``yes`` / ``not converged`` / ``n/a`` (sampled runs: the sample period, not dt, sets
    the answer) for one continuous-time run, from the convergence study's measured list."""
    if not res.continuous:
        return "n/a (sampled)"
    key = (name, res.condition, _realisation_key(res))
    return "not converged" if key in NOT_CONVERGED else "yes"


def _inline(comparison: pd.DataFrame) -> str:
    """The comparison as one Markdown table per metric group: controller, joint, status,
    converged, then ours | paper | ratio per metric with units in the headers."""
    df = comparison.copy()
    cols = ["controller", "joint", "status", "converged"]
    blocks = []
    for group in (METRIC_NAMES[:4], METRIC_NAMES[4:]):
        rows = []
        for (ctl, joint), sub in df.groupby(["controller", "joint"], sort=False):
            row: dict[str, Any] = {
                "controller": ctl,
                "joint": joint,
                "status": sub["status"].iloc[0],
                "converged": sub["converged"].iloc[0],
            }
            for m in group:
                r = sub[sub["metric"] == m].iloc[0]
                row[f"{m} ours [{METRIC_UNITS[m]}]"] = r["ours"]
                row[f"{m} paper [{METRIC_UNITS[m]}]"] = r["paper"]
                row[f"{m} ratio"] = r["ratio"]
            rows.append(row)
        table = pd.DataFrame.from_records(rows)
        blocks.append(_markdown(table[cols + [c for c in table.columns if c not in cols]], ".3g"))
    return "\n".join(blocks)


_STYLES = [("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"), ((0, (5, 1)), "v")]


def _figure(study: TableStudy, condition: str, setting: str, path: Path) -> None:
    """One panel per law and joint, reference dashed, the axis clipped to the reference's
    range and a run that leaves it (or fails) marked in its panel's title; a third column
    shows each law's torques (hip solid, knee dotted) against the 50 N m limit, so that
    chattering is visible."""
    from matplotlib.figure import Figure

    names = list(ALL)
    fig = Figure(figsize=(16, 2.3 * len(names) + 1.2))
    axes = fig.subplots(len(names), 3, sharex=True, squeeze=False)
    for i, name in enumerate(names):
        res = study.results[(condition, setting, name)]
        style, marker = _STYLES[i % len(_STYLES)]
        for j, joint in enumerate(JOINTS):
            ax = axes[i, j]
            ref = np.degrees(res.q_ref[:, j])
            q = np.degrees(res.q[:, j])
            ax.plot(res.t, ref, "k--", lw=1.3, label="reference")
            ax.plot(
                res.t,
                q,
                linestyle=style,
                marker=marker,
                markevery=max(1, len(res.t) // 12),
                ms=4,
                lw=1.0,
                color=f"C{i}",
                label=name,
            )
            span = max(float(np.ptp(ref)), 10.0)
            lo, hi = float(ref.min()) - 0.5 * span, float(ref.max()) + 0.5 * span
            ax.set_ylim(lo, hi)
            off = bool(np.any((q < lo) | (q > hi)) or not np.all(np.isfinite(q)))
            mse = float(_metrics(res).loc[joint, "mse_pos"])
            note = f"MSEp {mse:.2g} rad^2, {res.status}"
            if off:
                note += ", leaves the axis (clipped)"
            ax.set_title(f"{name}, {joint}: {note}", fontsize=8)
            ax.set_ylabel("[deg]")
            ax.grid(True, alpha=0.3)
        tax = axes[i, 2]
        tax.plot(res.t, res.u[:, 0], "-", lw=0.6, color=f"C{i}", label="hip")
        tax.plot(res.t, res.u[:, 1], ":", lw=0.9, color="0.3", label="knee")
        tax.axhline(50.0, color="r", lw=0.6, ls="--")
        tax.axhline(-50.0, color="r", lw=0.6, ls="--")
        tax.set_ylim(-55.0, 55.0)
        jumps = np.max(np.abs(np.diff(res.u[len(res.u) // 2 :], axis=0)), axis=0)
        tax.set_title(
            f"{name} torque [N m]; max jump/sample: hip {jumps[0]:.2g}, knee {jumps[1]:.2g}",
            fontsize=8,
        )
        tax.legend(loc="upper right", fontsize=6)
        tax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    handles = [axes[i, 0].get_lines()[1] for i in range(len(names))]  # the law's curve
    handles.insert(0, axes[0, 0].get_lines()[0])
    fig.legend(handles, ["reference", *names], loc="upper right", fontsize=8, ncol=6)
    settings = sorted({study.results[(condition, setting, n)].setting for n in names})
    title = f"Paper 001, {condition} condition, setting '{setting}'"
    fig.suptitle(title + "\n" + "; ".join(sorted(set(_short(x) for x in settings))), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=100)


def _short(setting: str) -> str:
    """A setting without the per-law realisation (the panels say which law is which)."""
    return setting.split(", order-")[0].split(", analytic")[0]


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
    # A run shared by several settings (same law, same keyword arguments, same timing) is run
    # once: PD+G and PID, and a cascade whose default is the variant's realisation.
    unique: dict[tuple[str, str, str], int] = {}
    runs: list[dict[str, Any]] = []
    where: dict[tuple[str, str, str], int] = {}
    for cond, setting, kwargs in jobs:
        for name in ALL:
            variant = VARIANTS.get(setting, {}).get(name, {})
            ident = (cond, repr(sorted(kwargs.items())), name + repr(sorted(variant.items())))
            if ident not in unique:
                unique[ident] = len(runs)
                runs.append(
                    {
                        "plant": leg,
                        "controller": _controller(setting, name)
                        if setting in VARIANTS
                        else ALL[name].paper(),
                        "reference": reference,
                        "duration": T,
                        "condition": cond,
                        **kwargs,
                    }
                )
            where[(cond, setting, name)] = unique[ident]
    # All runs at once, in parallel in Rust; results do not depend on the thread count.
    with tqdm(total=1, desc=f"paper 001 tables ({len(runs)} runs)", disable=not progress) as bar:
        outs = simulate_batch(runs)
        for key, idx in where.items():
            study.results[key] = outs[idx]
        bar.update()
    for condition, setting, _ in jobs:
        comparisons = []
        for name in ALL:
            res = study.results[(condition, setting, name)]
            cmp = compare_with_paper(_metrics(res), paper_rows(TABLES[condition], name))
            cmp.insert(0, "controller", name)
            cmp.insert(1, "setting", res.setting)
            cmp.insert(2, "status", res.status)
            cmp.insert(3, "converged", _converged(res, name))
            comparisons.append(cmp)
        table = pd.concat(comparisons, ignore_index=True)
        study.comparisons[(condition, setting)] = table
        stem = TABLES[condition] + ("" if condition == "hardware_like" else f"_{setting}")
        if condition == "hardware_like":
            stem = "table7_hardware_like"
        csv = out_dir / f"{stem}.csv"
        md = out_dir / f"{stem}.md"
        table.to_csv(csv, index=False)
        md.write_text(_table_markdown(table, condition, setting, T))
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


def _table_markdown(table: pd.DataFrame, condition: str, setting: str, T: float) -> str:
    return (
        f"# Paper 001 {TABLES[condition].capitalize()} ({condition}, setting `{setting}`)\n\n"
        "Settings: "
        + "; ".join(sorted(set(table["setting"])))
        + f". Metrics over {T:g} s from a state on the reference; each run's status"
        " (`res.status`) and whether its setting converged in dt are printed beside its"
        " numbers.\n\n" + _inline(table)
    )


_METRICS_CACHE: dict[int, tuple[SimulationResult, pd.DataFrame]] = {}


def _metrics(res: SimulationResult) -> pd.DataFrame:
    """A run's metrics (computed once per result); NaN when the result refuses them (a failed
    run: its status, printed beside the numbers, says why)."""
    hit = _METRICS_CACHE.get(id(res))
    if hit is not None and hit[0] is res:
        return hit[1]
    try:
        m = res.metrics()
    except (ValueError, RuntimeError):
        m = pd.DataFrame(np.nan, index=list(JOINTS), columns=list(METRIC_NAMES))
    _METRICS_CACHE[id(res)] = (res, m)
    return m


def _value(study: TableStudy, condition: str, setting: str, ctl: str, joint: str, m: str) -> float:
    return float(_metrics(study.results[(condition, setting, ctl)]).loc[joint, m])


def claim_verdicts(study: TableStudy, setting: str) -> dict[str, str]:
    """The paper's qualitative claims (sections 3-4) on our runs, each as a verdict of
    :func:`exoctl.studies._report.verdict`: ``undecided (reason)`` when a run it rests on did
    not complete or did not converge, or when a ranking is a tie (within :data:`TIE`)."""

    def res(condition: str, ctl: str) -> SimulationResult:
        s = "hardware_like" if condition == "hardware_like" else setting
        return study.results[(condition, s, ctl)]

    def v(condition: str, ctl: str, joint: str, metric: str) -> float:
        s = "hardware_like" if condition == "hardware_like" else setting
        return _value(study, condition, s, ctl, joint, metric)

    def doubt(pairs: list[tuple[str, str]]) -> str:
        """Why runs cannot decide: not completed or not converged (empty when they can)."""
        bad = []
        for condition, ctl in pairs:
            r = res(condition, ctl)
            if r.status != "completed":
                bad.append(f"{ctl} {condition} {r.status}")
            elif _converged(r, ctl) == "not converged":
                bad.append(f"{ctl} {condition} not converged in dt")
        return ", ".join(bad)

    def ranked(condition: str, joint: str, metric: str, claimed: str, largest: bool) -> str:
        values = {c: abs(v(condition, c, joint, metric)) for c in ALL}
        order = sorted(values, key=values.__getitem__, reverse=largest)
        first, second = order[0], order[1]
        why = doubt([(condition, first), (condition, second), (condition, claimed)])
        if why:
            return verdict(None, why)
        a, b = values[first], values[second]
        if metric.startswith("mse") and max(a, b) < MSE_FLOOR:
            return verdict(
                None,
                f"both at the numerical floor: {first} {a:.3g}, {second} {b:.3g} rad^2"
                f" < {MSE_FLOOR:g}",
            )
        if abs(a - b) <= TIE * max(a, b):
            return verdict(None, f"tie: {first} {a:.4g} vs {second} {b:.4g} (ratio {b / a:.4f})")
        return verdict(first == claimed, f"{first} {a:.3g}, then {second} {b:.3g}")

    def flips(ctl: str) -> float:
        r = study.results[("ideal", setting, ctl)]
        u = r.u[len(r.u) // 2 :]
        return float(np.max(np.mean(np.sign(u[1:]) * np.sign(u[:-1]) < 0, axis=0)))

    def ratio(ctl: str, joint: str) -> float:
        return v("nonideal", ctl, joint, "mse_pos") / v("ideal", ctl, joint, "mse_pos")

    def simple(holds: bool, pairs: list[tuple[str, str]], detail: str) -> str:
        why = doubt(pairs)
        return verdict(None, why) if why else verdict(holds, detail)

    pd_r = ratio("pd_gravity", "knee")
    bs_r = [ratio("bs_stsmc", j) for j in JOINTS]
    paper_hip = {c: float(paper_rows("table5", c).loc["hip", "peak_torque"]) for c in ALL}
    hip_ratio = {
        c: v("ideal", c, "hip", "peak_torque") / paper_hip[c] for c in ("pd_gravity", "pid")
    }
    jerk = [ranked(c, "knee", "jerk_index", "ct_smc", True) for c in ("ideal", "nonideal")]
    hw_mse = [ranked("hardware_like", j, "mse_pos", "bs_stsmc", False) for j in JOINTS]
    both = ("ideal", "nonideal")
    return {
        "ideal: CT-ST-SMC has the lowest hip MSEp": ranked(
            "ideal", "hip", "mse_pos", "ct_stsmc", False
        ),
        "nonideal: PD+G knee MSEp grows > 10x": simple(
            pd_r > 10, [(c, "pd_gravity") for c in both], f"{pd_r:.3g}x"
        ),
        "nonideal: BS-ST-SMC MSEp changes < 2x at both joints": simple(
            all(0.5 < r < 2 for r in bs_r),
            [(c, "bs_stsmc") for c in both],
            "hip {:.3g}x, knee {:.3g}x".format(*bs_r),
        ),
        "CT-SMC has the largest knee jerk index (both conditions)": _all_of(jerk),
        "CT-ST-SMC and BS-ST-SMC torques are continuous (sign flips < 1 % of samples)": simple(
            all(flips(c) < 0.01 for c in ("ct_stsmc", "bs_stsmc")),
            [("ideal", "ct_stsmc"), ("ideal", "bs_stsmc")],
            f"CT-ST-SMC {flips('ct_stsmc'):.2%}, BS-ST-SMC {flips('bs_stsmc'):.2%}",
        ),
        "SMC-family controllers reach 50 N m": simple(
            all(
                v("ideal", c, j, "peak_torque") >= 49.99
                for c in ("ct_smc", "ct_stsmc", "bs_stsmc")
                for j in JOINTS
            ),
            [("ideal", c) for c in ("ct_smc", "ct_stsmc", "bs_stsmc")],
            ", ".join(
                f"{c} {max(v('ideal', c, j, 'peak_torque') for j in JOINTS):.3g} N m"
                for c in ("ct_smc", "ct_stsmc", "bs_stsmc")
            ),
        ),
        "PD+G and PID hip peak torques within 2x of the paper": simple(
            all(0.5 <= r <= 2.0 for r in hip_ratio.values()),
            [("ideal", "pd_gravity"), ("ideal", "pid")],
            ", ".join(f"{c} ratio {r:.3g}" for c, r in hip_ratio.items()),
        ),
        "hardware-like: BS-ST-SMC lowest MSEp at both joints": _all_of(hw_mse),
        "hardware-like: BS-ST-SMC lowest knee phase lag": ranked(
            "hardware_like", "knee", "phase_lag_deg", "bs_stsmc", False
        ),
        "hardware-like: PID phase lag > 10 deg at both joints": simple(
            all(abs(v("hardware_like", "pid", j, "phase_lag_deg")) > 10 for j in JOINTS),
            [("hardware_like", "pid")],
            ", ".join(
                f"{j} {v('hardware_like', 'pid', j, 'phase_lag_deg'):.3g} deg" for j in JOINTS
            ),
        ),
    }


def _all_of(parts: list[str]) -> str:
    """The verdict of a conjunction of verdicts: does not hold if one does not, undecided if
    one is undecided, else holds; the reasons joined."""
    reasons = "; ".join(p.split("(", 1)[1].rstrip(")") for p in parts if "(" in p)
    if any(p.startswith("does not hold") for p in parts):
        return verdict(False, reasons)
    if any(p.startswith("undecided") for p in parts):
        return verdict(None, reasons)
    return verdict(True, reasons)


def claims(study: TableStudy, setting: str) -> dict[str, bool | None]:
    """:func:`claim_verdicts` as ``True`` (holds), ``False`` (does not hold) or ``None``
    (undecided)."""
    out: dict[str, bool | None] = {}
    for name, word in claim_verdicts(study, setting).items():
        out[name] = None if word.startswith("undecided") else word.startswith("holds")
    return out


HARDWARE_CLAIMS = "hardware-like:"


def claims_report(study: TableStudy) -> str:
    lines = [
        "# Paper 001: the paper's claims under our simulation\n",
        "Verdicts: holds / does not hold / undecided (reason); a ranking within"
        f" {TIE:.0%} is a tie (undecided). Each table prints every run's status and whether"
        " its continuous-time setting converged in dt (docs/assumptions.md H; the convergence"
        " study: `python -m exoctl convergence`).\n",
        "\n## Claims per setting and realisation (Tables 5 and 6)\n",
    ]
    per = {s: claim_verdicts(study, s) for s in SETTINGS}
    names = [n for n in per["continuous"] if not n.startswith(HARDWARE_CLAIMS)]
    header = "| claim | " + " | ".join(f"`{s}`" for s in SETTINGS) + " |"
    lines += [header, "|" + "---|" * (len(SETTINGS) + 1)]
    for n in names:
        lines.append(f"| {n} | " + " | ".join(per[s][n] for s in SETTINGS) + " |")
    lines.append("\nSettings:\n")
    for s in SETTINGS:
        lines.append(
            f"- `{s}`: "
            + "; ".join(sorted({study.results[(c, s, n)].setting for c in ("ideal",) for n in ALL}))
        )
    lines.append("\n## Hardware-like claims (Table 7)\n")
    for n, word in per["continuous"].items():
        if n.startswith(HARDWARE_CLAIMS):
            lines.append(f"- {n}: {word}")
    for condition, setting in study.comparisons:
        title = TABLES[condition].capitalize()
        lines.append(f"\n## {title}, {condition}, setting `{setting}`\n")
        lines.append(_inline(study.comparisons[(condition, setting)]))
    if study.stability is not None:
        lines.append("\n## Stability with Table 4's gains\n")
        lines.append(_markdown(study.stability))
    lines.append(
        "\nWhy claims fail where they do is discussed in docs/assumptions.md (A7, A8, B1-B7,"
        " H): PD+G and PID are unstable as published; every law is unstable sampled at 1 kHz"
        " or 21 Hz with Table 4's gains (spectral radii above); in continuous time CT-SMC and"
        " BS-ST-SMC track almost perfectly (far better than Table 5), and CT-ST-SMC tracks"
        " once its q_m^des derivatives are realised by a command filter (its analytic jets"
        " differentiate |s|^(1/2) sign(s), ill-posed at s = 0).\n"
    )
    return "\n".join(lines)
