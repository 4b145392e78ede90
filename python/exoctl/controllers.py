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

Gains use the paper's symbols (``lambda_`` for Lambda, a Python keyword); a scalar applies to
both joints, a pair is ``(hip, knee)``.
"""

from __future__ import annotations

from typing import Any

from exoctl._core import BacksteppingSuperTwisting, CtSmc, CtSuperTwisting, PdGravity, Pid

__all__ = ["ALL", "BacksteppingSuperTwisting", "CtSmc", "CtSuperTwisting", "PdGravity", "Pid"]

#: The five controllers of paper 001 with the names its tables use.
ALL: dict[str, Any] = {
    "pd_gravity": PdGravity,
    "pid": Pid,
    "ct_smc": CtSmc,
    "ct_stsmc": CtSuperTwisting,
    "bs_stsmc": BacksteppingSuperTwisting,
}
