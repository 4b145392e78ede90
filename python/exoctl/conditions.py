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

Use a name, or a :class:`Condition` for custom settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from exoctl._core import InvalidArgumentError, SeaLeg

__all__ = ["CONDITIONS", "Condition", "condition_named"]


@dataclass(frozen=True)
class Condition:
    """How the plant differs from the controller's model, and how the loop is closed.

    Attributes
    ----------
    name : label for reports.
    mass_scale : factor on the plant's link masses and inertias (and the human segments').
    link_damping : viscous resistance on each link, N m s/rad.
    control_period : controller sampling period, s (``None``: every integration step).
    counts_per_rev : encoder resolution per joint revolution (``None``: perfect measurement).
    angle_noise_std : encoder angle noise, rad (with ``counts_per_rev``).
    seed : noise seed.
    inner_loop : for the cascaded laws, ``"sampled"`` (the whole law at ``control_period``) or
        ``"continuous"`` (outer stage sampled, motor loop in continuous time).
    """

    name: str
    mass_scale: float = 1.0
    link_damping: float = 0.0
    control_period: float | None = None
    counts_per_rev: float | None = None
    angle_noise_std: float = 0.0
    seed: int = 42
    inner_loop: str = "sampled"

    def __post_init__(self) -> None:
        """Checks every field under its own name (not as the plant parameter it scales)."""
        import math

        from exoctl._validate import integer

        def real(name: str, v: Any) -> float:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise TypeError(f"{name}: expected a real number, got {type(v).__name__}")
            if not math.isfinite(v):
                raise InvalidArgumentError(f"{name}: must be finite")
            return float(v)

        if not 1e-3 <= real("mass_scale", self.mass_scale) <= 1e3:
            raise InvalidArgumentError(
                f"mass_scale: must lie in [1e-3, 1e3] (a plausible leg), got {self.mass_scale}"
            )
        if real("link_damping", self.link_damping) < 0.0:
            raise InvalidArgumentError("link_damping: must not be negative")
        if real("angle_noise_std", self.angle_noise_std) < 0.0:
            raise InvalidArgumentError("angle_noise_std: must not be negative")
        for name in ("control_period", "counts_per_rev"):
            v = getattr(self, name)
            if v is not None and real(name, v) <= 0.0:
                raise InvalidArgumentError(f"{name}: must be strictly positive")
        integer("seed", self.seed, minimum=0, maximum=2**64 - 1)
        if self.inner_loop not in ("sampled", "continuous"):
            raise InvalidArgumentError(
                f"inner_loop: expected 'sampled' or 'continuous', got {self.inner_loop!r}"
            )

    def plant(self, base: SeaLeg) -> SeaLeg:
        """The plant under this condition, built from ``base``."""
        if self.mass_scale == 1.0 and self.link_damping == 0.0:
            return base
        p = dict(base.params)
        s = self.mass_scale
        p.update(m1=p["m1"] * s, m2=p["m2"] * s, i1=p["i1"] * s, i2=p["i2"] * s)
        if p["human"] is not None:
            p["human"] = {**p["human"], "mass_scale": p["human"]["mass_scale"] * s}
        d0, d1 = p["link_damping"]
        p["link_damping"] = (d0 + self.link_damping, d1 + self.link_damping)
        # The base passed its own checks and the condition's scale is bounded above.
        return SeaLeg(unchecked=True, **p)

    def sensor(self) -> dict[str, float | int] | None:
        """Encoder settings for the engine, or ``None`` for perfect measurement."""
        if self.counts_per_rev is None:
            return None
        return {
            "counts_per_rev": self.counts_per_rev,
            "angle_noise_std": self.angle_noise_std,
            "seed": self.seed,
        }


CONDITIONS = {
    "ideal": Condition("ideal"),
    "nonideal": Condition("nonideal", mass_scale=1.2, link_damping=0.5),
    "hardware_like": Condition(
        "hardware_like",
        mass_scale=1.2,
        link_damping=0.5,
        control_period=1.0 / 21.0,
        counts_per_rev=4096.0,
        angle_noise_std=1e-4,
        inner_loop="continuous",
    ),
}


def condition_named(condition: str | Condition) -> Condition:
    """A condition from its name (``ideal``, ``nonideal``, ``hardware_like``) or itself."""
    if isinstance(condition, Condition):
        return condition
    if not isinstance(condition, str):
        raise TypeError("condition: expected a name or an exoctl.conditions.Condition")
    try:
        return CONDITIONS[condition]
    except KeyError:
        known = ", ".join(CONDITIONS)
        raise InvalidArgumentError(
            f"condition: unknown condition {condition!r}; known: {known}"
        ) from None
