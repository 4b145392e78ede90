"""Paper 002's tracking loop (M3 on the 4-joint arm, RK4 at 1 ms, 20 s) through exoctl's Python
API, next to a plain NumPy implementation of the same loop measured in the same run.

The NumPy version (recursive Newton-Euler, eq. (12)-(37), RK4 with a zero-order hold) is
written from the equations, not from the Rust code's structure; it first serves as a
cross-check: over ``--check-duration`` seconds both must give the same joint trajectory to
1e-8 rad. It is then timed over ``--numpy-duration`` seconds and scaled to 20 s (its cost per
step is constant). Writes ``<out>/paper002.md`` and ``.csv``.

The per-step figures of the Rust core alone come from ``cargo bench -p exo-core --bench
ppc_step`` (M3's step for N = 4 and N = 7, and the 20 s run without Python).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

import exoctl
from exoctl.controllers import m3

Q0 = np.array(exoctl.arm.Q0_PAPER)
SCALE = 0.8


class NumpyArm:
    """Modified-DH chain with RNEA, from ``SerialArm.params``."""

    def __init__(self, params: dict[str, Any]) -> None:
        self.links = params["links"]
        self.gravity = np.asarray(params["gravity"])
        self.n = len(self.links)

    def _transform(self, link: dict[str, Any], q: float) -> tuple[np.ndarray, np.ndarray]:
        ca, sa = np.cos(link["alpha"]), np.sin(link["alpha"])
        ct, st = np.cos(q + link["offset"]), np.sin(q + link["offset"])
        rot = np.array([[ct, -st, 0.0], [ca * st, ca * ct, -sa], [sa * st, sa * ct, ca]])
        pos = np.array([link["a"], -sa * link["d"], ca * link["d"]])
        return rot, pos

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, g: float) -> np.ndarray:
        z = np.array([0.0, 0.0, 1.0])
        w = np.zeros(3)
        wd = np.zeros(3)
        vd = -self.gravity * g
        frames, forces, moments = [], [], []
        for i, link in enumerate(self.links):
            rot, pos = self._transform(link, q[i])
            rt = rot.T
            vd = rt @ (np.cross(wd, pos) + np.cross(w, np.cross(w, pos)) + vd)
            w_prev = rt @ w
            w = w_prev + z * qd[i]
            wd = rt @ wd + np.cross(w_prev, z * qd[i]) + z * qdd[i]
            c = np.asarray(link["com"])
            inertia = np.asarray(link["inertia"])
            vdc = np.cross(wd, c) + np.cross(w, np.cross(w, c)) + vd
            forces.append(link["mass"] * vdc)
            moments.append(inertia @ wd + np.cross(w, inertia @ w))
            frames.append((rot, pos))
        tau = np.zeros(self.n)
        f = np.zeros(3)
        nm = np.zeros(3)
        for i in reversed(range(self.n)):
            c = np.asarray(self.links[i]["com"])
            if i + 1 < self.n:
                rot, pos = frames[i + 1]
                fc = rot @ f
                nc = rot @ nm + np.cross(pos, fc)
            else:
                fc = np.zeros(3)
                nc = np.zeros(3)
            f = fc + forces[i]
            nm = nc + moments[i] + np.cross(c, forces[i])
            tau[i] = nm[2]
        return tau

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        eye = np.eye(self.n)
        zero = np.zeros(self.n)
        m = np.column_stack([self.rnea(q, zero, eye[j], 0.0) for j in range(self.n)])
        return 0.5 * (m + m.T)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.rnea(q, qd, np.zeros(self.n), 1.0)

    def derivative(self, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q, qd = x[: self.n], x[self.n :]
        qdd = np.linalg.solve(self.mass_matrix(q), tau - self.bias(q, qd))
        return np.concatenate([qd, qdd])


def reference(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (44) and its derivative."""
    s, c = np.sin(t), np.cos(t)
    q = np.array([0.1 * s + 0.3 * c, 0.3 + 0.1 * s, 0.1 * s - 0.3 * c, 1.57 + 0.3 * c])
    qd = np.array([0.1 * c - 0.3 * s, 0.1 * c, 0.1 * c + 0.3 * s, -0.3 * s])
    return q, qd


class NumpyM3:
    """M3, eq. (12)-(37), with the choices of docs/assumptions.md D4 (7 diagonal nodes)."""

    def __init__(self, model: NumpyArm, nodes: int = 7) -> None:
        self.model = model
        self.k1 = np.array([10.0, 20.0, 15.0, 10.0])
        self.k2 = np.array([30.0, 45.0, 35.0, 30.0])
        self.r1 = np.array([12.0, 12.0, 15.0, 12.0])
        self.r2 = self.r1.copy()
        self.h1 = np.full(4, 0.01)
        self.h2 = np.full(4, 0.01)
        self.gamma = np.ones(4)
        self.p = 1.0
        self.t_conv, self.phi, self.rho_inf = 3.0, 3.0, 0.02
        self.eta = self.rho_inf / np.arctanh(self.rho_inf)
        self.lmax = 1.0 - 1e-6
        self.centres = np.linspace(-3.0, 3.0, nodes)
        self.inv_w2 = 1.0 / 100.0
        self.state: dict[str, np.ndarray] | None = None
        self.rates: dict[str, np.ndarray] = {}
        self.t0 = self.t_last = 0.0

    def rho(self, t: float) -> tuple[float, float]:
        if t < self.t_conv:
            s = (self.t_conv - t) / self.t_conv
            return s ** (self.phi + 1) * (1 - self.rho_inf) + self.rho_inf, -(
                self.phi + 1
            ) / self.t_conv * s**self.phi * (1 - self.rho_inf)
        return self.rho_inf, 0.0

    def step(
        self,
        t: float,
        q: np.ndarray,
        qd: np.ndarray,
        ref: tuple[np.ndarray, np.ndarray] | None = None,
        tau_h: np.ndarray | None = None,
    ) -> np.ndarray:
        """One sample; ``ref`` overrides eq. (44) with ``(q_c, q_c')``, ``tau_h`` is the human
        torque cancelled by (36) (paper 002 part 2; the Moore-Penrose term off)."""
        q_c, qd_c = reference(t) if ref is None else ref
        first = self.state is None
        if self.state is None:
            self.state = {k: np.zeros(4) for k in ("phi1", "phi2", "xi1", "xi2")} | {
                "w": np.zeros((len(self.centres), 4))
            }
            self.t0 = t
        else:
            h = t - self.t_last
            for k in self.state:
                self.state[k] = self.state[k] + self.rates[k] * h
        self.t_last = t
        rho, rho_dot = self.rho(t - self.t0)
        e = q - q_c
        lam = np.tanh(e / self.eta) / rho
        lam = np.where(np.abs(lam) >= self.lmax, self.lmax * np.sign(e), lam)
        chi = lam * rho
        den = 1.0 - lam**2
        theta = lam / den
        w1 = (1 + lam**2) * (1 - chi**2) / (den**2 * self.eta * rho)
        w2 = -(1 + lam**2) * chi * rho_dot / (den**2 * rho**2)
        alpha = qd_c - (self.k1 * theta + w2) / w1
        s = self.state
        if first:
            s["phi1"] = alpha.copy()
            s["phi2"] = np.zeros(4)
        d = s["phi1"] - alpha
        phi1_dot = -self.r1 * np.sqrt(np.abs(d)) * np.sign(d) + s["phi2"]
        phi2_dot = -self.r2 * np.sign(s["phi2"] - phi1_dot)
        z2 = qd - s["phi1"]
        v1 = theta - s["xi1"]
        v2 = z2 - s["xi2"]
        xi1_dot = (
            -self.k1 * s["xi1"]
            + w1 * (s["xi2"] + (s["phi1"] - alpha))
            - self.h1 * np.sign(s["xi1"])
        )
        xi2_dot = -self.k2 * s["xi2"] - self.h2 * np.sign(s["xi2"])
        x = np.concatenate([q, qd, s["phi1"], phi1_dot])
        basis = np.exp(-((x[:, None] - self.centres[None, :]) ** 2).sum(axis=0) * self.inv_w2)
        nn = s["w"].T @ basis
        w_dot = self.gamma[None, :] * (basis[:, None] * v2[None, :] - self.p * s["w"])
        inner = -w1 * v1 - nn - self.k2 * z2 + phi1_dot
        tau = self.model.bias(q, qd) + self.model.mass_matrix(q) @ inner
        if tau_h is not None:
            tau = tau - tau_h
        self.rates = {"phi1": phi1_dot, "phi2": phi2_dot, "xi1": xi1_dot, "xi2": xi2_dot}
        self.rates["w"] = w_dot
        return np.clip(tau, -85.0, 85.0)


def numpy_run(duration: float, dt: float = 1e-3) -> np.ndarray:
    arm = NumpyArm(exoctl.SerialArm().params)
    ctl = NumpyM3(NumpyArm(exoctl.SerialArm(mass_scale=SCALE).params))
    steps = round(duration / dt)
    x = np.concatenate([Q0, np.zeros(4)])
    out = np.empty((steps + 1, 8))
    for k in range(steps + 1):
        t = k * dt
        out[k] = x
        u = ctl.step(t, x[:4], x[4:])
        if k == steps:
            break
        k1 = arm.derivative(x, u)
        k2 = arm.derivative(x + 0.5 * dt * k1, u)
        k3 = arm.derivative(x + 0.5 * dt * k2, u)
        k4 = arm.derivative(x + dt * k3, u)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return out


def exoctl_run(duration: float) -> exoctl.ArmResult:
    return exoctl.simulate_arm(m3(exoctl.SerialArm(mass_scale=SCALE)), duration=duration)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--check-duration", type=float, default=1.0)
    parser.add_argument("--numpy-duration", type=float, default=2.0)
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    args = parser.parse_args()

    ours = exoctl_run(args.check_duration)
    theirs = numpy_run(args.check_duration)
    diff = float(np.abs(ours.q - theirs[:, :4]).max())
    assert diff < 1e-8, f"NumPy and exoctl loops disagree by {diff:.3e} rad"

    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        exoctl_run(20.0)
        times.append(time.perf_counter() - t0)
    ours_ms = 1e3 * statistics.median(times)
    t0 = time.perf_counter()
    numpy_run(args.numpy_duration)
    numpy_ms = 1e3 * (time.perf_counter() - t0) * 20.0 / args.numpy_duration
    rows = [
        ("exoctl (Python API, Rust loop)", ours_ms),
        (f"NumPy (timed over {args.numpy_duration:g} s, scaled to 20 s)", numpy_ms),
    ]
    md = [
        "Paper 002: M3 on the 4-joint arm, RK4 at 1 ms, 20 s (20,000 steps), wall time.",
        f"Cross-check over {args.check_duration:g} s: max |q_exoctl - q_numpy| = {diff:.2e} rad.",
        "",
        "| implementation | wall ms for 20 s | ratio to exoctl |",
        "|---|---|---|",
        *(f"| {name} | {ms:.1f} | {ms / ours_ms:.0f} |" for name, ms in rows),
        "",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "paper002.md").write_text("\n".join(md))
    (args.out / "paper002.csv").write_text(
        "implementation,wall_ms_20s\n" + "".join(f'"{n}",{ms:.3f}\n' for n, ms in rows)
    )
    print("\n".join(md))


if __name__ == "__main__":
    main()
