"""``SerialArm`` of 1 to 7 joints from DH tables and URDF files (issue 16).

The oracle is Pinocchio on the same URDFs (example-robot-data's double pendulum, Panda and
the left leg of its human model), stored by ``tests/fixtures/urdf/pinocchio_oracle.py``; where
Pinocchio is installed, the same comparison also runs live at other states.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import exoctl
from exoctl import SerialArm
from exoctl.arm import simulate_arm

FIXTURES = Path(__file__).parent / "fixtures" / "urdf"
ORACLE: dict[str, Any] = json.loads((FIXTURES / "pinocchio_oracle.json").read_text())


def assert_close(got: Any, want: Any) -> None:
    """Equal to 1e-10 relative to the largest entry (at least 1)."""
    want = np.asarray(want, dtype=float)
    scale = max(1.0, float(np.abs(want).max()))
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-10 * scale)


def check_against(arm: SerialArm, states: list[dict[str, Any]]) -> None:
    for s in states:
        q, qd = np.array(s["q"]), np.array(s["qd"])
        assert_close(arm.mass_matrix(q), s["mass_matrix"])
        assert_close(arm.coriolis(q, qd) + arm.gravity(q), s["nonlinear"])
        assert_close(arm.gravity(q), s["gravity"])
        position, rotation = arm.forward_kinematics(q)
        assert_close(position, s["tip_position"])
        assert_close(rotation, s["tip_rotation"])


def urdf_arm(name: str) -> SerialArm:
    case = ORACLE[name]
    return SerialArm.from_urdf(FIXTURES / case["file"], base=case["base"], tip=case["tip"])


@pytest.mark.parametrize("name", sorted(ORACLE))
def test_urdf_chains_match_pinocchio(name: str) -> None:
    arm = urdf_arm(name)
    assert arm.joint_names == ORACLE[name]["joints"]
    assert arm.dof == len(ORACLE[name]["joints"]) and arm.state_dim == 2 * arm.dof
    check_against(arm, ORACLE[name]["states"])


@pytest.mark.parametrize("name", sorted(ORACLE))
def test_urdf_chains_match_pinocchio_live(name: str) -> None:
    pytest.importorskip("pinocchio")
    spec = importlib.util.spec_from_file_location("oracle", FIXTURES / "pinocchio_oracle.py")
    assert spec is not None and spec.loader is not None
    oracle = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(oracle)
    case = ORACLE[name]
    live = oracle.oracle(case["file"], case["tip"], states=4, seed=2026)
    check_against(urdf_arm(name), live["states"])


def test_urdf_limits_and_the_arm_api_at_any_size() -> None:
    leg = urdf_arm("human_left_leg")
    limits = leg.joint_limits
    assert limits is not None
    assert limits["position"].shape == (6, 2) and limits["effort"].shape == (6,)
    np.testing.assert_array_equal(limits["position"][1], [-1.047196667, 1.570795])
    q = np.linspace(-0.5, 0.5, 6)
    x = leg.state(q)
    assert x.shape == (12,) and np.all(x[6:] == 0.0)
    # At rest, holding gravity: no acceleration.
    assert np.abs(leg.derivative(x, leg.gravity(q))[6:]).max() < 1e-9
    assert leg.jacobian(q).shape == (6, 6)
    qdd = leg.forward_dynamics(q, np.zeros(6), np.ones(6))
    np.testing.assert_allclose(leg.inverse_dynamics(q, np.zeros(6), qdd), np.ones(6), atol=1e-9)
    heavier = leg.scaled(2.0)
    np.testing.assert_allclose(heavier.mass_matrix(q), 2.0 * leg.mass_matrix(q), rtol=1e-12)
    assert heavier.joint_names == leg.joint_names
    assert SerialArm().joint_names is None and SerialArm().joint_limits is None


def pendulum_row(**overrides: Any) -> dict[str, Any]:
    row: dict[str, Any] = {
        "a": 0.0,
        "alpha": 0.0,
        "d": 0.0,
        "mass": 2.0,
        "com": [0.3, 0.0, 0.0],
        "inertia": [0.01, 0.0, 0.0, 0.02, 0.0, 0.025],
    }
    row.update(overrides)
    return row


def test_a_one_joint_pendulum_from_dh() -> None:
    """M = Izz + m lc^2, G = m g lc cos(q) with gravity along the base's -y."""
    arm = SerialArm.from_dh([pendulum_row()], gravity=[0.0, -9.81, 0.0], tool=[0.6, 0, 0])
    assert arm.dof == 1 and arm.state_dim == 2
    for q in (-1.0, 0.2, 2.5):
        np.testing.assert_allclose(arm.mass_matrix([q]), [[0.025 + 2.0 * 0.09]], rtol=1e-14)
        np.testing.assert_allclose(arm.gravity([q]), [2.0 * 9.81 * 0.3 * math.cos(q)], rtol=1e-13)
        position, _ = arm.forward_kinematics([q])
        np.testing.assert_allclose(position, [0.6 * math.cos(q), 0.6 * math.sin(q), 0], atol=1e-15)
    assert arm.params.links[0].a == 0.0


def test_standard_and_modified_dh_give_the_same_planar_arm() -> None:
    """The planar two-link arm written in both conventions: the same M, G and tip."""
    inertia = np.diag([0.03, 0.04, 0.05])
    standard = [
        pendulum_row(a=0.4, com=[0.18 - 0.4, 0, 0], inertia=inertia),
        pendulum_row(a=0.35, mass=1.5, com=[0.15 - 0.35, 0, 0], inertia=inertia),
    ]
    modified = [
        pendulum_row(a=0.0, com=[0.18, 0, 0], inertia=inertia),
        pendulum_row(a=0.4, mass=1.5, com=[0.15, 0, 0], inertia=inertia),
    ]
    g = [0.0, -9.81, 0.0]
    s = SerialArm.from_dh(standard, convention="standard", gravity=g)
    m = SerialArm.from_dh(modified, convention="modified", gravity=g, tool=[0.35, 0, 0])
    assert s.params.links[0].a is None and m.params.links[1].a == 0.4
    for q in ([0.3, -0.7], [1.2, 0.4], [-2.0, 2.5]):
        np.testing.assert_allclose(s.mass_matrix(q), m.mass_matrix(q), rtol=1e-12)
        np.testing.assert_allclose(s.gravity(q), m.gravity(q), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(
            s.forward_kinematics(q)[0], m.forward_kinematics(q)[0], atol=1e-15
        )


UNIT = 'ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"'
LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="1"/>'


def loop_urdf(inertia: str = UNIT, extra: str = "") -> str:
    """Two revolute links; ``inertia`` on the second, ``extra`` added inside the robot."""
    return f"""<robot name="t">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia {UNIT}/></inertial></link>
  <link name="b">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia {inertia}/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/>{LIMIT}
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0.3 0 0"/><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>{LIMIT}
  </joint>
  {extra}
</robot>"""


FIXED_LOOP = '<joint name="j3" type="fixed"><parent link="base"/><child link="b"/></joint>'
NOT_PSD = 'ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"'  # eigenvalues 3, 1, -1
ZERO = 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'
MASSLESS_TIP = loop_urdf(ZERO).replace(
    f'<mass value="1"/><inertia {ZERO}', f'<mass value="0"/><inertia {ZERO}'
)


@pytest.mark.parametrize(
    ("urdf", "base", "tip", "argument", "words"),
    [
        ("panda.urdf", "panda_link0", "panda_leftfinger", "urdf", "'panda_finger_joint1'"),
        ("panda.urdf", "panda_link0", "no_such_link", "tip", "'no_such_link'"),
        ("panda.urdf", "panda_link5", "panda_link2", "base", "not above"),
        ("human.urdf", "middle_pelvis", "left_hand", "tip", "more than 7"),
        (loop_urdf(extra=FIXED_LOOP), "base", "b", "urdf", "two parent joints"),
        (loop_urdf(NOT_PSD), "base", "b", "urdf", "semi-definite"),
        (MASSLESS_TIP, "base", "b", "urdf", "'j2'"),
        ("<robot", "a", "b", "urdf", "not a readable URDF"),
    ],
)
def test_bad_urdfs_are_refused_naming_what_is_wrong(
    tmp_path: Path, urdf: str, base: str, tip: str, argument: str, words: str
) -> None:
    path = FIXTURES / urdf if urdf.endswith(".urdf") else tmp_path / "robot.urdf"
    if not urdf.endswith(".urdf"):
        path.write_text(urdf)
    with pytest.raises(ValueError, match=rf"^{argument}: .*{words}"):
        SerialArm.from_urdf(path, base=base, tip=tip)


def test_bad_dh_tables_and_sizes_name_the_argument(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="^path: cannot read"):
        SerialArm.from_urdf(tmp_path / "missing.urdf", base="a", tip="b")
    with pytest.raises(TypeError, match="^links"):
        SerialArm.from_dh(3.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^links: .*not 0"):
        SerialArm.from_dh([])
    with pytest.raises(ValueError, match="^links: .*not 8"):
        SerialArm.from_dh([pendulum_row()] * 8)
    with pytest.raises(ValueError, match=r"^links\[1\]: missing 'mass'"):
        SerialArm.from_dh(
            [pendulum_row(), {k: v for k, v in pendulum_row().items() if k != "mass"}]
        )
    with pytest.raises(ValueError, match="^convention"):
        SerialArm.from_dh([pendulum_row()], convention="craig")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^links\[0\]\.com"):
        SerialArm.from_dh([pendulum_row(com=[1.0, 2.0])])
    with pytest.raises(ValueError, match=r"^links\[0\]\.a"):
        SerialArm.from_dh([pendulum_row(a=float("nan"))])
    with pytest.raises(ValueError, match="inertia"):
        SerialArm.from_dh([pendulum_row(inertia=[1.0, 0, 0, 1.0, 0, 5.0])])
    with pytest.raises(exoctl.UnknownKeywordError, match="mas"):
        SerialArm.from_dh([pendulum_row(mas=1.0)])
    two = SerialArm.from_dh([pendulum_row(), pendulum_row(a=0.5)])
    with pytest.raises(ValueError, match="^q"):
        two.mass_matrix([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="^model: paper 002's arm has 4 joints"):
        exoctl.controllers.m1(model=two)
    with pytest.raises(ValueError, match="^plant: the arm has 2 joints, the controller 4"):
        simulate_arm(exoctl.controllers.ArmPdGravity(), plant=two, duration=0.01)
