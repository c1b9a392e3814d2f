"""Copies of a robot keep where its watched pairs came from: found stays found, declared stays declared."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.app.task import task_from_dict
from dharm.calibrate.params import Model
from dharm.singularity.watched import watched_axes

TASK = {
    "robot": None,
    "units": {"length": "m", "angle": "deg"},
    "start": [0, -70, 80, -100, -90, 0],
    "path": [{"type": "line", "by": {"xyz": [0.01, 0, 0]}, "duration": 0.5}],
}


@pytest.fixture(scope="module")
def found():
    # A UR5 typed in as a bare table: its pairs are found from the geometry.
    ur5 = dharm.load("ur5")
    robot = dharm.Robot.from_dh(ur5.dh.rows, qlim=ur5.qlim, name="typed")
    assert watched_axes(robot).origin == "geometry" and robot.watched
    return robot


def _task_robot(robot_file, **extra):
    return task_from_dict({**TASK, "robot": str(robot_file), **extra}).robot


@pytest.mark.parametrize(
    "copy",
    [
        lambda r, p: _task_robot(p, tool={"xyz": [0, 0, 0.1]}),
        lambda r, p: _task_robot(p, joint_names=[f"joint_{k}" for k in range(6)]),
        lambda r, p: Model.of(r).robot_at(np.zeros(Model.of(r).size)),
        lambda r, p: r.to_dh(),
        lambda r, p: r.to_dh("modified"),
    ],
    ids=["task-tool", "task-joint-names", "calibrate", "to_dh", "to_dh-modified"],
)
def test_found_pairs_stay_found_on_a_copy(found, tmp_path, copy):
    path = dharm.save(found, tmp_path / "typed.yaml")
    source = dharm.load(path)
    assert watched_axes(source).origin == "geometry"
    out = copy(source, path)
    axes = watched_axes(out)
    assert axes.origin == "geometry", axes.note
    assert len(out.watched) == len(source.watched)


def test_declared_pairs_stay_declared_and_follow_new_joint_names(tmp_path):
    ur5 = dharm.load("ur5").replace(watched=[["J4", "J6"]])
    path = dharm.save(ur5, tmp_path / "declared.yaml")
    renamed = _task_robot(path, joint_names=[f"joint_{k}" for k in range(6)])
    assert watched_axes(renamed).origin == "declared"
    assert renamed.watched == (("joint_3", "joint_5"),)
    tooled = _task_robot(path, tool={"xyz": [0, 0, 0.1]})
    assert tooled.watched == (("J4", "J6"),) and watched_axes(tooled).origin == "declared"
