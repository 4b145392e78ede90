"""One :func:`simulate` (and :func:`simulate_batch`) for every plant: paper 001's SEA leg
(:class:`SimulationResult`, a :class:`exoctl.response.TimeResponse`), any
:class:`exoctl.SerialArm` under M1/M2/M3 (delegating to :func:`exoctl.simulate_arm`, an
:class:`exoctl.ArmResult`) and any :class:`exoctl.SeaChain` under a :class:`exoctl.ChainLaw`
(delegating to :func:`exoctl.simulate_chain`, an :class:`exoctl.ChainResult`).

The paper-001 names :func:`simulate_sea_leg` and :class:`SeaLegResult` are the same objects as
:func:`simulate` and :class:`SimulationResult`.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_EXCEPTION, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from functools import cache, cached_property, partial
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, ClassVar, overload

import numpy as np
from numpy.typing import NDArray

from exoctl import _core, arm, chain
from exoctl._validate import RunStatusWarning, integer, positive, warn_status
from exoctl.arm import ArmResult
from exoctl.chain import ChainResult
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


_Result = SimulationResult | ArmResult | ChainResult
_Plant = _core.SeaLeg | _core.SerialArm | _core.SeaChain
_ArmLaw = _core.ArmPdGravity | _core.PrescribedPerformance
_Reference = _core.GaitReference | _core.PiecewiseReference


@overload
def simulate(
    plant: _core.SeaLeg,
    controller: Any,
    reference: _Reference,
    duration: float,
    dt: float = ...,
    control_period: float | None = ...,
    x0: Any = ...,
    u_limit: Any = ...,
    log_every: int = ...,
    integrator: str | None = ...,
    continuous: bool = ...,
    jacobian_every: int = ...,
    condition: str | Condition = ...,
    inner_loop: str | None = ...,
    checks: dict[str, float] | None = ...,
    *,
    q0: Any = ...,
    qd0: Any = ...,
) -> SimulationResult: ...
@overload
def simulate(
    plant: _core.SerialArm,
    controller: _ArmLaw,
    reference: _Reference | dict[str, Any] | None,
    duration: float,
    dt: float = ...,
    control_period: float | None = ...,
    x0: Any = ...,
    u_limit: Any = ...,
    log_every: int = ...,
    integrator: str | None = ...,
    continuous: bool = ...,
    jacobian_every: int = ...,
    condition: str | Condition = ...,
    inner_loop: str | None = ...,
    checks: dict[str, float] | None = ...,
    *,
    q0: Any = ...,
    qd0: Any = ...,
) -> ArmResult: ...
@overload
def simulate(
    plant: _core.SeaChain,
    controller: _core.ChainLaw,
    reference: _Reference | dict[str, Any],
    duration: float,
    dt: float = ...,
    control_period: float | None = ...,
    x0: Any = ...,
    u_limit: Any = ...,
    log_every: int = ...,
    integrator: str | None = ...,
    continuous: bool = ...,
    jacobian_every: int = ...,
    condition: str | Condition = ...,
    inner_loop: str | None = ...,
    checks: dict[str, float] | None = ...,
    *,
    q0: Any = ...,
    qd0: Any = ...,
) -> ChainResult: ...
def simulate(
    plant: _Plant,
    controller: Any,
    reference: Any,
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
    *,
    q0: Any = None,
    qd0: Any = None,
) -> _Result:
    """Simulate ``plant`` under ``controller`` tracking ``reference``: any plant with a law of
    its kind and joint count.

    - :class:`exoctl.SeaLeg` with paper 001's laws (:mod:`exoctl.controllers`: ``PdGravity``,
      ``Pid``, ``CtSmc``, ``CtSuperTwisting``, ``BacksteppingSuperTwisting``): a
      :class:`SimulationResult`;
    - :class:`exoctl.SerialArm` with ``ArmPdGravity`` (M1) or ``PrescribedPerformance``
      (M2/M3) of as many joints: an :class:`exoctl.ArmResult`, as :func:`exoctl.simulate_arm`;
    - :class:`exoctl.SeaChain` with an :class:`exoctl.ChainLaw` of as many joints: an
      :class:`exoctl.ChainResult`, as :func:`exoctl.simulate_chain`.

    A run of an arm or a chain is the same run, bit for bit, as its dedicated entry point
    (:func:`exoctl.simulate_arm`, :func:`exoctl.simulate_chain`) with the mapped keywords:
    ``reference``, ``duration``, ``dt``, ``u_limit``, ``log_every``, and the initial state as
    ``q0``/``qd0`` or as ``x0 = [q0, qd0]`` (2 dof values). Their loops integrate by RK4 with
    the law sampled every step, so the keywords of paper 001's leg alone (``control_period``,
    ``integrator``, ``continuous``, ``jacobian_every``, ``condition``, ``inner_loop``,
    ``checks``) are refused there, naming the keyword, unless left at their defaults (or set
    to what the loop does: ``control_period=dt``, ``integrator="rk4"``). A law of another
    kind or joint count than the plant is a ``TypeError``/``ValueError`` naming
    ``controller`` and saying what would fit.

    Parameters
    ----------
    plant : exoctl.SeaLeg, exoctl.SerialArm or exoctl.SeaChain
    controller : a law for that plant (not modified: the run uses a copy, reset to its
        initial state).
    reference : on a SeaLeg, an exoctl.GaitReference or a 2-joint
        :class:`exoctl.references.PiecewiseReference` (a spline or recorded trajectory from
        :mod:`exoctl.references`); on an arm or a chain, what :func:`exoctl.simulate_arm` /
        :func:`exoctl.simulate_chain` take (a PiecewiseReference of its joints, a Fourier dict
        ``period``, ``offset``, ``cos``, ``sin``, a GaitReference on 2 joints; on paper 002's
        4-joint arm ``None`` is eq. (44)).
    duration : simulated time, s (> 0, an integer multiple of ``dt``).
    dt : integration step, s (RK4 unless ``integrator`` says otherwise).
    control_period : (SeaLeg) controller sampling period, s, an integer multiple of ``dt``
        (default ``dt``); the command is held in between (zero-order hold).
    x0 : initial state. SeaLeg: (8,); default: on the reference at t = 0 with the springs
        deflected to hold the links against gravity. Arm or chain: ``[q0, qd0]`` (2 dof,), the
        motors of a chain wound to hold the links (:meth:`exoctl.SeaChain.state_on`).
    u_limit : actuator limit, N m. SeaLeg: a scalar or pair (default the plant's
        ``tau_rated``); arm: a scalar (default 85); chain: a scalar or one per joint (default
        its ``torque_limit``).
    log_every : log every this many integration steps.
    integrator : (SeaLeg) ``"rk4"`` (explicit) or ``"ros2"`` (L-stable Rosenbrock W-method,
        for stiff loops). Default: ROS2 when a cascaded law's motor loop is integrated
        (``continuous`` or ``inner_loop="continuous"``), RK4 otherwise.
    continuous : (SeaLeg) integrate the control law's states with the plant's (no sampling);
        needs ``control_period=None``. The faithful way to run the cascaded laws with Table
        4's inner-loop gains (poles near -2.5e5 rad/s), with ``integrator="ros2"``.
    jacobian_every : (SeaLeg) with ROS2, recompute the Jacobian every this many steps.
    condition : (SeaLeg) ``"ideal"``, ``"nonideal"``, ``"hardware_like"`` or a
        :class:`exoctl.conditions.Condition`: changes the plant (never the controller's model),
        and for ``hardware_like`` the default control period (21 Hz) and the sensor (seeded
        encoders). ``dt`` must divide the control period.
    inner_loop : (SeaLeg) for the cascaded laws (CtSmc, CtSuperTwisting,
        BacksteppingSuperTwisting) in a sampled run: ``"sampled"`` (the whole law every
        ``control_period``) or ``"continuous"`` (outer link stage sampled, motor loop
        integrated with the plant, as a fast drive would run it). Default: the condition's
        (``hardware_like``: continuous).
    checks : (SeaLeg) the run checks that decide ``status`` beyond divergence, any of
        ``saturation_share`` (default 0.25), ``tracking_bound`` (rad, 0.5), ``max_angle``
        (rad, 10) and ``max_velocity`` (rad/s, 200); ``inf`` disables a bound.
    q0, qd0 : (arm or chain) initial joint positions and velocities (dof,) (default: the
        dedicated entry point's, see :func:`exoctl.simulate_arm`, :func:`exoctl.simulate_chain`).

    A run that is not ``completed`` emits a :class:`exoctl.RunStatusWarning` per condition.
    The default initial state of a SeaLeg run puts the links on the reference, the springs
    deflected against gravity and, for the cascaded laws, the motors on their virtual
    reference. The GIL is released while the Rust engine runs.
    """
    # First statement: locals() are the arguments, bound by Python with the defaults filled
    # in (measured: binding them again through the signature took 15 us a call).
    job = _plan(SimpleNamespace(**locals()))
    if isinstance(job, tuple):
        kwargs, meta = job
        result: _Result = _result(_core.simulate(**kwargs), meta)
    else:
        result = job()
    warn_status("simulate", result.status, result.events)
    return result


def simulate_batch(runs: list[dict[str, Any]], threads: int | None = None) -> list[Any]:
    """Run many independent simulations in parallel, the GIL released: runs of any plant of
    :func:`simulate`, mixed.

    Each item of ``runs`` is a dict of :func:`simulate`'s keyword arguments (``plant``,
    ``controller``, ``reference``, ``duration`` required). Results (each of its plant's
    result type: :class:`SimulationResult`, :class:`exoctl.ArmResult`,
    :class:`exoctl.ChainResult`) are in the order of ``runs`` and bit-identical to the same
    runs made one by one, whatever ``threads`` (default: all cores) is. The SeaLeg runs go to
    the Rust engine's batch (rayon) in one call; the arm and chain runs to a pool of
    ``threads`` Python threads, each call in Rust with the GIL released. Ctrl-C stops every
    run in flight (``KeyboardInterrupt``).
    """
    if not isinstance(runs, (list, tuple)):
        raise TypeError("runs: expected a list of dicts of simulate() arguments")
    jobs: list[tuple[_BatchRun, _Meta] | Callable[[], ArmResult | ChainResult]] = []
    for i, run in enumerate(runs):
        if not isinstance(run, dict):
            raise TypeError(f"runs[{i}]: expected a dict of simulate() arguments")
        try:
            jobs.append(_plan(_arguments(run)))
        except (TypeError, ValueError) as exc:
            raise _prefixed(exc, f"runs[{i}]") from None
    if threads is not None:
        threads = integer("threads", threads, maximum=_core.get_limits()["max_threads"])
    results: list[Any] = [None] * len(jobs)
    legs = [(i, job) for i, job in enumerate(jobs) if isinstance(job, tuple)]
    if legs:
        outs = _core.simulate_batch([kwargs for _, (kwargs, _) in legs], threads=threads)
        for (i, (_, meta)), out in zip(legs, outs, strict=True):
            results[i] = _result(out, meta)
    calls = [(i, job) for i, job in enumerate(jobs) if not isinstance(job, tuple)]
    labelled = [partial(_labelled, job, f"runs[{i}]") for i, job in calls]
    for (i, _), value in zip(calls, _in_threads(labelled, threads), strict=True):
        results[i] = value
    for i, r in enumerate(results):
        warn_status(f"simulate_batch runs[{i}]", r.status, r.events)
    return results


def _labelled(call: Callable[[], Any], where: str) -> Any:
    """``call()``, its ``TypeError``/``ValueError`` prefixed with ``where``."""
    try:
        return call()
    except (TypeError, ValueError) as exc:
        raise _prefixed(exc, where) from None


def _prefixed(exc: Exception, where: str) -> Exception:
    """``exc`` again, its message prefixed with ``where`` (the same type when it can be
    rebuilt from a message, else ``exc`` itself)."""
    try:
        return type(exc)(f"{where}: {exc}")
    except Exception:  # an exception type that takes other arguments
        return exc


def _in_threads(calls: Sequence[Callable[[], Any]], threads: int | None) -> list[Any]:
    """Every call's value, in order, run on ``threads`` threads (default: the cores this
    process may use); one thread or one call: in the calling thread.

    Each call is a Rust run that releases the GIL (``guard::interruptible``), so the threads
    run in parallel. A Ctrl-C reaches the calling thread while it waits (a worker thread sees
    no signal): the calls not started are cancelled, those in flight asked to stop
    (``_core.request_interrupt``) and waited for, and the ``KeyboardInterrupt`` goes on. The
    first error of a call cancels the calls not started and is raised once those in flight
    have ended."""
    workers = min(len(calls), threads if threads is not None else _cores())
    if workers <= 1:
        return [call() for call in calls]
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="exoctl-simulate")
    futures: list[Future[Any]] = []
    try:
        for call in calls:
            futures.append(pool.submit(call))
        wait(futures, return_when=FIRST_EXCEPTION)
    except BaseException:  # KeyboardInterrupt while waiting: stop the runs in flight
        for f in futures:
            f.cancel()
        while not all(f.done() for f in futures):
            _core.request_interrupt()  # again: a run started since may have cleared it
            wait(futures, timeout=0.02)
        pool.shutdown(wait=True)
        raise
    for f in futures:
        f.cancel()  # after an error: the calls not started
    pool.shutdown(wait=True)
    for f in futures:
        exc = None if f.cancelled() else f.exception()
        if exc is not None:
            raise exc  # the first error among the calls that ran, in their order
    return [f.result() for f in futures]


def _cores() -> int:
    """The cores this process may run on (as rayon counts them for the SeaLeg batch)."""
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity is not None else (os.cpu_count() or 1)


#: :func:`simulate`'s keywords of paper 001's leg alone: why each does not apply to an arm or
#: a chain run (refused there unless at its default or at what that loop does).
_LEG_ONLY: dict[str, str] = {
    "control_period": "its loop samples the law every integration step; leave it None (or dt)",
    "integrator": "its loop integrates by explicit RK4; leave it None (or 'rk4')",
    "continuous": "its law is sampled every step, never integrated with the plant",
    "jacobian_every": "only a SeaLeg run by ROS2 uses a Jacobian",
    "condition": "the non-ideal and hardware-like conditions are paper 001's leg's; build the "
    "plant you mean instead",
    "inner_loop": "only paper 001's cascaded laws on a SeaLeg have a motor loop to run apart",
    "checks": "its run checks are the defaults, with the joints' limits",
}


def _plan(a: SimpleNamespace) -> tuple[_BatchRun, _Meta] | Callable[[], ArmResult | ChainResult]:
    """One run of :func:`simulate`, checked: a SeaLeg run's core keywords and result metadata
    (:func:`_prepare`), or the call of an arm's or a chain's run."""
    plant, law = a.plant, a.controller
    if isinstance(plant, _core.SerialArm):
        return _arm_call(a)
    if isinstance(plant, _core.SeaChain):
        return _chain_call(a)
    if not isinstance(plant, _core.SeaLeg):
        raise TypeError(
            "plant: expected an exoctl.SeaLeg, SerialArm or SeaChain, got " + type(plant).__name__
        )
    if isinstance(law, (_core.ArmPdGravity, _core.PrescribedPerformance, _core.ChainLaw)):
        fits = (
            "an exoctl.SerialArm" if not isinstance(law, _core.ChainLaw) else "an exoctl.SeaChain"
        )
        raise TypeError(
            f"controller: a {type(law).__name__} runs on {fits}, not on a SeaLeg; on a SeaLeg "
            "use one of paper 001's laws (exoctl.controllers.PdGravity, Pid, CtSmc, "
            "CtSuperTwisting, BacksteppingSuperTwisting)"
        )
    for name in ("q0", "qd0"):
        if getattr(a, name) is not None:
            raise TypeError(
                f"{name}: does not apply to a SeaLeg run; give its 8-value state as x0 "
                "(exoctl.SeaLeg.state_on(q) winds the motors to hold the links)"
            )
    return _prepare(a)


def _arm_call(a: SimpleNamespace) -> Callable[[], ArmResult]:
    """The checked call of :func:`exoctl.simulate_arm`'s run for ``a``."""
    plant, law = a.plant, a.controller
    n = plant.dof
    if not isinstance(law, (_core.ArmPdGravity, _core.PrescribedPerformance)):
        chain_hint = (
            "; a ChainLaw needs series elastic joints: exoctl.SeaChain(arm, ...)"
            if isinstance(law, _core.ChainLaw)
            else ""
        )
        raise TypeError(
            f"controller: a {type(law).__name__} does not run on an exoctl.SerialArm; use "
            f"exoctl.controllers.ArmPdGravity (M1) or PrescribedPerformance (M2/M3) built on "
            f"its {n} joints{chain_hint}"
        )
    _law_fits(law, n, "SerialArm", f"{type(law).__name__}(model=arm)")
    dt = _common(a, "SerialArm")
    q0, qd0 = _initial(a, n, "SerialArm")
    given = {
        "duration": positive("duration", a.duration),
        "dt": dt,
        "q0": q0,
        "qd0": qd0,
        "u_limit": a.u_limit,
        "reference": a.reference,
    }
    settings = {k: v for k, v in given.items() if v is not None}
    log_every = integer("log_every", a.log_every, maximum=2**62)
    return partial(_run_arm, plant, law, log_every, settings)


def _run_arm(
    plant: _core.SerialArm, law: _ArmLaw, log_every: int, settings: dict[str, Any]
) -> ArmResult:
    """:func:`exoctl.simulate_arm`'s run (its body but the status warning, given by the
    caller)."""
    return arm._result(_core.simulate_arm(plant, law, log_every=log_every, **settings))


def _chain_call(a: SimpleNamespace) -> Callable[[], ChainResult]:
    """The checked call of :func:`exoctl.simulate_chain`'s run for ``a``."""
    plant, law = a.plant, a.controller
    n = plant.dof
    if not isinstance(law, _core.ChainLaw):
        arm_hint = (
            "; an arm law runs on the rigid arm itself (plant=exoctl.SerialArm)"
            if isinstance(law, (_core.ArmPdGravity, _core.PrescribedPerformance))
            else ""
        )
        raise TypeError(
            f"controller: a {type(law).__name__} does not run on an exoctl.SeaChain; use an "
            f"exoctl.ChainLaw built on it (ChainLaw.pd_gravity(chain, ...), "
            f"ChainLaw.pid(chain, ...)){arm_hint}"
        )
    _law_fits(law, n, "SeaChain", "ChainLaw.pd_gravity(chain, ...)")
    if a.reference is None:
        raise TypeError(
            "reference: required for a SeaChain run (a PiecewiseReference of its joints, a "
            "Fourier dict or a GaitReference on 2 joints)"
        )
    dt = _common(a, "SeaChain")
    q0, qd0 = _initial(a, n, "SeaChain")
    kwargs = {
        "reference": a.reference,
        "duration": positive("duration", a.duration),
        "dt": dt,
        "q0": q0,
        "qd0": qd0,
        "u_limit": a.u_limit,
        "log_every": integer("log_every", a.log_every, maximum=2**62),
    }
    return partial(_run_chain, plant, law, kwargs)


def _run_chain(plant: _core.SeaChain, law: _core.ChainLaw, kwargs: dict[str, Any]) -> ChainResult:
    """:func:`exoctl.simulate_chain`'s run (its body but the status warning, given by the
    caller)."""
    return chain._result(_core.simulate_chain(plant, law, **kwargs), plant.dof)


def _law_fits(law: Any, n: int, kind: str, build: str) -> None:
    """A ``ValueError`` naming ``controller`` when ``law`` is not of ``n`` joints."""
    if law.dof != n:
        raise ValueError(
            f"controller: a {law.dof}-joint {type(law).__name__} on a {n}-joint {kind}; build "
            f"the law on the plant ({build}) for {n} joints"
        )


def _common(a: SimpleNamespace, kind: str) -> float:
    """``dt``, checked, after refusing the keywords of paper 001's leg alone (named, with why
    they do not apply to a ``kind`` run)."""
    dt = positive("dt", a.dt)
    fits = {
        "control_period": a.control_period is None
        or (isinstance(a.control_period, (int, float)) and a.control_period == dt),
        "integrator": a.integrator is None or a.integrator == "rk4",
        "continuous": a.continuous is False,
        "jacobian_every": isinstance(a.jacobian_every, int) and a.jacobian_every == 1,
        "condition": isinstance(a.condition, str) and a.condition == "ideal",
        "inner_loop": a.inner_loop is None,
        "checks": a.checks is None,
    }
    for name, ok in fits.items():
        if not ok:
            raise TypeError(
                f"{name}: does not apply to a {kind} run ({_LEG_ONLY[name]}); it is a "
                "keyword of paper 001's SeaLeg runs"
            )
    return dt


def _initial(a: SimpleNamespace, n: int, kind: str) -> tuple[Any, Any]:
    """``(q0, qd0)`` of an arm or chain run: as given, or split from ``x0 = [q0, qd0]``."""
    if a.x0 is None:
        return a.q0, a.qd0
    if a.q0 is not None or a.qd0 is not None:
        raise TypeError("x0: give the initial state as x0 = [q0, qd0] or as q0/qd0, not both")
    try:
        x0 = np.array(a.x0, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"x0: expected {2 * n} real numbers [q0, qd0]") from None
    if x0.shape != (2 * n,):
        motors = (
            " (the motors are wound to hold the links: exoctl.SeaChain.state_on)"
            if kind == "SeaChain"
            else ""
        )
        raise ValueError(
            f"x0: expected [q0, qd0], {2 * n} values for a {n}-joint {kind}, got shape "
            f"{x0.shape}{motors}"
        )
    return x0[:n], x0[n:]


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
