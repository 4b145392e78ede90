"""Closed-loop simulation throughput: exoctl against NumPy and numba versions of the same loop.

What is measured
----------------
One closed loop, implemented three ways and run in this one Python process:

* **exoctl** -- ``exoctl.simulate(SeaLeg(), PdGravity.paper(), GaitReference(), duration=10,
  dt=1e-3)`` through the public Python API: 10,000 RK4 steps, logged every step, including the
  call overhead and the conversion of the log to NumPy arrays. The three objects are built
  once, before timing, as the baselines' loop data is.
* **NumPy** -- the identical loop written the way a researcher would write it in plain
  NumPy: per step, small arrays for ``M``, ``C``, ``g`` and the state, vector arithmetic for
  RK4. It is slow, so it is timed on a shorter run (``--numpy-duration``, default 1 s) and
  reported as steps per second.
* **numba** -- the identical loop as scalar ``@njit`` code with preallocated output arrays.
  It is compiled once before timing; the compile time (the first call) is reported
  separately and excluded from the run times.

The loop (paper 001's SEA leg under PD with gravity compensation, eq. (1)-(5)):

* plant state ``x = [q_e (2), q_e' (2), q_m (2), q_m' (2)]``, hip first; link side
  ``q_e'' = M(q_e)^-1 (K (q_m - q_e) - C(q_e, q_e') q_e' - g(q_e))`` solved by Cramer's rule,
  motor side ``q_m'' = (tau - B q_m' - K (q_m - q_e)) / J``;
* controller ``tau = K_p (q_des - q_e) + K_d (q_des' - q_e') + g(q_e)`` clipped to the rated
  torque, sampled at ``t_k = k dt`` from the true state and held over ``[t_k, t_k + dt)``;
* reference: exoctl's Fourier gait reference, its coefficients read from the
  ``GaitReference`` object; the initial state is ``SeaLeg.state_on(q_des(0), q_des'(0))``;
* classical RK4 at ``dt = 1 ms``; the state and the applied torque logged every step.

Parameters are read from the exoctl objects and checked against Table 2 / Table 4, so the
three implementations integrate the same system. The numba kernel follows exoctl's operation
order (including the angle-addition recurrence for the harmonics), the NumPy version evaluates
``cos(k w t)``, ``sin(k w t)`` and ``cos(q1 + q2)`` directly; both must reproduce exoctl's
link angles to within 1e-9 rad over the full 10 s run, or the script exits with status 1
before timing anything. exoctl does slightly more work per step than the baselines: it also
logs the time, checks every logged row against the tracking bound and the state envelope (the
run's status) and counts saturated samples.

How
---
``time.perf_counter`` around each complete run, the garbage collector disabled while timing
(as ``timeit`` does), one untimed warm-up run per implementation, exoctl and numba timed
interleaved round by round (so that drifts of a noisy machine hit both alike), and the
**median** over the repeats (``--repeats`` for exoctl and numba, ``--numpy-repeats`` for
NumPy; machines are noisy, so medians rather than means). Minor page faults per run are
reported too: whether a run's output buffers land on fresh pages depends on the allocator's
state and moves exoctl's time by a few tenths of a millisecond. Each implementation's time
per step is also given as a multiple of exoctl's. The Rust core's own figure, without
Python, comes from ``cargo bench -p exo-core --bench closed_loop``, not from this script.

Output: a Markdown table on stdout, also written with a CSV to ``--out`` (default
``out/bench``) as ``closed_loop.md`` and ``closed_loop.csv``.
"""

from __future__ import annotations

import argparse
import csv
import gc
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

import exoctl

try:
    import numba
    from numba import njit
except ImportError:  # pragma: no cover - numba is a benchmark-only dependency
    sys.exit('bench_closed_loop: numba is required: python -m pip install "numba>=0.59"')

FloatArray = NDArray[np.float64]

DURATION = 10.0
DT = 1e-3
TOLERANCE = 1e-9  # rad, max abs difference of link angles against exoctl

# Paper 001, Table 2 (exoskeleton only) and Table 4 (PD+G gains): the values the baselines
# are meant to integrate; the exoctl objects are checked against them.
TABLE_2 = {
    "m1": 1.509,
    "m2": 1.5,
    "lc1": 0.0983,
    "lc2": 0.0229,
    "l1": 0.364,
    "l2": 0.26,
    "i1": 0.1213,
    "i2": 0.0116,
    "j": (0.01, 0.01),
    "b": (0.015, 0.015),
    "k": (138.65, 138.65),
    "gravity": 9.81,
    "tau_rated": 50.0,
}
TABLE_4 = {"kp": (209.4915, 8.9701), "kd": (0.8808, 0.0)}

ROOT = Path(__file__).resolve().parent.parent


# --------------------------------------------------------------------------------------------
# The loop's data, read from the exoctl objects
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LoopData:
    """Everything the baselines need: plant constants, gains, reference, initial state."""

    a1: float
    a2: float
    a3: float
    b1: float
    b2: float
    gravity: float
    j: tuple[float, float]
    b: tuple[float, float]
    k: tuple[float, float]
    kp: tuple[float, float]
    kd: tuple[float, float]
    tau_max: float
    period: float
    offset: FloatArray  # (2,)
    cos: FloatArray  # (H, 2), harmonic k at row k - 1
    sin: FloatArray  # (H, 2)
    x0: FloatArray  # (8,)

    def packed(self) -> FloatArray:
        """The scalar parameters as one float64 array, the numba kernel's ``p``."""
        return np.array(
            [
                self.a1,
                self.a2,
                self.a3,
                self.b1,
                self.b2,
                self.gravity,
                self.j[0],
                self.j[1],
                self.b[0],
                self.b[1],
                self.k[0],
                self.k[1],
                self.kp[0],
                self.kp[1],
                self.kd[0],
                self.kd[1],
                self.tau_max,
            ],
            dtype=np.float64,
        )


def _pair(v: object) -> tuple[float, float]:
    a, b = (float(x) for x in np.asarray(v, dtype=np.float64).reshape(2))
    return a, b


def loop_data(
    leg: exoctl.SeaLeg, ctl: exoctl.controllers.PdGravity, ref: exoctl.GaitReference
) -> LoopData:
    """Reads the loop's constants from the exoctl objects and checks them against the paper.

    The inertial constants are computed as ``InertialConstants::from_params`` does without
    human segments. Raises ``SystemExit`` if a parameter differs from Table 2 / Table 4 or if
    a feature the baselines do not implement (human segments, link or motor damping) is on.
    """
    p = leg.params
    problems = []
    for name, want in TABLE_2.items():
        got = p[name]
        if np.any(np.asarray(got, dtype=np.float64) != np.asarray(want, dtype=np.float64)):
            problems.append(f"SeaLeg.{name} = {got}, Table 2 has {want}")
    for name, want in TABLE_4.items():
        got = _pair(getattr(ctl, name))
        if got != want:
            problems.append(f"PdGravity.{name} = {got}, Table 4 has {want}")
    if p["human"] is not None:
        problems.append("SeaLeg has human segments; the baselines model the exoskeleton only")
    if any(v != 0.0 for v in _pair(p["link_damping"])):
        problems.append("SeaLeg.link_damping is not zero; the baselines do not model it")
    if any(v != 0.0 for v in _pair(ctl.motor_damping)):
        problems.append("PdGravity.motor_damping is not zero; the baselines do not model it")
    if problems:
        sys.exit("bench_closed_loop: parameter mismatch:\n  " + "\n  ".join(problems))

    m1, m2, lc1, lc2, l1 = p["m1"], p["m2"], p["lc1"], p["lc2"], p["l1"]
    inertia1 = p["i1"] + m1 * lc1 * lc1
    inertia2 = p["i2"] + m2 * lc2 * lc2
    moment1 = m1 * lc1
    moment2 = m2 * lc2

    period = float(ref.period)
    offset = np.array(ref.offset, dtype=np.float64)
    cos_c = np.array(ref.cos, dtype=np.float64)
    sin_c = np.array(ref.sin, dtype=np.float64)
    # The initial state on the reference, q_des(0) evaluated in exoctl's operation order.
    # (The kernel's helper run as plain Python, so that no numba compilation happens here.)
    r0 = _reference.py_func(0.0, period, offset, cos_c, sin_c)
    x0 = np.array(leg.state_on(np.array(r0[0:2]), np.array(r0[2:4])), dtype=np.float64)
    return LoopData(
        a1=inertia1 + inertia2 + m2 * l1 * l1,
        a2=l1 * moment2,
        a3=inertia2,
        b1=moment1 + m2 * l1,
        b2=moment2,
        gravity=float(p["gravity"]),
        j=_pair(p["j"]),
        b=_pair(p["b"]),
        k=_pair(p["k"]),
        kp=_pair(ctl.kp),
        kd=_pair(ctl.kd),
        # The controller clips to the plant's rated torque (PdGravity.paper()), and so does
        # the engine (u_limit defaults to tau_rated).
        tau_max=float(p["tau_rated"]),
        period=period,
        offset=offset,
        cos=cos_c,
        sin=sin_c,
        x0=x0,
    )


# --------------------------------------------------------------------------------------------
# 1. exoctl
# --------------------------------------------------------------------------------------------


# The run's objects, built once, as the baselines' loop data is (`loop_data`, outside the
# timed calls): building the gait reference fits a Fourier series, a few microseconds that are
# not the loop's.
LEG = exoctl.SeaLeg()
PD_GRAVITY = exoctl.controllers.PdGravity.paper()
GAIT = exoctl.GaitReference()


def run_exoctl(duration: float) -> exoctl.SimulationResult:
    """One exoctl run through the public Python API."""
    return exoctl.simulate(LEG, PD_GRAVITY, GAIT, duration=duration, dt=DT)


# --------------------------------------------------------------------------------------------
# 2. Plain NumPy, the way a researcher would write it
# --------------------------------------------------------------------------------------------


def run_numpy(d: LoopData, duration: float) -> tuple[FloatArray, FloatArray]:
    """The loop in plain NumPy; returns the logged states (n+1, 8) and torques (n+1, 2)."""
    n = round(duration / DT)
    a1, a2, a3, b1, b2, grav = d.a1, d.a2, d.a3, d.b1, d.b2, d.gravity
    J, B, K = np.array(d.j), np.array(d.b), np.array(d.k)
    Kp, Kd = np.array(d.kp), np.array(d.kd)
    tau_max = d.tau_max
    wk = (2.0 * np.pi / d.period) * np.arange(1, d.cos.shape[0] + 1)
    offset, A, S = d.offset, d.cos, d.sin

    def gravity(q: FloatArray) -> FloatArray:
        g12 = b2 * grav * np.cos(q[0] + q[1])
        return np.array([b1 * grav * np.cos(q[0]) + g12, g12])

    def rhs(x: FloatArray, tau: FloatArray) -> FloatArray:
        q, qd, qm, qdm = x[0:2], x[2:4], x[4:6], x[6:8]
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        M = np.array([[a1 + 2.0 * a2 * c2, a3 + a2 * c2], [a3 + a2 * c2, a3]])
        h = a2 * s2
        C = np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])
        tau_spring = K * (qm - q)
        r = tau_spring - C @ qd - gravity(q)
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        qdd = np.array([M[1, 1] * r[0] - M[0, 1] * r[1], M[0, 0] * r[1] - M[1, 0] * r[0]]) / det
        qddm = (tau - B * qdm - tau_spring) / J
        return np.concatenate((qd, qdd, qdm, qddm))

    X = np.empty((n + 1, 8))
    U = np.empty((n + 1, 2))
    x = d.x0.copy()
    for k in range(n + 1):
        t = k * DT
        c, s = np.cos(wk * t), np.sin(wk * t)
        q_des = offset + c @ A + s @ S
        qd_des = (wk * c) @ S - (wk * s) @ A
        q, qd = x[0:2], x[2:4]
        u = np.clip(Kp * (q_des - q) + Kd * (qd_des - qd) + gravity(q), -tau_max, tau_max)
        X[k] = x
        U[k] = u
        if k == n:
            break
        k1 = rhs(x, u)
        k2 = rhs(x + 0.5 * DT * k1, u)
        k3 = rhs(x + 0.5 * DT * k2, u)
        k4 = rhs(x + DT * k3, u)
        x = x + (DT / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
    return X, U


# --------------------------------------------------------------------------------------------
# 3. numba: scalar code, exoctl's operation order
# --------------------------------------------------------------------------------------------
#
# p = [a1, a2, a3, b1, b2, gravity, J1, J2, B1, B2, K1, K2, Kp1, Kp2, Kd1, Kd2, tau_max]
# (LoopData.packed); passed as an argument, not frozen in as compile-time constants, just as
# the Rust core keeps them in the plant and controller structs.


@njit(cache=False, inline="always")
def _clip(v: float, lim: float) -> float:  # exoctl's saturate: clamp, NaN -> 0
    if v != v:
        return 0.0
    return min(max(v, -lim), lim)


@njit(cache=False, inline="always")
def _derivative(x: FloatArray, tau0: float, tau1: float, p: FloatArray, out: FloatArray) -> None:
    q0, q1, qd0, qd1 = x[0], x[1], x[2], x[3]
    qm0, qm1, qdm0, qdm1 = x[4], x[5], x[6], x[7]
    a1, a2, a3, b1, b2, grav = p[0], p[1], p[2], p[3], p[4], p[5]
    s1, c1 = math.sin(q0), math.cos(q0)
    s2, c2 = math.sin(q1), math.cos(q1)
    # M(q), C(q, qd) qd, g(q)
    m11 = a1 + 2.0 * a2 * c2
    m12 = a3 + a2 * c2
    m22 = a3
    h = a2 * s2
    cqd0 = (-h * qd1) * qd0 + (-h * (qd0 + qd1)) * qd1
    cqd1 = (h * qd0) * qd0
    c12 = c1 * c2 - s1 * s2
    g1 = b2 * grav * c12
    g0 = b1 * grav * c1 + g1
    # link side, Cramer's rule
    ts0 = p[10] * (qm0 - q0)
    ts1 = p[11] * (qm1 - q1)
    r0 = ts0 - cqd0 - g0
    r1 = ts1 - cqd1 - g1
    det = m11 * m22 - m12 * m12
    out[0] = qd0
    out[1] = qd1
    out[2] = (m22 * r0 - m12 * r1) / det
    out[3] = (m11 * r1 - m12 * r0) / det
    # motor side
    out[4] = qdm0
    out[5] = qdm1
    out[6] = (tau0 - p[8] * qdm0 - ts0) / p[6]
    out[7] = (tau1 - p[9] * qdm1 - ts1) / p[7]


@njit(cache=False, inline="always")
def _reference(
    t: float, period: float, offset: FloatArray, cos_c: FloatArray, sin_c: FloatArray
) -> tuple[float, float, float, float]:
    """``q_des(t)``, ``q_des'(t)`` as exoctl evaluates them: the phase reduced to one period,
    the harmonics by the angle-addition recurrences."""
    tau_c = 2.0 * math.pi
    w = tau_c / period
    cycles = t / period
    phase = tau_c * (cycles - math.floor(cycles))
    s_1, c_1 = math.sin(phase), math.cos(phase)
    sk, ck = s_1, c_1
    q0, q1 = offset[0], offset[1]
    qd0, qd1 = 0.0, 0.0
    for j in range(cos_c.shape[0]):
        wk = w * (j + 1)
        q0 += cos_c[j, 0] * ck + sin_c[j, 0] * sk
        q1 += cos_c[j, 1] * ck + sin_c[j, 1] * sk
        qd0 += (sin_c[j, 0] * ck - cos_c[j, 0] * sk) * wk
        qd1 += (sin_c[j, 1] * ck - cos_c[j, 1] * sk) * wk
        next_c = ck * c_1 - sk * s_1
        sk = sk * c_1 + ck * s_1
        ck = next_c
    return q0, q1, qd0, qd1


@njit(cache=False)
def _numba_kernel(
    x0: FloatArray,
    p: FloatArray,
    period: float,
    offset: FloatArray,
    cos_c: FloatArray,
    sin_c: FloatArray,
    dt: float,
    n: int,
    xs: FloatArray,
    us: FloatArray,
) -> int:
    """Runs ``n`` steps into ``xs`` (n+1, 8) and ``us`` (n+1, 2); returns the rows written."""
    h2 = 0.5 * dt
    x = x0.copy()
    xt = np.empty(8)
    k1 = np.empty(8)
    k2 = np.empty(8)
    k3 = np.empty(8)
    k4 = np.empty(8)
    for k in range(n + 1):
        t = k * dt
        qdes0, qdes1, qddes0, qddes1 = _reference(t, period, offset, cos_c, sin_c)
        # controller: PD + gravity compensation, clipped
        q0, q1 = x[0], x[1]
        s1, c1 = math.sin(q0), math.cos(q0)
        s2, c2 = math.sin(q1), math.cos(q1)
        gc1 = p[4] * p[5] * (c1 * c2 - s1 * s2)
        gc0 = p[3] * p[5] * c1 + gc1
        u0 = _clip(p[12] * (qdes0 - q0) + p[14] * (qddes0 - x[2]) + gc0, p[16])
        u1 = _clip(p[13] * (qdes1 - q1) + p[15] * (qddes1 - x[3]) + gc1, p[16])
        for i in range(8):
            xs[k, i] = x[i]
        us[k, 0] = u0
        us[k, 1] = u1
        if k == n:
            return k + 1
        # RK4 with u held over the step
        _derivative(x, u0, u1, p, k1)
        for i in range(8):
            xt[i] = x[i] + k1[i] * h2
        _derivative(xt, u0, u1, p, k2)
        for i in range(8):
            xt[i] = x[i] + k2[i] * h2
        _derivative(xt, u0, u1, p, k3)
        for i in range(8):
            xt[i] = x[i] + k3[i] * dt
        _derivative(xt, u0, u1, p, k4)
        finite = True
        for i in range(8):
            x[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0)
            finite = finite and math.isfinite(x[i])
        if not finite:  # exoctl stops at the first non-finite state too
            return k + 1
    return n + 1


def run_numba(d: LoopData, duration: float, p: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The numba loop; output arrays preallocated here, outside the kernel's step loop."""
    n = round(duration / DT)
    xs = np.empty((n + 1, 8))
    us = np.empty((n + 1, 2))
    rows = _numba_kernel(d.x0, p, d.period, d.offset, d.cos, d.sin, DT, n, xs, us)
    return xs[:rows], us[:rows]


# --------------------------------------------------------------------------------------------
# Timing, checking, reporting
# --------------------------------------------------------------------------------------------


def _minor_faults() -> int:
    """Minor page faults of this process so far (0 where ``resource`` is unavailable)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not on Windows
        return 0
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_minflt)


@dataclass
class Timing:
    """Wall times of the timed calls of one implementation and the page faults of each."""

    times: list[float] = field(default_factory=list)
    faults: list[int] = field(default_factory=list)


def time_runs(
    fns: dict[str, Callable[[], object]], repeats: int, collect: bool = True
) -> dict[str, Timing]:
    """Wall times of ``repeats`` calls of each function, interleaved round by round.

    Each function is called once untimed first (warm-up). Then every round calls each
    function once, the order rotated from round to round, so that slow drifts of a noisy
    machine (frequency scaling, neighbours) hit all implementations alike instead of whichever
    happened to be timed in a bad stretch. The garbage collector is off while timing, as in
    ``timeit``. Minor page faults are counted per call: fresh pages for the output buffers
    are a real and allocator-state dependent part of a run's cost.

    ``collect``: garbage is collected before every round (default), which leaves the caches
    cold for whichever call comes first in the round (measured: a 1-step ``exoctl.simulate``
    took 117 us right after a collection, 14 us otherwise; its Python layer touches more
    objects than numba's call does); ``False`` collects once, before the first round.
    """
    names = list(fns)
    for fn in fns.values():
        fn()
    out = {name: Timing() for name in names}
    was_enabled = gc.isenabled()
    try:
        gc.collect()
        for i in range(repeats):
            if collect:
                gc.collect()
            gc.disable()
            for name in names[i % len(names) :] + names[: i % len(names)]:
                fn = fns[name]
                f0 = _minor_faults()
                t0 = time.perf_counter()
                fn()
                t1 = time.perf_counter()
                out[name].faults.append(_minor_faults() - f0)
                out[name].times.append(t1 - t0)
            if was_enabled and collect:
                gc.enable()
    finally:
        if was_enabled:
            gc.enable()
    return out


@dataclass
class Row:
    """One line of the report."""

    name: str
    duration: float
    steps: int
    timing: Timing
    max_dq: float
    sim10_ms: float | None = None
    sim10_note: str = ""
    compile_s: float | None = None

    @property
    def times(self) -> list[float]:
        return self.timing.times

    @property
    def median(self) -> float:
        return statistics.median(self.times)

    @property
    def faults(self) -> float:
        return statistics.median(self.timing.faults)

    @property
    def steps_per_s(self) -> float:
        return self.steps / self.median


def check(name: str, x: FloatArray, u: FloatArray, ref: exoctl.SimulationResult) -> float:
    """Max abs link-angle difference against exoctl over ``x``'s rows; exits if too large."""
    rows = x.shape[0]
    if rows > ref.x.shape[0]:
        sys.exit(f"bench_closed_loop: {name} logged {rows} rows, exoctl {ref.x.shape[0]}")
    dq = float(np.max(np.abs(x[:, 0:2] - ref.x[:rows, 0:2])))
    dx = float(np.max(np.abs(x - ref.x[:rows])))
    du = float(np.max(np.abs(u - ref.u[:rows])))
    span = (rows - 1) * DT
    print(
        f"check {name:>6} vs exoctl over {span:g} s ({rows} rows): max |dq_e| = {dq:.3e} rad, "
        f"max |dx| = {dx:.3e}, max |du| = {du:.3e} N m"
    )
    if not dq < TOLERANCE:  # also catches NaN
        print(
            f"FAIL: {name} does not reproduce exoctl's trajectory "
            f"(max |dq_e| = {dq:.3e} rad >= {TOLERANCE:g} rad)",
            file=sys.stderr,
        )
        sys.exit(1)
    return dq


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def render(
    rows: list[Row], compile_s: float, collect: bool = True
) -> tuple[str, list[dict[str, object]]]:
    """The Markdown report and the CSV records."""
    base = rows[0]
    header = (
        "| implementation | timed run | repeats | median wall [ms] | steps/s "
        "| time/step vs exoctl | 10 s sim [ms] | page faults/run | max abs dq_e vs exoctl [rad] |"
    )
    lines = [
        "# Closed-loop throughput: SEA leg + PD+G, RK4, dt = 1 ms, logged every step",
        "",
        f"- date: {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
        f"- machine: {_cpu_name()}, {os.cpu_count()} logical CPUs, {platform.system()}",
        f"- Python {platform.python_version()}, NumPy {np.__version__}, "
        f"numba {numba.__version__}, exoctl {exoctl.__version__}",
        "",
        header,
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    records: list[dict[str, object]] = []
    for r in rows:
        ratio = base.steps_per_s / r.steps_per_s
        sim10 = "" if r.sim10_ms is None else f"{r.sim10_ms:.2f}{r.sim10_note}"
        dq = "(reference)" if r is base else f"{r.max_dq:.1e}"
        lines.append(
            f"| {r.name} | {r.duration:g} s ({r.steps} steps) | {len(r.times)} "
            f"| {r.median * 1e3:.2f} | {r.steps_per_s:,.0f} | {ratio:.2f}x | {sim10} "
            f"| {r.faults:.0f} | {dq} |"
        )
        records.append(
            {
                "implementation": r.name,
                "duration_s": r.duration,
                "steps": r.steps,
                "repeats": len(r.times),
                "median_s": r.median,
                "min_s": min(r.times),
                "max_s": max(r.times),
                "steps_per_s": r.steps_per_s,
                "time_per_step_vs_exoctl": ratio,
                "sim_10s_ms": r.sim10_ms,
                "minor_page_faults_per_run": r.faults,
                "max_abs_dq_rad": 0.0 if r is base else r.max_dq,
                "compile_s": r.compile_s,
            }
        )
    lines += [
        "",
        f"numba compile time (first call, excluded above): {compile_s:.2f} s.",
        "Medians of wall time (`time.perf_counter`, GC off) after one warm-up run each; exoctl "
        "and numba timed interleaved, round by round, garbage collected "
        + ("before every round. " if collect else "once before the first round (--no-collect). ")
        + "time/step vs exoctl = exoctl's steps/s divided by the implementation's.",
        "The NumPy 10 s figure is one run without warm-up (the correctness check's run). "
        "page faults/run: median minor page faults per timed call (fresh pages for the log).",
        "The Rust core's own figure comes from `cargo bench -p exo-core --bench closed_loop`.",
    ]
    return "\n".join(lines) + "\n", records


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--repeats", type=int, default=15, help="timed runs of exoctl and numba (>= 7)"
    )
    parser.add_argument("--numpy-repeats", type=int, default=3, help="timed runs of NumPy")
    parser.add_argument(
        "--no-collect",
        action="store_true",
        help="collect garbage once before timing, not before every round (warm caches)",
    )
    parser.add_argument(
        "--numpy-duration", type=float, default=1.0, help="simulated seconds per NumPy run"
    )
    parser.add_argument(
        "--out", type=Path, default=ROOT / "out" / "bench", help="folder for the .md and .csv"
    )
    args = parser.parse_args(argv)
    if args.repeats < 7:
        parser.error("--repeats must be at least 7")
    if args.numpy_repeats < 1:
        parser.error("--numpy-repeats must be at least 1")
    n_np = round(args.numpy_duration / DT)
    if n_np < 1 or abs(n_np * DT - args.numpy_duration) > 1e-9 or args.numpy_duration > DURATION:
        parser.error(f"--numpy-duration must be a multiple of {DT:g} s, at most {DURATION:g} s")

    steps = round(DURATION / DT)
    d = loop_data(exoctl.SeaLeg(), exoctl.controllers.PdGravity.paper(), exoctl.GaitReference())
    p = d.packed()

    # Correctness first, over the full 10 s run.
    ref = run_exoctl(DURATION)
    if ref.status != "completed" or ref.x.shape != (steps + 1, 8):
        sys.exit(f"bench_closed_loop: exoctl run {ref.status}, x shape {ref.x.shape}")
    if not np.array_equal(ref.x[0], d.x0):
        sys.exit("bench_closed_loop: exoctl's initial state differs from state_on(q_des(0))")
    t0 = time.perf_counter()
    run_numba(d, DT, p)  # one step: triggers compilation
    compile_s = time.perf_counter() - t0
    x_nb, u_nb = run_numba(d, DURATION, p)
    dq_nb = check("numba", x_nb, u_nb, ref)
    t0 = time.perf_counter()
    x_np, u_np = run_numpy(d, DURATION)
    numpy_10s = time.perf_counter() - t0
    dq_np = check("NumPy", x_np, u_np, ref)
    del ref, x_nb, u_nb, x_np, u_np  # the timed runs start from the same heap for everyone

    # Timing: exoctl and numba interleaved, then NumPy on its shorter run.
    fast = time_runs(
        {"exoctl": lambda: run_exoctl(DURATION), "numba": lambda: run_numba(d, DURATION, p)},
        args.repeats,
        collect=not args.no_collect,
    )
    slow = time_runs({"numpy": lambda: run_numpy(d, args.numpy_duration)}, args.numpy_repeats)
    rows = [
        Row("exoctl (Python API)", DURATION, steps, fast["exoctl"], 0.0),
        Row("numba @njit", DURATION, steps, fast["numba"], dq_nb, compile_s=compile_s),
        Row(
            "NumPy",
            args.numpy_duration,
            n_np,
            slow["numpy"],
            dq_np,
            sim10_ms=numpy_10s * 1e3,
            sim10_note=" (1 run)",
        ),
    ]
    for r in rows[:2]:
        r.sim10_ms = r.median * 1e3

    text, records = render(rows, compile_s, collect=not args.no_collect)
    print()
    print(text, end="")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "closed_loop.md").write_text(text, encoding="utf-8")
    with open(args.out / "closed_loop.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(records[0]))
        writer.writeheader()
        writer.writerows(records)
    print(f"\nwrote {args.out / 'closed_loop.md'} and {args.out / 'closed_loop.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
