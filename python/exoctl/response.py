"""One time response for every run: :class:`TimeResponse`.

Every simulation result (:class:`exoctl.SimulationResult`, :class:`exoctl.hybrid.TrialResult`,
:class:`exoctl.arm.ArmResult`, :class:`exoctl.hri.HriResult`) is a frozen dataclass that
derives from it, in the spirit of python-control's ``TimeResponseData``: the logged time
``t``, and the arrays a subclass names as its states, inputs and references, each with
column labels. The base class gives them one :meth:`~TimeResponse.window`, one
:meth:`~TimeResponse.to_pandas` and one :meth:`~TimeResponse.plot`; a subclass adds what its
experiment needs (paper 001's seven metrics, paper 000's allocation log, ...).

A subclass declares, as class attributes, which of its dataclass fields are time series
(``_series``: every field whose first axis runs along ``t``, cut by :meth:`window`), the
labels of its states, inputs and references (``state_labels`` ...) and the fields they are
made of (``_state_fields`` ...: one field is returned as it is, several side by side); a
subclass whose states are not whole fields overrides :attr:`states` (...) instead.
:class:`Columns` names a block of a 2-D field's columns as a read-only attribute.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar, overload

import numpy as np
from numpy.typing import NDArray

from exoctl import _core

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["Columns", "JointTracking", "TimeResponse", "labels", "outcome_fields"]

FloatArray = NDArray[np.float64]
Response = TypeVar("Response", bound="TimeResponse")


def labels(names: Sequence[str], axes: Sequence[str], pattern: str = "{}{}") -> tuple[str, ...]:
    """Column labels ``pattern.format(name, axis)``, every axis of each name in turn.

    ``labels(("q", "qd"), ("1", "2"))`` is ``("q1", "q2", "qd1", "qd2")``: the labels of a
    result's states, inputs or references (:attr:`TimeResponse.state_labels` ...).
    """
    return tuple(pattern.format(n, a) for n in names for a in axes)


class TimeResponse:
    """The common shape of a logged run: time, states, inputs, references and a status.

    Attributes a subclass provides
    ------------------------------
    t : (n,) logged times, s.
    status : how the run ended: ``"completed"``, or the most severe check that failed
        (``"diverged"``, ``"left_envelope"``, ``"lost_tracking"``, ``"saturated"``, or a
        result-specific one such as ``"bound_reached"``).
    status_at : when that condition first held, s (``None`` if completed).
    events : every condition that held, name to the time it first held.
    """

    #: Dataclass fields that are time series along ``t`` (cut by :meth:`window`).
    _series: ClassVar[tuple[str, ...]] = ("t",)
    #: Column labels of :attr:`states`, :attr:`inputs` and :attr:`references`.
    state_labels: ClassVar[tuple[str, ...]] = ()
    input_labels: ClassVar[tuple[str, ...]] = ()
    reference_labels: ClassVar[tuple[str, ...]] = ()
    #: The fields whose columns, side by side, are :attr:`states`, :attr:`inputs` and
    #: :attr:`references` (one field: that array itself).
    _state_fields: ClassVar[tuple[str, ...]] = ()
    _input_fields: ClassVar[tuple[str, ...]] = ()
    _reference_fields: ClassVar[tuple[str, ...]] = ()

    t: FloatArray
    status: str
    status_at: float | None
    events: dict[str, float] | None

    @property
    def states(self) -> FloatArray:
        """(n, len(state_labels)) the logged plant state."""
        return self._joined(self._state_fields)

    @property
    def inputs(self) -> FloatArray:
        """(n, len(input_labels)) the applied command."""
        return self._joined(self._input_fields)

    @property
    def references(self) -> FloatArray:
        """(n, len(reference_labels)) what the run tracked (empty columns if nothing)."""
        if not self._reference_fields:
            return np.empty((len(self.t), 0))
        return self._joined(self._reference_fields)

    def _joined(self, fields: Sequence[str]) -> FloatArray:
        """The named fields side by side (one field: that array, not a copy)."""
        if not fields:
            raise NotImplementedError(f"{type(self).__name__} names no fields for this block")
        if len(fields) == 1:
            return getattr(self, fields[0])  # type: ignore[no-any-return]
        return np.hstack([getattr(self, name) for name in fields])

    @property
    def completed(self) -> bool:
        """True when the run completed and no check failed."""
        return self.status == "completed"

    def window(self: Response, start: float | None = None, end: float | None = None) -> Response:
        """The rows with ``start <= t <= end`` (either bound optional), as the same type.

        Half a logged sample of slack keeps a row whose time was computed in floating point.
        Raises ``InvalidArgumentError`` when ``start > end`` or no row falls in between.
        """
        lo = -np.inf if start is None else float(start)
        hi = np.inf if end is None else float(end)
        if np.isnan(lo) or np.isnan(hi):
            raise _core.InvalidArgumentError("start: the window's bounds must not be NaN")
        if lo > hi:
            raise _core.InvalidArgumentError(f"start: {lo} is after end {hi}")
        step = float(np.median(np.diff(self.t))) if len(self.t) > 1 else 0.0
        slack = 0.5 * step
        keep = (self.t >= lo - slack) & (self.t <= hi + slack)
        if not np.any(keep):
            raise _core.InvalidArgumentError(f"start: no samples between {lo} and {hi}")
        cut = {name: getattr(self, name)[keep] for name in self._series}
        return dataclasses.replace(self, **cut)  # type: ignore[type-var]

    def to_pandas(self) -> pd.DataFrame:
        """One row per logged time (index ``t``, s), one labelled column per state, input
        and reference."""
        import pandas as pd

        blocks = [
            (self.state_labels, self.states),
            (self.input_labels, self.inputs),
            (self.reference_labels, self.references),
        ]
        columns: dict[str, FloatArray] = {}
        for labels, values in blocks:
            for j, label in enumerate(labels):
                columns[label] = values[:, j]
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t"))

    def plot(self, path: str | Path | None = None, title: str | None = None) -> Figure:
        """States (with their references where labels pair up) over inputs against time;
        saved as PNG when ``path`` is given. Subclasses may draw richer figures."""
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        styles = ["-", "--", "-.", ":"]
        _lines(top, self.t, self.states, self.state_labels, styles)
        _lines(top, self.t, self.references, self.reference_labels, styles, alpha=0.6)
        _lines(bottom, self.t, self.inputs, self.input_labels, styles)
        top.set_ylabel("state")
        bottom.set_ylabel("input")
        bottom.set_xlabel("t (s)")
        for ax in (top, bottom):
            if ax.lines:
                ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small")
            ax.grid(True, alpha=0.3)
        status = "" if self.completed else f" [{self.status}]"
        fig.suptitle(f"{title or type(self).__name__}{status}")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
            plt.close(fig)
        return fig


class JointTracking(TimeResponse):
    """A joint-space tracking run's error measures (an arm's, a chain's): the subclass has
    ``q`` and ``q_ref`` (n, dof) and ``u`` (n, dof)."""

    q: FloatArray
    q_ref: FloatArray
    u: FloatArray

    @property
    def error(self) -> FloatArray:
        """(n, dof) tracking error ``e = q - q_ref``."""
        return self.q - self.q_ref

    def rmse(self, t_from: float = 0.0) -> FloatArray:
        """(dof,) root-mean-square error per joint over ``t >= t_from``."""
        mask = self.t >= t_from
        if not np.any(mask):
            raise _core.InvalidArgumentError(f"t_from: no samples at or after {t_from}")
        return np.asarray(np.sqrt(np.mean(self.error[mask] ** 2, axis=0)))

    def peak_torque(self) -> FloatArray:
        """(dof,) largest applied ``|tau|`` per joint, N m."""
        return np.asarray(np.max(np.abs(self.u), axis=0))


class Columns:
    """Columns ``start:stop`` of a result's 2-D field ``field`` as a read-only attribute (a
    view, not a copy): ``theta = Columns("x", 0, 2, "(n, 2) joint angles.")``."""

    def __init__(self, field: str, start: int, stop: int, doc: str) -> None:
        self.field, self.start, self.stop = field, start, stop
        self.__doc__ = doc

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> Columns: ...
    @overload
    def __get__(self, obj: object, owner: type | None = None) -> FloatArray: ...
    def __get__(self, obj: object, owner: type | None = None) -> Columns | FloatArray:
        if obj is None:
            return self
        return getattr(obj, self.field)[:, self.start : self.stop]  # type: ignore[no-any-return]


def outcome_fields(outcome: _core.RunOutcome) -> dict[str, Any]:
    """A core run's outcome as a result's ``status`` (its name), ``status_at`` and ``events``
    (condition name to the time it first held): the one conversion every result uses."""
    return {
        "status": outcome.status.value,
        "status_at": outcome.status_at,
        "events": {status.value: t for status, t in outcome.events},
    }


def _lines(
    ax: object,
    t: FloatArray,
    values: FloatArray,
    labels: Sequence[str],
    styles: Sequence[str],
    alpha: float = 1.0,
) -> None:
    for j, label in enumerate(labels):
        ax.plot(t, values[:, j], styles[j % len(styles)], label=label, alpha=alpha)  # type: ignore[attr-defined]
