"""NN-ILC timing for paper 000 (issue 6), in one run:

1. the Rust core alone: ``cargo bench -p exo-core --bench nn_ilc`` (step median and p99,
   ten learning iterations in wall seconds);
2. ten learning iterations through the Python API (``run_learning``), median of 3;
3. a plain NumPy version of the controller step without the allocation (the nominal output
   dynamics, the two networks, the sigma difference law, the inputs), per step.

Writes ``out/bench/nn_ilc.md``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from _common import cargo_bench, write_report

from exoctl.controllers import NnIlc
from exoctl.hybrid import HybridSitToStand, run_learning
from exoctl.studies.paper000_ilc import mismatched_plant


class NumpyStep:
    """The NN-ILC step of ``control::nn_ilc`` (fixed shares) in NumPy, same sizes."""

    def __init__(self, exo: HybridSitToStand, hidden: int = 8, nodes: int = 9) -> None:
        p = exo.params()
        self.m = np.array(p["masses"])
        self.inertia = np.array(p["inertias"])
        self.length = np.array(p["lengths"])
        self.com = np.array(p["coms"])
        self.g = p["gravity"]
        rng = np.random.default_rng(0)
        self.v = rng.normal(0, 1 / np.sqrt(5), (2, hidden, 5))
        self.w = np.zeros((2, hidden + 1))
        self.centres = rng.normal(0, 1, (nodes, 5))
        self.r = np.full((2, nodes), 0.5)
        self.sigma_prev = np.zeros(3)
        self.vf2_prev = 0.0

    def dynamics(self, q, qd):
        m1, m2 = self.m
        i1, i2 = self.inertia
        l1 = self.length[0]
        c1, c2 = self.com
        cq = np.cos(q[1])
        m11 = i1 + m1 * c1**2 + i2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * cq)
        m12 = i2 + m2 * (c2**2 + l1 * c2 * cq)
        mass = np.array([[m11, m12], [m12, i2 + m2 * c2**2]])
        h = -m2 * l1 * c2 * np.sin(q[1])
        cor = np.array([h * (2 * qd[0] * qd[1] + qd[1] ** 2), -h * qd[0] ** 2])
        p1, p2 = q[0], q[0] + q[1]
        g2 = -m2 * self.g * c2 * np.sin(p2)
        grav = np.array([-(m1 * c1 + m2 * l1) * self.g * np.sin(p1) + g2, g2])
        return mass, cor, grav

    def step(self, q, qd, y, yd, jac, drift, dt=1e-3):
        mass, cor, grav = self.dynamics(q, qd)
        inv = np.linalg.inv(mass)
        f_nom = jac @ inv @ (-cor - grav) + drift
        dec = jac @ inv
        x = np.array([1.0, q[0], q[1], qd[0], qd[1]])
        vf1 = np.array([1.0, np.sin(q[0]), np.sin(q[0] + q[1])])
        w = np.zeros(2)
        u1 = np.zeros(2)
        for i in range(2):
            s = -(10 * y[i] + yd[i])
            sigma = self.sigma_prev - 2.0 * s * vf1
            hidden = np.tanh(self.v[i] @ x)
            out = self.w[i, 0] + self.w[i, 1:] @ hidden
            err = out - (self.vf2_prev - 0.5 * s)
            back = err * self.w[i, 1:] * (1 - hidden**2)
            self.w[i, 0] -= 0.05 * err
            self.w[i, 1:] -= 0.05 * err * hidden
            self.v[i] -= 0.01 * np.outer(back, x)
            vf2 = self.w[i, 0] + self.w[i, 1:] @ np.tanh(self.v[i] @ x)
            f_hat = f_nom[i] + sigma @ vf1 + vf2
            w[i] = -f_hat - 10 * yd[i] + 10 * s + 0.5 * np.clip(s / 0.05, -1, 1)
            phi = np.exp(-np.sum((x - self.centres) ** 2, axis=1) / 0.36)
            omega = phi @ self.r[i]
            u1[i] = np.clip(0.5 * w[i] / (omega + abs(omega) + 1), -1, 1)
            self.r[i] -= dt * phi * u1[i] * s
        tau = np.linalg.solve(dec, 0.5 * w)
        return u1, tau


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rust = cargo_bench("nn_ilc")
    lines = ["# NN-ILC (paper 000)", "", "## Rust core alone", ""]
    lines += [row for row in rust.splitlines() if row.startswith("|")]
    plant = mismatched_plant()
    walls = []
    for _ in range(3):
        c = NnIlc()
        t0 = time.perf_counter()
        run_learning(c, 10, plants=plant)
        walls.append(time.perf_counter() - t0)
    step = NumpyStep(HybridSitToStand())
    q, qd = np.array([-1.2, 1.8]), np.array([0.3, -0.2])
    jac, drift = np.array([[1.0, 0.0], [0.8, 1.0]]), np.zeros(2)
    times = []
    for _ in range(3000):
        t0 = time.perf_counter()
        step.step(q, qd, np.array([0.01, -0.02]), np.array([0.0, 0.1]), jac, drift)
        times.append(time.perf_counter() - t0)
    lines += [
        "",
        "## Same run, from Python",
        "",
        "| measure | median |",
        "|---|---|",
        f"| ten learning iterations through the Python API | {statistics.median(walls):.2f} s |",
        f"| plain NumPy controller step (fixed shares, no allocation) | "
        f"{1e6 * statistics.median(times):.1f} us |",
    ]
    write_report(args.out, "nn_ilc.md", lines)


if __name__ == "__main__":
    main()
