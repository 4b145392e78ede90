"""Joint references through waypoints and recorded trajectories, for any device of 1 to 7
joints.

Each function fits a spline with scipy and hands its piecewise-polynomial form (scipy's
``PPoly``, converted to the local power basis the core evaluates) to a
:class:`exoctl.PiecewiseReference`: the core then samples ``q`` and its first four
derivatives analytically, allocation-free, at every control instant of a run, and
:meth:`~exoctl.PiecewiseReference.sample` gives the same values to Python.

- :func:`spline`: through waypoints at given times; quintic by default with zero velocity and
  acceleration at both ends (derivatives up to the fourth continuous inside, so the
  computed-torque and backstepping laws, which use ``q''`` to ``q''''``, see no jumps); cubic
  or septic on request.
- :func:`recorded`: through (or, with ``smoothing``, near) the samples of a recorded
  trajectory (arrays with time).

Outside its time range a reference holds its end values with zero derivatives (``"hold"``)
or repeats the range (``"periodic"``); ``docs/assumptions.md`` R1-R4 state the choices.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import interpolate

from exoctl import _core
from exoctl._core import InvalidArgumentError, PiecewiseReference
from exoctl._validate import array_1d, integer

__all__ = ["PiecewiseReference", "recorded", "spline"]

MAX_JOINTS = 7
"""The most joints a reference may have (the arms' limit)."""

Boundary = Literal["clamped", "natural", "not-a-knot", "periodic"]
Extrapolate = Literal["hold", "periodic"]
_BOUNDARIES = ("clamped", "natural", "not-a-knot", "periodic")


def spline(
    times: ArrayLike,
    waypoints: ArrayLike,
    *,
    degree: int = 5,
    bc: Boundary = "clamped",
    extrapolate: Extrapolate | None = None,
) -> PiecewiseReference:
    """The interpolating spline of odd ``degree`` through ``waypoints`` at ``times``.

    Parameters
    ----------
    times : (n,) strictly increasing, finite times, s (n >= 2).
    waypoints : (n, joints) joint positions, rad (1 to 7 columns; a 1-D array is one joint).
    degree : 3, 5 (default) or 7. A spline of degree k has k - 1 continuous derivatives: the
        quintic's jerk and snap are continuous, the cubic's jerk jumps at every waypoint (its
        snap is zero between them), which the laws that use ``q'''`` see as steps.
    bc : the end conditions (``(degree - 1) / 2`` at each end): ``"clamped"`` (default: the
        first ``(degree - 1) / 2`` derivatives zero, a motion from rest to rest),
        ``"natural"`` (derivatives ``(degree + 1) / 2`` to ``degree - 1`` zero), ``"not-a-knot"``
        or ``"periodic"`` (the first and last waypoints must be equal; every derivative
        matches across the ends).
    extrapolate : ``"hold"`` or ``"periodic"`` beyond ``times`` (default: ``"periodic"`` for
        ``bc="periodic"``, ``"hold"`` otherwise).

    Returns
    -------
    PiecewiseReference
        The spline, evaluated analytically by the core.
    """
    k = integer("degree", degree, minimum=1, maximum=7)
    _extrapolation(extrapolate, none_ok=True)
    if k % 2 == 0:
        raise InvalidArgumentError(f"degree: must be 3, 5 or 7, got {k}")
    if k == 1:
        raise InvalidArgumentError("degree: must be 3, 5 or 7, got 1 (a polyline has no qd'')")
    if not isinstance(bc, str) or bc not in _BOUNDARIES:
        raise InvalidArgumentError(f"bc: expected one of {', '.join(_BOUNDARIES)}, got {bc!r}")
    t = _times("times", times, minimum=2)
    y = _columns("waypoints", waypoints, t)
    _check_size("times", t.size, k, y.shape[1])
    if bc == "periodic" and not np.array_equal(y[0], y[-1]):
        raise InvalidArgumentError(
            "waypoints: bc='periodic' needs the last waypoint equal to the first"
        )
    if t.size < k + 1 and bc in ("not-a-knot",):
        raise InvalidArgumentError(
            f"times: a not-a-knot spline of degree {k} needs at least {k + 1} waypoints"
        )
    half = (k - 1) // 2
    zeros = np.zeros(y.shape[1])
    bc_type: Any
    if bc == "clamped":
        ends = [(m, zeros) for m in range(1, half + 1)]
        bc_type = (ends, ends)
    elif bc == "natural":
        ends = [(m, zeros) for m in range(half + 1, k)]
        bc_type = (ends, ends)
    elif bc == "periodic":
        bc_type = "periodic"
    else:
        bc_type = None
    fitted = interpolate.make_interp_spline(t, y, k=k, bc_type=bc_type, axis=0)
    if extrapolate is None:
        extrapolate = "periodic" if bc == "periodic" else "hold"
    return _from_bspline(fitted, extrapolate)


def recorded(
    t: ArrayLike,
    q: ArrayLike,
    *,
    degree: int | None = None,
    smoothing: float | Literal["auto"] | None = None,
    extrapolate: Extrapolate = "hold",
) -> PiecewiseReference:
    """A reference through the samples ``q`` of a recorded trajectory at times ``t``.

    Parameters
    ----------
    t : (n,) strictly increasing, finite sample times, s (not necessarily uniform).
    q : (n, joints) joint positions, rad (1 to 7 columns; a 1-D array is one joint).
    degree : of the interpolating spline, 3, 5 (the default) or 7, with not-a-knot ends (the
        recording's own end velocities are kept, not forced to zero); a smoothing spline is
        cubic (``degree`` 3 or omitted).
    smoothing : ``None`` (default): interpolate every sample. Otherwise a cubic smoothing
        spline per joint (scipy's ``make_smoothing_spline``, penalising the integral of
        ``q''^2``) with this penalty weight ``lam`` (> 0), or ``"auto"`` for the weight chosen
        by generalised cross-validation. Its jerk jumps at the samples.
    extrapolate : ``"hold"`` (default) or ``"periodic"`` beyond ``t``.

    Returns
    -------
    PiecewiseReference
        The fitted spline, evaluated analytically by the core.
    """
    _extrapolation(extrapolate, none_ok=False)
    lam = _smoothing(smoothing)
    default = 5 if smoothing is None else 3
    k = default if degree is None else integer("degree", degree, minimum=1, maximum=7)
    if k not in (3, 5, 7):
        raise InvalidArgumentError(f"degree: must be 3, 5 or 7, got {k}")
    if smoothing is not None and k != 3:
        raise InvalidArgumentError("degree: a smoothing spline is cubic (pass degree=3)")
    times = _times("t", t, minimum=k + 1)
    y = _columns("q", q, times)
    _check_size("t", times.size, k, y.shape[1])
    if smoothing is None:
        fitted = interpolate.make_interp_spline(times, y, k=k, axis=0)
        return _from_bspline(fitted, extrapolate)
    pieces = [
        _ppoly(interpolate.make_smoothing_spline(times, y[:, j], lam=lam))
        for j in range(y.shape[1])
    ]
    x = pieces[0][0]
    return _core_reference(x, np.stack([c for _, c in pieces], axis=-1), extrapolate)


def _smoothing(value: object) -> float | None:
    """The penalty weight of ``smoothing`` (``None`` for ``"auto"`` or no smoothing)."""
    if value is None:
        return None
    if isinstance(value, str):
        if value != "auto":
            raise InvalidArgumentError(f"smoothing: expected a number or 'auto', got {value!r}")
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"smoothing: expected a number or 'auto', got {type(value).__name__}")
    lam = float(value)
    if not np.isfinite(lam) or lam <= 0.0:
        raise InvalidArgumentError(f"smoothing: must be finite and positive, got {lam}")
    return lam


def _times(name: str, value: ArrayLike, *, minimum: int) -> NDArray[np.float64]:
    """Finite, strictly increasing times of at least ``minimum`` samples."""
    t = array_1d(name, value, min_len=minimum)
    if np.any(np.diff(t) <= 0.0):
        raise InvalidArgumentError(f"{name}: must be strictly increasing")
    return t


def _columns(name: str, value: ArrayLike, t: NDArray[np.float64]) -> NDArray[np.float64]:
    """``value`` as a finite (n, joints) array with one row per time of ``t``."""
    try:
        y = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected an array of real numbers") from exc
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2:
        raise InvalidArgumentError(f"{name}: expected shape (n, joints), got {y.shape}")
    if y.shape[0] != t.size:
        raise InvalidArgumentError(
            f"{name}: has {y.shape[0]} rows, one per time expected ({t.size})"
        )
    if not 1 <= y.shape[1] <= MAX_JOINTS:
        raise InvalidArgumentError(
            f"{name}: needs 1 to {MAX_JOINTS} joint columns, got {y.shape[1]}"
        )
    if not np.all(np.isfinite(y)):
        raise InvalidArgumentError(f"{name}: must be finite (no NaN or infinity)")
    return y


def _check_size(name: str, samples: int, degree: int, joints: int) -> None:
    """Refuse, naming ``name``, a reference whose coefficients would exceed ``max_bytes``
    (checked before scipy builds anything; the core checks its own copies again)."""
    need = 8 * samples * (degree + 1) * joints
    limit = _core.get_limits()["max_bytes"]
    if need > limit:
        raise _core.TooLargeError(
            f"{name}: {samples} samples need about {need} bytes of coefficients, above the "
            f"limit of {limit} bytes; resample the trajectory or raise max_bytes"
        )


def _ppoly(b: interpolate.BSpline) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A 1-D B-spline as breakpoints (m + 1,) and coefficients (m, k + 1), powers ascending:
    scipy's ``PPoly.from_spline`` restricted to the base interval ``[t[k], t[-k-1]]`` (without
    the zero-width intervals of repeated end knots, or the knots a periodic spline places
    beyond its range)."""
    pp = interpolate.PPoly.from_spline(b)
    lo, hi = b.t[b.k], b.t[-b.k - 1]
    keep = (np.diff(pp.x) > 0.0) & (pp.x[:-1] >= lo) & (pp.x[1:] <= hi)
    x = np.concatenate([pp.x[:-1][keep], pp.x[1:][keep][-1:]])
    return x, np.ascontiguousarray(pp.c[::-1, keep].T)


def _from_bspline(b: interpolate.BSpline, extrapolate: Extrapolate) -> PiecewiseReference:
    """A (n, joints)-valued B-spline as a core reference (one ``PPoly`` per joint: scipy's
    conversion takes 1-D coefficients)."""
    columns = [
        _ppoly(interpolate.BSpline(b.t, b.c[:, j], b.k, extrapolate=False))
        for j in range(b.c.shape[1])
    ]
    return _core_reference(columns[0][0], np.stack([c for _, c in columns], axis=-1), extrapolate)


def _extrapolation(value: object, *, none_ok: bool) -> None:
    """Refuse, naming ``extrapolate``, anything but ``"hold"`` or ``"periodic"``."""
    if value is None and none_ok:
        return
    if not isinstance(value, str) or value not in ("hold", "periodic"):
        raise InvalidArgumentError(f"extrapolate: expected 'hold' or 'periodic', got {value!r}")


def _core_reference(
    x: NDArray[np.float64], c: NDArray[np.float64], extrapolate: Extrapolate
) -> PiecewiseReference:
    """The core reference of breakpoints ``x`` and coefficients (m, k + 1, joints)."""
    return PiecewiseReference(x, c, extrapolate=extrapolate)
