"""Paper 001's closed-loop runs of the SEA leg: :func:`simulate` and its
:class:`SimulationResult` (a :class:`exoctl.response.TimeResponse`).

The names are general for history; the paper-001 names :func:`simulate_sea_leg` and
:class:`SeaLegResult` are the same objects.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from exoctl import _core
from exoctl._validate import RunStatusWarning, integer, positive, warn_status
from exoctl.conditions import Condition, condition_named
from exoctl.metrics import METRIC_NAMES, tracking_metrics
from exoctl.response import TimeResponse, outcome_fields

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from exoctl._core import _BatchRun

__all__ = [
    "JOINTS",
    "RunStatusWarning",
    "SeaLegResult",
    "SimulationResult",
    "simulate",
    "simulate_batch",
    "simulate_sea_leg",
    "simulate_sea_leg_batch",
]

JOINTS = ("hip", "knee")

FloatArray = NDArray[np.float64]


def _pair(source: str, start: int, doc: str) -> Any:
    """A read-only property: columns ``start, start + 1`` (hip, knee) of array ``source``."""
    return property(lambda self: getattr(self, source)[:, start : start + 2], doc=doc)


@dataclass(frozen=True)
class SimulationResult(TimeResponse):
    """One closed-loop run of paper 001's SEA leg, logged every ``log_every`` integration
    steps (a :class:`exoctl.response.TimeResponse`: :meth:`window`, :meth:`to_pandas`).

    Attributes
    ----------
    t : (n,) times, s.
    x : (n, 8) true plant state ``[q_e, q_e', q_m, q_m']``, hip first.
    u : (n, 2) applied (saturated) motor torque, N m, held from ``t[i]`` on.
    reference : the reference tracked; :attr:`r` re-samples it at ``t`` on first use (the
        engine does not log it: that halves the memory a run touches).
    xc : (n, NC) the control law's internal states (continuous-time runs; (n, 0) otherwise).
    status : how the run ended, the most severe condition that held: ``"completed"``,
        ``"diverged"`` (the state became non-finite at ``diverged_at``), ``"left_envelope"``
        (an angle or velocity beyond the plausible envelope), ``"lost_tracking"`` (a link's
        error above ``checks["tracking_bound"]``) or ``"saturated"`` (torque at its limit in
        more than ``checks["saturation_share"]`` of the control samples). :func:`simulate`
        warns (:class:`exoctl.RunStatusWarning`) for each.
    status_at : when that condition first held, s (``None`` if completed).
    events : every condition that held, name to the time it first held.
    integrator, continuous, dt, control_period : how the run was simulated (reported by every
    study next to its numbers).
    """

    t: FloatArray
    x: FloatArray
    xc: FloatArray
    u: FloatArray
    reference: _core.GaitReference | _core.PiecewiseReference
    status: str
    diverged_at: float | None
    steps: int
    saturated_samples: int
    control_samples: int
    integrator: str
    dt: float
    control_period: float
    log_every: int
    period: float
    continuous: bool = False
    condition: str = "ideal"
    inner_loop: str = "sampled"
    realisation: str = ""
    status_at: float | None = None
    events: dict[str, float] | None = None

    _series: ClassVar[tuple[str, ...]] = ("t", "x", "xc", "u")
    state_labels: ClassVar[tuple[str, ...]] = tuple(
        f"{q}_{j}" for q in ("q", "qd", "qm", "qdm") for j in JOINTS
    )
    input_labels: ClassVar[tuple[str, ...]] = tuple(f"u_{j}" for j in JOINTS)
    reference_labels: ClassVar[tuple[str, ...]] = tuple(
        f"{q}_ref_{j}" for q in ("q", "qd") for j in JOINTS
    )

    @property
    def states(self) -> FloatArray:
        """The plant state ``x`` (n, 8)."""
        return self.x

    @property
    def inputs(self) -> FloatArray:
        """The applied torque ``u`` (n, 2)."""
        return self.u

    @property
    def references(self) -> FloatArray:
        """Desired link angles and velocities (n, 4)."""
        return self.r[:, 0:4]

    @property
    def setting(self) -> str:
        """How the run was simulated, for tables and figure titles (with a cascaded law's
        realisation of ``q_m^des'``, ``q_m^des''``)."""
        how = f", {self.realisation}" if self.realisation else ""
        if self.continuous:
            return f"continuous-time law, {self.integrator} dt={self.dt:g} s{how}"
        rate = f"sampled every {self.control_period:g} s (ZOH)"
        if self.inner_loop == "continuous":
            rate = f"link stage {rate}, motor loop in continuous time"
        return f"{rate}, {self.integrator} dt={self.dt:g} s{how}"

    @cached_property
    def r(self) -> FloatArray:
        """(n, 10) reference rows: q and its first four derivatives, hip and knee, at ``t``."""
        s = self.reference.sample(self.t)
        return np.hstack([s["q"], s["qd"], s["qdd"], s["qddd"], s["qdddd"]])

    @property
    def sample_time(self) -> float:
        """Time between logged rows, s."""
        return self.dt * self.log_every

    q = _pair("x", 0, "Link angles ``q_e`` (n, 2).")
    qd = _pair("x", 2, "Link velocities ``q_e'`` (n, 2).")
    qm = _pair("x", 4, "Motor angles ``q_m`` (n, 2).")
    qdm = _pair("x", 6, "Motor velocities ``q_m'`` (n, 2).")
    q_ref = _pair("r", 0, "Desired link angles (n, 2).")
    qd_ref = _pair("r", 2, "Desired link velocities (n, 2).")

    @property
    def error(self) -> FloatArray:
        """Tracking error ``q_ref - q`` (n, 2)."""
        return self.q_ref - self.q

    @property
    def diverged(self) -> bool:
        """True when the run stopped because the state became non-finite."""
        return self.status == "diverged"

    def metrics(self, start: float | None = None, end: float | None = None) -> pd.DataFrame:
        """The seven metrics of paper 001 per joint over ``[start, end]`` (default: all).

        Returns a DataFrame indexed by joint (hip, knee) with columns ``mse_pos, mse_vel,
        peak_error, jerk_index, peak_torque, peak_power, phase_lag_deg``. Warns
        (:class:`exoctl.RunStatusWarning`) when the run is not ``completed``: the numbers then
        describe a failed run.
        """
        import pandas as pd

        warn_status("metrics", self.status, self.events)

        w = self.window(start, end)
        rows = {}
        for j, name in enumerate(JOINTS):
            rows[name] = tracking_metrics(
                w.t,
                w.q_ref[:, j],
                w.q[:, j],
                w.qd_ref[:, j],
                w.qd[:, j],
                w.u[:, j],
                w.qdm[:, j],
                self.period,
            )
        return pd.DataFrame.from_dict(rows, orient="index")[list(METRIC_NAMES)]

    def plot(self, path: str | Path | None = None, title: str | None = None) -> Figure:
        """Reference vs actual link angles, tracking error and torque per joint."""
        # A plain Figure (no pyplot): works headless and leaves a notebook's backend alone.
        from matplotlib.figure import Figure

        fig = Figure(figsize=(11, 8))
        axes = fig.subplots(3, 2, sharex=True)
        for j, name in enumerate(JOINTS):
            axes[0, j].plot(self.t, np.degrees(self.q_ref[:, j]), "k--", lw=1.2, label="reference")
            axes[0, j].plot(self.t, np.degrees(self.q[:, j]), lw=1.0, label="actual")
            axes[0, j].set_ylabel(f"{name} angle [deg]")
            axes[0, j].legend(loc="best", fontsize=8)
            axes[1, j].plot(self.t, np.degrees(self.error[:, j]), lw=0.8)
            axes[1, j].set_ylabel(f"{name} error [deg]")
            axes[2, j].plot(self.t, self.u[:, j], lw=0.8)
            axes[2, j].set_ylabel(f"{name} torque [N m]")
            axes[2, j].set_xlabel("time [s]")
            for ax in axes[:, j]:
                ax.grid(True, alpha=0.3)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def simulate(
    plant: _core.SeaLeg,
    controller: Any,
    reference: _core.GaitReference | _core.PiecewiseReference,
    duration: float,
    dt: float = 1e-3,
    control_period: float | None = None,
    x0: Any = None,
    u_limit: Any = None,
    log_every: int = 1,
    integrator: str | None = None,
    continuous: bool = False,
    jacobian_every: int = 1,
    condition: str | Condition = "ideal",
    inner_loop: str | None = None,
    checks: dict[str, float] | None = None,
) -> SimulationResult:
    """Simulate ``plant`` under ``controller`` tracking ``reference``.

    Parameters
    ----------
    plant : exoctl.SeaLeg
    controller : a controller from :mod:`exoctl.controllers` (not modified: the run uses a
        copy, reset to its initial state).
    reference : exoctl.GaitReference, or a 2-joint :class:`exoctl.references.PiecewiseReference` (a
        spline or recorded trajectory from :mod:`exoctl.references`)
    duration : simulated time, s (> 0, an integer multiple of ``dt``).
    dt : integration step, s (RK4).
    control_period : controller sampling period, s, an integer multiple of ``dt`` (default
        ``dt``); the command is held in between (zero-order hold).
    x0 : initial state (8,); default: on the reference at t = 0 with the springs deflected to
        hold the links against gravity.
    u_limit : actuator limit per joint, N m (scalar or pair; default the plant's ``tau_rated``).
    log_every : log every this many integration steps.
    integrator : ``"rk4"`` (explicit) or ``"ros2"`` (L-stable Rosenbrock W-method, for stiff
        loops). Default: ROS2 when a cascaded law's motor loop is integrated (``continuous``
        or ``inner_loop="continuous"``), RK4 otherwise.
    continuous : integrate the control law's states with the plant's (no sampling); needs
        ``control_period=None``. The faithful way to run the cascaded laws with Table 4's
        inner-loop gains (poles near -2.5e5 rad/s), with ``integrator="ros2"``.
    jacobian_every : with ROS2, recompute the Jacobian every this many steps.
    condition : ``"ideal"``, ``"nonideal"``, ``"hardware_like"`` or a
        :class:`exoctl.conditions.Condition`: changes the plant (never the controller's model),
        and for ``hardware_like`` the default control period (21 Hz) and the sensor (seeded
        encoders). ``dt`` must divide the control period.
    inner_loop : for the cascaded laws (CtSmc, CtSuperTwisting, BacksteppingSuperTwisting) in
        a sampled run: ``"sampled"`` (the whole law every ``control_period``) or
        ``"continuous"`` (outer link stage sampled, motor loop integrated with the plant, as a
        fast drive would run it). Default: the condition's (``hardware_like``: continuous).
    checks : the run checks that decide ``status`` beyond divergence, any of
        ``saturation_share`` (default 0.25), ``tracking_bound`` (rad, 0.5), ``max_angle``
        (rad, 10) and ``max_velocity`` (rad/s, 200); ``inf`` disables a bound. A run that is
        not ``completed`` emits a :class:`exoctl.RunStatusWarning` per condition.

    The default initial state puts the links on the reference, the springs deflected against
    gravity and, for the cascaded laws, the motors on their virtual reference. The GIL is
    released while the Rust engine runs.
    """
    kwargs, meta = _prepare(_arguments(locals()))  # first statement: locals() are the arguments
    result = _result(_core.simulate(**kwargs), meta)
    warn_status("simulate", result.status, result.events)
    return result


def simulate_batch(
    runs: list[dict[str, Any]], threads: int | None = None
) -> list[SimulationResult]:
    """Run many independent simulations in parallel in Rust (rayon), the GIL released.

    Each item of ``runs`` is a dict of :func:`simulate`'s keyword arguments (``plant``,
    ``controller``, ``reference``, ``duration`` required). Results are in the order of ``runs``
    and bit-identical to the same runs made one by one, whatever ``threads`` (default: all
    cores) is.
    """
    if not isinstance(runs, (list, tuple)):
        raise TypeError("runs: expected a list of dicts of simulate() arguments")
    prepared = []
    for i, run in enumerate(runs):
        if not isinstance(run, dict):
            raise TypeError(f"runs[{i}]: expected a dict of simulate() arguments")
        try:
            prepared.append(_prepare(_arguments(run)))
        except TypeError as exc:
            raise TypeError(f"runs[{i}]: {exc}") from None
    if threads is not None:
        threads = integer("threads", threads, maximum=_core.get_limits()["max_threads"])
    outs = _core.simulate_batch([k for k, _ in prepared], threads=threads)
    results = [_result(out, meta) for out, (_, meta) in zip(outs, prepared, strict=True)]
    for i, r in enumerate(results):
        warn_status(f"simulate_batch runs[{i}]", r.status, r.events)
    return results


@dataclass(frozen=True)
class _Meta:
    reference: _core.GaitReference | _core.PiecewiseReference
    dt: float
    control_period: float
    log_every: int
    period: float
    continuous: bool
    condition: str
    inner_loop: str
    realisation: str = ""


def _arguments(kwargs: dict[str, Any]) -> SimpleNamespace:
    """:func:`simulate`'s arguments with its defaults filled in (``TypeError`` for a missing or
    unknown one): its signature is the one list of them."""
    bound = _signature().bind(**kwargs)
    bound.apply_defaults()
    return SimpleNamespace(**bound.arguments)


@cache
def _signature() -> inspect.Signature:
    """:func:`simulate`'s signature, read once (measured: reading and binding it on every call
    took 43 us, binding the cached one 18 us; median of 2000, fast profile)."""
    return inspect.signature(simulate)


def _prepare(a: SimpleNamespace) -> tuple[_BatchRun, _Meta]:
    """Checks the arguments, applies the condition, fills defaults: the keyword arguments of
    ``_core.simulate`` and what the result object needs."""
    # The core checks the values, naming the argument. Checked here once: the types the
    # extension would refuse without naming the argument (real numbers, integers), and what
    # this function reads before the core does (plant, reference).
    duration = positive("duration", a.duration)
    dt = positive("dt", a.dt)
    control_period = a.control_period
    if control_period is not None:
        control_period = positive("control_period", control_period)
    if not isinstance(a.plant, _core.SeaLeg):
        raise TypeError(f"plant: expected an exoctl.SeaLeg, got {type(a.plant).__name__}")
    reference = a.reference
    if not isinstance(reference, (_core.GaitReference, _core.PiecewiseReference)):
        raise TypeError(
            "reference: expected an exoctl.GaitReference or a 2-joint PiecewiseReference, got "
            f"{type(reference).__name__}"
        )
    cond = condition_named(a.condition)
    continuous = bool(a.continuous)
    if control_period is None and not continuous:
        control_period = cond.control_period
    sensor = cond.sensor()
    if continuous and sensor is not None:
        raise _core.InvalidArgumentError(
            f"condition: {cond.name!r} samples through encoders; it cannot run continuous=True"
        )
    log_every = integer("log_every", a.log_every, maximum=2**62)
    if a.checks is not None and not isinstance(a.checks, dict):
        raise TypeError("checks: expected a dict of run-check settings")
    if a.integrator is not None and not isinstance(a.integrator, str):
        raise TypeError("integrator: expected 'rk4' or 'ros2'")
    jacobian_every = integer("jacobian_every", a.jacobian_every, maximum=2**62)
    inner_loop = a.inner_loop
    if inner_loop is None:
        cascade = isinstance(a.controller, tuple(_core.CASCADE_LAWS))
        inner_loop = cond.inner_loop if (cascade and not continuous) else "sampled"
    # integrator=None: the core picks (RunSpec's default: ROS2 for a cascade's integrated
    # motor loop, RK4 otherwise).
    kwargs: _BatchRun = {
        "plant": cond.plant(a.plant),
        "controller": a.controller,
        "reference": reference,
        "duration": duration,
        "dt": dt,
        "control_period": control_period,
        "x0": a.x0,
        "u_limit": a.u_limit,
        "log_every": log_every,
        "integrator": a.integrator,
        "continuous": continuous,
        "jacobian_every": jacobian_every,
        "sensor": sensor,
        "inner_loop": inner_loop,
        "checks": a.checks,
    }
    meta = _Meta(
        reference=reference,
        dt=dt,
        control_period=dt if control_period is None else control_period,
        log_every=log_every,
        period=reference.period,
        continuous=continuous,
        condition=cond.name,
        inner_loop=inner_loop,
        realisation=str(getattr(a.controller, "realisation", "")),
    )
    return kwargs, meta


def _result(out: _core.SeaLegRun, meta: _Meta) -> SimulationResult:
    outcome = out.outcome
    return SimulationResult(
        t=out.t,
        x=out.x,
        xc=out.xc,
        u=out.u,
        reference=meta.reference,
        diverged_at=outcome.diverged_at,
        steps=out.steps,
        saturated_samples=out.saturated_samples,
        control_samples=out.control_samples,
        integrator=out.integrator,
        dt=meta.dt,
        control_period=meta.control_period,
        log_every=meta.log_every,
        period=meta.period,
        continuous=meta.continuous,
        condition=meta.condition,
        inner_loop=meta.inner_loop,
        realisation=meta.realisation,
        **outcome_fields(outcome),
    )


#: Paper 001's names for :func:`simulate`, :func:`simulate_batch` and :class:`SimulationResult`.
simulate_sea_leg = simulate
simulate_sea_leg_batch = simulate_batch
SeaLegResult = SimulationResult
