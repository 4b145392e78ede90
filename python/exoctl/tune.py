"""Gain tuning by particle swarm optimisation, paper 001 section 3.1 (eq. (52)-(54)).

:func:`pso` runs the paper's swarm (150 particles, 50 iterations per cycle, 4 cycles, search
box [0, 5000] per gain shrunk by 60 % around the global best at each new cycle, inertia 0.9 ->
0.45, c1 = c2 = 2, velocity clipped to 10 % of the box, seed 42) on the paper's objective (52):
``J = W1 MSEp + W2 MSEv + W3 JI + W4 P_tau`` over one gait cycle after a settling cycle, the
error terms min-max normalised on a log scale (docs/assumptions.md, C2).

Each iteration's particles are evaluated in parallel in Rust (rayon, GIL released), or spread
over any ``concurrent.futures.Executor`` (a Dask or Ray cluster's executor included): the
swarm's random numbers are drawn in one place from one seed, so the result is bit-identical
whatever evaluates the particles.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from tqdm.auto import tqdm

from exoctl import _core
from exoctl._validate import integer, positive
from exoctl.conditions import Condition, condition_named
from exoctl.controllers import ALL

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "CASCADES",
    "DEFAULT_NORMALIZATION",
    "DIVERGED_COST",
    "PAPER_WEIGHTS",
    "PsoResult",
    "SwarmResult",
    "minimize",
    "paper001_cost",
    "pso",
    "problem",
]

#: Cost of a run that diverged (``1e12 * (2 - t_diverged / T)``): finite, so that a swarm among
#: unstable gains still has a direction, and above any finite run's cost.
DIVERGED_COST = 1e12

#: Eq. (52)'s weights (W1, W2, W3, W4).
PAPER_WEIGHTS = (1.0, 1.0, 1.0, 1e4)

#: (lo, hi) bounds of MSEp [rad^2], MSEv [rad^2/s^2] and the jerk index [rad^2/s^5]; each term
#: maps log10(value) from [log10 lo, log10 hi] onto [0, 1].
DEFAULT_NORMALIZATION = ((1e-12, 1.0), (1e-10, 1e2), (1e0, 1e12))

CASCADES = tuple(name for name, cls in _core.LAWS if cls in _core.CASCADE_LAWS)

#: The swarm's defaults (section 3.1), from the core (``PsoConfig::paper``).
_SWARM = _core.swarm_defaults()


def _family(controller: Any) -> str:
    for name, cls in ALL.items():
        if controller is cls or isinstance(controller, cls) or controller == name:
            return name
    raise TypeError(
        "controller: expected one of the exoctl.controllers classes "
        f"({', '.join(c.__name__ for c in ALL.values())}) or its table name"
    )


@dataclass(frozen=True)
class _Spec:
    """Everything needed to rebuild a problem (picklable, for executors)."""

    family: str
    condition: Condition
    dt: float
    continuous: bool
    weights: tuple[float, float, float, float]
    normalization: tuple[tuple[float, float], ...]
    log_every: int
    jacobian_every: int

    def build(self) -> _core.GainProblem:
        nominal = _core.SeaLeg()
        return _core.GainProblem(
            self.family,
            self.condition.plant(nominal),
            nominal,
            _core.GaitReference(),
            dt=self.dt,
            control_period=self.dt,
            continuous=self.continuous,
            weights=self.weights,
            normalization=np.asarray(self.normalization, dtype=float),
            log_every=self.log_every,
            jacobian_every=self.jacobian_every,
        )


def _evaluate_chunk(spec: _Spec, positions: NDArray[np.float64]) -> NDArray[np.float64]:
    """Costs of some particles, on whatever machine runs it (one thread: the executor is the
    parallelism)."""
    return np.asarray(spec.build().evaluate(positions, threads=1))


def problem(
    controller: Any,
    condition: str | Condition = "ideal",
    dt: float | None = None,
    continuous: bool | None = None,
    weights: Sequence[float] = PAPER_WEIGHTS,
    normalization: Sequence[Sequence[float]] = DEFAULT_NORMALIZATION,
) -> _core.GainProblem:
    """The Rust problem :func:`pso` optimises (``evaluate(positions)`` gives costs)."""
    return _spec(controller, condition, dt, continuous, weights, normalization).build()


def _spec(
    controller: Any,
    condition: str | Condition,
    dt: float | None,
    continuous: bool | None,
    weights: Sequence[float],
    normalization: Sequence[Sequence[float]],
) -> _Spec:
    family = _family(controller)
    cascade = family in CASCADES
    if continuous is None:
        continuous = cascade
    if dt is None:
        dt = 1e-3
    dt = positive("dt", dt)
    w = tuple(float(v) for v in weights)
    if len(w) != 4 or not all(np.isfinite(w)) or min(w) < 0:
        raise _core.InvalidArgumentError(
            "weights: expected four finite, non-negative numbers (W1, W2, W3, W4)"
        )
    norm = tuple((float(lo), float(hi)) for lo, hi in normalization)
    return _Spec(
        family=family,
        condition=condition_named(condition),
        dt=dt,
        continuous=bool(continuous),
        weights=(w[0], w[1], w[2], w[3]),
        normalization=norm,
        log_every=1,
        # A W-method keeps its order with a stale Jacobian: refreshing it every 10 steps makes
        # a cascade's evaluation 2.2x cheaper for a 1 % change of its cost (docs, C3).
        jacobian_every=10 if continuous else 1,
    )


@dataclass(frozen=True)
class PsoResult:
    """What a swarm found.

    Attributes
    ----------
    controller : the controller class's instance with the best gains (paper model, 50 N m).
    gains : the best gains by constructor argument, each a (hip, knee) array.
    best_cost : eq. (52) at the best gains.
    history : best cost after each iteration (iterations x cycles values).
    evaluations : objective evaluations made.
    seed : the swarm's seed.
    """

    controller: Any
    gains: dict[str, NDArray[np.float64]]
    best_cost: float
    history: NDArray[np.float64]
    evaluations: int
    seed: int

    def plot(self, path: str | Path | None = None, title: str | None = None) -> Figure:
        """Convergence: the best cost per iteration (log scale), cycles marked."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7, 4))
        ax = fig.subplots()
        it = np.arange(1, len(self.history) + 1)
        ax.semilogy(it, self.history, lw=1.5)
        ax.set_xlabel("iteration")
        ax.set_ylabel("best cost J, eq. (52)")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(
            title or f"PSO convergence ({type(self.controller).__name__}, seed {self.seed})"
        )
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def _count(name: str, value: Any) -> int:
    return integer(name, value, minimum=1, maximum=2**63 - 1)


def _box(name: str, value: Any, dims: int, names: Sequence[str]) -> NDArray[np.float64]:
    """A search-box bound: a scalar for every gain or one value per gain coordinate."""
    if np.iscomplexobj(value):
        raise TypeError(f"{name}: expected real numbers, got complex")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected a number or a sequence of numbers") from exc
    if arr.ndim == 0:
        return np.full(dims, float(arr))
    if arr.shape != (dims,):
        raise _core.InvalidArgumentError(
            f"{name}: expected a scalar or {dims} values ({', '.join(names)}), got shape "
            f"{arr.shape}"
        )
    return arr.copy()


@dataclass(frozen=True)
class SwarmResult:
    """What :func:`minimize` found.

    Attributes
    ----------
    best : (dims,) the best position.
    best_cost : the objective there.
    named : the best position by ``names`` (empty if no names were given).
    history : best cost after each iteration (iterations x cycles values).
    evaluations : objective evaluations made.
    seed : the swarm's seed.
    """

    best: NDArray[np.float64]
    best_cost: float
    named: dict[str, float]
    history: NDArray[np.float64]
    evaluations: int
    seed: int


def _fly(
    swarm: _core.Swarm,
    costs_of: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    total: int,
    desc: str,
    progress: bool,
) -> int:
    """Runs ``swarm`` to the end, ``costs_of`` giving each iteration's costs, with a progress
    bar; returns the number of evaluations. Raises when no evaluation was finite."""
    bar = tqdm(total=total, desc=desc, disable=not progress)
    evaluations = 0
    while not swarm.finished:
        x = np.asarray(swarm.ask())
        swarm.tell(costs_of(x))
        evaluations += len(x)
        bar.update()
        bar.set_postfix(best=f"{swarm.best_cost:.4g}")
    bar.close()
    if swarm.finite_evaluations == 0:
        raise _core.InvalidArgumentError(
            f"objective: returned no finite cost in {evaluations} evaluations (NaN or "
            "infinity everywhere in the box); nothing was evaluated successfully"
        )
    return evaluations


def _swarm(
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
    particles: int,
    iterations: int,
    cycles: int,
    seed: int,
    swarm_options: dict[str, float],
) -> tuple[_core.Swarm, int]:
    """The core swarm with the counts and the seed checked, and its seed."""
    seed = integer("seed", seed, minimum=0, maximum=2**64 - 1)
    swarm = _core.Swarm(
        lo,
        hi,
        particles=_count("particles", particles),
        iterations=_count("iterations", iterations),
        cycles=_count("cycles", cycles),
        seed=seed,
        **swarm_options,
    )
    return swarm, seed


def minimize(
    objective: Callable[[NDArray[np.float64]], float],
    lower: float | Sequence[float],
    upper: float | Sequence[float],
    *,
    dims: int | None = None,
    names: Sequence[str] | None = None,
    particles: int = _SWARM["particles"],
    iterations: int = _SWARM["iterations"],
    cycles: int = _SWARM["cycles"],
    seed: int = _SWARM["seed"],
    executor: Executor | None = None,
    threads: int | None = None,
    progress: bool = True,
    **swarm_options: float,
) -> SwarmResult:
    """Minimise any ``objective`` of a parameter vector with paper 001's swarm: tune any law on
    any plant (the objective builds the law from the vector and runs it, e.g. with
    :func:`exoctl.simulate_chain` or :func:`exoctl.simulate_arm`).

    Parameters
    ----------
    objective : cost of a (dims,) vector; NaN counts as +inf (a diverged run), and at least
        one evaluation must be finite.
    lower, upper : the initial search box, per coordinate or for all.
    dims : the number of coordinates when ``lower`` and ``upper`` are scalars (else from
        ``names`` or the bounds).
    names : a name per coordinate, for :attr:`SwarmResult.named`.
    particles, iterations, cycles, seed : the swarm (paper: 150, 50, 4, 42).
    executor : a ``concurrent.futures.Executor`` evaluating each iteration's particles (e.g.
        ``dask.distributed.Client(...).get_executor()``).
    threads : without an executor, evaluate on this many threads (exoctl's runs release the
        GIL, so an objective that calls them runs in parallel); default: one, in order.
    swarm_options : shrink, w_start, w_end, c1, c2, max_velocity (paper defaults).

    The swarm's random numbers come from one seed in one place: the result is bit-identical
    whatever evaluates the particles, in whatever order.
    """
    if not callable(objective):
        raise TypeError("objective: expected a callable of a parameter vector")
    if names is not None:
        names = [str(n) for n in names]
    size = [np.size(lower), np.size(upper), len(names) if names else 1, dims or 1]
    n = max(size)
    if dims is not None:
        n = integer("dims", dims)
    labels_ = list(names) if names else [f"x{i}" for i in range(n)]
    if len(labels_) != n:
        raise _core.InvalidArgumentError(f"names: expected {n} names, got {len(labels_)}")
    lo = _box("lower", lower, n, labels_)
    hi = _box("upper", upper, n, labels_)
    swarm, seed = _swarm(lo, hi, particles, iterations, cycles, seed, swarm_options)
    if executor is not None and not isinstance(executor, Executor):
        raise TypeError("executor: expected a concurrent.futures.Executor")
    if threads is not None:
        threads = integer("threads", threads, maximum=_core.get_limits()["max_threads"])

    def costs_of(x: NDArray[np.float64]) -> NDArray[np.float64]:
        rows = list(x)
        if executor is not None:
            return np.array(list(executor.map(objective, rows)), dtype=float)
        if threads is not None and threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(threads) as pool:
                return np.array(list(pool.map(objective, rows)), dtype=float)
        return np.array([float(objective(row)) for row in rows])

    evaluations = _fly(swarm, costs_of, int(iterations) * int(cycles), "PSO", progress)
    best = np.asarray(swarm.best)
    return SwarmResult(
        best=best,
        best_cost=float(swarm.best_cost),
        named=dict(zip(names, (float(v) for v in best), strict=True)) if names else {},
        history=np.asarray(swarm.history),
        evaluations=evaluations,
        seed=int(seed),
    )


def paper001_cost(
    run: Any,
    *,
    t_from: float = 0.0,
    weights: Sequence[float] | None = None,
    normalization: Sequence[Sequence[float]] | None = None,
    tau_limit: float | None = None,
    horizon: float | None = None,
) -> float:
    """Paper 001's objective, eq. (52), of any plant's run: the cost :func:`pso` minimises on
    the leg, for :func:`minimize` on an arm or a chain of 1 to 7 joints.

    ``J = W1 MSEp + W2 MSEv + W3 JI + W4 P_tau`` over the logged rows with ``t >= t_from`` (the
    swarm scores one gait cycle after a settling one: pass the settling time), each error term
    normalised on a log scale (``normalization``, default :data:`DEFAULT_NORMALIZATION`) and
    averaged over the joints, ``P_tau`` the largest excess of ``|u|`` over ``tau_limit``
    (default 50 N m), weights ``(W1, W2, W3, W4)`` (default :data:`PAPER_WEIGHTS`). The same
    core function scores the swarm's own runs.

    ``run`` is a result of :func:`exoctl.simulate` (a leg's, an arm's or a chain's) logged at a
    constant step. ``u`` is the torque the run applied: for ``P_tau`` to see an excess, as in
    the paper's tuning, simulate with a torque limit above the one penalised (``u_limit``, or
    the chain's ``torque_limit``). A run that diverged costs ``DIVERGED_COST * (2 - t / horizon)``
    (``t`` when it diverged, ``horizon`` the run's planned duration; without it, ``2 *
    DIVERGED_COST``): finite, and larger the earlier it failed, as the swarm's.
    """
    for field in ("t", "q", "qd", "q_ref", "qd_ref", "u", "status"):
        if not hasattr(run, field):
            raise TypeError(
                f"run: expected a result of exoctl.simulate (with t, q, qd, q_ref, qd_ref, u), "
                f"got {type(run).__name__} without {field!r}"
            )
    if horizon is not None:
        horizon = positive("horizon", horizon)
    if run.status == "diverged":
        at = run.status_at if run.status_at is not None else 0.0
        share = min(max(at / horizon, 0.0), 1.0) if horizon is not None else 0.0
        return DIVERGED_COST * (2.0 - share)
    window = run.window(start=t_from)
    t = np.asarray(window.t, dtype=float)
    if t.size < 5:
        raise _core.InvalidArgumentError(
            f"t_from: {t.size} logged rows at or after {t_from}; eq. (52) needs at least 5"
        )
    steps = np.diff(t)
    sample = float(np.median(steps))
    if not np.allclose(steps, sample, rtol=1e-6, atol=0.0):
        raise _core.InvalidArgumentError("run: logged at a varying step; eq. (52) needs one")

    def rows(values: Any) -> NDArray[np.float64]:
        a = np.asarray(values, dtype=float)
        return a[:, None] if a.ndim == 1 else a

    return float(
        _core.paper001_window_cost(
            rows(window.q),
            rows(window.qd),
            rows(window.q_ref),
            rows(window.qd_ref),
            rows(window.u),
            sample,
            weights=weights,
            normalization=normalization,
            tau_limit=tau_limit,
        )
    )


def pso(
    controller: Any,
    condition: str | Condition = "ideal",
    particles: int = _SWARM["particles"],
    iterations: int = _SWARM["iterations"],
    cycles: int = _SWARM["cycles"],
    seed: int = _SWARM["seed"],
    executor: Executor | None = None,
    progress: bool = True,
    lower: float | Sequence[float] = 0.0,
    upper: float | Sequence[float] = 5000.0,
    weights: Sequence[float] = PAPER_WEIGHTS,
    normalization: Sequence[Sequence[float]] = DEFAULT_NORMALIZATION,
    objective: Callable[[NDArray[np.float64]], float] | None = None,
    dt: float | None = None,
    continuous: bool | None = None,
    threads: int | None = None,
    chunks: int | None = None,
    **swarm_options: float,
) -> PsoResult:
    """Tune ``controller``'s gains (a class of :mod:`exoctl.controllers`) with the paper's PSO.

    Parameters
    ----------
    condition : the plant the gains are tuned on (``"ideal"``, ``"nonideal"``, ...).
    particles, iterations, cycles, seed : the swarm (paper: 150, 50, 4, 42).
    executor : a ``concurrent.futures.Executor`` to evaluate each iteration's particles on
        (e.g. ``dask.distributed.Client(...).get_executor()``); default: in-process, in
        parallel in Rust on ``threads`` threads.
    lower, upper : the initial search box, per gain or for all (paper: [0, 5000]).
    weights : (W1, W2, W3, W4) of eq. (52) (paper: 1, 1, 1, 1e4).
    normalization : ((lo, hi) for MSEp, MSEv, jerk index), log-scale min-max bounds.
    objective : your own cost of a gain vector instead of eq. (52) (evaluated in Python).
    dt, continuous : the simulation setting (default: PD+G and PID sampled every dt = 1 ms
        with RK4; the cascades in continuous time with ROS2 at dt = 1 ms).
    chunks : with an executor, the number of tasks per iteration (default: 4 per worker-ish,
        ``min(particles, 16)``).
    swarm_options : shrink, w_start, w_end, c1, c2, max_velocity (paper defaults).
    """
    family = _family(controller)
    cls = ALL[family]
    spec = _spec(controller, condition, dt, continuous, weights, normalization)
    local = spec.build()
    dims = len(local.gain_names)
    lo = _box("lower", lower, dims, local.gain_names)
    hi = _box("upper", upper, dims, local.gain_names)
    if threads is not None:
        threads = integer("threads", threads, maximum=_core.get_limits()["max_threads"])
    if objective is not None and not callable(objective):
        raise TypeError("objective: expected a callable of a gain vector")
    swarm, seed = _swarm(lo, hi, particles, iterations, cycles, seed, swarm_options)
    if executor is not None and not isinstance(executor, Executor):
        raise TypeError("executor: expected a concurrent.futures.Executor")

    def costs_of(x: NDArray[np.float64]) -> NDArray[np.float64]:
        if objective is not None:
            if executor is None:
                return np.array([float(objective(row)) for row in x])
            return np.array(list(executor.map(objective, list(x))), dtype=float)
        if executor is None:
            return np.asarray(local.evaluate(x, threads=threads))
        n = chunks or min(len(x), 16)
        parts = np.array_split(x, n)
        return np.concatenate(list(executor.map(_evaluate_chunk, [spec] * n, parts)))

    evaluations = _fly(swarm, costs_of, int(iterations) * int(cycles), f"PSO {family}", progress)
    best = np.asarray(swarm.best)
    names = [n.split("[")[0] for n in local.gain_names[::2]]
    gains = {name: best[2 * i : 2 * i + 2].copy() for i, name in enumerate(names)}
    return PsoResult(
        controller=cls(**{k: v for k, v in gains.items()}),
        gains=gains,
        best_cost=float(swarm.best_cost),
        history=np.asarray(swarm.history),
        evaluations=evaluations,
        seed=int(seed),
    )
