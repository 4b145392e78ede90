"""Paper 002's tracking loop from Python: :func:`simulate_arm` and its :class:`ArmResult`.

The 4-joint arm (:class:`exoctl.SerialArm`) under M1 (:class:`exoctl.controllers.ArmPdGravity`)
or M2/M3 (:class:`exoctl.controllers.PrescribedPerformance`) tracks eq. (44)'s trajectory,
integrated by explicit RK4 with the controller sampled every step (zero-order hold) and the
torques clipped to the 85 N m limit. The loop runs in Rust with the GIL released.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from exoctl import _core
from exoctl._validate import integer, warn_status
from exoctl.response import TimeResponse, labels, outcome_fields

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from exoctl._core import _TrackingSettings

__all__ = ["Q0_PAPER", "ArmResult", "simulate_arm"]

FloatArray = NDArray[np.float64]

#: Initial state of section IV.A (``exo_core::papers::p002::Q0``).
Q0_PAPER: tuple[float, ...] = tuple(_core.ARM_Q0)

_JOINTS = ("1", "2", "3", "4")


@dataclass(frozen=True)
class ArmResult(TimeResponse):
    """One run of the tracking loop.

    Attributes
    ----------
    t : (n,) times, s.
    q, qd : (n, 4) joint positions and velocities (the states).
    u : (n, 4) applied (saturated) torques, N m (the inputs).
    q_ref, qd_ref : (n, 4) the desired trajectory (eq. (44) by default; ``q_ref`` is the
        reference).
    status : ``"completed"``, ``"diverged"`` (state non-finite at ``diverged_at``),
        ``"left_envelope"`` (an angle beyond 10 rad or a velocity beyond 200 rad/s),
        ``"lost_tracking"`` (a joint's error above 0.5 rad) or ``"saturated"`` (a torque at
        ``u_limit`` in more than a quarter of the samples); the most severe that held.
        :func:`simulate_arm` warns (:class:`exoctl.RunStatusWarning`) for each.
    status_at, events : when that condition first held; every condition with its time.
    ppc_status : for M2/M3, the controller's bound events (:class:`exoctl._core.PpcStatus`:
        ``bound_samples``, ``first_bound_time``, ``first_bound_joint``, ``fallback_time``,
        ``nonfinite_samples``, ``samples``); ``None`` for M1.
    initial_error : (4,) ``e(0) = q(0) - q_c(0)``.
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

    @property
    def error(self) -> FloatArray:
        """(n, 4) tracking error ``e = q - q_c``."""
        return self.q - self.q_ref

    def rmse(self, t_from: float = 0.0) -> FloatArray:
        """(4,) root-mean-square error per joint over ``t >= t_from`` (the paper's RMSE)."""
        mask = self.t >= t_from
        if not np.any(mask):
            raise _core.InvalidArgumentError(f"t_from: no samples at or after {t_from}")
        return np.asarray(np.sqrt(np.mean(self.error[mask] ** 2, axis=0)))

    def peak_torque(self) -> FloatArray:
        """(4,) largest applied ``|tau|`` per joint, N m."""
        return np.asarray(np.max(np.abs(self.u), axis=0))


def simulate_arm(
    controller: _core.ArmPdGravity | _core.PrescribedPerformance,
    *,
    plant: _core.SerialArm | None = None,
    log_every: int = 1,
    **settings: Unpack[_TrackingSettings],
) -> ArmResult:
    """Run the tracking loop of paper 002, section IV.A.

    Omitted values (or ``None``) are the section's (one home:
    ``exo_core::papers::p002::TrackingSpec``); the keywords besides ``controller``, ``plant``
    and ``log_every`` are the core's (``_core._TrackingSettings``).

    Parameters
    ----------
    controller : M1 (``ArmPdGravity``) or M2/M3 (``PrescribedPerformance``); its nominal model
        is its own (``model=`` at construction).
    plant : the true arm (default ``SerialArm()``, Panda joints 1-4).
    duration, dt : run length and RK4 step, s (default 20 s at 1 ms; the controller is
        sampled every step).
    q0, qd0 : initial joint state (default: the paper's ``q0`` (:data:`Q0_PAPER`), at rest).
    u_limit : torque limit, N m (the paper: 85).
    reference : override of eq. (44): a dict with ``period``, ``offset``, ``cos``, ``sin``.
    log_every : log every this many steps.
    """
    plant = plant if plant is not None else _core.SerialArm()
    run = _core.simulate_arm(
        plant, controller, log_every=integer("log_every", log_every, maximum=2**62), **settings
    )
    x, q_ref = run.x, run.q_ref
    e0 = run.initial_error
    outcome = run.outcome
    result = ArmResult(
        t=run.t,
        q=x[:, :4],
        qd=x[:, 4:],
        u=run.u,
        q_ref=q_ref,
        qd_ref=run.qd_ref,
        diverged_at=outcome.diverged_at,
        saturated_samples=run.saturated_samples,
        ppc_status=run.ppc_status,
        initial_error=np.asarray(x[0, :4] - q_ref[0] if e0 is None else e0, dtype=np.float64),
        **outcome_fields(outcome),
    )
    warn_status("simulate_arm", result.status, result.events)
    return result
