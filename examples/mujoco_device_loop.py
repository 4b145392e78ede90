"""An exoctl controller drives a MuJoCo model of the same arm through the device-loop API.

Paper 002's 4-joint arm (``exoctl.SerialArm()``, Panda joints 1-4) is written out as MJCF
from its modified-DH table (:func:`exoctl.interop.mujoco.mjcf`), M1 (PD + gravity
compensation, ``exoctl.controllers.m1()``) is stepped once per millisecond with
``controller.step(t, y, reference)`` on eq. (44)'s trajectory and its torque applied to MuJoCo
for one RK4 step; the same controller and arm then run in exoctl's own loop
(:func:`exoctl.arm.simulate_arm`, RK4 at 1 ms, zero-order hold) and the two trajectories are
compared. Needs the ``interop`` extra (``pip install 'exoctl[interop]'``: MuJoCo and
python-control).

Run: ``python examples/mujoco_device_loop.py [--duration 20] [--plot out/mujoco_loop.png]``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

import exoctl
from exoctl.arm import Q0_PAPER, simulate_arm
from exoctl.controllers import m1
from exoctl.interop import mujoco as xm

#: Eq. (44) of paper 002 (exo_core::papers::p002::DesiredTrajectory::default).
EQ44: dict[str, Any] = {
    "period": 2.0 * math.pi,
    "offset": Q0_PAPER,
    "cos": (0.3, 0.0, -0.3, 0.3),
    "sin": (0.1, 0.1, 0.1, 0.0),
}
U_LIMIT = 85.0  # N m, section IV.A


def compare(duration: float = 20.0, dt: float = 1e-3) -> dict[str, Any]:
    """Run both loops for ``duration`` s at step ``dt``; return the runs and their gaps."""
    arm = exoctl.SerialArm()
    model = xm.model_from_arm(arm, timestep=dt)
    mujoco_run = xm.run_device_loop(
        model,
        m1(),
        lambda t: xm.fourier_rows(t, **EQ44),
        duration=duration,
        q0=Q0_PAPER,
        u_limit=U_LIMIT,
    )
    own = simulate_arm(m1(), plant=arm, duration=duration, dt=dt, u_limit=U_LIMIT)
    return {
        "mujoco": mujoco_run,
        "exoctl": own,
        "max_dq": float(np.max(np.abs(mujoco_run.q - own.q))),
        "max_dqd": float(np.max(np.abs(mujoco_run.qd - own.qd))),
        "max_du": float(np.max(np.abs(mujoco_run.u - own.u))),
        "step_median_us": float(np.median(mujoco_run.step_seconds) * 1e6),
        "step_p99_us": float(np.percentile(mujoco_run.step_seconds, 99) * 1e6),
    }


def plot(result: dict[str, Any], path: Path) -> None:
    """Joint angles of both loops and their difference."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run, own = result["mujoco"], result["exoctl"]
    assert isinstance(run, xm.DeviceLoopRun)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    styles = ("-", "--", "-.", ":")
    markers = ("o", "s", "^", "D")
    every = max(1, run.t.size // 12)
    for j in range(run.q.shape[1]):
        top.plot(own.t, own.q[:, j], styles[j], color=f"C{j}", label=f"q{j + 1} exoctl")
        top.plot(
            run.t[::every],
            run.q[::every, j],
            markers[j],
            color=f"C{j}",
            fillstyle="none",
            linestyle="none",
            label=f"q{j + 1} MuJoCo",
        )
        bottom.semilogy(
            run.t,
            np.abs(run.q[:, j] - own.q[:, j]) + 1e-18,
            styles[j],
            marker=markers[j],
            markevery=every,
            color=f"C{j}",
            label=f"joint {j + 1}",
        )
    top.set_ylabel("joint angle, rad")
    bottom.set_ylabel("|q MuJoCo - q exoctl|, rad")
    bottom.set_xlabel("t, s")
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    dt = float(run.t[1] - run.t[0])
    fig.suptitle(
        f"M1 on the 4-joint Panda arm, eq. (44): MuJoCo (RK4, {dt * 1e3:g} ms) driven through"
        " step() vs exoctl.simulate_arm"
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="run length, s")
    parser.add_argument("--dt", type=float, default=1e-3, help="step and control period, s")
    parser.add_argument("--plot", type=Path, default=None, help="write a PNG here")
    args = parser.parse_args(argv)
    result = compare(args.duration, args.dt)
    own = result["exoctl"]
    print(f"exoctl run: {own.status}, RMSE per joint {np.round(own.rmse(), 5)} rad")
    print(
        f"MuJoCo vs exoctl over {args.duration:g} s: max |dq| {result['max_dq']:.2e} rad,"
        f" max |dqd| {result['max_dqd']:.2e} rad/s, max |du| {result['max_du']:.2e} N m"
    )
    print(
        f"controller.step through Python: median {result['step_median_us']:.1f} us,"
        f" p99 {result['step_p99_us']:.1f} us"
    )
    if args.plot is not None:
        plot(result, args.plot)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
