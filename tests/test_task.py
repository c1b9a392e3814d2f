"""Task files: the built-in insertion task, units, relative robots, and errors naming file, field, row."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dharm
from dharm.app.task import (
    Task,
    TaskFileError,
    builtin_task_path,
    list_tasks,
    load_task,
    task_from_dict,
    with_tool,
)
from dharm.singularity import measures, parallel_index

DEG = math.pi / 180

# A small valid task in m/deg; each bad-file case below breaks one thing in it.
GOOD = {
    "name": "probe",
    "robot": "humanoid7",
    "tool": {"xyz": [0, 0, 0.05]},
    "units": {"length": "m", "angle": "deg"},
    "start": [0, 80, 0, -20, 0, 80, 0],
    "servo_period": 0.002,
    "path": [
        {"type": "line", "by": {"xyz": [0, 0, -0.02]}, "speed": 0.05},
        {"type": "line", "to": {"xyz": [0.50, 0.05, -0.04], "rpy": [180, 0, 10]}, "duration": 1.0},
        {
            "type": "arc",
            "via": [0.52, 0.08, -0.04],
            "to": {"xyz": [0.55, 0.05, -0.04]},
            "speed": 0.05,
        },
    ],
    "timing": "minjerk",
    "thresholds": {"p_warning": 0.9},
    "strategy": "nullspace",
    "controller": "dls",
}


def write(tmp_path, data, name="task.yaml"):
    p = tmp_path / name
    p.write_text(json.dumps(data) if name.endswith(".json") else yaml.safe_dump(data))
    return p


# ----------------------------------------------------------------- the built-in task
@pytest.fixture(scope="module")
def builtin():
    return load_task(builtin_task_path("humanoid7_insertion"))


def test_builtin_task_loads(builtin):
    assert "humanoid7_insertion" in list_tasks()
    assert isinstance(builtin, Task)
    assert builtin.name == "humanoid7_insertion"
    assert builtin.source == builtin_task_path("humanoid7_insertion")
    assert builtin.robot.name == "humanoid7" and builtin.robot.n == 7
    np.testing.assert_allclose(builtin.robot.tool[:3, 3], [0, 0, 0.05])
    np.testing.assert_allclose(builtin.q_start, np.array([0, 80, 0, -20, 0, 80, 0]) * DEG)
    assert builtin.strategy == "auto" and builtin.controller == "guarded"
    assert builtin.thresholds["p_critical"] == 0.99 and builtin.path.dt == 0.001
    # the path starts at the tool pose of the start configuration, pointing down
    T0, T1 = builtin.path.poses[0], builtin.path.poses[-1]
    np.testing.assert_allclose(T0, builtin.robot.fk(builtin.q_start), atol=1e-12)
    np.testing.assert_allclose(T0[:3, 2], [0, 0, -1], atol=1e-12)
    # and runs 0.10 m straight down, keeping the orientation
    np.testing.assert_allclose(T1[:3, 3] - T0[:3, 3], [0, 0, -0.10], atol=1e-12)
    assert np.abs(builtin.path.poses[:, :3, :3] - T0[:3, :3]).max() < 1e-12
    assert np.abs(builtin.path.poses[:, :2, 3] - T0[:2, 3]).max() < 1e-12


def test_builtin_task_straightens_the_elbow_towards_the_singularity(builtin):
    robot, path = builtin.robot, builtin.path
    sol = robot.ik_path(path.poses, builtin.q_start)
    assert sol.success.all() and sol.jumps.size == 0
    J4 = np.abs(sol.q[:, 3]) / DEG
    assert J4[0] == pytest.approx(20.0) and 4.0 < J4[-1] < 8.0
    P = parallel_index(robot, sol.q, ["J3", "J5"])
    np.testing.assert_allclose(P, np.cos(sol.q[:, 3]), atol=1e-9)  # |cos J4|
    assert P[0] < 0.95 and P.max() > 0.99
    m = measures(robot, sol.q)
    assert m.sigma_min[0] > 0.035 and m.sigma_min[-1] < 0.3 * m.sigma_min[0]
    # the elbow only opens over the second half: σ_min falls towards the end
    half = len(path) // 2
    assert (np.diff(m.sigma_min[half:]) <= 1e-12).all()
    # the stretched elbow lies just below the end: 6 mm further is out of reach
    from dharm.motion import line

    T_end = path.poses[-1]
    T_beyond = T_end.copy()
    T_beyond[2, 3] -= 0.006
    further = robot.ik_path(line(T_end, T_beyond, 0.5).poses, sol.q[-1])
    assert not further.success.all()


# ----------------------------------------------------------------- good variants
def test_task_from_a_dict_builds_every_segment_type(tmp_path):
    task = task_from_dict(copy.deepcopy(GOOD), where="inline")
    assert task.name == "probe" and task.strategy == "nullspace" and task.controller == "dls"
    assert task.thresholds["p_warning"] == 0.9 and task.thresholds["p_critical"] == 0.99
    assert task.path.dt == 0.002 and task.source is None
    T0 = task.robot.fk(task.q_start)
    np.testing.assert_allclose(task.path.poses[0], T0, atol=1e-12)
    np.testing.assert_allclose(task.path.poses[-1][:3, 3], [0.55, 0.05, -0.04], atol=1e-12)
    # the second row's absolute orientation, kept by the arc (rpy left out)
    R = dharm.se3.pose(rpy=[180, 0, 10], degrees=True)[:3, :3]
    np.testing.assert_allclose(task.path.poses[-1][:3, :3], R, atol=1e-12)
    # speed is the peak tool speed of its segment (rows 1 and 3; row 2 is timed)
    v = np.linalg.norm(task.path.twists[:, :3], axis=1)
    row1 = task.path.t <= 1.875 * 0.02 / 0.05 + 1e-9
    row3 = task.path.t >= task.path.t[row1][-1] + 1.0 - 1e-9
    for rows in (row1, row3):
        assert 0.05 * (1 - 1e-3) <= v[rows].max() <= 0.05 * (1 + 1e-3)


def test_task_choices_come_from_the_controller_and_strategy_tables(monkeypatch):
    # One table each: a controller or strategy added to motion's table is a valid task
    # choice at once, and the error lists the table's names.
    import dharm.app.task as task_module
    from dharm.motion import controllers, replanning

    monkeypatch.setitem(controllers.CONTROLLERS, "probe_ctl", controllers.CONTROLLERS["dls"])
    task = task_from_dict({**copy.deepcopy(GOOD), "controller": "probe_ctl"}, where="inline")
    assert task.controller == "probe_ctl"
    assert task_module.strategies() == ("auto", *replanning.STRATEGIES, "none")
    with pytest.raises(TaskFileError, match=r"controller.*'pinv', 'dls', 'guarded', 'probe_ctl'"):
        task_from_dict({**copy.deepcopy(GOOD), "controller": "nope"}, where="inline")


def test_units_mm_and_rad_give_the_same_task_as_m_and_deg(tmp_path):
    data = copy.deepcopy(GOOD)
    data["units"] = {"length": "mm", "angle": "rad"}
    data["tool"] = {"xyz": [0, 0, 50]}
    data["start"] = [v * DEG for v in GOOD["start"]]
    data["path"][0]["by"] = {"xyz": [0, 0, -20]}
    data["path"][0]["speed"] = 50
    data["path"][1]["to"] = {"xyz": [500, 50, -40], "rpy": [math.pi, 0, 10 * DEG]}
    data["path"][2]["via"] = [520, 80, -40]
    data["path"][2]["to"] = {"xyz": [550, 50, -40]}
    data["path"][2]["speed"] = 50
    a = load_task(write(tmp_path, data))
    b = task_from_dict(copy.deepcopy(GOOD))
    np.testing.assert_allclose(a.q_start, b.q_start, atol=1e-12)
    assert len(a.path) == len(b.path)
    np.testing.assert_allclose(a.path.poses, b.path.poses, atol=1e-9)


def test_robot_files_are_found_relative_to_the_task_file(tmp_path):
    sub = tmp_path / "cell"
    sub.mkdir()
    dharm.save(dharm.load("humanoid7"), sub / "arm.yaml")
    data = copy.deepcopy(GOOD)
    data["robot"] = "arm.yaml"
    task = load_task(write(sub, data, "task.json"))
    assert task.name == "probe" and task.source == sub / "task.json"
    ref = task_from_dict(copy.deepcopy(GOOD))
    np.testing.assert_allclose(task.path.poses, ref.path.poses, atol=1e-12)


def test_with_tool_appends_the_tool_for_dh_and_urdf_robots(tmp_path, rng):
    X = dharm.se3.pose([0.01, -0.02, 0.05], rpy=[0.1, 0.2, 0.3])
    dh = dharm.load("humanoid7")
    dharm.save(dh, tmp_path / "arm.urdf")
    urdf = dharm.load(tmp_path / "arm.urdf")
    q = dh.random_q(5, seed=3)
    for robot in (dh, urdf):
        longer = with_tool(robot, X)
        np.testing.assert_allclose(longer.fk(q), robot.fk(q) @ X, atol=1e-12)
        np.testing.assert_allclose(longer.tool, robot.tool @ X, atol=1e-12)
        assert longer.joint_names == robot.joint_names and longer.watched == robot.watched
        assert (longer.dh is None) == (robot.dh is None)


# ----------------------------------------------------------------- bad files
def _set(*keys, value):
    def change(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value

    return change


def _drop(*keys):
    def change(d):
        for k in keys[:-1]:
            d = d[k]
        del d[keys[-1]]

    return change


# (change, field named in the message, row named in the message or None)
BAD = {
    "unknown robot": (_set("robot", value="nosuchbot"), "robot", None),
    "missing robot file": (_set("robot", value="nothere.yaml"), "robot", None),
    "missing start": (_drop("start"), "start", None),
    "missing path": (_drop("path"), "path", None),
    "missing units": (_drop("units"), "units", None),
    "empty path": (_set("path", value=[]), "path", None),
    "start too short": (_set("start", value=[0, 80, 0]), "start", None),
    "start as text": (_set("start", value="home"), "start", None),
    "start outside limits": (_set("start", 3, value=170), "start[3] (J4)", None),
    "start not a number": (_set("start", 1, value="x"), "start[1] (J2)", None),
    "unknown top field": (_set("speed", value=1), "speed", None),
    "unknown length unit": (_set("units", "length", value="inch"), "units.length", None),
    "unknown angle unit": (_set("units", "angle", value="grad"), "units.angle", None),
    "unknown strategy": (_set("strategy", value="pray"), "strategy", None),
    "unknown controller": (_set("controller", value="pid"), "controller", None),
    "unknown timing": (_set("timing", value="fast"), "timing", None),
    "bad servo period": (_set("servo_period", value=0), "servo_period", None),
    "bad tool": (_set("tool", value={"xyz": [0, 0]}), "tool.xyz", None),
    "unknown threshold": (_set("thresholds", "p_alarm", value=0.9), "thresholds.p_alarm", None),
    "inconsistent thresholds": (_set("thresholds", "p_warning", value=0.999), "thresholds", None),
    "negative speed": (_set("path", 0, "speed", value=-0.05), "speed", "path row 1"),
    "zero speed": (_set("path", 2, "speed", value=0), "speed", "path row 3"),
    "zero duration": (_set("path", 1, "duration", value=0), "duration", "path row 2"),
    "speed and duration": (_set("path", 1, "speed", value=0.1), "speed/duration", "path row 2"),
    "neither speed nor duration": (_drop("path", 0, "speed"), "speed/duration", "path row 1"),
    "unknown segment type": (_set("path", 1, "type", value="spline"), "type", "path row 2"),
    "missing segment type": (_drop("path", 0, "type"), "type", "path row 1"),
    "unknown segment key": (_set("path", 2, "radius", value=0.1), "radius", "path row 3"),
    "to and by": (_set("path", 0, "to", value={"xyz": [0.5, 0, 0]}), "to/by", "path row 1"),
    "neither to nor by": (_drop("path", 1, "to"), "to/by", "path row 2"),
    "unknown target key": (_set("path", 0, "by", "quat", value=[0, 0, 0, 1]), "by", "path row 1"),
    "arc without via": (_drop("path", 2, "via"), "via", "path row 3"),
    "line with via": (_set("path", 0, "via", value=[0, 0, 0]), "via", "path row 1"),
    "collinear arc": (_set("path", 2, "via", value=[0.525, 0.05, -0.04]), "via", "path row 3"),
    "segment not a mapping": (_set("path", 1, value="line"), "path row 2", "path row 2"),
    "turn without angular speed": (
        _set("path", 0, "by", value={"rpy": [0, 0, 30]}),
        "speed",
        "path row 1",
    ),
    "segment shorter than a servo period": (
        _set("path", 1, "duration", value=0.001),
        "dt",
        "path row 2",
    ),
    "named segment": (_set("path", 1, "name", value="insert"), "to/by", "path row 2 (insert)"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_task_files_name_file_field_and_row(tmp_path, case):
    change, field, row = BAD[case]
    data = copy.deepcopy(GOOD)
    change(data)
    if case == "named segment":
        del data["path"][1]["to"]
    p = write(tmp_path, data)
    with pytest.raises(TaskFileError) as info:
        load_task(p)
    message = str(info.value)
    assert message.startswith(f"{p}: ")
    assert field in message
    if row is not None:
        assert row in message


def test_unreadable_and_malformed_files_raise_the_task_error(tmp_path):
    with pytest.raises(TaskFileError, match="cannot read"):
        load_task(tmp_path / "absent.yaml")
    p = tmp_path / "broken.yaml"
    p.write_text("robot: [humanoid7\n")
    with pytest.raises(TaskFileError, match=r"broken\.yaml: line"):
        load_task(p)
    p.write_text("- just\n- a list\n")
    with pytest.raises(TaskFileError, match="document"):
        load_task(p)
    with pytest.raises(TaskFileError, match="built-in task"):
        builtin_task_path("nosuchtask")


junk = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=4),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 5),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.sampled_from(["xyz", "rpy", "q"]), st.integers(), max_size=2),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    where=st.sampled_from(
        [
            ("start",),
            ("units",),
            ("tool",),
            ("strategy",),
            ("servo_period",),
            ("thresholds",),
            ("path",),
            ("path", 0),
            ("path", 0, "by"),
            ("path", 1, "to"),
            ("path", 2, "via"),
            ("path", 0, "speed"),
            ("path", 1, "duration"),
            ("path", 2, "timing"),
        ]
    ),
    value=junk,
)
def test_junk_in_any_field_raises_the_task_error_or_loads(where, value):
    data = copy.deepcopy(GOOD)
    _set(*where, value=value)(data)
    try:
        task = task_from_dict(data, where="junk.yaml")
    except TaskFileError as exc:
        assert str(exc).startswith("junk.yaml: ")
        if where[0] == "path" and len(where) > 1:
            assert f"path row {where[1] + 1}" in str(exc)
    else:
        assert isinstance(task, Task)  # some junk is valid (e.g. a positive duration)
