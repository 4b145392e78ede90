"""Paper 002 part 2 (section IV.B) performance: one subject's full task under C1, C2 and C3
in wall seconds; the six subjects (x three controllers) in parallel through the batch API
against the same runs one after another; and the robot side's control step (sEMG envelope
(40)-(41), stiffness (42)-(43), intention estimate (38), admittance (3), CLIK (5), M3's (36))
in microseconds, timed in Rust, next to a plain NumPy version of the same C3 step measured in
the same run. Medians over ``--repeats`` (machines are noisy). Writes
``<out>/paper002_hri.md`` and ``.csv``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import deque
from pathlib import Path

import numpy as np
from bench_paper002 import SCALE, NumpyArm, NumpyM3

import exoctl
from exoctl import _core
from exoctl.hri import DEFAULT_PARAMS, STRATEGIES, simulate_hri, simulate_hri_batch
from exoctl.studies.paper002_hri import subjects

Q0 = np.array(_core.HRI_START_POSE)


class NumpyHriStep:
    """C3's robot side in NumPy: the same equations as ``exo_core::papers::p002::interaction``
    (F of the assumptions), the inner loop from ``bench_paper002.NumpyM3``."""

    def __init__(self, rate: float = 1000.0) -> None:
        self.arm = NumpyArm(exoctl.SerialArm().params)
        self.m3 = NumpyM3(NumpyArm(exoctl.SerialArm(mass_scale=SCALE).params))
        self.tool = np.asarray(exoctl.SerialArm().params["tool"])
        p = DEFAULT_PARAMS
        self.p = p
        self.q_c = Q0.copy()
        tip = self.fk(Q0)[0]
        self.height = tip[2]
        self.x_c = tip[:2].copy()
        self.v_c = np.zeros(2)
        self.x_hat = tip[:2].copy()
        self.window: deque[float] = deque(maxlen=round(p["emg_window"] * rate))
        k = np.tan(np.pi * p["emg_cutoff"] / rate)
        norm = 1.0 / (1.0 + np.sqrt(2) * k + k * k)
        b0 = k * k * norm
        self.b = (b0, 2 * b0, b0)
        self.a = (2 * (k * k - 1) * norm, (1 - np.sqrt(2) * k + k * k) * norm)
        self.xs = self.ys = None
        self.mu_max = 0.5

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool point and positional Jacobian (3, 4)."""
        rot, pos = np.eye(3), np.zeros(3)
        axes, origins = [], []
        for i, link in enumerate(self.arm.links):
            r, p = self.arm._transform(link, q[i])
            pos = pos + rot @ p
            rot = rot @ r
            axes.append(rot[:, 2].copy())
            origins.append(pos.copy())
        tip = pos + rot @ self.tool
        jac = np.column_stack([np.cross(z, tip - o) for z, o in zip(axes, origins, strict=True)])
        return tip, jac

    def envelope(self, emg: np.ndarray) -> float:
        self.window.append(float(np.mean(np.abs(emg))))
        mu = sum(self.window) / len(self.window)
        if self.xs is None:
            self.xs = [mu, mu]
            self.ys = [mu, mu]
        y = (
            self.b[0] * mu
            + self.b[1] * self.xs[0]
            + self.b[2] * self.xs[1]
            - self.a[0] * self.ys[0]
            - self.a[1] * self.ys[1]
        )
        self.xs = [mu, self.xs[0]]
        self.ys = [y, self.ys[0]]
        return y

    def step(
        self, t: float, dt: float, q: np.ndarray, qd: np.ndarray, f: np.ndarray, emg: np.ndarray
    ) -> np.ndarray:
        p = self.p
        mu_bar = min(max(self.envelope(emg) / self.mu_max, 0.0), 1.0)
        e = np.exp(-p["varphi"] * mu_bar)
        k_x = (1 - e) / (1 + e) * (p["k_max"] - p["k_min"]) + p["k_min"]
        v_hat = p["rho"] * f
        self.x_hat = self.x_hat + v_hat * dt
        acc = (f - p["c3_damping"] * (self.v_c - v_hat) - k_x * (self.x_c - self.x_hat)) / p["mass"]
        self.v_c = self.v_c + acc * dt
        self.x_c = self.x_c + self.v_c * dt
        tip_c, jac_c = self.fk(self.q_c)
        target = np.array([self.x_c[0], self.x_c[1], self.height])
        qd_c = p["clik_gain"] * jac_c.T @ (target - tip_c)
        q_c = self.q_c.copy()
        self.q_c = self.q_c + qd_c * dt
        _, jac = self.fk(q)
        tau_h = jac.T @ np.array([f[0], f[1], 0.0])
        return self.m3.step(t, q, qd, ref=(q_c, qd_c), tau_h=tau_h)


def numpy_step_us(steps: int) -> float:
    ctl = NumpyHriStep()
    rng = np.random.default_rng(1)
    emg = 0.3 * rng.standard_normal((steps, 8))
    qd = np.zeros(4)
    start = time.perf_counter()
    for k in range(steps):
        t = k * 1e-3
        f = np.array([np.sin(3 * t), np.cos(2 * t)])
        ctl.step(t, 1e-3, Q0, qd, f, emg[k])
    return (time.perf_counter() - start) / steps * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--numpy-steps", type=int, default=500)
    ap.add_argument("--out", type=Path, default=Path("out/bench"))
    args = ap.parse_args()
    rows = []

    def median(fn, n: int = args.repeats) -> float:
        return statistics.median(fn() for _ in range(n))

    def one_subject() -> float:
        t0 = time.perf_counter()
        for s in STRATEGIES:
            simulate_hri(s, subject={"seed": 1000})
        return time.perf_counter() - t0

    rows.append(("one subject, C1 + C2 + C3, 20 s each (wall s)", median(one_subject)))
    runs = [{"strategy": s, "subject": sub} for sub in subjects() for s in STRATEGIES]

    def batch() -> float:
        t0 = time.perf_counter()
        simulate_hri_batch(runs)
        return time.perf_counter() - t0

    def serial() -> float:
        t0 = time.perf_counter()
        for r in runs:
            simulate_hri(r["strategy"], subject=r["subject"])
        return time.perf_counter() - t0

    rows.append(("six subjects x 3 controllers, batch API (wall s)", median(batch, 3)))
    rows.append(("six subjects x 3 controllers, one after another (wall s)", median(serial, 3)))
    steps = 20_000
    for s in STRATEGIES:
        us = median(lambda s=s: _core.time_hri_step(s, steps) / steps * 1e6)
        rows.append((f"{s} robot-side step, Rust (us)", us))
    np_us = median(lambda: numpy_step_us(args.numpy_steps), 3)
    rows.append(("C3 robot-side step, plain NumPy (us)", np_us))
    c3 = next(v for n, v in rows if n.startswith("C3 robot-side step, Rust"))
    rows.append(("NumPy / Rust, C3 step", np_us / c3))
    args.out.mkdir(parents=True, exist_ok=True)
    md = ["| what | median |", "|---|---|"] + [f"| {n} | {v:.4g} |" for n, v in rows]
    (args.out / "paper002_hri.md").write_text("\n".join(md) + "\n")
    (args.out / "paper002_hri.csv").write_text(
        "what,median\n" + "\n".join(f'"{n}",{v}' for n, v in rows) + "\n"
    )
    print("\n".join(md))


if __name__ == "__main__":
    main()
