"""Paper 000's hybrid FES + motor exoskeleton: one sit-to-stand trial from Python.

A trial rises from seat-off, stands, and sits back down, under the computed-torque baseline on
the virtual-constraint outputs (eq. (5)-(8)) with the MPC allocation of the joint torque
between FES and motor (section 3.4). :func:`simulate_sit_to_stand` runs it in the Rust core
(the GIL is released) and returns a :class:`TrialResult`; :func:`run_trials` repeats trials with
the muscle fatigue carried across them and a seated rest in between.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exoctl import _core
from exoctl._core import AllocationLog, HybridSitToStand, SitToStandRun
from exoctl._validate import warn_status
from exoctl.allocation import AllocationSettings, settings_of
from exoctl.response import Columns, TimeResponse, outcome_fields

__all__ = [
    "MUSCLES",
    "HybridSitToStand",
    "NnIlc",
    "rms_per_trial",
    "run_learning",
    "TrialResult",
    "TrialTiming",
    "run_trials",
    "simulate_sit_to_stand",
]

FloatArray = NDArray[np.float64]

#: The core's trial defaults (``papers::p000::TrialSpec::new``): their one home.
_DEFAULTS = _core.sit_to_stand_defaults()
_START, _RISE, _STAND, _DESCEND = _DEFAULTS["timing"]

#: Muscle order of the state, the stimulation and every per-muscle parameter.
MUSCLES = ("knee extensor", "knee flexor", "hip extensor", "hip flexor")
JOINTS = ("knee", "hip")


@dataclass(frozen=True)
class TrialTiming:
    """When the phase moves (s): rise starts at ``start`` and lasts ``rise``; the subject
    stands ``stand`` s, sits down over ``descend`` s, and the run goes on ``settle`` s more.
    The default rise of 3 s is within the 1.7-3.5 s reported for (assisted) sit-to-stand."""

    start: float = _START
    rise: float = _RISE
    stand: float = _STAND
    descend: float = _DESCEND
    settle: float = _DEFAULTS["settle"]

    @property
    def duration(self) -> float:
        """Length of the run."""
        return self.start + self.rise + self.stand + self.descend + self.settle


@dataclass(frozen=True)
class TrialResult(TimeResponse):
    """One trial, logged every ``log_every`` steps (a :class:`~exoctl.response.TimeResponse`).

    t : (n,) s. x : (n, 12) state ``[theta, theta', a (4), mu (4)]`` (:attr:`states`).
    u : (n, 6) command ``[u_F (4), u_M (2)]`` (:attr:`inputs`). desired : (n, 6) the desired
    motion ``[theta_d, theta_d', theta_d'']`` (:attr:`references`). allocations : the
    :class:`~exoctl.allocation.AllocationLog`, one entry per allocation (empty under the
    NN-ILC and with ``motor_only``). counters : per joint (allocations, fallbacks).
    """

    _series: ClassVar[tuple[str, ...]] = ("t", "x", "u", "desired")
    _state_fields, _input_fields, _reference_fields = ("x",), ("u",), ("desired",)
    state_labels: ClassVar[tuple[str, ...]] = (
        "theta_knee",
        "theta_hip",
        "theta_dot_knee",
        "theta_dot_hip",
        *(f"a_{m.replace(' ', '_')}" for m in MUSCLES),
        *(f"mu_{m.replace(' ', '_')}" for m in MUSCLES),
    )
    input_labels: ClassVar[tuple[str, ...]] = (
        *(f"u_{m.replace(' ', '_')}" for m in MUSCLES),
        "motor_knee",
        "motor_hip",
    )
    reference_labels: ClassVar[tuple[str, ...]] = (
        "theta_d_knee",
        "theta_d_hip",
        "theta_dot_d_knee",
        "theta_dot_d_hip",
        "theta_ddot_d_knee",
        "theta_ddot_d_hip",
    )

    t: FloatArray
    x: FloatArray
    u: FloatArray
    desired: FloatArray
    allocations: AllocationLog
    counters: list[tuple[int, int]]
    rejected: int
    status: str
    plant: HybridSitToStand
    timing: TrialTiming
    status_at: float | None = None
    events: dict[str, float] | None = None

    @classmethod
    def of(cls, run: SitToStandRun, plant: HybridSitToStand, timing: TrialTiming) -> TrialResult:
        """The result of a core run on ``plant`` with ``timing``."""
        logged = {name: getattr(run, name) for name in ("t", "x", "u", "allocations", "counters")}
        return cls(
            desired=run.r,
            rejected=run.rejected,
            plant=plant,
            timing=timing,
            **logged,
            **outcome_fields(run.outcome),
        )

    theta = Columns("x", 0, 2, "(n, 2) joint angles ``[knee, hip]`` (rad).")
    activation = Columns("x", 4, 8, "(n, 4) muscle activations.")
    fatigue = Columns("x", 8, 12, "(n, 4) muscle fatigue ``mu`` (1 fresh, ``mu_min`` exhausted).")
    stimulation = Columns("u", 0, 4, "(n, 4) stimulation.")
    motor_torque = Columns("u", 4, 6, "(n, 2) motor torque (N m).")

    @cached_property
    def fes_torque(self) -> FloatArray:
        """(n, 2) net FES torque per joint (N m), from the true muscle states."""
        return np.asarray(self.plant.fes_torque(self.x))

    @cached_property
    def fes_share(self) -> FloatArray:
        """(n, 2) FES share of the total actuation ``tau_F / (tau_F + tau_M)`` where the two
        act in the same direction, else NaN."""
        total = self.fes_torque + self.motor_torque
        with np.errstate(invalid="ignore", divide="ignore"):
            share = self.fes_torque / total
        share[(np.abs(total) < 1e-6) | (share < 0) | (share > 1)] = np.nan
        return share

    @property
    def tracking_error(self) -> FloatArray:
        """(n, 2) ``theta - theta_d`` (rad)."""
        return self.theta - self.desired[:, :2]

    def rms_error(self) -> FloatArray:
        """(2,) RMS tracking error per joint over the trial (rad)."""
        return np.sqrt(np.mean(self.tracking_error**2, axis=0))

    def final_muscle_state(self) -> tuple[FloatArray, FloatArray]:
        """Activation and fatigue at the end of the trial."""
        return self.x[-1, 4:8].copy(), self.x[-1, 8:12].copy()


def _timing(timing: TrialTiming | None) -> TrialTiming:
    if timing is None:
        return TrialTiming()
    if not isinstance(timing, TrialTiming):
        raise TypeError(
            f"timing: expected an exoctl.hybrid.TrialTiming, got {type(timing).__name__}"
        )
    return timing


def _allocation(allocation: AllocationSettings | None) -> dict[str, Any] | None:
    """The keyword form of ``allocation`` (``None``: the core's default settings)."""
    return None if allocation is None else settings_of("allocation", allocation).as_dict()


def simulate_sit_to_stand(
    plant: HybridSitToStand | None = None,
    *,
    nominal: HybridSitToStand | None = None,
    hip: ArrayLike | None = None,
    timing: TrialTiming | None = None,
    omega: float = _DEFAULTS["omega"],
    allocation: AllocationSettings | None = None,
    motor_only: bool = False,
    fes_joints: Sequence[str] = ("knee", "hip"),
    activation: ArrayLike | None = None,
    fatigue: ArrayLike | None = None,
    dt: float = _DEFAULTS["dt"],
    control_period: float | None = None,
    log_every: int = 1,
) -> TrialResult:
    """Run one sit-to-stand trial.

    plant : the simulated exoskeleton (default :class:`HybridSitToStand`'s documented one).
    nominal : the controller's model (default ``plant``: no mismatch).
    hip : the hip's 6 Bezier coefficients (degree 5) as a function of the knee phase; the
        first is the seat-off hip angle (default: a 40 deg forward lean straightening late).
    timing : :class:`TrialTiming`. omega : natural frequency (rad/s) of the critically damped
        output loop (``kp = omega^2``, ``kd = 2 omega``).
    allocation : :class:`AllocationSettings` (default settings when ``None``);
        ``motor_only=True`` turns the FES off. fes_joints : which joints get FES.
    activation, fatigue : initial muscle states (four values or a scalar); the controller's
        estimate starts there too. Defaults: resting (0) and fresh (1).
    dt, control_period, log_every : RK4 step, control period (default ``dt``), log decimation.
    """
    timing = _timing(timing)
    plant = plant if plant is not None else HybridSitToStand()
    for j in fes_joints:
        if j not in JOINTS:
            raise _core.InvalidArgumentError(f"fes_joints: unknown joint {j!r}; known: knee, hip")
    run = _core.simulate_sit_to_stand(
        plant=plant,
        nominal=nominal,
        hip=hip,
        timing=[timing.start, timing.rise, timing.stand, timing.descend],
        settle=timing.settle,
        omega=omega,
        allocation=_allocation(allocation),
        motor_only=motor_only,
        allocate=("knee" in fes_joints, "hip" in fes_joints),
        activation=activation,
        fatigue=fatigue,
        dt=dt,
        control_period=control_period,
        log_every=log_every,
    )
    result = TrialResult.of(run, plant, timing)
    warn_status("simulate_sit_to_stand", result.status, result.events)
    return result


def _repeat(
    trial: Callable[[HybridSitToStand, FloatArray, FloatArray], TrialResult],
    plants: list[HybridSitToStand],
    rest: float,
    activation: ArrayLike | None,
    fatigue: ArrayLike | None,
    progress: str | None,
) -> list[TrialResult]:
    """Run ``trial(plant, a, mu)`` once per plant from the same seat-off posture, the muscle
    state carried from each trial to the next after ``rest`` s seated without stimulation
    (the plant's own muscle model: activation decays, fatigue recovers with ``T_rec``)."""
    if not (np.isfinite(rest) and rest >= 0):
        raise _core.InvalidArgumentError("rest: must be a non-negative finite number")
    a = np.broadcast_to(np.asarray(0.0 if activation is None else activation, float), (4,))
    mu = np.broadcast_to(np.asarray(1.0 if fatigue is None else fatigue, float), (4,))
    iterator: Any = plants
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(plants, desc=progress, leave=False)
    results = []
    for plant in iterator:
        res = trial(plant, a, mu)
        results.append(res)
        a_end, mu_end = res.final_muscle_state()
        a, mu = plant.rest(np.clip(a_end, 0, 1), np.clip(mu_end, 0, 1), rest)
    return results


def _check_trials(trials: Any) -> int:
    if isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1:
        raise _core.InvalidArgumentError("trials: must be a positive integer")
    return int(trials)


def run_trials(
    trials: int,
    *,
    plant: HybridSitToStand | None = None,
    rest: float = 20.0,
    progress: bool = False,
    **kwargs: Any,
) -> list[TrialResult]:
    """``trials`` trials in a row from the same seat-off posture, the muscle fatigue carried
    from each trial to the next after ``rest`` s seated without stimulation (fatigue recovers
    with ``T_rec``; activation decays). Keyword arguments go to :func:`simulate_sit_to_stand`
    (``activation``/``fatigue`` set the first trial's start)."""
    n = _check_trials(trials)
    plant = plant if plant is not None else HybridSitToStand()
    activation = kwargs.pop("activation", None)
    fatigue = kwargs.pop("fatigue", None)
    return _repeat(
        lambda p, a, mu: simulate_sit_to_stand(p, activation=a, fatigue=mu, **kwargs),
        [plant] * n,
        rest,
        activation,
        fatigue,
        "trials" if progress else None,
    )


class NnIlc:
    """Paper 000's neural-network iterative learning controller (eq. (9)-(28)).

    Per joint: a one-hidden-layer network learns the non-parameterised drift ``v_f2``
    (eq. (11), (13), (17)-(19)), a difference law across trials the time-varying ``sigma(t)``
    of the parameterised drift (eq. (21)), a Gaussian network the FES input gain ``Omega``
    (eq. (12), (14), (20)); the feedback is the sliding surface with the integrator (28); the
    MPC allocation of part 1 gives the FES shares (eq. (27)). The controller knows the nominal
    model ``nominal`` (its rigid-body dynamics and motor decoupling) and learns what differs.
    It keeps what it learns from one :meth:`run_trial` to the next; :meth:`reset` forgets it.

    Parameters (keyword; defaults and reasons in ``docs/assumptions.md``, section G):
    lambda1, lambda2 (surface ``s = lambda1 e + lambda2 e'``), alpha3, switching (the
    switching gain ``4/3 alpha_2``, sign corrected), boundary_layer, beta2, gamma, b_q, xi,
    kappa1, kappa2, beta, hidden (``N_2``), omega_nodes (``N_Omega``), omega_width, seed,
    learning (False: the same controller without learning, the baseline), eb_sign
    (``"corrected"`` or ``"printed"``), fixed_share (a pair, instead of the MPC's shares).
    """

    def __init__(
        self,
        nominal: HybridSitToStand | None = None,
        *,
        hip: ArrayLike | None = None,
        timing: TrialTiming | None = None,
        dt: float = _DEFAULTS["dt"],
        allocation: AllocationSettings | None = None,
        **params: Any,
    ) -> None:
        self.timing = tm = _timing(timing)
        self.nominal = nominal if nominal is not None else HybridSitToStand()
        self._inner = _core.NnIlc(
            self.nominal,
            hip=hip,
            timing=[tm.start, tm.rise, tm.stand, tm.descend],
            settle=tm.settle,
            dt=dt,
            allocation=_allocation(allocation),
            **params,
        )

    @property
    def trials(self) -> int:
        """Completed trials since construction or :meth:`reset`."""
        return self._inner.trials

    def params(self) -> dict[str, Any]:
        """Every parameter."""
        return dict(self._inner.params())

    def run_trial(
        self,
        plant: HybridSitToStand | None = None,
        *,
        activation: ArrayLike | None = None,
        fatigue: ArrayLike | None = None,
        log_every: int = 1,
    ) -> TrialResult:
        """One trial on ``plant`` (default: the nominal model) from the muscle state
        ``activation``/``fatigue`` (four values or a scalar). The controller learns during it;
        call :meth:`reset_trial` before the next (``run_learning`` does)."""
        plant = plant if plant is not None else self.nominal
        run = self._inner.run_trial(
            plant,
            activation=activation,
            fatigue=fatigue,
            log_every=log_every,
        )
        result = TrialResult.of(run, plant, self.timing)
        warn_status("NnIlc.run_trial", result.status, result.events)
        return result

    def reset_trial(self) -> None:
        """End a trial: its ``sigma(t)`` and ``v_f2(t)`` become the previous trial's; the
        integrator restarts; the learned weights stay."""
        self._inner.reset_trial()

    def reset(self) -> None:
        """Back to the state right after construction."""
        self._inner.reset()


def run_learning(
    controller: NnIlc,
    trials: int,
    *,
    plants: Sequence[HybridSitToStand] | HybridSitToStand | None = None,
    rest: float = 10.0,
    activation: ArrayLike | None = None,
    fatigue: ArrayLike | None = None,
    progress: bool = False,
    log_every: int = 1,
) -> list[TrialResult]:
    """``trials`` learning iterations from the same seat-off posture: each trial on its
    plant (one plant for all, or one per trial: day-to-day variation), the fatigue carried to
    the next trial after ``rest`` s seated (the plant's own muscle model), the controller's
    memory carried by :meth:`NnIlc.reset_trial`."""
    n = _check_trials(trials)
    if plants is None or isinstance(plants, HybridSitToStand):
        plant_list = [plants or controller.nominal] * n
    else:
        plant_list = list(plants)
        if len(plant_list) != n:
            raise _core.InvalidArgumentError(
                f"plants: expected {n} plants (one per trial), got {len(plant_list)}"
            )

    def trial(plant: HybridSitToStand, a: FloatArray, mu: FloatArray) -> TrialResult:
        res = controller.run_trial(plant, activation=a, fatigue=mu, log_every=log_every)
        controller.reset_trial()
        return res

    return _repeat(trial, plant_list, rest, activation, fatigue, "iterations" if progress else None)


def rms_per_trial(results: Sequence[TrialResult]) -> FloatArray:
    """(trials, 2) RMS tracking error of knee and hip per trial (rad): paper Fig. 4."""
    return np.array([r.rms_error() for r in results])
