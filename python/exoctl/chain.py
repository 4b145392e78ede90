"""Series-elastic chains from Python: :func:`simulate_chain` and its :class:`ChainResult`.

A :class:`exoctl.SeaChain` (series elastic actuators on any :class:`exoctl.SerialArm` of 1 to
7 joints) under a :class:`exoctl.ChainLaw` (PD+G or PID) tracks a joint reference, integrated
by explicit RK4 with the law sampled every step (zero-order hold), the motor torques clipped
to the limit (the chain's ``torque_limit``, and each joint's URDF ``effort``), and the run
checked against the envelope and the joints' position and speed limits. The loop runs in Rust
with the GIL released.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exoctl import _core
from exoctl._validate import integer, warn_status
from exoctl.response import JointTracking, labels, outcome_fields

__all__ = ["ChainResult", "simulate_chain"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ChainResult(JointTracking):
    """One tracking run of a series-elastic chain.

    Attributes
    ----------
    t : (n,) times, s.
    q, qd, qm, qdm : (n, dof) link and motor positions and velocities (the states).
    u : (n, dof) applied (clipped) motor torques, N m (the inputs).
    q_ref, qd_ref : (n, dof) the reference.
    u_limit : (dof,) the torque limit applied per joint, N m.
    status : ``"completed"``, ``"diverged"``, ``"left_envelope"`` (an angle beyond 10 rad, a
        velocity beyond 200 rad/s, or a joint outside its position or speed limits),
        ``"lost_tracking"`` (a joint's error above 0.5 rad) or ``"saturated"`` (a torque at its
        limit in more than a quarter of the samples); the most severe that held.
        :func:`simulate_chain` warns (:class:`exoctl.RunStatusWarning`) for each.
    status_at, events : when that condition first held; every condition with its time.
    """

    _series: ClassVar[tuple[str, ...]] = ("t", "q", "qd", "qm", "qdm", "u", "q_ref", "qd_ref")
    _state_fields, _input_fields, _reference_fields = ("q", "qd", "qm", "qdm"), ("u",), ("q_ref",)

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qm: FloatArray
    qdm: FloatArray
    u: FloatArray
    q_ref: FloatArray
    qd_ref: FloatArray
    u_limit: FloatArray
    status: str
    diverged_at: float | None
    saturated_samples: int
    status_at: float | None = None
    events: dict[str, float] | None = None


@cache
def _result_class(dof: int) -> type[ChainResult]:
    """:class:`ChainResult` with the labels of ``dof`` joints."""
    joints = tuple(str(i + 1) for i in range(dof))
    attributes = {
        "state_labels": labels(("q", "qd", "qm", "qdm"), joints),
        "input_labels": labels(("tau",), joints),
        "reference_labels": labels("q", joints, "{}{}_ref"),
        "__doc__": f"A :class:`ChainResult` of a {dof}-joint chain.",
    }
    return type(f"ChainResult{dof}", (ChainResult,), attributes)


def simulate_chain(
    plant: _core.SeaChain,
    controller: _core.ChainLaw,
    *,
    reference: _core.PiecewiseReference | _core.GaitReference | dict[str, Any],
    duration: float,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    u_limit: ArrayLike | None = None,
    log_every: int = 1,
) -> ChainResult:
    """Run ``controller`` on ``plant`` along ``reference``.

    Parameters
    ----------
    plant : the true chain; ``controller`` (of the same joint count) carries its own model.
    reference : a :class:`exoctl.PiecewiseReference` of the chain's joints (a spline or a
        recording, :mod:`exoctl.references`); a Fourier series as a dict with ``period`` (s,
        default ``2 pi``), ``offset`` (a scalar or dof values, default 0) and ``cos``, ``sin``
        (one harmonic as a scalar or dof values, or one row of dof per harmonic; one alone
        makes the other zero); or a :class:`exoctl.GaitReference` for a two-joint chain.
    duration, dt : run length and RK4 step (the law is sampled every step), s.
    q0, qd0 : initial link state (default: on the reference), with the motors wound to hold
        it (:meth:`exoctl.SeaChain.state_on`).
    u_limit : torque limit per joint or for all, N m (default: the chain's ``torque_limit``);
        a joint's URDF ``effort`` clips it further.
    log_every : log every this many steps.
    """
    log_every = integer("log_every", log_every, maximum=2**62)
    run = _core.simulate_chain(
        plant,
        controller,
        reference=reference,
        duration=duration,
        dt=dt,
        q0=q0,
        qd0=qd0,
        u_limit=u_limit,
        log_every=log_every,
    )
    result = _result(run, plant.dof)
    warn_status("simulate_chain", result.status, result.events)
    return result


def _result(run: _core.ChainRun, n: int) -> ChainResult:
    """The :class:`ChainResult` of a core run of ``n`` joints (no status warning: the caller
    warns)."""
    x = run.x
    return _result_class(n)(
        t=run.t,
        q=x[:, :n],
        qd=x[:, n : 2 * n],
        qm=x[:, 2 * n : 3 * n],
        qdm=x[:, 3 * n :],
        u=run.u if run.u.ndim == 2 else run.u[:, None],
        q_ref=run.q_ref if run.q_ref.ndim == 2 else run.q_ref[:, None],
        qd_ref=run.qd_ref if run.qd_ref.ndim == 2 else run.qd_ref[:, None],
        u_limit=np.asarray(run.u_limit, dtype=np.float64),
        diverged_at=run.outcome.diverged_at,
        saturated_samples=run.saturated_samples,
        **outcome_fields(run.outcome),
    )
