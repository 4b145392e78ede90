"""Controllers of the papers, each with its paper preset ``.paper()``.

Every controller validates its gains at construction, allocates nothing while it runs, and
saturates its output to the actuator limit as its last stage.

- :class:`PdGravity`: PD with gravity compensation, paper 001 eq. (5).
"""

from __future__ import annotations

from exoctl._core import PdGravity

__all__ = ["PdGravity"]
