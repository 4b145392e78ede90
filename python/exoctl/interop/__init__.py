"""exoctl next to other tools (optional dependencies: ``pip install exoctl[interop]``).

- :mod:`exoctl.interop.control`: a :class:`exoctl.Linearization` as a python-control
  ``StateSpace`` (also :meth:`exoctl.Linearization.to_statespace`);
- :mod:`exoctl.interop.mujoco`: a MuJoCo model of an :class:`exoctl.SerialArm` (MJCF generated
  from its DH table, or its URDF loaded by MuJoCo), its mass matrix and bias forces, and a
  device loop in which an exoctl controller drives that model through ``step(t, y, reference)``.

Neither submodule is imported here: each imports its tool when it is itself imported and says
which extra to install when the tool is missing.
"""

from __future__ import annotations

__all__ = ["require"]


def require(module: str, package: str) -> object:
    """Import ``module`` or raise an ``ImportError`` naming the PyPI ``package`` and the extra.

    Parameters
    ----------
    module : the import name (``"control"``, ``"mujoco"``).
    package : the PyPI distribution that provides it.

    Returns
    -------
    The imported module.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(
            f"exoctl.interop needs the optional package '{package}' (import name '{module}'):"
            f" pip install 'exoctl[interop]' (or pip install {package})"
        ) from exc
