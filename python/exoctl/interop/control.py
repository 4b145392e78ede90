"""A linearised closed loop (:class:`exoctl.Linearization`) as a python-control ``StateSpace``.

python-control (``control`` on PyPI, the ``interop`` extra) is imported on first use; without
it :func:`statespace` raises an ``ImportError`` naming the extra.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from exoctl._core import InvalidArgumentError
from exoctl.interop import require

if TYPE_CHECKING:
    import control

    from exoctl.analysis import Linearization

__all__ = ["statespace"]


def _matrix(name: str, value: Any, shape: tuple[int | None, int | None]) -> NDArray[np.float64]:
    """``value`` as a finite 2-D float64 array whose shape matches ``shape`` (``None``: any)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected a matrix of real numbers") from exc
    if arr.ndim != 2 or any(s not in (None, a) for s, a in zip(shape, arr.shape, strict=True)):
        want = " x ".join("any" if s is None else str(s) for s in shape)
        raise InvalidArgumentError(f"{name}: expected a ({want}) matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name}: must be finite (no NaN or infinity)")
    return arr


def statespace(
    lin: Linearization, B: Any = None, C: Any = None, D: Any = None
) -> control.StateSpace:
    """``control.StateSpace(A, B, C, D)`` of ``lin`` (see
    :meth:`exoctl.Linearization.to_statespace`, which calls this).

    Parameters
    ----------
    lin : the linearised loop; ``A = lin.jacobian``, continuous time when ``lin.period`` is
        ``None``, else discrete time with ``dt = lin.period``.
    B : (n, m); default ``lin.input_matrix`` (required for a sampled loop).
    C : (p, n); default the (n, n) identity.
    D : (p, m); default zero.

    Returns
    -------
    control.StateSpace
    """
    ct: Any = require("control", "control")
    a = np.asarray(lin.jacobian, dtype=np.float64)
    n = a.shape[0]
    if B is None:
        if lin.input_matrix is None:
            raise InvalidArgumentError(
                "B: a sampled loop's input matrix is not known (the one-period map has no"
                " input); pass B"
            )
        B = lin.input_matrix
    b = _matrix("B", B, (n, None))
    c = np.eye(n) if C is None else _matrix("C", C, (None, n))
    d = (
        np.zeros((c.shape[0], b.shape[1]))
        if D is None
        else _matrix("D", D, (c.shape[0], b.shape[1]))
    )
    if lin.period is None:
        return ct.StateSpace(a, b, c, d)
    return ct.StateSpace(a, b, c, d, lin.period)
