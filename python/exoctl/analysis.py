"""Local stability of a closed loop: linearisation about a point on the reference."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from exoctl import _core

if TYPE_CHECKING:
    import control

__all__ = ["Linearization", "linearize"]


@dataclass(frozen=True)
class Linearization:
    """A linearised closed loop: the continuous-time Jacobian ``A`` (``period is None``) or
    the one-period map of the loop sampled every ``period`` s, and its eigenvalues.

    ``eigenvalues`` are sorted dominant first (largest real part; for a sampled loop, largest
    modulus). :attr:`max_real` is a growth rate in 1/s either way (for a sampled loop
    ``ln |lambda| / period``), so ``max_real > 0`` means locally unstable in both cases.

    ``input_matrix`` (continuous loops from :func:`linearize`): ``d x' / d w`` of a torque
    ``w`` added to the plant's input (the controller's states take no part: zero rows), the
    ``B`` of :meth:`to_statespace`; ``None`` for a sampled loop.
    """

    jacobian: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]
    t: float
    period: float | None = None
    input_matrix: NDArray[np.float64] | None = None

    @property
    def spectral_radius(self) -> float:
        """Largest eigenvalue modulus (sampled loops: > 1 is unstable)."""
        return float(np.max(np.abs(self.eigenvalues)))

    @property
    def max_real(self) -> float:
        """Growth rate of the dominant mode, 1/s (> 0: locally unstable)."""
        if self.period is None:
            return float(self.eigenvalues[0].real)
        return float(np.log(max(abs(self.eigenvalues[0]), 1e-300)) / self.period)

    @property
    def stable(self) -> bool:
        """True when every mode decays."""
        return self.max_real < 0.0

    @property
    def dominant_frequency_hz(self) -> float:
        """Oscillation frequency of the dominant mode, Hz."""
        lam = self.eigenvalues[0]
        if self.period is None:
            return float(abs(lam.imag) / (2.0 * np.pi))
        return float(abs(np.angle(lam)) / (2.0 * np.pi * self.period))

    @property
    def e_folding_time(self) -> float:
        """Time for the dominant mode to grow (``inf`` if it decays) by a factor e, s."""
        return float(1.0 / self.max_real) if self.max_real > 0 else float("inf")

    def to_statespace(self, B: Any = None, C: Any = None, D: Any = None) -> control.StateSpace:
        """The linearised loop as a python-control ``StateSpace(A, B, C, D)`` about its
        operating point (python-control is optional: ``pip install exoctl[interop]``).

        ``A`` is :attr:`jacobian`: a continuous-time system, or for a sampled loop the
        one-period map as a discrete-time system with ``dt = period``. The deviations are
        those of the closed loop's state (plant states, then the law's), so poles equal
        :attr:`eigenvalues`.

        Parameters
        ----------
        B : (n, m) input matrix; default :attr:`input_matrix` (a torque added at the plant's
            input, continuous loops). A sampled loop has none: pass ``B``.
        C : (p, n) output matrix; default the identity (every state is an output).
        D : (p, m) feed-through; default zero.

        Returns
        -------
        control.StateSpace

        Raises
        ------
        ImportError
            python-control is not installed (the message names the extra).
        ValueError
            ``B``, ``C`` or ``D`` of the wrong shape or not finite, or ``B`` missing for a
            sampled loop (named).
        """
        from exoctl.interop.control import statespace

        return statespace(self, B=B, C=C, D=D)


def linearize(
    plant: _core.SeaLeg,
    controller: Any,
    reference: _core.GaitReference,
    t: float = 0.0,
    x: Any = None,
    xc: Any = None,
    control_period: float | None = None,
    dt: float = 1e-5,
) -> Linearization:
    """Linearise ``plant`` under ``controller`` (plant states, then the law's internal states
    ``xc``) about state ``x`` (default: on the reference at time ``t``, motors on a cascade's
    virtual reference) by central differences.

    Without ``control_period``: the continuous-time closed loop. With it: the loop sampled
    every ``control_period`` s (zero-order hold; the plant integrated with RK4 steps of ``dt``
    inside the period), whose one-period map is unstable when its spectral radius exceeds 1.
    """
    jac = np.asarray(
        _core.closed_loop_jacobian(
            plant, controller, reference, t=t, x=x, xc=xc, control_period=control_period, dt=dt
        )
    )
    eig = np.linalg.eigvals(jac).astype(np.complex128)
    key = -eig.real if control_period is None else -np.abs(eig)
    order = np.argsort(key, kind="stable")
    b = _input_matrix(plant, jac.shape[0]) if control_period is None else None
    return Linearization(
        jacobian=jac, eigenvalues=eig[order], t=float(t), period=control_period, input_matrix=b
    )


def _input_matrix(plant: _core.SeaLeg, n: int) -> NDArray[np.float64]:
    """``d x' / d tau`` of ``plant`` padded with zero rows to the closed loop's ``n`` states.

    The plant's derivative is affine in its input (paper 001 eq. (1): the motor torque
    enters the motor equation linearly), so the difference of two derivatives is exact and
    the same at every state; it is taken at the zero state.
    """
    m, dim = int(plant.input_dim), int(plant.state_dim)
    x0 = np.zeros(dim)
    base = np.asarray(plant.derivative(x0, np.zeros(m)))
    b = np.zeros((n, m))
    for j in range(m):
        b[:dim, j] = np.asarray(plant.derivative(x0, np.eye(m)[j])) - base
    return b
