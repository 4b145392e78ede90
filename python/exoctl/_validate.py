"""Argument checks shared by the Python layer (the Rust boundary checks again)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exoctl._core import InvalidArgumentError


def array_1d(name: str, value: Any, *, min_len: int = 1) -> NDArray[np.float64]:
    """``value`` as a finite 1-D float64 array of at least ``min_len`` samples."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected an array of real numbers") from exc
    if arr.ndim != 1:
        raise InvalidArgumentError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    if arr.size < min_len:
        raise InvalidArgumentError(f"{name}: needs at least {min_len} samples, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name}: must be finite (no NaN or infinity)")
    return arr


def same_length(names: tuple[str, str], a: NDArray[Any], b: NDArray[Any]) -> None:
    """Raise unless ``a`` and ``b`` have the same length."""
    if a.shape[0] != b.shape[0]:
        raise InvalidArgumentError(
            f"{names[1]}: length {b.shape[0]} differs from {names[0]} length {a.shape[0]}"
        )


def positive(name: str, value: Any) -> float:
    """``value`` as a finite, strictly positive float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise InvalidArgumentError(f"{name}: must be finite")
    if v <= 0.0:
        raise InvalidArgumentError(f"{name}: must be strictly positive, got {v}")
    return v


def uniform_step(name: str, t: NDArray[np.float64]) -> float:
    """The sampling step of a uniformly sampled, strictly increasing time array."""
    if t.size < 2:
        raise InvalidArgumentError(f"{name}: needs at least 2 samples")
    steps = np.diff(t)
    dt = float(np.mean(steps))
    if dt <= 0.0 or np.any(steps <= 0.0):
        raise InvalidArgumentError(f"{name}: must be strictly increasing")
    if np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise InvalidArgumentError(f"{name}: must be uniformly sampled (resample the log first)")
    return dt


class RunStatusWarning(RuntimeWarning):
    """A run did not complete cleanly: it diverged, left the plausible envelope, lost tracking
    or saturated (its ``status`` says which and ``status_at`` when)."""


STATUSES = ("completed", "diverged", "left_envelope", "lost_tracking", "saturated")


def warn_status(
    what: str, status: str, events: dict[str, float] | None, stacklevel: int = 3
) -> None:
    """Emit a :class:`RunStatusWarning` for each condition of a run that is not completed."""
    import warnings

    if status == "completed":
        return
    for name, t in (events or {status: float("nan")}).items():
        warnings.warn(
            f"{what}: run {name} (first at t = {t:.6g} s); its numbers describe a failed run",
            RunStatusWarning,
            stacklevel=stacklevel,
        )


def integer(name: str, value: Any, *, minimum: int = 1, maximum: int | None = None) -> int:
    """``value`` as a Python int in ``[minimum, maximum]`` (``TypeError`` for non-integers,
    ``ValueError`` naming ``name`` out of range, never ``OverflowError``)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}")
    v = int(value)
    if v < minimum:
        raise InvalidArgumentError(f"{name}: must be at least {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise InvalidArgumentError(f"{name}: must be at most {maximum}, got {v}")
    return v
