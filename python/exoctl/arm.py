"""The arm tracking loop from Python: :func:`simulate_arm` and its :class:`ArmResult`.

An arm of 1 to 7 joints (:class:`exoctl.SerialArm`) under M1
(:class:`exoctl.controllers.ArmPdGravity`) or M2/M3
(:class:`exoctl.controllers.PrescribedPerformance`) tracks a joint reference, integrated by
explicit RK4 with the controller sampled every step (zero-order hold) and the torques clipped
to the limit (85 N m by default). On paper 002's 4-joint arm this is section IV.A's loop on
eq. (44)'s trajectory; on any other arm the same loop on a Fourier reference of its joints.
The loop runs in Rust with the GIL released.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, ClassVar, overload

import numpy as np
from numpy.typing import NDArray

from exoctl import _core
from exoctl._validate import integer, warn_status
from exoctl.response import JointTracking, labels, outcome_fields

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from exoctl._core import _TrackingSettings

__all__ = ["Q0_PAPER", "ArmResult", "simulate_arm"]

FloatArray = NDArray[np.float64]

#: Initial state of section IV.A (``exo_core::papers::p002::Q0``).
Q0_PAPER: tuple[float, ...] = tuple(_core.ARM_Q0)

_JOINTS = ("1", "2", "3", "4")


@dataclass(frozen=True)
class ArmResult(JointTracking):
    """One run of the tracking loop.

    Attributes
    ----------
    t : (n,) times, s.
    q, qd : (n, dof) joint positions and velocities (the states).
    u : (n, dof) applied (saturated) torques, N m (the inputs).
    q_ref, qd_ref : (n, dof) the desired trajectory (eq. (44) by default on the 4-joint arm;
        ``q_ref`` is the reference).
    status : ``"completed"``, ``"diverged"`` (state non-finite at ``diverged_at``),
        ``"left_envelope"`` (an angle beyond 10 rad or a velocity beyond 200 rad/s),
        ``"lost_tracking"`` (a joint's error above 0.5 rad) or ``"saturated"`` (a torque at
        ``u_limit`` in more than a quarter of the samples); the most severe that held.
        :func:`simulate_arm` warns (:class:`exoctl.RunStatusWarning`) for each.
    status_at, events : when that condition first held; every condition with its time.
    ppc_status : for M2/M3, the controller's bound events (:class:`exoctl._core.PpcStatus`:
        ``bound_samples``, ``first_bound_time``, ``first_bound_joint``, ``fallback_time``,
        ``nonfinite_samples``, ``samples``); ``None`` for M1.
    initial_error : (dof,) ``e(0) = q(0) - q_c(0)``.

    The labels (``state_labels`` ...) name joints 1 to dof: a run of an arm of other than 4
    joints is an instance of a subclass of this class with its own labels.
    """

    _series: ClassVar[tuple[str, ...]] = ("t", "q", "qd", "u", "q_ref", "qd_ref")
    state_labels = labels(("q", "qd"), _JOINTS)
    input_labels, reference_labels = labels(("tau",), _JOINTS), labels("q", _JOINTS, "{}{}_ref")
    _state_fields, _input_fields, _reference_fields = ("q", "qd"), ("u",), ("q_ref",)

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    u: FloatArray
    q_ref: FloatArray
    qd_ref: FloatArray
    status: str
    diverged_at: float | None
    saturated_samples: int
    ppc_status: _core.PpcStatus | None
    initial_error: FloatArray
    status_at: float | None = None
    events: dict[str, float] | None = None


@cache
def _result_class(dof: int) -> type[ArmResult]:
    """:class:`ArmResult` with the labels of ``dof`` joints (itself for 4)."""
    if dof == len(_JOINTS):
        return ArmResult
    joints = tuple(str(i + 1) for i in range(dof))
    attributes = {
        "state_labels": labels(("q", "qd"), joints),
        "input_labels": labels(("tau",), joints),
        "reference_labels": labels("q", joints, "{}{}_ref"),
        "__doc__": f"An :class:`ArmResult` of a {dof}-joint arm.",
    }
    return type(f"ArmResult{dof}", (ArmResult,), attributes)


_Controller = _core.ArmPdGravity | _core.PrescribedPerformance


@overload
def simulate_arm(
    controller: _Controller,
    /,
    *,
    plant: _core.SerialArm | None = None,
    log_every: int = 1,
    **settings: Unpack[_TrackingSettings],
) -> ArmResult: ...
@overload
def simulate_arm(
    plant: _core.SerialArm,
    controller: _Controller,
    /,
    *,
    log_every: int = 1,
    **settings: Unpack[_TrackingSettings],
) -> ArmResult: ...
def simulate_arm(
    first: _Controller | _core.SerialArm,
    second: _Controller | None = None,
    /,
    *,
    plant: _core.SerialArm | None = None,
    log_every: int = 1,
    **settings: Unpack[_TrackingSettings],
) -> ArmResult:
    """Run the arm tracking loop (paper 002, section IV.A, on any arm of 1 to 7 joints).

    Called as ``simulate_arm(controller, plant=arm, ...)`` or ``simulate_arm(arm, controller,
    ...)``. Omitted values (or ``None``) are the section's (one home:
    ``exo_core::papers::p002::TrackingSpec``); the keywords besides ``controller``, ``plant``
    and ``log_every`` are the core's (``_core._TrackingSettings``).

    Parameters
    ----------
    controller : M1 (``ArmPdGravity``) or M2/M3 (``PrescribedPerformance``) of as many joints
        as the plant; its nominal model is its own (``model=`` at construction).
    plant : the true arm (default ``SerialArm()``, Panda joints 1-4, for a 4-joint
        controller; required for any other).
    duration, dt : run length and RK4 step, s (default 20 s at 1 ms; the controller is
        sampled every step).
    q0, qd0 : initial joint state (default on the 4-joint arm: the paper's ``q0``
        (:data:`Q0_PAPER`); on any other: the reference at ``t = 0``; at rest).
    u_limit : torque limit, N m (the paper: 85).
    reference : on the 4-joint arm, an override of eq. (44): a dict with ``period``,
        ``offset``, ``cos``, ``sin``; on any other arm (required there), a Fourier series of
        its joints: a dict with ``period`` (default ``2 pi``), ``offset`` (a scalar or dof
        values), ``cos`` and ``sin`` (one harmonic as a scalar or dof values, or
        ``(harmonics, dof)``; one alone: the other zero), or a :class:`exoctl.GaitReference`
        for a 2-joint arm.
    log_every : log every this many steps.
    """
    if isinstance(first, _core.SerialArm):
        if plant is not None:
            raise TypeError("plant: given twice (positionally and by keyword)")
        if second is None:
            raise TypeError("controller: missing (simulate_arm(plant, controller, ...))")
        plant, controller = first, second
    else:
        if second is not None:
            raise TypeError("plant: pass it first or by keyword (simulate_arm(plant, controller))")
        controller = first
    if plant is None:
        dof = getattr(controller, "dof", None)
        if dof not in (None, len(_JOINTS)):
            raise ValueError(f"plant: required for a {dof}-joint controller")
        plant = _core.SerialArm()
    run = _core.simulate_arm(
        plant, controller, log_every=integer("log_every", log_every, maximum=2**62), **settings
    )
    result = _result(run)
    warn_status("simulate_arm", result.status, result.events)
    return result


def _result(run: _core.ArmRun) -> ArmResult:
    """The :class:`ArmResult` of a core run (no status warning: the caller warns)."""
    x, q_ref = run.x, run.q_ref
    dof = q_ref.shape[1]
    e0 = run.initial_error
    outcome = run.outcome
    result = _result_class(dof)(
        t=run.t,
        q=x[:, :dof],
        qd=x[:, dof:],
        u=run.u,
        q_ref=q_ref,
        qd_ref=run.qd_ref,
        diverged_at=outcome.diverged_at,
        saturated_samples=run.saturated_samples,
        ppc_status=run.ppc_status,
        initial_error=np.asarray(x[0, :dof] - q_ref[0] if e0 is None else e0, dtype=np.float64),
        **outcome_fields(outcome),
    )
    return result
