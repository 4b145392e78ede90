"""Allocation step timing for paper 000 (issue 5), everything in one run.

1. The Rust core alone: ``cargo bench -p exo-core --bench allocation`` (median, 99th
   percentile, worst case, heap allocations per allocation), its table printed as is.
2. From Python, on the same sequence of knee allocations (horizons 10, 20, 40): exoctl's
   ``MpcAllocator`` (Clarabel SQP, Clarabel frozen-fatigue QP, the same two with exoctl's
   interior-point method ``solver="interior"``, Table 1 gradient); the same
   frozen-fatigue QPs (exported by exoctl after each step) re-solved with the PyPI ``clarabel``
   package (built once, ``update`` per step) and with ``osqp`` (built once, warm-started); and a
   plain NumPy implementation of the Table 1 gradient method.

3. The worst cases of exoctl's solvers, told apart: each call's wall time and the calling
   thread's CPU time (``time.thread_time``) around it, so that a call the machine paused (wall
   far above CPU) is not mistaken for a slow solve; the interior-point iterations of the
   slowest call and the most any call took.
4. The binding's own cost per call: ``MpcAllocator.step`` on a trivial problem (horizon 1,
   zero gains: the gradient vanishes at the warm start, no iteration), which is the argument
   conversion, the call and the result object around a negligible core.

Medians and 99th percentiles in microseconds; the machine is noisy, compare ratios. Writes
``out/bench/allocation.md``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp
from _common import cargo_bench, write_report

from exoctl.allocation import AllocationSettings, MpcAllocator
from exoctl.hybrid import HybridSitToStand

DT = 0.05


def sequence(exo: HybridSitToStand, h: int, steps: int) -> list[dict]:
    """The Rust bench's knee sequence: demand and gains drift, fatigue falls, activation
    follows the previous stimulation (filled in by the caller)."""
    p = exo.params()
    out = []
    for step in range(steps):
        t = (step + np.arange(1, h + 1)) * DT
        phase = (t / 6.0) % 1.0
        theta = -1.57 + 1.5 * np.sin(np.pi * phase)
        demand = 40.0 + 80.0 * (1.0 - phase) * np.abs(np.cos(2 * np.pi * phase))
        gains = []
        for m in range(2):
            z = (theta - p["optimal_angle"][m]) / p["angle_width"][m]
            v = -p["direction"][m] * 0.3 / p["max_speed"][m]
            fv = max(0.54 * np.arctan(5.69 * v + 0.51) + 0.745, 0.0)
            gains.append(p["peak_torque"][m] * np.exp(-(z**2)) * fv)
        out.append({"demand": demand, "gains": np.array(gains)})
    return out


class NumpyTable1:
    """Plain NumPy/Python Table 1 method on the same discrete problem (the baseline)."""

    def __init__(self, exo: HybridSitToStand, h: int, s: AllocationSettings) -> None:
        p = exo.params()
        self.h = h
        self.alpha = np.exp(-DT / np.array(p["t_activation"][:2]))
        self.t_fat = np.array(p["t_fatigue"][:2])
        self.t_rec = np.array(p["t_recovery"][:2])
        self.mu_min = np.array(p["mu_min"][:2])
        self.dir = np.array(p["direction"][:2])
        self.tc = max(p["peak_torque"][:2])
        self.limit = p["motor_limit"][0] / self.tc
        self.s = s
        self.plan = None

    def fatigue_step(self, mu, a):
        rate = a / self.t_fat + (1 - a) / self.t_rec
        source = self.mu_min * a / self.t_fat + (1 - a) / self.t_rec
        mu_inf = source / rate
        dr = 1 / self.t_fat - 1 / self.t_rec
        dmu_inf = (self.mu_min / self.t_fat - 1 / self.t_rec - mu_inf * dr) / rate
        decay = np.exp(-rate * DT)
        return (
            mu_inf + (mu - mu_inf) * decay,
            decay,
            dmu_inf * (1 - decay) - (mu - mu_inf) * DT * dr * decay,
        )

    def cost_grad(self, u, pr, a0, mu0, prev):
        h, s = self.h, self.s
        a = np.zeros((2, h + 1))
        mu = np.zeros((2, h + 1))
        fmu = np.zeros((2, h))
        fa = np.zeros((2, h))
        a[:, 0], mu[:, 0] = a0, mu0
        for k in range(h):
            a[:, k + 1] = self.alpha * a[:, k] + (1 - self.alpha) * u[:, k]
            mu[:, k + 1], fmu[:, k], fa[:, k] = self.fatigue_step(mu[:, k], a[:, k])
        g = pr["gains"]
        A, M = a[:, 1:], mu[:, 1:]
        den = M + s.u_offset
        root = np.sqrt(s.w / den)
        r = root * g * M * A / self.tc
        dr_da = root * g * M / self.tc
        dr_dmu = g * A / self.tc * np.sqrt(s.w) * (0.5 * M + s.u_offset) / (den * np.sqrt(den))
        motor = pr["demand"] / self.tc - np.sum(self.dir[:, None] * g * M * A, axis=0) / self.tc
        excess = np.abs(motor) - self.limit
        slack = np.maximum(excess, 0)
        du = np.diff(np.concatenate([prev[:, None], u], axis=1), axis=1)
        cost = DT * np.sum(
            motor**2 + np.sum(r**2, axis=0) + s.slack * slack**2 + s.slack_linear * slack
        )
        cost += s.stimulation_penalty * DT * np.sum(u**2) + s.rate_penalty * np.sum(du**2)
        slope = np.where(excess > 0, (2 * s.slack * slack + s.slack_linear) * np.sign(motor), 0)
        dl_dm = DT * (2 * motor + slope)
        la = 2 * DT * r * dr_da - dl_dm * self.dir[:, None] * g * M / self.tc
        lm = 2 * DT * r * dr_dmu - dl_dm * self.dir[:, None] * g * A / self.tc
        for k in range(h - 2, -1, -1):
            la[:, k] += self.alpha * la[:, k + 1] + fa[:, k + 1] * lm[:, k + 1]
            lm[:, k] += fmu[:, k + 1] * lm[:, k + 1]
        grad = (1 - self.alpha)[:, None] * la + 2 * s.stimulation_penalty * DT * u
        grad += 2 * s.rate_penalty * du
        grad[:, :-1] -= 2 * s.rate_penalty * du[:, 1:]
        return cost, grad

    def step(self, pr, a0, mu0, prev, max_iter=200, tol=1e-10):
        h = self.h
        if self.plan is None:
            u = np.repeat(prev[:, None], h, axis=1)
        else:
            u = np.concatenate([self.plan[:, 1:], self.plan[:, -1:]], axis=1)
        u = np.clip(u, 0, 1)
        cost, g = self.cost_grad(u, pr, a0, mu0, prev)
        sigma = 0.1 / max(np.max(np.abs(g)), 1e-300)
        for _ in range(max_iter):
            for _half in range(30):
                cand = np.clip(u - sigma * g, 0, 1)
                c_cost, c_g = self.cost_grad(cand, pr, a0, mu0, prev)
                if c_cost <= cost + 1e-4 * np.sum(g * (cand - u)):
                    break
                sigma *= 0.5
            if c_cost > cost:
                break
            sv, yv = cand - u, c_g - g
            sy = np.sum(sv * yv)
            change = cost - c_cost
            u, g, cost = cand, c_g, c_cost
            if abs(change) <= tol:
                break
            sigma = np.clip(np.sum(sv * sv) / sy, 1e-8, 1e8) if sy > 0 else sigma * 2
        self.plan = u
        return u[:, 0], cost


def muscle_update(exo: HybridSitToStand, a, mu, u):
    p = exo.params()
    out_a, out_mu = a.copy(), mu.copy()
    for m in range(2):
        ta, tf, tr, mn = (p[k][m] for k in ("t_activation", "t_fatigue", "t_recovery", "mu_min"))
        rate = a[m] / tf + (1 - a[m]) / tr
        mu_inf = (mn * a[m] / tf + (1 - a[m]) / tr) / rate
        out_mu[m] = mu_inf + (mu[m] - mu_inf) * np.exp(-rate * DT)
        alpha = np.exp(-DT / ta)
        out_a[m] = alpha * a[m] + (1 - alpha) * u[m]
    return out_a, out_mu


def fixed_pattern(dense: list[np.ndarray]) -> tuple[sp.csc_matrix, np.ndarray, np.ndarray]:
    """A CSC template over the union of the non-zeros of ``dense`` and, in its storage order,
    the rows and columns of its entries (to write values in place)."""
    mask = np.any([d != 0 for d in dense], axis=0)
    rows, cols = np.nonzero(mask)
    tpl = sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=mask.shape)
    tpl.sort_indices()
    csc_cols = np.repeat(np.arange(mask.shape[1]), np.diff(tpl.indptr))
    return tpl, tpl.indices.copy(), csc_cols


def stats(times: list[float]) -> tuple[float, float]:
    arr = np.array(times[5:]) * 1e6
    return float(np.median(arr)), float(np.percentile(arr, 99))


def row(h: int, solver: str, times: list[float], iterations: float) -> dict:
    """One table row: the median and 99th percentile of ``times`` (after a warm-up), in us."""
    med, p99 = stats(times)
    return {
        "horizon": h,
        "solver": solver,
        "median_us": med,
        "p99_us": p99,
        "qps_or_iterations": iterations,
    }


def worst(h: int, solver: str, wall: list[float], cpu: list[float], inner: list[int]) -> dict:
    """The worst calls (after the warm-up) by wall and by thread CPU time, in us, with the
    interior-point iterations of the slowest call by wall and the most of any call."""
    w, c, n = (np.array(x[5:], dtype=float) for x in (wall, cpu, inner))
    slowest = int(np.argmax(w))
    return {
        "horizon": h,
        "solver": solver,
        "worst_wall_us": float(w[slowest] * 1e6),
        "its_cpu_us": float(c[slowest] * 1e6),
        "worst_cpu_us": float(np.max(c) * 1e6),
        "its_inner": int(n[slowest]),
        "max_inner": int(np.max(n)),
        "median_inner": float(np.median(n)),
    }


def binding_overhead(repeats: int = 20000) -> float:
    """Median us of ``MpcAllocator.step`` on a trivial problem (horizon 1, zero gains, the
    gradient method: no iteration), over 5 blocks of ``repeats`` calls."""
    alloc = MpcAllocator(
        HybridSitToStand(), "knee", AllocationSettings(horizon=1, solver="gradient")
    )
    demand, gains = np.zeros(1), np.zeros((2, 1))
    a, mu, prev = np.zeros(2), np.ones(2), np.zeros(2)
    assert alloc.step(demand, gains, a, mu, prev).iterations == 0
    blocks = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeats):
            alloc.step(demand, gains, a, mu, prev)
        blocks.append((time.perf_counter() - t0) / repeats)
    return float(np.median(blocks) * 1e6)


def python_side(steps: int) -> tuple[list[dict], list[dict]]:
    import clarabel
    import osqp

    exo = HybridSitToStand()
    rows = []
    worst_rows = []
    for h in (10, 20, 40):
        seq = sequence(exo, h, steps)
        for label, settings in (
            ("exoctl Clarabel SQP (Python API)", AllocationSettings(horizon=h)),
            (
                "exoctl Clarabel frozen QP (Python API)",
                AllocationSettings(horizon=h, formulation="frozen"),
            ),
            (
                "exoctl interior-point SQP (Python API)",
                AllocationSettings(horizon=h, solver="interior"),
            ),
            (
                "exoctl interior-point frozen QP (Python API)",
                AllocationSettings(horizon=h, solver="interior", formulation="frozen"),
            ),
            (
                "exoctl Table 1 gradient (Python API)",
                AllocationSettings(horizon=h, solver="gradient"),
            ),
        ):
            alloc = MpcAllocator(exo, "knee", settings)
            a, mu, prev = np.zeros(2), np.ones(2), np.zeros(2)
            times, cpu, qps, inner = [], [], [], []
            qp_sequence: list[Any] = []
            for pr in seq:
                c0 = time.thread_time()
                t0 = time.perf_counter()
                out = alloc.step(pr["demand"], pr["gains"], a, mu, prev)
                t1 = time.perf_counter()
                cpu.append(time.thread_time() - c0)
                times.append(t1 - t0)
                qps.append(out.iterations)
                inner.append(out.inner_iterations)
                if settings.formulation == "frozen" and settings.solver == "clarabel":
                    qp_sequence.append(alloc.qp_data())
                a, mu = muscle_update(exo, a, mu, out.stimulation)
                prev = out.stimulation
            rows.append(row(h, label, times, float(np.mean(qps))))
            worst_rows.append(worst(h, label, times, cpu, inner))
            if qp_sequence:
                frozen_qps = qp_sequence
        # The same frozen QPs with the PyPI packages: built once on the first with a fixed
        # pattern (the union of every step's non-zeros), values updated in place after.
        first = frozen_qps[0]
        neq = first.equalities
        p_tpl, p_rows, p_cols = fixed_pattern([np.triu(d.P) for d in frozen_qps])
        a_tpl, a_rows, a_cols = fixed_pattern([d.A for d in frozen_qps])
        p_tpl.data[:] = np.triu(first.P)[p_rows, p_cols]
        a_tpl.data[:] = first.A[a_rows, a_cols]
        cones = [clarabel.ZeroConeT(neq), clarabel.NonnegativeConeT(len(first.b) - neq)]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False
        settings.input_sparse_dropzeros = False
        settings.iterative_refinement_enable = False
        solver = clarabel.DefaultSolver(p_tpl, first.q, a_tpl, first.b, cones, settings)
        times = []
        for d in frozen_qps:
            pv = np.triu(d.P)[p_rows, p_cols]
            av = d.A[a_rows, a_cols]
            t0 = time.perf_counter()
            solver.update(P=pv, q=d.q, A=av, b=d.b)
            solver.solve()
            times.append(time.perf_counter() - t0)
        rows.append(row(h, "PyPI clarabel, same frozen QPs (update + solve)", times, 1.0))
        lower = np.concatenate([first.b[:neq], np.full(len(first.b) - neq, -np.inf)])
        prob = osqp.OSQP()
        prob.setup(
            p_tpl,
            first.q,
            a_tpl,
            lower,
            first.b,
            verbose=False,
            warm_starting=True,
            eps_abs=1e-6,
            eps_rel=1e-6,
            polishing=False,
        )
        times = []
        for d in frozen_qps:
            pv = np.triu(d.P)[p_rows, p_cols]
            av = d.A[a_rows, a_cols]
            low = np.concatenate([d.b[:neq], np.full(len(d.b) - neq, -np.inf)])
            t0 = time.perf_counter()
            prob.update(Px=pv, q=d.q, Ax=av, l=low, u=d.b)
            prob.solve(raise_error=False)
            times.append(time.perf_counter() - t0)
        rows.append(row(h, "PyPI osqp, same frozen QPs (warm-started)", times, 1.0))
        base = NumpyTable1(exo, h, AllocationSettings(horizon=h))
        a, mu, prev = np.zeros(2), np.ones(2), np.zeros(2)
        times = []
        for pr in seq[: max(20, steps // 10)]:
            t0 = time.perf_counter()
            u0, _ = base.step(pr, a, mu, prev)
            times.append(time.perf_counter() - t0)
            a, mu = muscle_update(exo, a, mu, u0)
            prev = u0
        rows.append(row(h, "plain NumPy Table 1 gradient", times, float("nan")))
    return rows, worst_rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    parser.add_argument("--skip-rust", action="store_true")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    lines = ["# Allocation step (paper 000)", ""]
    if not args.skip_rust:
        rust = cargo_bench("allocation")
        lines += [
            "## Rust core alone (cargo bench)",
            "",
            *[row for row in rust.splitlines() if row.startswith("|")],
            "",
        ]
    rows, worst_rows = python_side(args.steps)
    lines += [
        "## From Python, same run",
        "",
        "| horizon | solver | median us | p99 us | QPs or iterations |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['horizon']} | {r['solver']} | {r['median_us']:.1f} | {r['p99_us']:.1f} "
            f"| {r['qps_or_iterations']:.2f} |"
        )
    lines += [
        "",
        "## Worst cases from Python (wall time and the thread's CPU time of each call)",
        "",
        "| horizon | solver | worst wall us | its CPU us | worst CPU us "
        "| its IPM iterations | most IPM iterations | median IPM iterations |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in worst_rows:
        lines.append(
            f"| {r['horizon']} | {r['solver']} | {r['worst_wall_us']:.1f} "
            f"| {r['its_cpu_us']:.1f} | {r['worst_cpu_us']:.1f} | {r['its_inner']} "
            f"| {r['max_inner']} | {r['median_inner']:.1f} |"
        )
    lines += [
        "",
        f"The binding's cost per call (`MpcAllocator.step`, horizon 1, zero gains, no "
        f"iteration): {binding_overhead():.2f} us median.",
    ]
    write_report(args.out, "allocation.md", lines)


if __name__ == "__main__":
    main()
