"""Paper 001: the SEA leg under PD+G (section 2.4.1, Table 5) and its stability.

Run ``python -m exoctl paper001 --out out`` (or the README's main command). Writes, in
``<out>/paper001/``:

- ``pd_gravity_table5.csv`` / ``.md``: the seven metrics per joint over the first gait cycle,
  next to Table 5's PD+G rows, with the ratio ours / paper;
- ``pd_gravity_tracking.png``: reference vs actual hip and knee angles, errors and torques;
- ``pd_gravity_stability.md`` and ``pd_gravity_growth.png``: the closed-loop eigenvalues with
  Table 4's gains, the hip Kd range that is stable, the growth of the unstable motor-spring
  mode over ten cycles, and the motor-damping option that removes it;
- ``REPORT.md``: what holds, what does not, and why.

The choices behind every number are in ``docs/assumptions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from exoctl import GaitReference, SeaLeg, linearize, simulate
from exoctl.controllers import PdGravity
from exoctl.data import paper001_table
from exoctl.metrics import METRIC_NAMES
from exoctl.simulation import JOINTS, SimulationResult
from exoctl.studies._report import markdown_table as _markdown
from exoctl.studies._report import verdict

__all__ = [
    "PAPER_COLUMNS",
    "paper_rows",
    "Paper001PdGravity",
    "compare_with_paper",
    "eigen_scan",
    "run_pd_gravity",
    "stable_kd_range",
]

#: Our metric names -> Table 5/6/7 column names.
PAPER_COLUMNS = {
    "mse_pos": "mse_pos_rad2",
    "mse_vel": "mse_vel_rad2_s2",
    "peak_error": "peak_error_rad",
    "jerk_index": "jerk_index",
    "peak_torque": "peak_torque_nm",
    "peak_power": "peak_power_w",
    "phase_lag_deg": "phase_lag_deg",
}

DT = 1e-3


def paper_rows(table: str, controller: str) -> pd.DataFrame:
    """A controller's rows of one of paper 001's metric tables, indexed by joint, with our
    metric names as columns."""
    df = paper001_table(table)
    rows = df[df["controller"] == controller].set_index("joint")
    return rows[[PAPER_COLUMNS[m] for m in METRIC_NAMES]].set_axis(list(METRIC_NAMES), axis=1)


def compare_with_paper(ours: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """Long table: one row per (joint, metric) with ours, paper and ours / paper."""
    records = []
    for joint in JOINTS:
        for metric in METRIC_NAMES:
            o = float(ours.loc[joint, metric])
            p = float(paper.loc[joint, metric])
            ratio = o / p if p != 0.0 else float("nan")
            records.append(
                {"joint": joint, "metric": metric, "ours": o, "paper": p, "ratio": ratio}
            )
    return pd.DataFrame.from_records(records)


def eigen_scan(
    leg: SeaLeg, controller: PdGravity, reference: GaitReference, points: int = 12
) -> pd.DataFrame:
    """Dominant closed-loop eigenvalue at ``points`` instants spread over one gait cycle."""
    rows = []
    for t in np.linspace(0.0, reference.period, points, endpoint=False):
        lin = linearize(leg, controller, reference, t=float(t))
        rows.append(
            {
                "t": float(t),
                "max_real": lin.max_real,
                "frequency_hz": lin.dominant_frequency_hz,
                "eigenvalue": lin.eigenvalues[0],
            }
        )
    return pd.DataFrame.from_records(rows)


def _max_real(leg: SeaLeg, reference: GaitReference, kp, kd, motor_damping=0.0) -> float:
    c = PdGravity(kp=kp, kd=kd, motor_damping=motor_damping, model=leg)
    return float(eigen_scan(leg, c, reference, points=6)["max_real"].max())


def stable_kd_range(
    leg: SeaLeg, reference: GaitReference, kp_hip: float, kd_knee: float, kp_knee: float
) -> tuple[float, float]:
    """The interval of hip Kd for which the linearised loop is stable along the reference,
    found by a scan (0 to 2 N m s/rad, step 0.01) refined by bisection at both ends."""
    grid = np.round(np.arange(0.0, 2.0001, 0.01), 10)
    stable = [_max_real(leg, reference, (kp_hip, kp_knee), (k, kd_knee)) < 0 for k in grid]
    if not any(stable):
        return (float("nan"), float("nan"))
    idx = np.flatnonzero(stable)
    lo_i, hi_i = int(idx[0]), int(idx[-1])

    def bisect(a: float, b: float, stable_at_a: bool) -> float:
        for _ in range(30):
            m = 0.5 * (a + b)
            s = _max_real(leg, reference, (kp_hip, kp_knee), (m, kd_knee)) < 0
            if s == stable_at_a:
                a = m
            else:
                b = m
        return 0.5 * (a + b)

    lo = grid[lo_i] if lo_i == 0 else bisect(grid[lo_i], grid[lo_i - 1], True)
    hi = grid[hi_i] if hi_i == len(grid) - 1 else bisect(grid[hi_i], grid[hi_i + 1], True)
    return (float(lo), float(hi))


def _per_cycle(result: SimulationResult, period: float) -> pd.DataFrame:
    cycles = int(round((result.t[-1] - result.t[0]) / period))
    rows = []
    for k in range(cycles):
        w = result.window(k * period, (k + 1) * period)
        rows.append(
            {
                "cycle": k + 1,
                "hip_mse_pos": float(np.mean(w.error[:, 0] ** 2)),
                "knee_mse_pos": float(np.mean(w.error[:, 1] ** 2)),
                "hip_max_motor_speed": float(np.max(np.abs(w.qdm[:, 0]))),
                "hip_peak_torque": float(np.max(np.abs(w.u[:, 0]))),
            }
        )
    return pd.DataFrame.from_records(rows)


@dataclass
class Paper001PdGravity:
    """Everything the PD+G study computed (also written to disk)."""

    result: SimulationResult
    metrics: pd.DataFrame
    comparison: pd.DataFrame
    clinical_comparison: pd.DataFrame
    eigen: pd.DataFrame
    kd_range: tuple[float, float]
    growth: pd.DataFrame
    damped_growth: pd.DataFrame
    motor_damping: float
    files: list[Path] = field(default_factory=list)


def run_pd_gravity(
    out: str | Path = "out", cycles: int = 10, progress: bool = True
) -> Paper001PdGravity:
    """Run the PD+G part of paper 001 and write its tables, figures and report."""
    out_dir = Path(out) / "paper001"
    out_dir.mkdir(parents=True, exist_ok=True)
    leg = SeaLeg.paper()
    reference = GaitReference.paper()
    period = reference.period
    controller = PdGravity.paper()
    steps = tqdm(total=6, desc="paper 001 PD+G", disable=not progress)

    # 1. One gait cycle from a state on the reference: the window Table 5 can be compared on.
    result = simulate(leg, controller, reference, duration=period, dt=DT)
    metrics = result.metrics()
    comparison = compare_with_paper(metrics, paper_rows("table5", "pd_gravity"))
    steps.update()

    # 2. The same with clinical angles fed to the model unmapped (see assumptions).
    clinical_ref = GaitReference.paper(convention="clinical")
    clinical = simulate(leg, controller, clinical_ref, duration=period, dt=DT)
    clinical_comparison = compare_with_paper(clinical.metrics(), paper_rows("table5", "pd_gravity"))
    steps.update()

    # 3. Linear stability along the reference, and the stable hip Kd interval.
    eigen = eigen_scan(leg, controller, reference)
    kp, kd = controller.kp, controller.kd
    kd_range = stable_kd_range(leg, reference, float(kp[0]), float(kd[1]), float(kp[1]))
    steps.update()

    # 4. Ten cycles with Table 4's gains: the unstable mode grows.
    long_run = simulate(leg, controller, reference, duration=cycles * period, dt=DT)
    growth = _per_cycle(long_run, period)
    steps.update()

    # 5. The motor-damping option: the smallest of a few round values that stabilises the loop.
    motor_damping = next(
        (
            d
            for d in (0.05, 0.1, 0.2, 0.5, 1.0)
            if _max_real(leg, reference, kp, kd, motor_damping=d) < 0.0
        ),
        float("nan"),
    )
    damped = PdGravity(kp=kp, kd=kd, motor_damping=motor_damping, model=leg)
    damped_run = simulate(leg, damped, reference, duration=cycles * period, dt=DT)
    damped_growth = _per_cycle(damped_run, period)
    steps.update()

    # 6. Files.
    files = []
    table_csv = out_dir / "pd_gravity_table5.csv"
    comparison.to_csv(table_csv, index=False)
    table_md = out_dir / "pd_gravity_table5.md"
    table_md.write_text(
        "# Paper 001, Table 5, PD+G: ours (first gait cycle) vs the paper\n\n"
        f"Integrator {result.integrator}, dt = {DT} s, controller every {result.control_period}"
        f" s, gait period {period} s, Table 2 leg, Table 4 gains.\n\n"
        + _markdown(_comparison_table(comparison))
    )
    result.plot(
        out_dir / "pd_gravity_tracking.png",
        title="Paper 001, PD+G (Table 4 gains), ideal conditions, first gait cycle",
    )
    files += [table_csv, table_md, out_dir / "pd_gravity_tracking.png"]
    _plot_growth(growth, damped_growth, motor_damping, out_dir / "pd_gravity_growth.png")
    files.append(out_dir / "pd_gravity_growth.png")
    stability_md = out_dir / "pd_gravity_stability.md"
    stability_md.write_text(
        _stability_text(eigen, kd_range, float(kd[0]), growth, damped_growth, motor_damping)
    )
    files.append(stability_md)
    study = Paper001PdGravity(
        result=result,
        metrics=metrics,
        comparison=comparison,
        clinical_comparison=clinical_comparison,
        eigen=eigen,
        kd_range=kd_range,
        growth=growth,
        damped_growth=damped_growth,
        motor_damping=motor_damping,
        files=files,
    )
    report = out_dir / "REPORT.md"
    report.write_text(_report_text(study))
    files.append(report)
    steps.update()
    steps.close()
    return study


def _plot_growth(
    growth: pd.DataFrame, damped: pd.DataFrame, motor_damping: float, path: Path
) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4))
    axes = fig.subplots(1, 2)
    axes[0].semilogy(growth["cycle"], growth["hip_mse_pos"], "o-", label="hip, eq. (5)")
    axes[0].semilogy(growth["cycle"], growth["knee_mse_pos"], "s-", label="knee, eq. (5)")
    axes[0].semilogy(
        damped["cycle"], damped["hip_mse_pos"], "o--", label=f"hip, D_m = {motor_damping}"
    )
    axes[0].semilogy(
        damped["cycle"], damped["knee_mse_pos"], "s--", label=f"knee, D_m = {motor_damping}"
    )
    axes[0].axhline(1.09e-6, color="gray", lw=0.8, ls=":", label="Table 5 hip")
    axes[0].set_xlabel("gait cycle")
    axes[0].set_ylabel("MSEp per cycle [rad^2]")
    axes[0].legend(fontsize=8)
    axes[1].semilogy(growth["cycle"], growth["hip_max_motor_speed"], "o-", label="eq. (5)")
    axes[1].semilogy(
        damped["cycle"], damped["hip_max_motor_speed"], "o--", label=f"D_m = {motor_damping}"
    )
    axes[1].set_xlabel("gait cycle")
    axes[1].set_ylabel("hip max |q_m'| [rad/s]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("PD+G with Table 4 gains: growth of the motor-spring mode")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _eigen_table(eigen: pd.DataFrame) -> pd.DataFrame:
    """The eigen scan with the dominant eigenvalue as real numbers: its real part, its
    frequency and the e-folding (growth) time ``1 / real part``."""
    lam = eigen["eigenvalue"].to_numpy(dtype=complex)
    return pd.DataFrame(
        {
            "t [s]": eigen["t"].to_numpy(dtype=float),
            "real part [1/s]": lam.real,
            "imaginary part [rad/s]": np.abs(lam.imag),
            "frequency [Hz]": eigen["frequency_hz"].to_numpy(dtype=float),
            "e-folding time [s]": np.where(lam.real > 0, 1.0 / np.abs(lam.real), np.inf),
        }
    )


_GROWTH_COLUMNS = {
    "cycle": "cycle",
    "hip_mse_pos": "hip MSEp [rad^2]",
    "knee_mse_pos": "knee MSEp [rad^2]",
    "hip_max_motor_speed": "hip max motor speed [rad/s]",
    "hip_peak_torque": "hip peak torque [N m]",
}


def _stability_text(
    eigen: pd.DataFrame,
    kd_range: tuple[float, float],
    kd_hip: float,
    growth: pd.DataFrame,
    damped: pd.DataFrame,
    motor_damping: float,
) -> str:
    worst_i = int(eigen["max_real"].to_numpy(dtype=float).argmax())
    max_real = float(eigen["max_real"].iloc[worst_i])
    freq = float(eigen["frequency_hz"].iloc[worst_i])
    stable = max_real < 0
    growth_text = (
        f"it grows by a factor e every {1 / max_real:.2f} s"
        if not stable
        else f"it decays by a factor e every {1 / abs(max_real):.2f} s"
    )
    return (
        "# PD+G (eq. (5), Table 4 gains) on the Table 2 leg: linear stability\n\n"
        "Continuous-time closed-loop Jacobian (central differences) at 12 instants of the gait"
        " cycle; the dominant eigenvalue (largest real part) of each, its frequency and its"
        " e-folding time (inf: decaying):\n\n"
        + _markdown(_eigen_table(eigen), ".4g")
        + f"\nLargest real part {max_real:+.3f} 1/s, at {freq:.1f} Hz: the loop is "
        + ("stable" if stable else "**unstable** as published")
        + f" ({growth_text}).\n\n"
        f"Stable hip Kd interval (other gains as Table 4): {kd_range[0]:.3f} .. {kd_range[1]:.3f}"
        f" N m s/rad; Table 4 has {kd_hip}.\n\n"
        "Per gait cycle with Table 4's gains (eq. (5) as written):\n\n"
        + _markdown(growth.rename(columns=_GROWTH_COLUMNS), ".4g")
        + f"\nWith the motor-damping option D_m = {motor_damping} N m s/rad (not in the paper):\n\n"
        + _markdown(damped.rename(columns=_GROWTH_COLUMNS), ".4g")
    )


#: Units of the seven metrics (Table 5's columns).
METRIC_UNITS = {
    "mse_pos": "rad^2",
    "mse_vel": "rad^2/s^2",
    "peak_error": "rad",
    "jerk_index": "rad^2/s^5",
    "peak_torque": "N m",
    "peak_power": "W",
    "phase_lag_deg": "deg",
}

#: Within this factor of the paper a metric is of the same order of magnitude.
ORDER = 10.0


def _comparison_table(comparison: pd.DataFrame) -> pd.DataFrame:
    """Ours | paper | ratio with the metric's unit, and whether it is within 10x."""
    return pd.DataFrame(
        {
            "joint": comparison["joint"],
            "metric": comparison["metric"],
            "unit": [METRIC_UNITS[m] for m in comparison["metric"]],
            "ours": comparison["ours"],
            "paper": comparison["paper"],
            "ratio": comparison["ratio"],
        }
    )


def _band_share(result: SimulationResult, joint: int, band: tuple[float, float]) -> float:
    """Fraction of the velocity error's mean square within ``band`` (Hz)."""
    e = result.qd_ref[:, joint] - result.qd[:, joint]
    spectrum = np.abs(np.fft.rfft(e)) ** 2
    freq = np.fft.rfftfreq(len(e), d=float(np.mean(np.diff(result.t))))
    return float(spectrum[(freq >= band[0]) & (freq <= band[1])].sum() / spectrum.sum())


def _dominant_frequency(result: SimulationResult, joint: int) -> float:
    """The strongest frequency (Hz, DC excluded) of the velocity error."""
    e = result.qd_ref[:, joint] - result.qd[:, joint]
    spectrum = np.abs(np.fft.rfft(e)) ** 2
    freq = np.fft.rfftfreq(len(e), d=float(np.mean(np.diff(result.t))))
    return float(freq[1 + int(np.argmax(spectrum[1:]))])


def _far_off_reason(s: Paper001PdGravity, joint: str, metric: str, ratio: float) -> str:
    """Why a metric is more than 10x from Table 5, from our numbers (or that we do not know)."""
    j = JOINTS.index(joint)
    paper = float(s.comparison.set_index(["joint", "metric"]).loc[(joint, metric), "paper"])
    ours = float(s.metrics.loc[joint, metric])
    if metric == "jerk_index":
        exponent = int(np.floor(np.log10(abs(paper))))
        other = paper / 10.0 ** (2 * exponent)
        return (
            "the printed exponents lost their signs (docs/assumptions.md A5): read as "
            f"{paper:.2g} the ratio is {ratio:.2g}, read as {other:.2g} it is "
            f"{ours / other:.2g}; a smooth 6.2 s gait's jerk is about 1 rad/s^3, so values "
            "near 1e5-1e7 rad^2/s^5 need a noisier or faster signal"
        )
    if metric == "mse_vel":
        f_dom = _dominant_frequency(s.result, j)
        lam = linearize(SeaLeg.paper(), PdGravity.paper(), GaitReference.paper()).eigenvalues
        mode = lam[int(np.argmin(np.abs(np.abs(lam.imag) / (2 * np.pi) - f_dom)))]
        zeta = -mode.real / abs(mode)
        share = _band_share(s.result, j, (0.5 * f_dom, 1.5 * f_dom))
        return (
            f"{100 * share:.0f} % of our velocity error's mean square is near {f_dom:.1f} Hz: "
            f"the loop's lightly damped pair at {abs(mode.imag) / (2 * np.pi):.1f} Hz (damping "
            f"ratio {zeta:.3f}; Table 4's knee Kd is 0) rings in the link velocity; at that "
            f"frequency an error weighs (2 pi f)^2 = {(2 * np.pi * f_dom) ** 2:.0f} times more "
            "in MSEv than in MSEp, which stays within 10x"
        )
    if metric == "phase_lag_deg":
        samples = paper / 360.0 * GaitReference.paper().period / DT
        if abs(samples - round(samples)) < 0.01 and abs(ours) < abs(paper):
            ours_ms = ours / 360.0 * GaitReference.paper().period * 1e3
            return (
                f"the paper's lag is a whole number of {DT * 1e3:g} ms samples "
                f"({samples:.2f}, {samples * DT * 1e3:.0f} ms); ours, refined below a sample "
                f"(docs/assumptions.md A5), is {ours_ms:.2f} ms: the paper's loop had a delay "
                "of whole samples that ours (ideal, no delay) does not; not explained further"
            )
    return "not explained by our checks (docs/assumptions.md A5-A7 list the choices)"


def _report_text(s: Paper001PdGravity) -> str:
    c = s.comparison.set_index(["joint", "metric"])
    cc = s.clinical_comparison.set_index(["joint", "metric"])
    lines = ["# Paper 001: PD+G on the SEA leg, reproduced\n"]
    lines.append(
        "Simulation: Table 2 leg, Table 4 PD+G gains, Winter gait fitted with 6 harmonics over"
        " a 6.2 s cycle (horizontal angle convention), RK4 at dt = 1 ms, controller every step,"
        " +-50 N m saturation; metrics over the first gait cycle from a state on the"
        " reference.\n"
    )
    lines.append("## Table 5 (PD+G rows): ours, the paper's, ours / paper\n")
    lines.append(_markdown(_comparison_table(s.comparison)))
    checks = []
    for joint in JOINTS:
        for metric in METRIC_NAMES:
            r = float(c.loc[(joint, metric), "ratio"])
            within = bool(np.isfinite(r) and 1 / ORDER <= r <= ORDER)
            why = "" if within else _far_off_reason(s, joint, metric, r)
            checks.append(
                {
                    "joint": joint,
                    "metric": metric,
                    "ratio": r,
                    "verdict": verdict(within),
                    "why far off": why,
                }
            )
    held = sum(ch["verdict"] == verdict(True) for ch in checks)
    lines.append(
        f"\n## Order of magnitude: every metric within {ORDER:g}x of Table 5 ({held} of "
        f"{len(checks)} hold)\n"
    )
    lines.append(_markdown(pd.DataFrame(checks), ".3g"))
    lines.append(
        "\n## The angle convention\n\n"
        "With clinical angles fed to eq. (4) unmapped (thigh near horizontal), the hip peak torque"
        f" is {cc.loc[('hip', 'peak_torque'), 'ours']:.3g} N m against the paper's"
        f" {cc.loc[('hip', 'peak_torque'), 'paper']:.4g} N m (ratio"
        f" {cc.loc[('hip', 'peak_torque'), 'ratio']:.3g}); with the mapped (hanging) leg it is"
        f" {c.loc[('hip', 'peak_torque'), 'ours']:.3g} N m. The paper's PD+G hip torque exceeds"
        " the gravity torque a hanging Table 2 leg can produce at any gait angle, so its"
        " simulation most likely used unmapped angles; both are offered (GaitReference"
        " convention='horizontal' | 'clinical').\n"
    )
    worst = float(s.eigen["max_real"].max())
    lines.append(
        "\n## Stability as published\n\n"
        f"| claim | verdict |\n|---|---|\n"
        f"| PD+G with Table 4's gains is stable on the Table 2 leg (linearised) |"
        f" {verdict(worst < 0, f'largest real part {worst:+.3f} 1/s')} |\n\n"
        f"The linearised loop has a dominant pair with real part {worst:+.3f} 1/s at"
        f" {s.eigen['frequency_hz'].iloc[0]:.1f} Hz (the motor-spring mode): eq. (5) with Table"
        " 4's hip Kd is unstable on the Table 2 leg. The stable hip Kd interval is"
        f" {s.kd_range[0]:.3f} .. {s.kd_range[1]:.3f} N m s/rad (Table 4: 0.8808). Started on"
        " the reference the mode is barely excited, so the first cycle still tracks at Table 5's"
        " level; it then grows by about e every "
        f"{1 / worst:.1f} s: hip MSEp per cycle {s.growth['hip_mse_pos'].iloc[0]:.3g} (cycle 1)"
        f" -> {s.growth['hip_mse_pos'].iloc[-1]:.3g} rad^2 (cycle {len(s.growth)}). Table 5's"
        f" numbers can be compared over the first {_comparable_cycles(s.growth)} cycle(s)"
        f" ({_comparable_cycles(s.growth) * 6.2:.1f} s; after that the hip MSEp per cycle is"
        " more than 10x Table 5's); this study compares on the first."
        f" The motor-damping option D_m = {s.motor_damping} N m s/rad (not in the paper) makes"
        f" the loop stable: hip MSEp per cycle stays at {s.damped_growth['hip_mse_pos'].max():.3g}"
        " rad^2 over all cycles. See pd_gravity_stability.md and pd_gravity_growth.png.\n"
    )
    return "\n".join(lines)


def _comparable_cycles(growth: pd.DataFrame) -> int:
    within = growth["hip_mse_pos"] <= 10 * 1.09e-6
    return int(np.argmin(within.to_numpy())) if not within.all() else len(growth)
