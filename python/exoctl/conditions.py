"""Test conditions of paper 001 (section 3): ideal, non-ideal and hardware-like.

A condition changes the *plant* (never the controller's model) and how the loop is closed:

- ``ideal``: plant = controller model (Table 2), perfect full-state measurement.
- ``nonideal``: section 3.1: the masses in the plant +20 % (link masses and inertias scaled
  together; the Table 2 leg carries no separate patient, see docs/assumptions.md) and a viscous
  resistance on each link, ``-D q_e'`` with ``D = 0.5 N m s/rad`` (the paper gives no value).
- ``hardware_like``: the non-ideal plant, closed at 21 Hz (the paper's myRIO loop) with
  zero-order hold, through seeded encoders (4096 counts per joint revolution, 1e-4 rad noise,
  velocities differenced from the counts). The cascaded laws run their inner motor loop as a
  drive would, far faster than the link loop: in continuous time (``inner_loop=
  "continuous"``), fed with the 21 Hz motor reference extrapolated by its derivatives; with
  Table 4's gains a sampled motor loop would need more than about 125 kHz.

The presets, the defaults and the rules live in the core (``papers::p001::Condition``, bound as
``exoctl._core.TestCondition``); :class:`Condition` keeps them as a frozen dataclass. Use a
name, or a :class:`Condition` for custom settings.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from typing import TYPE_CHECKING

from exoctl._core import SeaLeg, TestCondition

if TYPE_CHECKING:
    from exoctl._core import _Sensor

__all__ = ["CONDITIONS", "Condition", "condition_named"]

_DEFAULT = TestCondition.preset("ideal").params()


@dataclass(frozen=True)
class Condition:
    """How the plant differs from the controller's model, and how the loop is closed.

    Attributes
    ----------
    name : label for reports.
    mass_scale : factor on the plant's link masses and inertias (and the human segments'),
        in ``[1e-3, 1e3]``.
    link_damping : viscous resistance on each link, N m s/rad (>= 0).
    control_period : controller sampling period, s (``None``: every integration step).
    counts_per_rev : encoder resolution per joint revolution (``None``: perfect measurement).
    angle_noise_std : encoder angle noise, rad (with ``counts_per_rev``).
    seed : noise seed.
    inner_loop : for the cascaded laws, ``"sampled"`` (the whole law at ``control_period``) or
        ``"continuous"`` (outer stage sampled, motor loop in continuous time).

    The defaults are the ideal condition's; every field is checked under its own name (by the
    core) on construction.
    """

    name: str
    mass_scale: float = _DEFAULT["mass_scale"]
    link_damping: float = _DEFAULT["link_damping"]
    control_period: float | None = _DEFAULT["control_period"]
    counts_per_rev: float | None = _DEFAULT["counts_per_rev"]
    angle_noise_std: float = _DEFAULT["angle_noise_std"]
    seed: int = _DEFAULT["seed"]
    inner_loop: str = _DEFAULT["inner_loop"]

    def __post_init__(self) -> None:
        """Checks the fields (the core's rules): built here, not taken from the cache, whose
        keys compare by value (``seed=True`` equals ``seed=1`` there, but the core refuses
        it)."""
        _build(self)

    def _spec(self) -> TestCondition:
        """The core's condition (built on use: the dataclass stays plain data, picklable)."""
        return _core_condition(self)

    def plant(self, base: SeaLeg) -> SeaLeg:
        """The plant under this condition, built from ``base``."""
        return self._spec().plant(base)

    def sensor(self) -> _Sensor | None:
        """Encoder settings for the engine, or ``None`` for perfect measurement."""
        return self._spec().sensor()


def _build(cond: Condition) -> TestCondition:
    kwargs = {f.name: getattr(cond, f.name) for f in fields(cond) if f.name != "name"}
    return TestCondition(cond.name, **kwargs)


@lru_cache(maxsize=64)
def _core_condition(cond: Condition) -> TestCondition:
    """The core's condition of a checked ``cond`` (a frozen dataclass, so a key; conditions
    equal by value give the same core condition), built once: every SeaLeg run asks for its
    plant and sensor (measured: building it twice cost 12 us a run)."""
    return _build(cond)


def _preset(name: str) -> Condition:
    return Condition(**TestCondition.preset(name).params())


CONDITIONS = {name: _preset(name) for name in TestCondition.PRESETS}


def condition_named(condition: str | Condition) -> Condition:
    """A condition from its name (``ideal``, ``nonideal``, ``hardware_like``) or itself."""
    if isinstance(condition, Condition):
        return condition
    if not isinstance(condition, str):
        raise TypeError("condition: expected a name or an exoctl.conditions.Condition")
    return CONDITIONS.get(condition) or _preset(condition)
