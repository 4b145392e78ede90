"""Your own device: ``SerialArm`` dynamics next to Pinocchio, and the device loop's call time.

(a) Rigid-body dynamics on the same URDF (tests/fixtures/urdf: the 7-joint Panda, the
double pendulum), both called from Python, in the same run: exoctl's ``mass_matrix`` (CRBA),
``coriolis`` (``C(q, qd) qd``), ``gravity``, ``inverse_dynamics`` (RNEA) and
``forward_dynamics`` (CRBA, RNEA bias and a Cholesky solve) against Pinocchio's ``crba``,
``rnea(q, qd, 0)`` on a gravity-free copy of the model, ``computeGeneralizedGravity``,
``rnea(q, qd, qdd)`` and ``aba(q, qd, tau)`` (the articulated-body algorithm, O(N)).
Pinocchio's model is the URDF with every joint off the chain locked at
zero (``tests/fixtures/urdf/pinocchio_oracle.py``'s reduction, the same chain as
``SerialArm.from_urdf``). Per call: the median of ``--calls`` individually timed calls at one
random state; batch: a Python loop over ``--batch`` random states (neither library takes a
batch of states in one call), the least of ``--repeats`` loops divided by the batch size.
exoctl returns a new NumPy array and checks its input (shape, finite) at every call;
Pinocchio's ``crba`` returns a view of its workspace (the upper triangle only).

(b) The device loop: ``controller.step(t, y, reference)`` of every controller that has it, for
each joint count it accepts (paper 001's five laws on the 2-joint SEA leg; the arm laws on
``SerialArm.from_dh`` chains of 1 to 7 joints where they take them, otherwise the 4-joint
Panda preset; ``ChainLaw``'s PD+G, PID and paper 001's three cascades on series elastic chains
of those arms; ``AdmittanceLoop`` around M1, whose third argument is a sensed force), each call
timed on its own over ``--steps`` samples of a tracking run's time (after ``--warmup`` calls):
median and 99th percentile, for the plain call (a new result array) and for
``step(t, y, reference, out=buf)`` into a caller-owned array, each form on its own controller,
the two alternating in four blocks. Baselines through the same timer: an
empty Python function of the same arguments (the timer's and the call's own cost) and a NumPy
PD law ``clip(-kp e - kd e', -tau_max, tau_max)`` of the same size.

(c) Closed loops through ``exoctl.simulate`` (20 s at 1 ms, RK4, logged every step): M1 and
M3 on the 4-joint arm, PD + gravity and M3 on the 7-joint Panda URDF, and PD + gravity on
that Panda behind series springs (a ``SeaChain``); steps per second.

Markdown and CSV to ``--out`` (default ``out/bench``): ``device.md``, ``device_dynamics.csv``,
``device_loop.csv``. Timing only; nothing is asserted.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import itertools
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from _common import write_report

import exoctl
from exoctl import AdmittanceLoop, ChainLaw, SeaChain, SerialArm
from exoctl.controllers import ALL, ArmPdGravity, PrescribedPerformance, m1, m3

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "urdf"
CHAINS = [
    ("panda", "panda.urdf", "panda_link0", "panda_link8"),
    ("double_pendulum", "double_pendulum.urdf", "base_link", "link2"),
]
# The cascades' link gain and motor loop in (b) (a double pole at 300 rad/s for J = 0.02).
MOTOR_LOOP = {"lambda_": 20.0, "kp_motor": 1800.0, "kv_motor": 12.0}


def _per_call(fn: Callable[..., object], args: tuple, calls: int) -> float:
    """Median seconds of ``calls`` individually timed calls ``fn(*args)`` (after 50 warm-up
    calls)."""
    for _ in range(50):
        fn(*args)
    clock = time.perf_counter_ns
    times = np.empty(calls)
    for k in range(calls):
        start = clock()
        fn(*args)
        times[k] = clock() - start
    return float(np.median(times)) * 1e-9


def _batch(fn: Callable[[Any, Any, Any], object], states: list[tuple], repeats: int) -> float:
    """Least over ``repeats`` of the seconds per state of one Python loop over ``states`` (the
    least, not the median: a loop of tens of milliseconds on a shared machine is often
    preempted, a single call of microseconds rarely)."""
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for q, qd, qdd in states:
            fn(q, qd, qdd)
        runs.append((time.perf_counter() - start) / len(states))
    return min(runs)


def _pinocchio_chain(file: str, tip: str) -> tuple[Any, Any, Any, Any]:
    """Pinocchio's model of the chain (joints off it locked at zero), its data, and a
    gravity-free copy with its data (for ``C(q, qd) qd = rnea(q, qd, 0)`` without ``g``)."""
    import pinocchio as pin

    spec = importlib.util.spec_from_file_location("oracle", FIXTURES / "pinocchio_oracle.py")
    assert spec is not None and spec.loader is not None
    oracle = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(oracle)
    full = pin.buildModelFromUrdf(str(FIXTURES / file))
    keep = oracle.chain_joints(full, full.getFrameId(tip))
    lock = [j for j in range(1, full.njoints) if j not in keep]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    free = model.copy()
    free.gravity.linear[:] = 0.0
    return model, model.createData(), free, free.createData()


def dynamics_rows(calls: int, batch: int, repeats: int) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for name, file, base, tip in CHAINS:
        rows += _chain_rows(name, file, base, tip, calls, batch, repeats)
    return rows


def _chain_rows(
    name: str, file: str, base: str, tip: str, calls: int, batch: int, repeats: int
) -> list[dict[str, Any]]:
    import pinocchio as pin

    arm = SerialArm.from_urdf(FIXTURES / file, base=base, tip=tip)
    model, data, free, free_data = _pinocchio_chain(file, tip)
    n = arm.dof
    assert model.nv == n
    rng = np.random.default_rng(3)
    states = [
        (rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n))
        for _ in range(batch)
    ]
    q, qd, qdd = states[0]
    zero = np.zeros(n)
    # Same numbers first (what is timed computes the same thing).
    m = pin.crba(model, data, q)
    np.testing.assert_allclose(arm.mass_matrix(q), np.triu(m) + np.triu(m, 1).T, atol=1e-9)
    np.testing.assert_allclose(
        arm.coriolis(q, qd), pin.rnea(free, free_data, q, qd, zero), atol=1e-9
    )
    np.testing.assert_allclose(
        arm.gravity(q), pin.computeGeneralizedGravity(model, data, q), atol=1e-9
    )
    np.testing.assert_allclose(
        arm.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd), atol=1e-9
    )
    np.testing.assert_allclose(
        arm.forward_dynamics(q, qd, qdd), pin.aba(model, data, q, qd, qdd), rtol=1e-9, atol=1e-9
    )
    pairs: list[tuple[str, Callable[..., object], Callable[..., object]]] = [
        (
            "mass matrix / crba",
            lambda q, qd, qdd: arm.mass_matrix(q),
            lambda q, qd, qdd: pin.crba(model, data, q),
        ),
        (
            "C qd / rnea(q, qd, 0), no gravity",
            lambda q, qd, qdd: arm.coriolis(q, qd),
            lambda q, qd, qdd: pin.rnea(free, free_data, q, qd, zero),
        ),
        (
            "gravity / computeGeneralizedGravity",
            lambda q, qd, qdd: arm.gravity(q),
            lambda q, qd, qdd: pin.computeGeneralizedGravity(model, data, q),
        ),
        (
            "inverse dynamics / rnea",
            lambda q, qd, qdd: arm.inverse_dynamics(q, qd, qdd),
            lambda q, qd, qdd: pin.rnea(model, data, q, qd, qdd),
        ),
        (
            "forward dynamics / aba (tau = the third vector)",
            lambda q, qd, tau: arm.forward_dynamics(q, qd, tau),
            lambda q, qd, tau: pin.aba(model, data, q, qd, tau),
        ),
    ]
    rows = []
    for what, ours, theirs in pairs:
        one_ours = _per_call(ours, (q, qd, qdd), calls)
        one_theirs = _per_call(theirs, (q, qd, qdd), calls)
        many_ours = _batch(ours, states, repeats)
        many_theirs = _batch(theirs, states, repeats)
        rows.append(
            {
                "chain": name,
                "dof": n,
                "what": what,
                "exoctl_call_us": one_ours * 1e6,
                "pinocchio_call_us": one_theirs * 1e6,
                "ratio_call": one_ours / one_theirs,
                "exoctl_batch_us": many_ours * 1e6,
                "pinocchio_batch_us": many_theirs * 1e6,
                "ratio_batch": many_ours / many_theirs,
            }
        )
    return rows


def _dh_chain(n: int) -> SerialArm:
    """An n-joint arm from a modified-DH table (alternating +-90 degree twists, 0.3 m links)."""
    links = []
    for k in range(n):
        links.append(
            {
                "a": 0.0 if k == 0 else 0.1,
                "alpha": 0.0 if k == 0 else (np.pi / 2 if k % 2 else -np.pi / 2),
                "d": 0.3,
                "mass": 2.0,
                "com": [0.0, 0.0, 0.15],
                "inertia": [0.02, 0.0, 0.0, 0.02, 0.0, 0.005],
            }
        )
    return SerialArm.from_dh(links)


def _timed(step: Callable[[float, Any, Any], object], ys: Any, refs: Any, ts: Any) -> np.ndarray:
    clock = time.perf_counter_ns
    out = np.empty(len(ts))
    for k in range(len(ts)):
        y, r, t = ys[k], refs[k], ts[k]
        start = clock()
        step(t, y, r)
        out[k] = clock() - start
    return out * 1e-9


def _samples(n: int, steps: int, dt: float, with_motor: bool) -> tuple[list, list, list]:
    """States near a sinusoidal reference and the reference rows, at ``steps`` times."""
    rng = np.random.default_rng(11)
    ts, ys, refs = [], [], []
    for k in range(steps):
        t = k * dt
        q = 0.3 * np.sin(t + np.arange(n))
        qd = 0.3 * np.cos(t + np.arange(n))
        qdd = -q
        noise = 1e-3 * rng.standard_normal(n)
        state = [q + noise, qd]
        if with_motor:
            state += [q + noise, qd]  # motor angle/velocity = link's (SEA state of paper 001)
        ts.append(t)
        ys.append(np.concatenate(state))
        refs.append(np.stack([q, qd, qdd]))
    return ts, ys, refs


def loop_rows(steps: int, warmup: int) -> tuple[list[dict[str, Any]], list[str]]:
    dt = 1e-3
    rows: list[dict[str, Any]] = []
    notes: list[str] = []
    missing: dict[tuple[str, str], list[int]] = {}

    def add(
        name: str,
        n: int,
        make: Callable[[], Any],
        motor: bool,
        out: bool = True,
        force: bool = False,
    ) -> None:
        """Times ``step(t, y, r)`` of the callable ``make()`` returns and, with ``out``,
        ``step(t, y, r, out=buf)`` (the result written into a caller-owned array) of a
        second one on the same samples: each goes through the samples in order (warm-up
        first), the two forms alternating block by block so that both see the same load.
        With ``force``, ``r`` is a sensed task-plane force (2,) instead of reference rows
        (the admittance loop's third argument)."""
        ts, ys, refs = _samples(n, steps + warmup, dt, motor)
        if force:
            refs = [np.array([2.0 * np.sin(t), -1.0]) for t in ts]
        buf = np.empty(n)
        plain, other = make(), make()

        def into(t: float, y: Any, r: Any) -> object:
            return other(t, y, r, out=buf)

        forms: list[Callable[[float, Any, Any], object]] = [plain, into] if out else [plain]
        times: list[list[np.ndarray]] = [[] for _ in forms]
        bounds = [0, warmup] + [warmup + (b + 1) * steps // 4 for b in range(4)]
        for b, (lo, hi) in enumerate(itertools.pairwise(bounds)):
            for k, form in enumerate(forms):
                block = _timed(form, ys[lo:hi], refs[lo:hi], ts[lo:hi])
                if b > 0:  # the first block is the warm-up
                    times[k].append(block)
        stats = [np.concatenate(t) for t in times]
        rows.append(
            {
                "controller": name,
                "joints": n,
                "median_us": float(np.median(stats[0])) * 1e6,
                "p99_us": float(np.percentile(stats[0], 99)) * 1e6,
                "median_out_us": float(np.median(stats[-1])) * 1e6 if out else float("nan"),
                "p99_out_us": float(np.percentile(stats[-1], 99)) * 1e6 if out else float("nan"),
                "calls": stats[0].size,
            }
        )

    def empty(t: float, y: Any, r: Any) -> None:
        return None

    def numpy_pd(n: int) -> Callable[[float, Any, Any], object]:
        kp, kd, tau_max = np.full(n, 135.0), np.full(n, 62.0), np.full(n, 85.0)

        def step(t: float, y: Any, r: Any) -> Any:
            return np.clip(-kp * (y[:n] - r[0]) - kd * (y[n : 2 * n] - r[1]), -tau_max, tau_max)

        return step

    add("(empty Python function, with the timer)", 2, lambda: empty, True, out=False)
    for name, cls in ALL.items():
        add(f"{name} (paper 001, SEA leg)", 2, lambda cls=cls: cls.paper().step, True)
    for n in (2, 4, 7):
        add("(NumPy PD, baseline)", n, lambda n=n: numpy_pd(n), False, out=False)
    for n in range(1, 8):
        arm = SerialArm() if n == 4 else _dh_chain(n)
        for label, make in (
            (
                "ArmPdGravity (M1)",
                lambda arm: m1(model=arm) if arm.dof == 4 else ArmPdGravity(model=arm),
            ),
            (
                "PrescribedPerformance (M3)",
                lambda arm: (
                    m3(model=arm)
                    if arm.dof == 4
                    else PrescribedPerformance("predefined", model=arm)
                ),
            ),
        ):
            try:
                make(arm)  # a joint count the law does not take is listed, not timed
            except ValueError as exc:
                missing.setdefault((label, str(exc).split(",")[0]), []).append(n)
                continue
            add(label, n, lambda make=make, arm=arm: make(arm).step, False)
        chain = SeaChain(
            arm, stiffness=3000.0, motor_inertia=0.02, motor_damping=5.0, torque_limit=80.0
        )
        for label, law in (
            ("ChainLaw PD+G (SEA chain)", lambda c: ChainLaw.pd_gravity(c, kp=300.0, kd=5.0)),
            ("ChainLaw PID (SEA chain)", lambda c: ChainLaw.pid(c, kp=300.0, ki=50.0, kd=5.0)),
            (
                "ChainLaw CT-SMC (SEA chain)",
                lambda c: ChainLaw.ct_smc(c, k=2.0, phi=0.05, **MOTOR_LOOP),
            ),
            (
                "ChainLaw CT-ST-SMC (SEA chain)",
                lambda c: ChainLaw.ct_super_twisting(c, k1=2.0, k2=20.0, **MOTOR_LOOP),
            ),
            (
                "ChainLaw BS-ST-SMC (SEA chain)",
                lambda c: ChainLaw.backstepping_super_twisting(
                    c, kd=2.0, lambda_=20.0, k1=50.0, k2=100.0
                ),
            ),
        ):
            add(label, n, lambda law=law, chain=chain: law(chain).step, True)

        def admittance(arm: SerialArm = arm) -> Any:
            inner = ArmPdGravity(model=arm, kp=400.0, kd=40.0, tau_max=80.0)
            q0 = 0.3 * np.sin(np.arange(arm.dof)) + 0.5
            return AdmittanceLoop(
                arm, inner, mass=2.0, damping=40.0, stiffness=200.0, clik_gain=1000.0, q0=q0
            )

        try:
            admittance()
        except ValueError as exc:
            missing.setdefault(("AdmittanceLoop", str(exc).split(",")[0]), []).append(n)
        else:
            add("AdmittanceLoop around M1", n, lambda: admittance().step, False, force=True)
    for (label, why), counts in missing.items():
        notes.append(f"{label}: not available for N = {counts} ({why})")
    return rows, notes


def closed_loop_rows() -> tuple[list[dict[str, Any]], list[str]]:
    rows, notes = [], []
    panda = SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link8")
    # The Panda cases of tests/test_arm_laws.py and tests/test_sea_chain.py (their gains, the
    # wrist's lower; references about a bent pose).
    home = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
    swing = {"period": 4.0, "offset": home, "cos": 0.2, "sin": 0.1}
    kp, kd = [400.0] * 4 + [50.0, 50.0, 20.0], [40.0] * 4 + [4.0, 4.0, 1.5]
    springs = SeaChain(
        SerialArm.from_urdf(FIXTURES / "panda.urdf", base="panda_link0", tip="panda_link7"),
        stiffness=4000.0,
        motor_inertia=0.01,
        motor_damping=5.0,
        torque_limit=87.0,
    )
    mid = [0.0, 0.3, 0.0, -1.5, 0.0, 1.8, 0.4]
    spring_swing = {"period": 4.0, "offset": mid, "sin": 0.1}
    spring_law = ChainLaw.pd_gravity(
        springs, kp=[400.0] * 4 + [100.0] * 3, kd=[20.0] * 4 + [2.0] * 3, motor_damping=10.0
    )
    cases: list[tuple[str, Callable[[], tuple[Any, Any, Any, dict[str, Any]]]]] = [
        ("M1, 4-joint Panda preset", lambda: (SerialArm(), m1(), None, {})),
        ("M3, 4-joint Panda preset", lambda: (SerialArm(), m3(), None, {})),
        (
            "PD+G (ArmPdGravity), 7-joint Panda URDF",
            lambda: (panda, ArmPdGravity(model=panda, kp=kp, kd=kd), swing, {}),
        ),
        (
            "M3 (PrescribedPerformance), 7-joint Panda URDF, model 20 % light",
            lambda: (panda, PrescribedPerformance(model=panda.scaled(0.8)), swing, {}),
        ),
        (
            "PD+G (ChainLaw), 7-joint Panda URDF behind springs",
            lambda: (springs, spring_law, spring_swing, {}),
        ),
    ]
    for label, make in cases:
        try:
            plant, controller, reference, start = make()
            exoctl.simulate(plant, controller, reference, duration=0.1, dt=1e-3, **start)
        except (ValueError, TypeError) as exc:
            notes.append(f"{label}: not available through simulate ({exc})")
            continue
        times = []
        for _ in range(3):
            begin = time.perf_counter()
            res = exoctl.simulate(plant, controller, reference, duration=20.0, dt=1e-3, **start)
            times.append(time.perf_counter() - begin)
        wall = statistics.median(times)
        rows.append(
            {
                "case": label,
                "steps": res.t.size - 1,
                "wall_s": wall,
                "steps_per_s": (res.t.size - 1) / wall,
                "status": res.status,
            }
        )
    return rows, notes


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=5000, help="timed calls per function")
    parser.add_argument("--batch", type=int, default=1000, help="states per batch")
    parser.add_argument("--repeats", type=int, default=7, help="batches per function")
    parser.add_argument("--steps", type=int, default=20000, help="timed step() calls")
    parser.add_argument("--warmup", type=int, default=500, help="untimed step() calls first")
    parser.add_argument("--out", type=Path, default=Path("out/bench"))
    args = parser.parse_args()

    lines = [f"# Your own device (exoctl {exoctl.__version__})", ""]
    if importlib.util.find_spec("pinocchio") is None:
        lines += ["(a) skipped: Pinocchio (`pin`) is not installed.", ""]
        dyn: list[dict[str, Any]] = []
    else:
        import pinocchio as pin

        dyn = dynamics_rows(args.calls, args.batch, args.repeats)
        lines += [
            f"## (a) Rigid-body dynamics from Python: exoctl vs Pinocchio {pin.__version__}",
            "",
            f"Per call: median of {args.calls} timed calls; batch: a Python loop over "
            f"{args.batch} states, least of {args.repeats}, per state. Ratio = exoctl / "
            "Pinocchio (below 1: exoctl faster).",
            "",
            "| chain | dof | exoctl / Pinocchio | exoctl call [us] | Pinocchio call [us] | "
            "ratio | exoctl batch [us/state] | Pinocchio batch [us/state] | ratio |",
            "|---|---:|---|---:|---:|---:|---:|---:|---:|",
        ]
        lines += [
            f"| {r['chain']} | {r['dof']} | {r['what']} | {r['exoctl_call_us']:.2f} | "
            f"{r['pinocchio_call_us']:.2f} | {r['ratio_call']:.2f} | {r['exoctl_batch_us']:.2f}"
            f" | {r['pinocchio_batch_us']:.2f} | {r['ratio_batch']:.2f} |"
            for r in dyn
        ]
        lines.append("")
        _write_csv(args.out / "device_dynamics.csv", dyn)

    loop, loop_notes = loop_rows(args.steps, args.warmup)
    lines += [
        "## (b) The device loop: `controller.step(t, y, reference)` through Python",
        "",
        f"Each call timed on its own (`time.perf_counter_ns`), {args.steps} calls (after "
        f"{args.warmup} warm-up calls per block of four); the first row is the cost of the timer "
        "and of a Python call that does nothing. `out=`: the same law and samples with the "
        "result written into a caller-owned array (`step(t, y, r, out=buf)`), alternated with "
        "the plain call block by block.",
        "",
        "| controller | joints | median [us] | p99 [us] | median, out= [us] | p99, out= [us] |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {r['controller']} | {r['joints']} | {r['median_us']:.2f} | {r['p99_us']:.2f} | "
        f"{r['median_out_us']:.2f} | {r['p99_out_us']:.2f} |".replace("nan", "-")
        for r in loop
    ]
    lines += [""] + [f"- {note}" for note in loop_notes] + [""]
    _write_csv(args.out / "device_loop.csv", loop)

    closed, closed_notes = closed_loop_rows()
    lines += [
        "## (c) Closed loop through `exoctl.simulate` (20 s at 1 ms, RK4, median of 3)",
        "",
        "| case | steps | wall [s] | steps/s | status |",
        "|---|---:|---:|---:|---|",
    ]
    lines += [
        f"| {r['case']} | {r['steps']} | {r['wall_s']:.4f} | {r['steps_per_s']:,.0f} | "
        f"{r['status']} |"
        for r in closed
    ]
    lines += [""] + [f"- {note}" for note in closed_notes]
    write_report(args.out, "device.md", lines)


if __name__ == "__main__":
    main()
