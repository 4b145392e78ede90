"""Controllers of paper 001, each with its paper preset ``.paper()`` (Table 4 gains).

Every controller validates its gains at construction, allocates nothing while it runs, and
saturates its output to the actuator limit as its last stage. Each can be stepped one sample
at a time (``step(t, y, reference)``, as a device loop would) and passed to
:func:`exoctl.simulate`, which runs it sampled (``control_period``) or in continuous time
(``continuous=True``, for the cascaded laws whose inner motor loop is too stiff to sample).

- :class:`PdGravity`: PD with gravity compensation, eq. (5).
- :class:`Pid`: PID, eq. (11)-(12), with conditional-integration anti-windup.
- :class:`CtSmc`: computed-torque sliding mode, eq. (17)-(26).
- :class:`CtSuperTwisting`: computed-torque super-twisting sliding mode, eq. (27)-(33).
- :class:`BacksteppingSuperTwisting`: backstepping with a super-twisting motor loop,
  eq. (34)-(49).

Paper 002 (section IV.A), on any :class:`exoctl.SerialArm` of 1 to 7 joints (its ``model=``;
default the paper's 4-joint arm), gains a scalar for every joint or one value per joint:

- :class:`ArmPdGravity`: M1, PD with gravity compensation.
- :class:`PrescribedPerformance`: M3 (``form="predefined"``, eq. (12)-(37)) and M2
  (``form="shifted"``, the classic function (11) with a shift function), its RBF network
  over the ``4 dof`` inputs ``[q, qd, alpha_bar, alpha_bar']``; see :func:`m1`, :func:`m2` and
  :func:`m3` for the paper's settings (on its 4-joint arm only).

Paper 002, part 2 (section IV.B, the interaction loop):

- :class:`InteractionController`: the robot side of C1, C2 or C3 (sEMG stiffness (42)-(43),
  intention estimate (38), admittance (3), CLIK (5), M3 inside), stepped once per sample
  from the measured joint state, handle force and sEMG; :func:`exoctl.simulate_hri` runs it
  with a simulated subject.

Paper 001's gains use the paper's symbols (``lambda_`` for Lambda, a Python keyword); a scalar
applies to both joints, a pair is ``(hip, knee)``.
"""

from __future__ import annotations

from typing import Any

from exoctl import _core
from exoctl._core import (
    ArmPdGravity,
    BacksteppingSuperTwisting,
    CtSmc,
    CtSuperTwisting,
    InteractionController,
    PdGravity,
    Pid,
    PrescribedPerformance,
    SerialArm,
)

__all__ = [
    "ALL",
    "ArmPdGravity",
    "BacksteppingSuperTwisting",
    "CtSmc",
    "CtSuperTwisting",
    "InteractionController",
    "PdGravity",
    "Pid",
    "PrescribedPerformance",
    "m1",
    "m2",
    "m3",
    "NnIlc",
]


def m1(model: SerialArm | None = None) -> ArmPdGravity:
    """Paper 002's M1: ``k_p = 135``, ``k_d = 62``, 85 N m; ``model`` supplies ``G0``."""
    return ArmPdGravity.paper(model=model)


def _paper_model(model: SerialArm | None) -> SerialArm | None:
    """``model`` if it is a 4-joint arm (paper 002's presets are written for its arm)."""
    if isinstance(model, SerialArm) and model.dof != 4:
        raise ValueError(f"model: paper 002's arm has 4 joints, this one {model.dof}")
    return model


def m2(model: SerialArm | None = None, **overrides: Any) -> PrescribedPerformance:
    """Paper 002's M2 (our form of its ref. [48]): M3's gains, eq. (11) with ``rho0 = 1``,
    ``phi = 3``, ``rho_inf = 0.02`` on the error shifted by ``(1 - t/3)^3 e(0)``; a 4-joint
    ``model`` (for another arm: :class:`PrescribedPerformance` with ``form="shifted"``)."""
    return PrescribedPerformance("shifted", model=_paper_model(model), **overrides)


def m3(model: SerialArm | None = None, **overrides: Any) -> PrescribedPerformance:
    """Paper 002's M3 with section IV.A's gains (``T = 3``, ``phi = 3``, ``rho_inf = 0.02``),
    a 7-node network over ``[-3, 3]`` of width 10; a 4-joint ``model`` (for another arm:
    :class:`PrescribedPerformance`)."""
    return PrescribedPerformance("predefined", model=_paper_model(model), **overrides)


from exoctl.hybrid import NnIlc  # noqa: E402  (paper 000; lives with the hybrid exoskeleton)

#: The five controllers of paper 001 with the names its tables use: the core's registry
#: (``papers::p001::LawKind``), in table order.
ALL: dict[str, Any] = dict(_core.LAWS)
