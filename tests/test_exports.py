"""What the check writes holds the trajectory it tracked, under the names a controller knows."""

from __future__ import annotations

import json
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import dharm
from dharm.app import run_check, task_from_dict, write_outputs
from dharm.io.trajectory import joint_trajectory_message, read_csv

UR5_URDF = (
    Path(sysconfig.get_paths()["purelib"])
    / "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
)
UR_NAMES = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
]


def _task(robot, **extra):
    data = {
        "robot": str(robot),
        "units": {"length": "m", "angle": "deg"},
        "start": [0, -70, 80, -100, -90, 0],
        "servo_period": 0.01,
        "path": [{"type": "line", "by": {"xyz": [0.02, 0, 0]}, "duration": 0.3}],
        "strategy": "none",
        **extra,
    }
    return task_from_dict(data, where="export")


@pytest.fixture(scope="module")
def ur5_check():
    return run_check(_task("ur5"))


def test_csv_holds_the_tracked_trajectory(ur5_check, tmp_path):
    write_outputs(ur5_check, tmp_path)
    traj = ur5_check.trajectory
    back = read_csv(tmp_path / "trajectory.csv")
    assert back.joint_names == tuple(ur5_check.task.robot.joint_names)
    assert np.allclose(back.t, traj.t, rtol=1e-9, atol=1e-12)
    assert np.allclose(back.q, traj.q, rtol=1e-9, atol=1e-12)
    assert np.allclose(back.qd, traj.qd, rtol=1e-9, atol=1e-12)


def test_ros_message_holds_positions_velocities_and_times(ur5_check, tmp_path):
    write_outputs(ur5_check, tmp_path)
    traj = ur5_check.trajectory
    msg = json.loads((tmp_path / "trajectory_ros.json").read_text())
    assert msg["joint_names"] == list(ur5_check.task.robot.joint_names)
    assert len(msg["points"]) == len(traj.t)
    P = np.array([p["positions"] for p in msg["points"]])
    V = np.array([p["velocities"] for p in msg["points"]])
    T = np.array(
        [
            p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"]
            for p in msg["points"]
        ]
    )
    assert np.array_equal(P, traj.q) and np.array_equal(V, traj.qd)
    assert np.abs(T - traj.t).max() < 1e-9
    assert all(0 <= p["time_from_start"]["nanosec"] < 10**9 for p in msg["points"])


def test_ros_time_stamps_carry_into_seconds():
    t = np.array([0.0, 0.9999999999, 1.5])
    q = np.zeros((3, 1))
    msg = joint_trajectory_message(t, q, q, ["j"])
    stamps = [(p["time_from_start"]["sec"], p["time_from_start"]["nanosec"]) for p in msg["points"]]
    assert stamps == [(0, 0), (1, 0), (1, 500_000_000)]


def test_task_joint_names_go_into_the_exports(tmp_path):
    result = run_check(_task("ur5", joint_names=UR_NAMES))
    assert result.task.robot.joint_names == tuple(UR_NAMES)
    assert result.task.robot.watched == (("wrist_1_joint", "wrist_3_joint"),)
    write_outputs(result, tmp_path)
    assert json.loads((tmp_path / "trajectory_ros.json").read_text())["joint_names"] == UR_NAMES
    assert read_csv(tmp_path / "trajectory.csv").joint_names == tuple(UR_NAMES)
    with pytest.raises(dharm.TaskFileError, match="joint_names"):
        _task("ur5", joint_names=UR_NAMES[:5])
    with pytest.raises(dharm.TaskFileError, match="joint_names"):
        _task("ur5", joint_names=["a"] * 6)


def test_a_task_names_a_urdf_chain_and_keeps_its_joint_names(tmp_path):
    if not UR5_URDF.is_file():
        pytest.fail(f"example-robot-data (a test dependency) has no {UR5_URDF}")
    task = _task(UR5_URDF, base_link="base_link", tip_link="tool0")
    assert task.robot.joint_names == tuple(UR_NAMES)
    # The chain really ends at tool0: the same pose as the URDF's tool0 frame.
    other = _task(UR5_URDF, base_link="base_link", tip_link="wrist_3_link")
    assert not np.allclose(task.robot.fk(task.q_start), other.robot.fk(other.q_start))
    with pytest.raises(dharm.TaskFileError, match="no_such_link"):
        _task(UR5_URDF, tip_link="no_such_link")
    with pytest.raises(dharm.TaskFileError, match="names links of a URDF"):
        _task("ur5", tip_link="tool0")
