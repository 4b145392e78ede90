"""Local stability of a closed loop: linearisation about a point on the reference."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exoctl import _core

__all__ = ["Linearization", "linearize"]


@dataclass(frozen=True)
class Linearization:
    """The continuous-time closed-loop Jacobian ``A`` and its eigenvalues.

    ``eigenvalues`` are sorted by decreasing real part, so ``eigenvalues[0]`` is dominant.
    """

    jacobian: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]
    t: float

    @property
    def max_real(self) -> float:
        """Largest real part, rad/s (> 0: locally unstable)."""
        return float(self.eigenvalues[0].real)

    @property
    def stable(self) -> bool:
        """True when every eigenvalue has a negative real part."""
        return self.max_real < 0.0

    @property
    def dominant_frequency_hz(self) -> float:
        """Oscillation frequency of the dominant eigenvalue, Hz."""
        return float(abs(self.eigenvalues[0].imag) / (2.0 * np.pi))

    @property
    def e_folding_time(self) -> float:
        """Time for the dominant mode to grow (``inf`` if it decays) by a factor e, s."""
        return float(1.0 / self.max_real) if self.max_real > 0 else float("inf")


def linearize(
    plant: _core.SeaLeg,
    controller: Any,
    reference: _core.GaitReference,
    t: float = 0.0,
    x: Any = None,
    xc: Any = None,
) -> Linearization:
    """Linearise ``plant`` under ``controller`` in continuous time (plant states, then the
    law's internal states ``xc``) about state ``x`` (default: on the reference at time ``t``,
    motors on a cascade's virtual reference) by central differences."""
    jac = np.asarray(_core.closed_loop_jacobian(plant, controller, reference, t=t, x=x, xc=xc))
    eig = np.linalg.eigvals(jac).astype(np.complex128)
    order = np.argsort(-eig.real, kind="stable")
    return Linearization(jacobian=jac, eigenvalues=eig[order], t=float(t))
