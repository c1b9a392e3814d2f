"""The default tip of a URDF chain stops at the arm: gripper and finger joints left out."""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pytest

import dharm
from dharm.errors import URDFError
from dharm.io.urdf import load_urdf

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"


def _joint(name, kind, parent, child, *, z=0.1, extra=""):
    limit = '<limit lower="-2" upper="2" velocity="1"/>' if kind != "fixed" else ""
    axis = '<axis xyz="0 1 0"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><origin xyz="0 0 {z}"/>'
        f'<parent link="{parent}"/><child link="{child}"/>{axis}{limit}{extra}</joint>\n'
    )


def _write(tmp_path, joints: str) -> Path:
    links = sorted(set(__import__("re").findall(r'link="([^"]+)"', joints)))
    body = "".join(f'<link name="{k}"/>\n' for k in links)
    path = tmp_path / "arm.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="arm">\n{body}{joints}</robot>\n')
    return path


ARM = "".join(_joint(f"j{i}", "revolute", f"l{i - 1}", f"l{i}") for i in range(1, 4))


def test_one_gripper_joint_after_the_wrist_is_left_out(tmp_path):
    # Unitree Z1's shape: a fixed gripper body, then one moving jaw joint.
    path = _write(
        tmp_path,
        ARM
        + _joint("gripperStator", "fixed", "l3", "stator")
        + _joint("jointGripper", "revolute", "stator", "mover"),
    )
    robot = load_urdf(path)
    assert robot.joint_names == ("j1", "j2", "j3")
    assert "l0 → stator" in robot.source
    assert "jointGripper" in robot.description
    # Asking for the jaw still gets it.
    assert load_urdf(path, tip_link="mover").n == 4


def test_finger_branches_and_mimic_joints_are_left_out(tmp_path):
    # Panda's shape: the hand branches into a TCP frame and two fingers (one a mimic).
    path = _write(
        tmp_path,
        ARM
        + _joint("hand_joint", "fixed", "l3", "hand")
        + _joint("hand_tcp_joint", "fixed", "hand", "tcp")
        + _joint("left_finger_joint", "prismatic", "hand", "left")
        + _joint("right", "prismatic", "hand", "right", extra='<mimic joint="left_finger_joint"/>'),
    )
    robot = load_urdf(path)
    assert robot.joint_names == ("j1", "j2", "j3")
    assert "l0 → tcp" in robot.source
    q = np.array([0.3, -0.2, 0.5])
    assert np.allclose(robot.fk(q), load_urdf(path, tip_link="tcp").fk(q), atol=0)


def test_two_tool_frames_are_ambiguous_and_the_side_frame_is_no_candidate(tmp_path):
    # A UR's shape: a fixed 'base' frame off the base link, ee_link and tool0 at the wrist.
    path = _write(
        tmp_path,
        ARM
        + _joint("base_frame", "fixed", "l0", "base")
        + _joint("ee", "fixed", "l3", "ee_link")
        + _joint("tool", "fixed", "l3", "tool0"),
    )
    with pytest.raises(URDFError, match="tip_link") as info:
        load_urdf(path)
    assert "'ee_link'" in str(info.value) and "'tool0'" in str(info.value)
    assert "'base'" not in str(info.value)


def test_two_arms_are_ambiguous_naming_both_ends_without_the_fingers(tmp_path):
    path = _write(
        tmp_path,
        _joint("a1", "revolute", "torso", "a1l")
        + _joint("a2", "revolute", "a1l", "a_hand")
        + _joint("b1", "revolute", "torso", "b1l")
        + _joint("b2", "revolute", "b1l", "b_hand")
        + _joint("a_finger", "revolute", "a_hand", "a_tip"),
    )
    with pytest.raises(URDFError) as info:
        load_urdf(path)
    message = str(info.value)
    assert "'a_hand'" in message and "'b_hand'" in message
    assert "'a_tip'" not in message and "a_finger" in message


@pytest.mark.parametrize(
    ("rel", "n", "tip", "left_out"),
    [
        ("panda_description/urdf/panda.urdf", 7, "panda_hand_tcp", "panda_finger_joint1"),
        ("z1_description/urdf/z1.urdf", 6, "gripperStator", "jointGripper"),
        ("kinova_description/robots/kinova.urdf", 6, "j2s6s200_end_effector", None),
        ("so_arm_description/urdf/so100.urdf", 5, "gripper", "gripper"),
    ],
)
def test_vendor_urdfs_stop_at_the_arm(rel, n, tip, left_out):
    path = ROBOTS / rel
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {rel}")
    robot = dharm.load(path)
    assert robot.n == n
    assert robot.source.endswith(f"→ {tip})")
    assert not any("finger" in j.lower() or j == "jointGripper" for j in robot.joint_names)
    if left_out:
        assert left_out in robot.description


def test_ur5_without_a_tip_names_its_two_tool_frames():
    path = ROBOTS / "ur_description/urdf/ur5_robot.urdf"
    if not path.is_file():
        pytest.skip("example-robot-data has no UR5")
    with pytest.raises(URDFError, match=r"\['ee_link', 'tool0'\]"):
        dharm.load(path)


def test_many_candidates_are_cut_to_a_short_message(tmp_path):
    arms = "".join(
        _joint(f"a{k}", "revolute", "torso", f"l{k}")
        + _joint(f"b{k}", "revolute", f"l{k}", f"end{k}")
        for k in range(40)
    )
    with pytest.raises(URDFError) as info:
        load_urdf(_write(tmp_path, arms))
    message = str(info.value)
    assert "'end0'" in message and "(40 in all)" in message and len(message) < 600
