"""Paper 002, part 2: the human-robot interaction loop and the sEMG processing from Python.

- :func:`simulate_hri` runs one interaction task (section IV.B): a simulated subject guides the
  4-joint arm's task point along a figure eight the robot does not know, under C1 (admittance
  with zero stiffness), C2 (force-adapted damping, the paper's ref. [21]) or C3 (the proposed
  controller: intention estimate (38), sEMG stiffness (42)-(43)); the inner loop is part 1's
  M3. :func:`simulate_hri_batch` runs many in parallel (Rust threads, GIL released).
- :func:`process_emg` turns a recorded ``(n, 8)`` armband log into the envelope of
  eq. (40)-(41) (rectification, moving average, 2.5 Hz low-pass), normalised when ``mu_max``
  is given; :func:`emg_stiffness` is the map (42)-(43); :func:`synthesize_emg` the synthetic
  signal of the simulated subjects.
- :func:`axis_metrics` are the paper's MaxE, ME, AE and SD (Tables I-II);
  :meth:`HriResult.effort` is the human effort J of eq. (45).

All loops run in Rust (``exo_core::papers::p002::interaction``); see
``docs/assumptions.md`` section F.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exoctl import _core
from exoctl._core import InvalidArgumentError
from exoctl._validate import integer, positive, warn_status
from exoctl.response import TimeResponse, labels

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from exoctl._core import _HriRunSettings, _HriSettings

__all__ = [
    "DEFAULT_PARAMS",
    "STRATEGIES",
    "HriResult",
    "axis_metrics",
    "emg_stiffness",
    "process_emg",
    "simulate_hri",
    "simulate_hri_batch",
    "start_point",
    "synthesize_emg",
]

FloatArray = NDArray[np.float64]

#: The three controllers of section IV.B.
STRATEGIES = ("C1", "C2", "C3")

#: The controllers' parameters (``exo_core::papers::p002::HriParams::paper``, their one home;
#: F4 of the assumptions).
DEFAULT_PARAMS: dict[str, float] = dict(_core.hri_default_params())


def start_point() -> tuple[float, float]:
    """The figure eight's centre: the task point of the start pose ``[0, 0.2, 0, -2.0]``, m."""
    return _core.hri_start_point()


def axis_metrics(e: ArrayLike) -> dict[str, float]:
    """Tables I-II's metrics of one axis' signal ``e``: ``MaxE = max |e|``, ``ME`` the mean,
    ``AE`` the mean of ``|e|``, ``SD`` the sample standard deviation (``n - 1``)."""
    a = np.asarray(e, dtype=np.float64)
    if a.ndim != 1 or a.size < 2:
        raise InvalidArgumentError(f"e: expected a 1-D array of at least 2 samples, got {a.shape}")
    return {
        "MaxE": float(np.max(np.abs(a))),
        "ME": float(np.mean(a)),
        "AE": float(np.mean(np.abs(a))),
        "SD": float(np.std(a, ddof=1)),
    }


_PLANE = ("x", "y")


@dataclass(frozen=True)
class HriResult(TimeResponse):
    """One interaction run; arrays have one row per logged sample.

    ``x, v``: hand position and velocity in the task plane (m, m/s); ``x_d``: the subject's
    intention; ``x_c``: the admittance output; ``x_hat``: the intention estimate (C3);
    ``force``: the interaction force (N); ``k_x``: the sEMG stiffness (C3, N/m); ``k_h``: the
    subject's true hand stiffness; ``mu_bar``: the normalised envelope; ``damping``: the
    admittance damping used; ``tau, q, qd, q_c``: joint torque, position, velocity and
    command. States: the hand ``[x, v]``; inputs: the force ``F_h``; references: the
    intention ``x_d``.
    """

    _series: ClassVar[tuple[str, ...]] = (
        "t", "x", "v", "x_d", "x_c", "x_hat", "force", "k_x", "k_h", "mu_bar", "damping",
        "tau", "q", "qd", "q_c",
    )  # fmt: skip
    state_labels = labels(("x", "v"), _PLANE, "{}_{}")
    input_labels, reference_labels = labels("F", _PLANE, "{}_{}"), labels(("x_d",), _PLANE, "{}_{}")
    _state_fields, _input_fields, _reference_fields = ("x", "v"), ("force",), ("x_d",)

    strategy: str
    t: FloatArray
    x: FloatArray
    v: FloatArray
    x_d: FloatArray
    x_c: FloatArray
    x_hat: FloatArray
    force: FloatArray
    k_x: FloatArray
    k_h: FloatArray
    mu_bar: FloatArray
    damping: FloatArray
    tau: FloatArray
    q: FloatArray
    qd: FloatArray
    q_c: FloatArray
    diverged_at: float | None
    bound_samples: int

    @property
    def status(self) -> str:  # type: ignore[override]
        """``"completed"`` or ``"diverged"`` (the state became non-finite at
        ``diverged_at``); the shared vocabulary of :class:`exoctl.SimulationResult`."""
        return "completed" if self.diverged_at is None else "diverged"

    @property
    def status_at(self) -> float | None:  # type: ignore[override]
        """When the run diverged, s (``None`` if it completed)."""
        return self.diverged_at

    @property
    def events(self) -> dict[str, float] | None:  # type: ignore[override]
        """``{"diverged": diverged_at}`` if the run diverged, else empty."""
        return {} if self.diverged_at is None else {"diverged": self.diverged_at}

    @property
    def position_error(self) -> FloatArray:
        """(n, 2) ``x - x_d``, m."""
        return np.asarray(self.x - self.x_d)

    def metrics(self) -> dict[str, dict[str, dict[str, float]]]:
        """Tables I-II per axis: ``{"position_cm": {"x": {...}, ...}, "force_n": ...}``."""
        e = self.position_error * 100.0
        return {
            "position_cm": {ax: axis_metrics(e[:, i]) for i, ax in enumerate("xy")},
            "force_n": {ax: axis_metrics(self.force[:, i]) for i, ax in enumerate("xy")},
        }

    def average_error_norm(self) -> float:
        """Mean ``|x - x_d|`` over the task, cm (Table III)."""
        return float(np.mean(np.linalg.norm(self.position_error, axis=1)) * 100.0)

    def average_force_norm(self) -> float:
        """Mean ``|F_h|`` over the task, N (Table IV)."""
        return float(np.mean(np.linalg.norm(self.force, axis=1)))

    def effort(self) -> float:
        """Human effort eq. (45), ``J = integral |F_h^T v_s| dt`` (J), with ``v_s`` the hand
        velocity, by the trapezoidal rule."""
        p = np.abs(np.sum(self.force * self.v, axis=1))
        return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(self.t)))


def _result(strategy: str, run: _core.HriRun) -> HriResult:
    fields = {name: getattr(run, name) for name in HriResult._series}
    result = HriResult(
        strategy=strategy.upper(),
        diverged_at=run.diverged_at,
        bound_samples=run.bound_samples,
        **fields,
    )
    if result.diverged_at is not None:
        warn_status("simulate_hri", "diverged", result.events, stacklevel=4)
    return result


def simulate_hri(
    strategy: str, *, log_every: int = 1, **settings: Unpack[_HriSettings]
) -> HriResult:
    """Run one interaction task (section IV.B).

    Omitted values (or ``None``) are the study's (``exo_core::papers::p002::HriConfig::study``);
    the keywords besides ``strategy`` and ``log_every`` are the core's (``_core._HriSettings``).

    Parameters
    ----------
    strategy : ``"C1"``, ``"C2"`` or ``"C3"``.
    subject : overrides of the simulated subject: ``centre`` (2,), ``amplitude`` (2,),
        ``period`` (s), ``k_h0`` (N/m), ``k_gain``, ``c_lo``, ``c_hi`` (co-contraction),
        ``tremor_rms`` (N), ``seed``.
    params : overrides of :data:`DEFAULT_PARAMS`.
    duration : run length, s (default: one period of the figure eight).
    dt : RK4 step and control period, s (default 1 ms; below ``1 / (2 emg_cutoff)``).
    nominal_scale : masses of the inner loop's nominal model relative to the true arm
        (default 0.8).
    log_every : log every this many samples.
    """
    log_every = integer("log_every", log_every, maximum=2**62)
    return _result(strategy, _core.simulate_hri(strategy, log_every=log_every, **settings))


def simulate_hri_batch(runs: list[_HriRunSettings], *, log_every: int = 1) -> list[HriResult]:
    """Run many tasks in parallel; each dict holds :func:`simulate_hri`'s keyword arguments
    and ``strategy``. Results in input order, independent of the number of threads."""
    log_every = integer("log_every", log_every, maximum=2**62)
    out = _core.simulate_hri_batch(list(runs), log_every=log_every)
    return [_result(str(r["strategy"]), run) for r, run in zip(runs, out, strict=True)]


def _emg_array(emg: Any) -> FloatArray:
    try:
        a = np.asarray(emg, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError("emg: expected an (n, 8) array of real numbers") from exc
    if a.ndim != 2 or a.shape[1] != 8:
        raise InvalidArgumentError(f"emg: expected shape (n, 8) (8 channels), got {a.shape}")
    if a.shape[0] == 0:
        raise InvalidArgumentError("emg: needs at least one sample")
    if not np.all(np.isfinite(a)):
        bad = int(np.argwhere(~np.isfinite(a))[0, 0])
        raise InvalidArgumentError(f"emg: must be finite (NaN or infinity at sample {bad})")
    return a


def process_emg(
    emg: ArrayLike,
    rate: float,
    *,
    window: float | None = None,
    cutoff: float | None = None,
    mu_max: float | None = None,
) -> FloatArray:
    """The sEMG envelope of eq. (40)-(41) for a recorded ``(n, 8)`` array sampled at ``rate``
    Hz: mean of the rectified channels (40), moving average over ``window`` seconds (41),
    second-order Butterworth low-pass at ``cutoff`` Hz (defaults: the study's ``emg_window``
    and ``emg_cutoff`` of :data:`DEFAULT_PARAMS`, 0.1 s and 2.5 Hz). With ``mu_max`` (the
    envelope at maximal contraction, from a calibration trial) the result is normalised and
    clipped to [0, 1] as in (42).

    Raises ``ValueError`` (``InvalidArgumentError``) naming ``emg``, ``rate``, ``window``,
    ``cutoff`` or ``mu_max`` for a wrong channel count, non-finite samples or non-positive
    values."""
    a = _emg_array(emg)
    fs = positive("rate", rate)
    win = positive("window", DEFAULT_PARAMS["emg_window"] if window is None else window)
    cutoff = positive("cutoff", DEFAULT_PARAMS["emg_cutoff"] if cutoff is None else cutoff)
    if cutoff >= 0.5 * fs:
        raise InvalidArgumentError(f"cutoff: must be below half the sampling rate ({fs / 2} Hz)")
    d = max(1, round(win * fs))
    if d > 1024:
        raise InvalidArgumentError(f"window: {d} samples exceeds the 1024-sample maximum")
    env = _core.process_emg(a, fs, d, cutoff)
    if mu_max is None:
        return env
    m = positive("mu_max", mu_max)
    return np.asarray(np.clip(env / m, 0.0, 1.0))


def emg_stiffness(
    mu_bar: ArrayLike,
    *,
    varphi: float | None = None,
    k_min: float | None = None,
    k_max: float | None = None,
) -> FloatArray:
    """Eq. (42)-(43): ``K_x = p (K_max - K_min) + K_min``, ``p = (1 - e^(-varphi mu)) /
    (1 + e^(-varphi mu))`` for normalised envelopes ``mu_bar`` in [0, 1] (defaults: the
    study's, ``varphi = 3``, 200 and 600 N/m)."""
    return _core.emg_stiffness(mu_bar, varphi=varphi, k_min=k_min, k_max=k_max)


def synthesize_emg(
    c: ArrayLike, *, seed: int = 0, rest: float | None = None, noise: float | None = None
) -> FloatArray:
    """Synthetic 8-channel sEMG (one row per entry of the co-contraction ``c``): channel ``i``
    is ``g_i (rest + c) n_i + noise w_i`` with seeded standard normal ``n, w`` and gains
    ``g_i`` uniform in [0.5, 1.5] (``rest``, ``noise``: the study's 0.05 and 0.01 unless
    given)."""
    seed = integer("seed", seed, minimum=0, maximum=2**64 - 1)
    return _core.synthesize_emg(c, seed=seed, rest=rest, noise=noise)
