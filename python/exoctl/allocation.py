"""Paper 000's model-predictive allocation of a joint torque between FES and a motor.

The allocator chooses the stimulation of a joint's two muscles (extensor, flexor) over a
horizon so as to minimise the discretised eq. (49) of paper 000,

    J = sum_k delta [ m_k^2 + sum_m w / (mu_m + U) (tau_m / tau_c)^2 ] + penalties,

with the motor taking the remainder of the demand (eq. (27)) and the muscles' activation and
fatigue predicted exactly as the plant integrates them. Two solvers minimise the same ``J``:
Clarabel on a sparse QP (``formulation="frozen"``: fatigue held over the horizon, one QP;
``"sqp"``: Gauss-Newton sequential QP, about two QPs), the same QPs with exoctl's own
allocation-free interior-point method (``solver="interior"``: Clarabel's answer to the
tolerance, a few times faster), and the paper's Table 1 gradient method
(``solver="gradient"``), corrected with an activation costate. See ``docs/assumptions.md``
(E5-E7, Q) for every choice the paper leaves open.

Example::

    import numpy as np
    from exoctl import HybridSitToStand
    from exoctl.allocation import MpcAllocator
    exo = HybridSitToStand()
    alloc = MpcAllocator(exo, "knee", horizon=20, solver="clarabel")
    demand = np.linspace(60.0, 110.0, 20)        # knee torque over the horizon, N m
    peak = exo.params()["peak_torque"][:2]       # knee extensor, flexor, N m
    gains = 0.8 * np.outer(peak, np.ones(20))    # torque per unit mu * a along the motion
    out = alloc.step(demand, gains, activation=[0.3, 0.0], fatigue=[0.9, 1.0])
    print(out.stimulation, out.share, out.status)  # AllocationStatus.SOLVED / FALLBACK
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from exoctl import _core
from exoctl._core import AllocationLog, AllocationStatus, AllocationStep, QpData

__all__ = [
    "AllocationLog",
    "AllocationResult",
    "AllocationSettings",
    "AllocationStatus",
    "AllocationStep",
    "MpcAllocator",
    "QpData",
]

#: The core's defaults (``exo_core::allocation::AllocationSettings::default``): their one home.
_DEFAULTS = _core.allocation_defaults()

#: One allocation (typed, frozen; the former name of :class:`AllocationStep`).
AllocationResult = AllocationStep


@dataclass(frozen=True)
class AllocationSettings:
    """Settings of the allocation; the defaults are the Rust core's (documented in
    ``docs/assumptions.md``, E6) and every rule is checked there.

    horizon, step : number of steps and their length (s); the device should allocate every
        ``step`` (the plan is shifted by one step between calls). Default 20 x 50 ms.
    solver : ``"clarabel"``, ``"interior"`` (the same QP with exoctl's banded interior-point
        method) or ``"gradient"`` (Table 1).
    formulation : ``"sqp"`` or ``"frozen"`` (QP solvers only).
    w, u_offset : the weight ``w / (mu + U)`` of eq. (49); fresh-muscle FES share is about
        ``(1 + U) / (1 + U + w)``.
    stimulation_penalty, rate_penalty : small penalties on ``u^2`` and on its step change,
        which make the problem strictly convex and the stimulation smooth.
    slack, slack_linear : quadratic and linear penalties on exceeding the motor limit.
    torque_scale : torque normalisation (N m); default the larger muscle peak torque.
    stimulation_bounds : ``(lower, upper)`` within [0, 1] (a comfort limit lowers ``upper``).
    qp_tolerance : the QP solver's gap and feasibility tolerance on the normalised QP (1e-6).
    qp_max_iterations : its interior-point limit per QP (100); reaching it falls back.
    max_iterations, tolerance : SQP (default 5, 1e-4 on the stimulation change) or Table 1
        (default 200, 1e-10 on the cost change).
    """

    horizon: int = _DEFAULTS["horizon"]
    step: float = _DEFAULTS["step"]
    solver: str = _DEFAULTS["solver"]
    formulation: str = _DEFAULTS["formulation"]
    w: float = _DEFAULTS["w"]
    u_offset: float = _DEFAULTS["u_offset"]
    stimulation_penalty: float = _DEFAULTS["stimulation_penalty"]
    rate_penalty: float = _DEFAULTS["rate_penalty"]
    slack: float = _DEFAULTS["slack"]
    slack_linear: float = _DEFAULTS["slack_linear"]
    torque_scale: float | None = _DEFAULTS["torque_scale"]
    stimulation_bounds: tuple[float, float] = _DEFAULTS["stimulation_bounds"]
    qp_tolerance: float = _DEFAULTS["qp_tolerance"]
    qp_max_iterations: int = _DEFAULTS["qp_max_iterations"]
    max_iterations: int | None = _DEFAULTS["max_iterations"]
    tolerance: float | None = _DEFAULTS["tolerance"]

    def as_dict(self) -> dict[str, Any]:
        """The keyword form the Rust core takes (``None``: the core's default)."""
        return asdict(self)


class MpcAllocator(_core.MpcAllocator):
    """The allocation of one joint (``"knee"`` or ``"hip"``) of a :class:`HybridSitToStand`.

    Built once (Clarabel's QP with its fixed sparsity pattern), updated and solved at every
    :meth:`step`. Keyword arguments are the fields of :class:`AllocationSettings`; the
    settings used are :attr:`settings`. :meth:`step`, :meth:`cost`, :meth:`plan`,
    :meth:`counters`, :meth:`reset`, :meth:`qp_data` and :attr:`horizon` are the core's
    (documented in ``exoctl/_core.pyi``).
    """

    settings: AllocationSettings
    joint: str

    def __new__(
        cls,
        plant: _core.HybridSitToStand | None = None,
        joint: str = "knee",
        settings: AllocationSettings | None = None,
        **kwargs: Any,
    ) -> MpcAllocator:
        if settings is not None and kwargs:
            raise TypeError("pass either settings or keyword arguments, not both")
        chosen = settings_of("settings", settings if settings is not None else kwargs)
        self = super().__new__(cls, plant, joint, **chosen.as_dict())
        self.settings, self.joint = chosen, joint
        return self


def settings_of(name: str, value: Any) -> AllocationSettings:
    """``value`` as :class:`AllocationSettings`: itself, or a dict of its fields (unknown or
    ill-typed fields raise ``TypeError`` naming ``name``)."""
    if isinstance(value, AllocationSettings):
        return value
    if isinstance(value, dict):
        try:
            return AllocationSettings(**value)
        except TypeError as exc:
            raise TypeError(f"{name}: {exc}") from None
    raise TypeError(
        f"{name}: expected an exoctl.allocation.AllocationSettings or a dict of its fields, "
        f"got {type(value).__name__}"
    )
