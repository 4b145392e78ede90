"""Bit-identity check: a hash of the results of the runs the simulation-speed work touches.

Prints one line per run: a SHA-256 prefix of its arrays (``t``, ``x``, ``xc``, ``u``) with its
status and events, of tuning costs, and of a short PSO's result. Run it with two builds on the
same machine and compare the outputs (``diff``): identical lines mean identical numbers, bit for
bit. For example, with an older build's wheel unpacked into ``old/``::

    PYTHONPATH=old python benchmarks/run_hashes.py > old.txt
    python benchmarks/run_hashes.py > new.txt
    diff old.txt new.txt

The runs: every paper-001 law sampled for 10 s at 1 ms, for 2 s on the non-ideal plant logged
every 3rd step, and for 3 s at 200 Hz logged every 7th; each cascade in its two-rate loop (outer
stage at 100 Hz), in continuous time by RK4 at 5e-6 s and by ROS2 at 1e-4 s; eq. (52) for 40
random PD+G and PID gain sets and 6 CT-SMC ones; a 150 x 12 PD+G swarm (seed 42); and the
realisations of the cascades' motor-reference derivatives (command filter, Levant's
differentiator of orders 1 to 3) by RK4 (ideal and non-ideal plant), two-rate and by ROS2.
"""

from __future__ import annotations

import hashlib
import warnings

import numpy as np

import exoctl
from exoctl import controllers as C
from exoctl import tune


def digest(*arrays: object) -> str:
    """SHA-256 prefix of the arrays' float64 bytes, in order."""
    m = hashlib.sha256()
    for a in arrays:
        m.update(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes())
    return m.hexdigest()[:16]


def of_run(r: exoctl.SimulationResult) -> str:
    return f"{digest(r.t, r.x, r.xc, r.u)} {r.status} {r.status_at} {r.events}"


def main() -> None:
    warnings.simplefilter("ignore")  # the failed runs' status warnings: their status is printed
    leg, ref = exoctl.SeaLeg(), exoctl.GaitReference()
    out: dict[str, str] = {}
    laws = [
        ("pdg", C.PdGravity.paper()),
        ("pid", C.Pid.paper()),
        ("ctsmc", C.CtSmc.paper()),
        ("ctst", C.CtSuperTwisting.paper()),
        ("bs", C.BacksteppingSuperTwisting.paper()),
    ]
    for name, law in laws:
        out[f"sim {name} 10s"] = of_run(exoctl.simulate(leg, law, ref, 10.0, dt=1e-3))
        out[f"sim {name} log3 nonideal"] = of_run(
            exoctl.simulate(leg, law, ref, 2.0, dt=1e-3, log_every=3, condition="nonideal")
        )
        held = exoctl.simulate(leg, law, ref, 3.0, dt=1e-3, control_period=5e-3, log_every=7)
        out[f"sim {name} 200 Hz log7"] = of_run(held)
        if name not in ("pdg", "pid"):
            two_rate = exoctl.simulate(
                leg, law, ref, 3.0, dt=1e-3, control_period=1e-2, inner_loop="continuous"
            )
            out[f"sim {name} two-rate"] = of_run(two_rate)
            rk4 = exoctl.simulate(
                leg, law, ref, 0.02, dt=5e-6, continuous=True, integrator="rk4", log_every=20
            )
            out[f"sim {name} ct rk4"] = of_run(rk4)
            ros2 = exoctl.simulate(leg, law, ref, 0.2, dt=1e-4, continuous=True)
            out[f"sim {name} ct ros2"] = of_run(ros2)
    # The realisations of q_m^des', q_m^des'' (command filter; Levant's differentiator at the
    # convergence study's setting, order 2 and L = 1e6, at its default and at orders 1 and 3).
    realised = [
        ("ctst filter", C.CtSuperTwisting, {"motor_reference": "filter", "bandwidth": 2e4}),
        ("ctst levant", C.CtSuperTwisting, {"motor_reference": "levant", "lipschitz": 1e6}),
        ("ctst levant default", C.CtSuperTwisting, {"motor_reference": "levant"}),
        ("ctsmc levant 1", C.CtSmc, {"motor_reference": "levant", "reference_order": 1}),
        (
            "bs levant 3",
            C.BacksteppingSuperTwisting,
            {"motor_reference": "levant", "reference_order": 3},
        ),
    ]
    for name, cls, kwargs in realised:
        law = cls(**kwargs)
        rk4 = exoctl.simulate(
            leg, law, ref, 0.05, dt=5e-6, continuous=True, integrator="rk4", log_every=20
        )
        out[f"sim {name} ct rk4"] = of_run(rk4)
        nonideal = exoctl.simulate(
            leg,
            law,
            ref,
            0.02,
            dt=5e-6,
            continuous=True,
            integrator="rk4",
            log_every=20,
            condition="nonideal",
        )
        out[f"sim {name} ct rk4 nonideal"] = of_run(nonideal)
        two_rate = exoctl.simulate(
            leg, law, ref, 1.0, dt=1e-3, control_period=1e-2, inner_loop="continuous"
        )
        out[f"sim {name} two-rate"] = of_run(two_rate)
        ros2 = exoctl.simulate(leg, law, ref, 0.1, dt=1e-4, continuous=True)
        out[f"sim {name} ct ros2"] = of_run(ros2)
    rng = np.random.default_rng(0)
    for cls in (C.PdGravity, C.Pid, C.CtSmc):
        spec = tune._spec(cls, "ideal", None, None, tune.PAPER_WEIGHTS, tune.DEFAULT_NORMALIZATION)
        local = spec.build()
        x = rng.uniform(0, 500, size=(6 if cls is C.CtSmc else 40, len(local.gain_names)))
        out[f"costs {cls.__name__}"] = digest(local.evaluate(x, threads=2))
    r = tune.pso(C.PdGravity, particles=150, iterations=12, cycles=1, seed=42, progress=False)
    out["pso pdg"] = digest([r.best_cost], *r.gains.values())
    for k, v in out.items():
        print(f"{k:28s} {v}")


if __name__ == "__main__":
    main()
