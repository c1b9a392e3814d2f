"""A task file in the wrong length unit fails as it is read, naming the field and the unit."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from dharm.app.task import TaskFileError, task_from_dict

GOOD = {
    "robot": "humanoid7",
    "tool": {"xyz": [0, 0, 0.05]},
    "units": {"length": "m", "angle": "deg"},
    "start": [0, 80, 0, -20, 0, 80, 0],
    "path": [
        {"type": "line", "by": {"xyz": [0, 0, -0.06]}, "speed": 0.05},
        {
            "type": "arc",
            "via": [0.52, 0.08, -0.04],
            "to": {"xyz": [0.55, 0.05, -0.04]},
            "speed": 0.05,
        },
    ],
}


def _scaled(task, factor, unit):
    # The same task with every length multiplied by `factor`, declared in `unit`.
    t = copy.deepcopy(task)
    t["units"]["length"] = unit
    t["tool"]["xyz"] = [x * factor for x in t["tool"]["xyz"]]
    for row in t["path"]:
        for key in ("to", "by"):
            if key in row:
                row[key]["xyz"] = [x * factor for x in row[key]["xyz"]]
        if "via" in row:
            row["via"] = [x * factor for x in row["via"]]
        row["speed"] *= factor
    return t


def test_the_good_task_in_either_unit_reads_the_same():
    a = task_from_dict(GOOD)
    b = task_from_dict(_scaled(GOOD, 1000, "mm"))
    assert np.allclose(a.path.poses, b.path.poses, atol=1e-12)


@pytest.fixture
def no_samples(monkeypatch):
    # The checks run before any path sample is made (a km-long path at the file's speed
    # would be millions of samples, then an IK search for each).
    def refuse(*args, **kwargs):
        raise AssertionError("a path was built before the lengths were checked")

    monkeypatch.setattr("dharm.app.task_path.line", refuse)
    monkeypatch.setattr("dharm.app.task_path.arc", refuse)


def test_millimetres_declared_as_metres_fail_at_once_naming_the_tool(no_samples):
    with pytest.raises(TaskFileError, match=r"tool: .*declare \{length: mm\}"):
        task_from_dict(_scaled(GOOD, 1000, "m"))


def test_a_target_beyond_reach_names_the_path_row_and_the_unit(no_samples):
    t = _scaled(GOOD, 1000, "m")
    t["tool"] = GOOD["tool"]  # only the path in mm
    with pytest.raises(TaskFileError, match=r"path row 1, by: the target is 60\.\d+ m") as info:
        task_from_dict(t)
    assert "declare {length: mm}" in str(info.value)
    arc = copy.deepcopy(GOOD["path"][1])
    arc["via"] = [520, 80, -40]  # an arc's via point is checked too
    t["path"] = [arc]
    with pytest.raises(TaskFileError, match=r"path row 1, to: the via point is"):
        task_from_dict(t)


def test_a_far_target_in_mm_does_not_suggest_mm():
    t = _scaled(GOOD, 1000, "mm")
    t["path"][0]["by"]["xyz"] = [0, 0, -5000]
    with pytest.raises(TaskFileError, match="path row 1, by") as info:
        task_from_dict(t)
    assert "declare {length: mm}" not in str(info.value)


def test_metres_declared_as_millimetres_are_refused_as_a_tiny_path():
    t = copy.deepcopy(GOOD)
    t["units"]["length"] = "mm"
    t["path"] = [GOOD["path"][0]]
    with pytest.raises(TaskFileError, match=r"path: .*0\.06 mm in all.*declare \{length: m\}"):
        task_from_dict(t)
    # A real sub-millimetre move in mm written with a length of 1 or more reads fine.
    t["path"] = [{"type": "line", "by": {"xyz": [0, 0, -1]}, "speed": 5}]
    assert task_from_dict(t).path.poses.shape[0] > 2
