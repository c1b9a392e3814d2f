"""robot.to_dh: any canonical chain as a DH table, FK unchanged; refusals name the joint pair."""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pytest

import dharm
from _robots import mixed_robot, ur5_table

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
URDFS = [
    ("ur_description/urdf/ur5_robot.urdf", "ee_link"),
    ("ur_description/urdf/ur10_robot.urdf", "tool0"),
    ("ur_description/urdf/ur3_robot.urdf", "ee_link"),
    ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ("xarm_description/urdf/xarm7.urdf", "link7"),
    ("so_arm_description/urdf/so100.urdf", "jaw"),
]


def _same_fk(a, b, tol):
    Q = a.random_q(300, seed=1)
    return float(np.abs(a.fk(Q) - b.fk(Q)).max()) <= tol


@pytest.mark.parametrize("rel,tip", URDFS)
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_urdf_round_trip(rel, tip, convention):
    urdf = dharm.Robot.from_urdf(ROBOTS / rel, tip_link=tip)
    d = urdf.to_dh(convention)
    assert d.dh is not None and d.dh.convention.value == convention
    assert (d.directions == 1).all() and d.joint_names == urdf.joint_names
    assert _same_fk(d, urdf, 1e-12)
    # The table is a real DH table: the product of its rows is FK again.
    Q = urdf.random_q(5, seed=2)
    A = d.link_transforms(Q)
    T = np.broadcast_to(d.base, (5, 4, 4))
    for i in range(d.n):
        T = T @ A[:, i]
    assert np.allclose(T @ d.tool, urdf.fk(Q), atol=1e-12)


def test_dh_robot_with_directions_prismatic_base_tool():
    r = mixed_robot()
    for convention in ("standard", "modified"):
        d = r.to_dh(convention)
        assert _same_fk(d, r, 1e-12)
        assert d.joint_types == r.joint_types


def test_standard_to_modified_keeps_lengths():
    ur5 = dharm.Robot.from_dh(ur5_table())
    m = ur5.to_dh("modified")
    # Craig's table of a UR arm carries the same |a| and |α| one row later.
    assert np.allclose(
        np.sort(np.abs(m.dh.rows[:, 2])), np.sort(np.abs(ur5.dh.rows[:, 2])), atol=1e-12
    )
    assert _same_fk(m, ur5, 1e-12)


def test_rules_give_the_vendor_table_on_a_ur5():
    # Parallel J2 ∥ J3 ∥ J4 take the normal through the previous origin (d = 0 there).
    d = dharm.Robot.from_dh(ur5_table()).to_dh()
    assert np.allclose(np.abs(d.dh.rows[1:3, 2]), [0.425, 0.39225], atol=1e-12)
    assert np.allclose(np.abs(d.dh.rows[[0, 3], 3]), np.pi / 2, atol=1e-12)


def test_nearly_parallel_axes_are_refused_naming_the_pair(tmp_path):
    text = (ROBOTS / URDFS[0][0]).read_text()
    # The elbow's origin tilted by 1e-5 rad about x (a mistyped rpy): J2 and J3 are then
    # nearly but not exactly parallel and their common normal lies kilometres away.
    old = '<origin rpy="0.0 0.0 0.0" xyz="0.0 -0.1197 0.425"/>'
    assert old in text
    p = tmp_path / "ur5_tilted.urdf"
    p.write_text(text.replace(old, '<origin rpy="0.00001 0.0 0.0" xyz="0.0 -0.1197 0.425"/>'))
    robot = dharm.Robot.from_urdf(p, tip_link="ee_link")
    with pytest.raises(dharm.ModelError, match="shoulder_lift_joint–elbow_joint"):
        robot.to_dh()


def test_unknown_convention():
    with pytest.raises(dharm.ModelError, match="convention"):
        dharm.Robot.from_dh(ur5_table()).to_dh("craig")
