"""An :class:`exoctl.SerialArm` in MuJoCo, driven by an exoctl controller (the device loop).

Two ways to the same chain:

- :func:`mjcf` / :func:`model_from_arm`: MJCF generated from the arm's modified-DH table
  (``arm.params``: ``a, alpha, d, offset``, mass, centre of mass, inertia, gravity), one body
  per link whose frame is the link frame of eq. (1)'s model (paper 002), so the mass
  properties carry over unchanged;
- :func:`model_from_urdf`: the URDF the arm was read from, compiled by MuJoCo itself (visual
  and collision geometry dropped, every joint that is not one of the arm's welded at zero as
  :meth:`exoctl.SerialArm.from_urdf` folds it, gravity turned into the world frame of the
  base).

In both the model is the rigid chain alone: no contact, no joint limit, damping, armature or
friction loss (the :class:`~exoctl.SerialArm` has none), the input a joint torque
(``qfrc_applied``), explicit RK4 at ``timestep``. :func:`dynamics` gives MuJoCo's ``M(q)`` and
bias force ``C(q, qd) qd + g(q)``; :func:`run_device_loop` steps a controller through
``step(t, y, reference)`` once per ``timestep`` with the torque held over the step (zero-order
hold), which is the scheme of :func:`exoctl.arm.simulate_arm`.

MuJoCo (``mujoco`` on PyPI, the ``interop`` extra) is imported on first use; without it the
functions raise an ``ImportError`` naming the extra.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exoctl import _core
from exoctl._core import InvalidArgumentError
from exoctl._validate import integer, positive
from exoctl.interop import require

__all__ = [
    "DeviceLoopRun",
    "dynamics",
    "fourier_rows",
    "mjcf",
    "model_from_arm",
    "model_from_urdf",
    "run_device_loop",
]

FloatArray = NDArray[np.float64]


def _mujoco() -> Any:
    return require("mujoco", "mujoco")


def _num(x: float) -> str:
    """A float written so that MuJoCo's parser reads back the same double."""
    return repr(float(x))


def _vec(v: ArrayLike) -> str:
    return " ".join(_num(x) for x in np.asarray(v, dtype=np.float64).ravel())


def mjcf(arm: _core.SerialArm, *, timestep: float = 1e-3, name: str = "exoctl_arm") -> str:
    """MJCF text of ``arm``'s rigid chain (see the module docstring).

    Link ``i``'s body sits in link ``i - 1``'s at ``Rot_x(alpha_i) Trans_x(a_i) Rot_z(offset_i)
    Trans_z(d_i)`` (the modified DH transform of ``exoctl.SerialArm`` at ``q_i = 0``; the
    joint's ``Rot_z(q_i)`` commutes with ``Rot_z(offset_i) Trans_z(d_i)``), its hinge about
    the body's z through its origin; ``inertial`` is the link's mass, centre of mass and
    full inertia tensor in that frame.

    Parameters
    ----------
    arm : an arm with a modified-DH table (``SerialArm()``, ``panda4()``,
        ``from_dh(..., convention="modified")``). An arm of placed joints (a URDF's, a
        standard-DH table's) has none: use :func:`model_from_urdf`.
    timestep : MuJoCo's step, s (the device loop's period).
    name : the model's name.

    Returns
    -------
    str
        The MJCF document.
    """
    if not isinstance(arm, _core.SerialArm):
        raise TypeError(f"arm: expected an exoctl.SerialArm, got {type(arm).__name__}")
    dt = positive("timestep", timestep)
    params = arm.params
    links = params.links
    table: list[tuple[float, float, float, float]] = []
    for link in links:
        if link.a is None or link.alpha is None or link.d is None or link.offset is None:
            raise InvalidArgumentError(
                "arm: its joints are placements (a URDF's or a standard-DH table's), not a"
                " modified-DH table; build the MuJoCo model with model_from_urdf"
            )
        table.append((link.a, link.alpha, link.d, link.offset))
    lines = [
        f'<mujoco model="{name}">',
        '  <compiler angle="radian" balanceinertia="false"/>',
        f'  <option timestep="{_num(dt)}" integrator="RK4" gravity="{_vec(params.gravity)}">',
        '    <flag contact="disable" constraint="disable"/>',
        "  </option>",
        "  <worldbody>",
    ]
    indent = "    "
    for i, (link, (a, alpha, d, offset)) in enumerate(zip(links, table, strict=True), start=1):
        sa, ca = math.sin(alpha), math.cos(alpha)
        so, co = math.sin(0.5 * offset), math.cos(0.5 * offset)
        sh, ch = math.sin(0.5 * alpha), math.cos(0.5 * alpha)
        # Rot_x(alpha) Rot_z(offset) as a quaternion (w, x, y, z); origin Trans_x(a) then
        # Rot_x(alpha) Trans_z(d).
        quat = (ch * co, sh * co, -sh * so, ch * so)
        pos = (a, -sa * d, ca * d)
        inertia = np.asarray(link.inertia, dtype=np.float64)
        full = (
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        )
        lines += [
            f'{indent}<body name="link{i}" pos="{_vec(pos)}" quat="{_vec(quat)}">',
            f'{indent}  <joint name="joint{i}" type="hinge" axis="0 0 1" pos="0 0 0"/>',
            f'{indent}  <inertial pos="{_vec(link.com)}" mass="{_num(link.mass)}"'
            f' fullinertia="{_vec(full)}"/>',
        ]
        indent += "  "
    for _ in links:
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)


def model_from_arm(arm: _core.SerialArm, *, timestep: float = 1e-3) -> Any:
    """``mujoco.MjModel`` compiled from :func:`mjcf` of ``arm``."""
    return _mujoco().MjModel.from_xml_string(mjcf(arm, timestep=timestep))


def _strip_urdf(path: str | os.PathLike[str], compiler: dict[str, str]) -> str:
    """The URDF's text without visual and collision elements (their meshes are not needed
    for the dynamics and are usually not where MuJoCo would look), revolute joints as
    continuous ones, and MuJoCo's compiler settings."""
    try:
        tree = ET.parse(os.fspath(path))
    except (OSError, ET.ParseError) as exc:
        raise InvalidArgumentError(f"urdf: cannot read {os.fspath(path)!r}: {exc}") from exc
    root = tree.getroot()
    for joint in root.iter("joint"):
        # No joint limit in the model (the arm has none): a revolute joint is read as a
        # continuous one, which also spares MuJoCo's warning about limits written as
        # lower = upper = 0 ("not given", the double pendulum's), logged to MUJOCO_LOG.TXT.
        if joint.get("type") == "revolute":
            joint.set("type", "continuous")
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for child in link.findall(tag):
                link.remove(child)
    for extra in root.findall("mujoco"):
        root.remove(extra)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(
        ext,
        "compiler",
        {"discardvisual": "true", "fusestatic": "false", "balanceinertia": "false", **compiler},
    )
    return ET.tostring(root, encoding="unicode")


def model_from_urdf(
    path: str | os.PathLike[str],
    arm: _core.SerialArm,
    *,
    base: str,
    timestep: float = 1e-3,
    min_mass: float = 0.0,
    min_inertia: float = 0.0,
) -> Any:
    """``mujoco.MjModel`` of the URDF ``path`` reduced to ``arm``'s chain.

    Parameters
    ----------
    path : the URDF file ``arm`` was read from (``SerialArm.from_urdf(path, base=..., tip=...)``).
    arm : the arm; its ``joint_names`` are kept as hinges (in that order), every other joint
        is deleted (the body welded at joint value zero, as ``from_urdf`` folds it).
    base : the arm's base link; gravity ``arm.params.gravity`` (given in its frame) is turned
        into MuJoCo's world frame.
    timestep : MuJoCo's step, s.
    min_mass, min_inertia : MuJoCo's ``boundmass`` and ``boundinertia`` (kg, kg m^2): MuJoCo
        refuses a moving body of zero mass (a URDF's massless "virtual" link between the
        hinges of a ball joint, such as the hip of ``human.urdf``); a small floor (say
        ``1e-9``, ``1e-12``) lets it compile and changes ``M`` by about that much. Default:
        none (the URDF's masses unchanged).

    Returns
    -------
    mujoco.MjModel
        ``qpos`` ordered as ``arm``'s joints.
    """
    mj = _mujoco()
    if not isinstance(arm, _core.SerialArm):
        raise TypeError(f"arm: expected an exoctl.SerialArm, got {type(arm).__name__}")
    names = arm.joint_names
    if names is None:
        raise InvalidArgumentError("arm: not read from a URDF (no joint names); use model_from_arm")
    dt = positive("timestep", timestep)
    bounds = {}
    for key, value in (("boundmass", min_mass), ("boundinertia", min_inertia)):
        if value != 0.0:
            bounds[key] = _num(positive("min_mass" if key == "boundmass" else "min_inertia", value))
    spec = mj.MjSpec.from_string(_strip_urdf(path, bounds))
    bodies = {b.name for b in spec.bodies}
    if base not in bodies:
        raise InvalidArgumentError(f"base: no link {base!r} in the URDF")
    joints = {j.name: j for j in spec.joints}
    missing = [n for n in names if n not in joints]
    if missing:
        raise InvalidArgumentError(f"arm: joints {missing} are not in the URDF {os.fspath(path)!r}")
    # A mimic joint is an equality on two joints (the Panda's fingers): no joint but the arm's
    # stays, so neither does any equality.
    for equality in list(spec.equalities):
        spec.delete(equality)
    for jname, joint in joints.items():
        if jname not in names:
            spec.delete(joint)
    for jname in names:
        joint = joints[jname]
        joint.limited = mj.mjtLimited.mjLIMITED_FALSE
        for attr in ("damping", "armature", "frictionloss", "stiffness"):
            # A scalar, or in MuJoCo 4 a (3,) polynomial for damping and stiffness.
            setattr(joint, attr, np.zeros_like(getattr(joint, attr), dtype=np.float64))
    spec.option.timestep = dt
    spec.option.integrator = mj.mjtIntegrator.mjINT_RK4
    spec.option.disableflags |= int(mj.mjtDisableBit.mjDSBL_CONTACT) | int(
        mj.mjtDisableBit.mjDSBL_CONSTRAINT
    )
    model = spec.compile()
    order = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n) for n in names]
    if [int(model.jnt_qposadr[j]) for j in order] != list(range(len(names))):
        raise InvalidArgumentError("arm: the URDF's joint order differs from the arm's")
    data = mj.MjData(model)
    mj.mj_kinematics(model, data)
    rot = data.xmat[mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, base)].reshape(3, 3)
    model.opt.gravity[:] = rot @ np.asarray(arm.params.gravity, dtype=np.float64)
    return model


def dynamics(model: Any, q: ArrayLike, qd: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """MuJoCo's ``M(q)`` (nv, nv) and bias force ``C(q, qd) qd + g(q)`` (nv,) of ``model``.

    Parameters
    ----------
    model : a ``mujoco.MjModel`` of hinges only (``nq == nv``).
    q, qd : joint positions and velocities (nv,).
    """
    mj = _mujoco()
    data = mj.MjData(model)
    nv = int(model.nv)
    data.qpos[:] = _joint_vector("q", q, nv)
    data.qvel[:] = _joint_vector("qd", qd, nv)
    mj.mj_forward(model, data)
    full = np.zeros((nv, nv))
    try:
        mj.mj_fullM(model, data, full)  # MuJoCo >= 3.4: (m, d, dst)
    except TypeError:
        mj.mj_fullM(model, full, data.qM)  # earlier: (m, dst, M)
    return full, np.array(data.qfrc_bias, dtype=np.float64)


def _joint_vector(name: str, value: ArrayLike, n: int) -> FloatArray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected {n} real numbers") from exc
    if arr.shape != (n,):
        raise InvalidArgumentError(f"{name}: expected shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name}: must be finite (no NaN or infinity)")
    return arr


def fourier_rows(
    t: float, period: float, offset: ArrayLike, cos: ArrayLike, sin: ArrayLike
) -> FloatArray:
    """The rows ``q, qd, qdd, qddd, qdddd`` (5, N) at ``t`` of the one-harmonic trajectory
    ``q(t) = offset + cos * cos(w t) + sin * sin(w t)``, ``w = 2 pi / period`` (paper 002's
    eq. (44) form), the ``reference`` a device loop passes to ``step``."""
    w = 2.0 * math.pi / period
    c, s = math.cos(w * t), math.sin(w * t)
    a, b = np.asarray(cos, dtype=np.float64), np.asarray(sin, dtype=np.float64)
    q = np.asarray(offset, dtype=np.float64) + a * c + b * s
    qd = w * (-a * s + b * c)
    qdd = -(w**2) * (a * c + b * s)
    qddd = w**3 * (a * s - b * c)
    qdddd = w**4 * (a * c + b * s)
    return np.stack([q, qd, qdd, qddd, qdddd])


@dataclass(frozen=True)
class DeviceLoopRun:
    """A device-loop run on a MuJoCo model.

    Attributes
    ----------
    t : (n,) sample times, s (the controller's ``t``).
    q, qd : (n, N) joint positions and velocities at ``t`` (the ``y`` the controller saw).
    u : (n, N) applied torques over ``[t, t + timestep)`` (after clipping), N m.
    step_seconds : (n,) wall time of each ``controller.step`` call, s.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    u: FloatArray
    step_seconds: FloatArray


def run_device_loop(
    model: Any,
    controller: Any,
    reference: Callable[[float], ArrayLike],
    *,
    duration: float,
    q0: ArrayLike,
    qd0: ArrayLike | None = None,
    u_limit: float | None = None,
) -> DeviceLoopRun:
    """Drive ``model`` with ``controller`` once per ``model.opt.timestep`` (zero-order hold).

    Each sample: ``y = [qpos, qvel]``, ``tau = controller.step(t, y, reference(t))``, clipped to
    ``+-u_limit``, written to ``qfrc_applied`` and held over one ``mj_step``.

    Parameters
    ----------
    model : a ``mujoco.MjModel`` of the arm (:func:`model_from_arm`, :func:`model_from_urdf`).
    controller : any exoctl controller with ``step(t, y, reference)`` for this arm.
    reference : ``t -> rows`` (k, N) ``q, qd, ...`` (for instance :func:`fourier_rows`).
    duration : run length, s; ``round(duration / timestep)`` steps.
    q0, qd0 : initial joint state (qd0 default zero).
    u_limit : torque limit, N m (default: none).

    Returns
    -------
    DeviceLoopRun
        ``n = steps + 1`` samples, the last one without a step after it (``u`` there is the
        controller's output at that state, not applied).
    """
    import time

    mj = _mujoco()
    nv = int(model.nv)
    steps = integer(
        "duration", round(positive("duration", duration) / model.opt.timestep), maximum=10**8
    )
    limit = math.inf if u_limit is None else positive("u_limit", u_limit)
    data = mj.MjData(model)
    data.qpos[:] = _joint_vector("q0", q0, nv)
    data.qvel[:] = np.zeros(nv) if qd0 is None else _joint_vector("qd0", qd0, nv)
    mj.mj_forward(model, data)
    n = steps + 1
    t = np.empty(n)
    q, qd, u = np.empty((n, nv)), np.empty((n, nv)), np.empty((n, nv))
    wall = np.empty(n)
    y = np.empty(2 * nv)
    clock = time.perf_counter
    for k in range(n):
        tk = float(data.time)
        y[:nv], y[nv:] = data.qpos, data.qvel
        rows = reference(tk)
        start = clock()
        tau = controller.step(tk, y, rows)
        wall[k] = clock() - start
        tau = np.clip(tau, -limit, limit)
        t[k], q[k], qd[k], u[k] = tk, y[:nv], y[nv:], tau
        if k < steps:
            data.qfrc_applied[:] = tau
            mj.mj_step(model, data)
    return DeviceLoopRun(t=t, q=q, qd=qd, u=u, step_seconds=wall)
