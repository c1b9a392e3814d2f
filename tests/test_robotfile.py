"""Robot files (YAML/JSON): round trips, declared units, errors naming file, field and row."""

from __future__ import annotations

import copy
import json
import math
import string
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import dharm
from dharm.robot import DEFAULT_SPEED

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
DEG = math.pi / 180.0

BUILTIN = dharm.list_models()

# Three hand-written files, so the round trip covers mm/deg, modified DH in m/rad, a
# prismatic joint and reversed joints even before (and beside) the built-in models.
HANDWRITTEN = {
    "six_mm_deg.yaml": """\
name: six_mm_deg
description: a six-axis standard DH arm in millimetres and degrees
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0,  d: 340, a: 0,   alpha: 90,  limits: [-170, 170], speed: 250}
  - {type: revolute, theta: 90, d: 0,   a: 270, alpha: 0,   limits: [-110, 110], speed: 250}
  - {type: revolute, theta: 0,  d: 0,   a: 70,  alpha: 90,  limits: [-110, 110], speed: 250}
  - {type: revolute, theta: 0,  d: 302, a: 0,   alpha: -90, limits: [-180, 180], speed: 320}
  - {type: revolute, theta: 0,  d: 0,   a: 0,   alpha: 90,  limits: [-120, 120], speed: 320}
  - {type: revolute, theta: 0,  d: 98,  a: 0,   alpha: 0,   limits: [-180, 180], speed: 420}
base: {xyz: [10, -20, 400], rpy: [0, 0, 45]}
tool: {xyz: [0, 0, 100], rpy: [0, -90, 0]}
singularity: {pairs: [[J4, J6]]}
""",
    "seven_m_rad.yaml": """\
name: seven_m_rad
source: hand-written for the tests (Panda-like numbers)
convention: modified
units: {length: m, angle: rad}
joints:
  - {name: s_yaw, type: revolute, theta: 0, d: 0.333, a: 0, alpha: 0, limits: [-2.9, 2.9],
     speed: 2.175}
  - {name: s_pitch, theta: 0, d: 0, a: 0, alpha: -1.5707963267948966, limits: [-1.76, 1.76]}
  - {name: a_roll, theta: 0, d: 0.316, a: 0, alpha: 1.5707963267948966, limits: [-2.9, 2.9]}
  - {name: elbow, theta: 0, d: 0, a: 0.0825, alpha: 1.5707963267948966, limits: [-3.07, -0.07]}
  - {name: f_roll, theta: 0, d: 0.384, a: -0.0825, alpha: -1.5707963267948966,
     limits: [-2.9, 2.9], speed: 2.61}
  - {name: w_pitch, theta: 0, d: 0, a: 0, alpha: 1.5707963267948966, limits: [-0.0175, 3.75],
     direction: -1}
  - {name: flange, theta: 0.7853981633974483, d: 0, a: 0.088, alpha: 1.5707963267948966,
     limits: [-2.9, 2.9]}
tool: {xyz: [0, 0, 0.107]}
singularity: {pairs: [[s_yaw, a_roll], [f_roll, flange], [s_yaw, elbow, flange]]}
""",
    "prismatic_dir.json": json.dumps(
        {
            "name": "prismatic_dir",
            "convention": "standard",
            "units": {"length": "m", "angle": "deg"},
            "joints": [
                {
                    "type": "revolute",
                    "theta": 0,
                    "d": 0.4,
                    "a": 0,
                    "alpha": -90,
                    "limits": [-170, 170],
                },
                {
                    "type": "revolute",
                    "theta": 0,
                    "d": 0.15,
                    "a": 0,
                    "alpha": 90,
                    "limits": [-170, 170],
                },
                {
                    "type": "prismatic",
                    "theta": -90,
                    "d": 0.1,
                    "a": 0.02,
                    "alpha": 0,
                    "limits": [0.3, 1.2],
                    "speed": 0.4,
                    "direction": -1,
                },
                {
                    "type": "revolute",
                    "theta": 0,
                    "d": 0,
                    "a": 0,
                    "alpha": -90,
                    "limits": [-170, 170],
                    "direction": -1,
                },
                {"type": "revolute", "theta": 0, "d": 0, "a": 0, "alpha": 90, "limits": [-90, 90]},
                {
                    "type": "revolute",
                    "theta": 0,
                    "d": 0.05,
                    "a": 0,
                    "alpha": 0,
                    "limits": [-170, 170],
                },
            ],
            "base": {"xyz": [0, 0, 0.2]},
            "singularity": {"pairs": [["J4", "J6"]]},
        },
        indent=1,
    ),
}


def _write(directory: Path, name: str, text: str) -> Path:
    p = directory / name
    p.write_text(text, encoding="utf-8")
    return p


def _dump(data, path: Path) -> Path:
    if path.suffix == ".json":
        path.write_text(json.dumps(data), encoding="utf-8")
    else:
        path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _snapshot(directory: Path) -> dict:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(directory.iterdir())}


def assert_same_robot(a, b, *, tol=1e-12, metadata=True):
    assert a.n == b.n
    assert a.joint_names == b.joint_names
    assert a.joint_types == b.joint_types
    assert a.watched == b.watched
    np.testing.assert_array_equal(a.directions, b.directions)
    np.testing.assert_allclose(a.qlim, b.qlim, rtol=tol, atol=tol)
    np.testing.assert_allclose(a.qd_max, b.qd_max, rtol=tol, atol=tol)
    np.testing.assert_allclose(a.base, b.base, atol=tol)
    np.testing.assert_allclose(a.tool, b.tool, atol=tol)
    assert a.dh.convention == b.dh.convention
    np.testing.assert_allclose(a.dh.rows, b.dh.rows, atol=tol)
    q = a.random_q(64, seed=7)
    np.testing.assert_allclose(a.fk(q), b.fk(q), atol=tol)
    np.testing.assert_allclose(a.joint_frames(q), b.joint_frames(q), atol=tol)
    if metadata:
        assert (a.name, a.description, a.source) == (b.name, b.description, b.source)


# ----------------------------------------------------------------------------- round trips
@pytest.fixture(params=[f"builtin:{m}" for m in BUILTIN] + [f"file:{m}" for m in HANDWRITTEN])
def model_robot(request, tmp_path):
    kind, name = request.param.split(":", 1)
    if kind == "builtin":
        return dharm.load(name)
    return dharm.load(_write(tmp_path, name, HANDWRITTEN[name]))


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
def test_load_save_load_gives_the_same_robot(model_robot, suffix, tmp_path):
    p = dharm.save(model_robot, tmp_path / f"copy{suffix}")
    assert p.is_file()
    again = dharm.load(p)
    assert_same_robot(model_robot, again)
    # A second round trip is as good as the first: nothing drifts.
    twice = dharm.load(dharm.save(again, tmp_path / f"copy2{suffix}"))
    assert_same_robot(model_robot, twice)


def test_yaml_and_json_copies_agree(model_robot, tmp_path):
    a = dharm.load(dharm.save(model_robot, tmp_path / "a.yaml"))
    b = dharm.load(dharm.save(model_robot, tmp_path / "a.json"))
    assert_same_robot(a, b)
    assert isinstance(json.loads((tmp_path / "a.json").read_text()), dict)


def test_builtin_models_are_listed_and_load():
    assert BUILTIN == sorted(BUILTIN)
    for name in BUILTIN:
        robot = dharm.load(name)
        assert robot.n >= 1 and robot.dh is not None
        assert robot.name == name


def test_handwritten_files_load_as_written(tmp_path):
    six = dharm.load(_write(tmp_path, "six_mm_deg.yaml", HANDWRITTEN["six_mm_deg.yaml"]))
    assert six.name == "six_mm_deg" and six.n == 6
    np.testing.assert_allclose(six.dh.rows[0], [0.0, 0.340, 0.0, math.pi / 2], atol=1e-15)
    np.testing.assert_allclose(six.dh.rows[1, 0], math.pi / 2, atol=1e-15)
    np.testing.assert_allclose(six.qd_max[5], 420 * DEG, rtol=1e-15)
    np.testing.assert_allclose(six.base[:3, 3], [0.010, -0.020, 0.400], atol=1e-15)
    np.testing.assert_allclose(six.tool[:3, 3], [0.0, 0.0, 0.100], atol=1e-15)
    assert six.watched == (("J4", "J6"),)

    seven = dharm.load(_write(tmp_path, "seven_m_rad.yaml", HANDWRITTEN["seven_m_rad.yaml"]))
    assert seven.dh.convention is dharm.Convention.MODIFIED
    assert seven.joint_names[0] == "s_yaw" and seven.joint_names[-1] == "flange"
    assert seven.directions.tolist() == [1, 1, 1, 1, 1, -1, 1]
    np.testing.assert_allclose(seven.qd_max, [2.175] + [math.pi] * 3 + [2.61] + [math.pi] * 2)
    assert len(seven.watched) == 3 and len(seven.watched[2]) == 3

    pj = dharm.load(_write(tmp_path, "prismatic_dir.json", HANDWRITTEN["prismatic_dir.json"]))
    assert pj.joint_types[2] == "prismatic"
    np.testing.assert_allclose(pj.qlim[2], [0.3, 1.2])
    np.testing.assert_allclose(pj.qd_max, [math.pi, math.pi, 0.4, math.pi, math.pi, math.pi])
    assert pj.directions.tolist() == [1, 1, -1, -1, 1, 1]
    # direction -1: the joint moves the other way from its reading, offsets unchanged.
    forward = json.loads(HANDWRITTEN["prismatic_dir.json"])
    for row in forward["joints"]:
        row.pop("direction", None)
    pf = dharm.load(_dump(forward, tmp_path / "forward.json"))
    q = pj.random_q(16, seed=5)
    q_flipped = q * np.array([1, 1, -1, -1, 1, 1])
    np.testing.assert_allclose(pj.fk(q), pf.fk(q_flipped), atol=1e-12)
    assert not np.allclose(pj.fk(q), pf.fk(q))


# ----------------------------------------------------------------------------- units
def test_a_table_in_mm_deg_equals_the_same_table_in_m_rad(tmp_path):
    mm_deg = """\
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute,  theta: 30, d: 340, a: 25,  alpha: 90,  limits: [-170, 170], speed: 200}
  - {type: prismatic, theta: -90, d: 50, a: 270, alpha: 0,  limits: [100, 900], speed: 250,
     direction: -1}
  - {type: revolute,  theta: 0,  d: 0,   a: 70,  alpha: -90, limits: [-45, 135]}
  - {type: prismatic, theta: 0,  d: 0,   a: 0,   alpha: 0,   limits: [-20, 20]}
base: {xyz: [100, 200, -300], rpy: [10, 20, 30]}
tool: {xyz: [0, 0, 120], rpy: [0, 0, -45]}
"""
    r = math.radians
    m_rad = {
        "convention": "standard",
        "units": {"length": "m", "angle": "rad"},
        "joints": [
            {"type": "revolute", "theta": r(30), "d": 0.34, "a": 0.025, "alpha": r(90)},
            {"type": "prismatic", "theta": r(-90), "d": 0.05, "a": 0.27, "alpha": 0},
            {"type": "revolute", "theta": 0, "d": 0, "a": 0.07, "alpha": r(-90)},
            {"type": "prismatic", "theta": 0, "d": 0, "a": 0, "alpha": 0},
        ],
        "base": {"xyz": [0.1, 0.2, -0.3], "rpy": [r(10), r(20), r(30)]},
        "tool": {"xyz": [0, 0, 0.12], "rpy": [0, 0, r(-45)]},
    }
    extras = [
        {"limits": [r(-170), r(170)], "speed": r(200)},
        {"limits": [0.1, 0.9], "speed": 0.25, "direction": -1},
        {"limits": [r(-45), r(135)]},
        {"limits": [-0.02, 0.02]},
    ]
    for row, extra in zip(m_rad["joints"], extras, strict=True):
        row.update(extra)
    a = dharm.load(_write(tmp_path, "mm_deg.yaml", mm_deg))
    b = dharm.load(_dump(m_rad, tmp_path / "m_rad.yaml"))
    assert_same_robot(a, b, metadata=False)
    # And the SI values themselves, independently of the loader's arithmetic.
    np.testing.assert_allclose(a.qlim[1], [0.1, 0.9], atol=1e-15)
    np.testing.assert_allclose(a.qlim[2], np.radians([-45, 135]), atol=1e-15)
    np.testing.assert_allclose(a.qd_max, [r(200), 0.25, math.pi, 0.5], rtol=1e-15)
    np.testing.assert_allclose(a.base[:3, 3], [0.1, 0.2, -0.3], atol=1e-15)
    np.testing.assert_allclose(
        a.base[:3, :3],
        Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix(),
        atol=1e-15,
    )


def test_saved_files_declare_their_units(tmp_path):
    robot = dharm.load(_write(tmp_path, "six_mm_deg.yaml", HANDWRITTEN["six_mm_deg.yaml"]))
    data = yaml.safe_load(dharm.save(robot, tmp_path / "out.yaml").read_text())
    assert data["units"]["length"] in ("m", "mm") and data["units"]["angle"] in ("rad", "deg")
    L = 1.0 if data["units"]["length"] == "m" else 1e3
    A = 1.0 if data["units"]["angle"] == "rad" else 1 / DEG
    assert data["joints"][0]["d"] == pytest.approx(0.340 * L)
    assert data["joints"][0]["alpha"] == pytest.approx(math.pi / 2 * A)
    assert data["joints"][5]["speed"] == pytest.approx(420 * DEG * A)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_saved_text_is_written_as_text_not_escapes(tmp_path, suffix):
    # Was "base_footprint \\u2192 tool0" in the file for a URDF chain's description.
    robot = dharm.load("ur5").replace(description="base → tool0, J6 ±360°")
    path = tmp_path / f"arm{suffix}"
    dharm.save(robot, path)
    text = path.read_text(encoding="utf-8")
    assert "base → tool0, J6 ±360°" in text and "\\u" not in text
    assert dharm.load(path).description == robot.description


@pytest.mark.parametrize("off", [0.0, 1e-9, 1e-6])
def test_round_trip_of_a_base_and_tool_near_gimbal_lock(off, tmp_path):
    # save() writes base and tool as rpy; near pitch ±90° that used to lose ~1e-8.
    from dharm.se3 import pose

    base = pose([0.1, 0.2, 0.3], rpy=[37.0, 90.0 - off, -61.0], degrees=True)
    tool = pose([0.0, 0.0, 0.1], rpy=[-12.0, -90.0 + off, 100.0], degrees=True)
    robot = dharm.Robot.from_dh([[0.0, 0.3, 0.2, 0.5]] * 3, base=base, tool=tool)
    for suffix in (".yaml", ".json"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            again = dharm.load(dharm.save(robot, tmp_path / f"g{suffix}"))
        assert_same_robot(robot, again)


# ----------------------------------------------------------------------------- malformed files
VALID = {
    "name": "probe",
    "convention": "standard",
    "units": {"length": "mm", "angle": "deg"},
    "joints": [
        {
            "type": "revolute",
            "theta": 0,
            "d": 340,
            "a": 0,
            "alpha": 90,
            "limits": [-170, 170],
            "speed": 250,
        },
        {"type": "revolute", "theta": 0, "d": 0, "a": 270, "alpha": 0, "limits": [-110, 110]},
        {
            "type": "prismatic",
            "theta": 0,
            "d": 0,
            "a": 70,
            "alpha": 90,
            "limits": [0, 300],
            "speed": 200,
            "direction": -1,
        },
        {
            "type": "revolute",
            "theta": 0,
            "d": 302,
            "a": 0,
            "alpha": -90,
            "limits": [-180, 180],
            "name": "wrist",
        },
    ],
    "base": {"xyz": [0, 0, 100], "rpy": [0, 0, 90]},
    "tool": {"xyz": [0, 0, 50], "rpy": [0, 0, 0]},
    "singularity": {"pairs": [["J2", "wrist"]]},
}


def _set(path, value):
    def mutate(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return mutate


def _delete(path):
    def mutate(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]

    return mutate


MALFORMED = {
    # missing fields
    "missing joints": (_delete(["joints"]), ["joints", "missing"]),
    "missing convention": (_delete(["convention"]), ["convention", "missing"]),
    "missing units": (_delete(["units"]), ["units"]),
    "missing units.angle": (_delete(["units", "angle"]), ["units"]),
    "missing row alpha": (_delete(["joints", 1, "alpha"]), ["row 2", "alpha", "missing"]),
    "missing row theta": (_delete(["joints", 3, "theta"]), ["row 4", "theta"]),
    "missing row limits": (_delete(["joints", 2, "limits"]), ["row 3", "limits"]),
    # wrong types
    "string for d": (_set(["joints", 1, "d"], "0.3m"), ["row 2", "d", "number", "0.3m"]),
    "string for limit": (_set(["joints", 0, "limits", 1], "170"), ["row 1", "limits", "number"]),
    "string for speed": (_set(["joints", 3, "speed"], "fast"), ["row 4", "speed", "fast"]),
    "bool for theta": (_set(["joints", 0, "theta"], True), ["row 1", "theta", "number"]),
    "null for a": (_set(["joints", 2, "a"], None), ["row 3", "a", "number"]),
    "list for alpha": (_set(["joints", 1, "alpha"], [90]), ["row 2", "alpha"]),
    "nan for a": (_set(["joints", 1, "a"], math.nan), ["row 2", "a", "finite"]),
    "inf for limit": (_set(["joints", 1, "limits", 0], -math.inf), ["row 2", "limits", "finite"]),
    "string in base xyz": (_set(["base", "xyz", 1], "a"), ["base.xyz", "number"]),
    "list for units": (_set(["units"], ["mm", "deg"]), ["units"]),
    "list for a row": (_set(["joints", 1], [0, 0, 270, 0]), ["row 2", "mapping"]),
    "list for base": (_set(["base"], [0, 0, 0]), ["base", "mapping"]),
    "list for singularity": (_set(["singularity"], [["J1", "J2"]]), ["singularity"]),
    "mapping for joints": (_set(["joints"], {"J1": {"theta": 0}}), ["joints", "list"]),
    "mapping for limits": (_set(["joints", 0, "limits"], {"lo": -1, "hi": 1}), ["row 1", "limits"]),
    "number for name": (_set(["name"], 5), ["name"]),
    "empty joint name": (_set(["joints", 2, "name"], ""), ["row 3", "name"]),
    "empty joints": (_set(["joints"], []), ["joints"]),
    # unknown values
    "unknown length unit": (_set(["units", "length"], "cm"), ["units.length", "cm"]),
    "unknown angle unit": (_set(["units", "angle"], "grad"), ["units.angle", "grad"]),
    "extra units key": (_set(["units", "time"], "s"), ["units"]),
    "unknown convention": (_set(["convention"], "craig"), ["convention", "craig"]),
    "unknown joint type": (
        _set(["joints", 3, "type"], "spherical"),
        ["row 4", "type", "spherical"],
    ),
    # rows of the wrong shape
    "one limit": (_set(["joints", 2, "limits"], [1]), ["row 3", "limits", "2"]),
    "three limits": (_set(["joints", 0, "limits"], [1, 2, 3]), ["row 1", "limits"]),
    "two xyz": (_set(["tool", "xyz"], [0, 1]), ["tool.xyz", "3"]),
    # unknown keys
    "unknown top key": (_set(["colour"], "red"), ["colour", "unknown"]),
    "unknown row key": (_set(["joints", 1, "offset"], 0.1), ["row 2", "offset", "unknown"]),
    "unknown base key": (_set(["base", "quat"], [0, 0, 0, 1]), ["base"]),
    "unknown singularity key": (_set(["singularity", "triples"], []), ["singularity"]),
    # inconsistent values
    "reversed limits": (_set(["joints", 1, "limits"], [110, -110]), ["row 2", "limits", "lower"]),
    "reversed prismatic limits": (_set(["joints", 2, "limits"], [300, 0]), ["row 3", "limits"]),
    "negative speed": (_set(["joints", 0, "speed"], -5), ["row 1", "speed", "-5"]),
    "zero speed": (_set(["joints", 2, "speed"], 0), ["row 3", "speed"]),
    "direction 2": (_set(["joints", 2, "direction"], 2), ["row 3", "direction", "2"]),
    "direction 0": (_set(["joints", 0, "direction"], 0), ["row 1", "direction"]),
    "direction string": (_set(["joints", 1, "direction"], "-1"), ["row 2", "direction"]),
    "direction true": (_set(["joints", 1, "direction"], True), ["row 2", "direction"]),
    "unknown joint in pairs": (
        _set(["singularity", "pairs"], [["J2", "wrist"], ["J1", "J9"]]),
        ["singularity.pairs", "row 2", "J9"],
    ),
    "pair of one": (_set(["singularity", "pairs"], [["J1"]]), ["singularity.pairs", "row 1"]),
    "pairs not a list": (_set(["singularity", "pairs"], "J1 J2"), ["singularity.pairs"]),
}


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_file_names_file_field_and_row(case, suffix, tmp_path):
    mutate, words = MALFORMED[case]
    doc = copy.deepcopy(VALID)
    mutate(doc)
    p = _dump(doc, tmp_path / f"broken_{case.replace(' ', '_')}{suffix}")
    before = _snapshot(tmp_path)
    with pytest.raises(dharm.RobotFileError) as info:
        dharm.load(p)
    assert isinstance(info.value, dharm.DharmError)
    msg = str(info.value)
    assert p.name in msg
    for w in words:
        assert w in msg, f"{w!r} not in {msg!r}"
    assert _snapshot(tmp_path) == before


def test_the_valid_probe_file_loads(tmp_path):
    for suffix in (".yaml", ".json"):
        robot = dharm.load(_dump(copy.deepcopy(VALID), tmp_path / f"probe{suffix}"))
        assert robot.joint_names == ("J1", "J2", "J3", "wrist")
        assert robot.joint_types[2] == "prismatic" and robot.directions[2] == -1


RAW = {
    "not YAML": ("x.yaml", "convention: standard\njoints: [a, b\n  units: {", ["YAML", "line"]),
    "tab indent": ("x.yaml", "convention:\tstandard\n\tjoints: 1\n", ["YAML"]),
    "not JSON": ("x.json", "{'convention': 'standard'}", ["JSON", "line 1"]),
    "truncated JSON": ("x.json", '{"convention": "standard", "joints": [', ["JSON"]),
    "empty YAML": ("x.yaml", "", ["document"]),
    "comments only": ("x.yml", "# nothing here\n", ["document"]),
    "empty JSON": ("x.json", "", ["JSON"]),
    "a YAML scalar": ("x.yaml", "just some words\n", ["document"]),
    "a YAML list": ("x.yaml", "- convention: standard\n", ["document"]),
    "a JSON list": ("x.json", "[1, 2, 3]", ["document"]),
    "python tag": ("x.yaml", "convention: !!python/object:os.system x\n", ["YAML"]),
}


@pytest.mark.parametrize("case", sorted(RAW))
def test_unreadable_text_is_a_robot_file_error(case, tmp_path):
    name, text, words = RAW[case]
    p = _write(tmp_path, name, text)
    before = _snapshot(tmp_path)
    with pytest.raises(dharm.RobotFileError) as info:
        dharm.load(p)
    msg = str(info.value)
    assert p.name in msg
    for w in words:
        assert w in msg
    assert _snapshot(tmp_path) == before


def test_missing_file_and_directory(tmp_path):
    for p in (tmp_path / "nowhere.yaml", tmp_path / "no" / "such" / "dir.json"):
        with pytest.raises(dharm.RobotFileError) as info:
            dharm.load(p)
        assert p.name in str(info.value) and "read" in str(info.value)
    d = tmp_path / "folder.yaml"
    d.mkdir()
    with pytest.raises(dharm.RobotFileError, match="folder.yaml"):
        dharm.load(d)
    assert not (tmp_path / "nowhere.yaml").exists()


def test_unknown_builtin_name_lists_the_builtin_names(tmp_path):
    with pytest.raises(dharm.UnknownRobotError) as info:
        dharm.load("no_such_robot_42")
    assert isinstance(info.value, dharm.DharmError) and isinstance(info.value, LookupError)
    msg = str(info.value)
    assert "no_such_robot_42" in msg
    for name in BUILTIN:
        assert name in msg
    # An existing file with an unknown suffix is not taken for a robot file either.
    p = _write(tmp_path, "robot.txt", HANDWRITTEN["six_mm_deg.yaml"])
    with pytest.raises(dharm.UnknownRobotError, match="robot.txt"):
        dharm.load(p)


def test_save_rejects_an_unknown_suffix_and_writes_nothing(tmp_path):
    robot = dharm.load(_write(tmp_path, "six_mm_deg.yaml", HANDWRITTEN["six_mm_deg.yaml"]))
    before = _snapshot(tmp_path)
    with pytest.raises(dharm.InputError, match="out.txt"):
        dharm.save(robot, tmp_path / "out.txt")
    with pytest.raises(dharm.RobotFileError, match="x.yaml"):
        dharm.save(robot, tmp_path / "missing_dir" / "x.yaml")
    assert _snapshot(tmp_path) == before


# Malformed files that once escaped as a non-dharm exception or with an incomplete message.
ODD_FILES = {
    "units.length a list": (
        _set(["units", "length"], ["mm"]),
        ["units.length"],
        "TypeError (unhashable type: 'list') from `units['length'] not in LENGTH_UNITS`",
    ),
    "units.angle a mapping": (
        _set(["units", "angle"], {"deg": 1}),
        ["units.angle"],
        "TypeError (unhashable type: 'dict') from `units['angle'] not in ANGLE_UNITS`",
    ),
    "integer top-level key": (
        _set([7], "seven"),
        ["7", "unknown"],
        "TypeError from `', '.join(sorted(unknown))` on a non-str top-level key (YAML `7: x`)",
    ),
    "mixed row keys": (
        lambda doc: doc["joints"][1].update({1: 2, "foo": 3}),
        ["row 2", "unknown"],
        "TypeError from `sorted(unknown)` when a row has both str and int unknown keys",
    ),
    "huge integer d": (
        _set(["joints", 0, "d"], 10**400),
        ["row 1", "d"],
        "OverflowError from math.isfinite on an integer beyond the float range",
    ),
    "huge integer limit": (
        _set(["joints", 1, "limits", 1], 10**400),
        ["row 2", "limits"],
        "OverflowError from math.isfinite on an integer beyond the float range",
    ),
    "duplicate joint names": (
        _set(["joints", 3, "name"], "J2"),
        ["name", "row 4"],
        "a duplicated joint name is reported as 'joints, name' without the row of the duplicate",
    ),
}


@pytest.mark.parametrize(
    "case",
    [pytest.param(case, id=case) for case in sorted(ODD_FILES)],
)
def test_odd_malformed_files_are_robot_file_errors(case, tmp_path):
    mutate, words, _ = ODD_FILES[case]
    doc = copy.deepcopy(VALID)
    mutate(doc)
    p = _dump(doc, tmp_path / "bad.yaml")
    with pytest.raises(dharm.RobotFileError) as info:
        dharm.load(p)
    msg = str(info.value)
    assert p.name in msg
    for w in words:
        assert w in msg


def test_a_duplicated_key_is_a_robot_file_error(tmp_path):
    text = yaml.safe_dump(VALID, sort_keys=False) + "units: {length: m, angle: rad}\n"
    p = _write(tmp_path, "twice.yaml", text)
    with pytest.raises(dharm.RobotFileError) as info:
        dharm.load(p)
    assert "twice.yaml" in str(info.value) and "units" in str(info.value)


@pytest.mark.parametrize("name", ["binary.yaml", "binary.json"])
def test_a_binary_file_is_a_robot_file_error(name, tmp_path):
    p = tmp_path / name
    p.write_bytes(bytes(range(256)))
    with pytest.raises(dharm.RobotFileError, match=name):
        dharm.load(p)


# ----------------------------------------------------------------------------- hypothesis
NAME_POOL = ["shoulder", "elbow", "wrist_1", "yes", "null", "1", "0x1f", "on", "a b", "ünï"]


@st.composite
def robot_docs(draw):
    """A random valid robot file as a mapping, in random units."""
    n = draw(st.integers(1, 8))
    length = draw(st.sampled_from(["m", "mm"]))
    angle = draw(st.sampled_from(["rad", "deg"]))
    L = 1e3 if length == "mm" else 1.0
    A = 1 / DEG if angle == "deg" else 1.0

    def num(lo, hi):
        return st.one_of(st.integers(math.ceil(lo), math.floor(hi)), st.floats(lo, hi))

    names = draw(
        st.lists(st.sampled_from(NAME_POOL), min_size=n, max_size=n, unique=True) | st.none()
    )
    joints = []
    for i in range(n):
        kind = draw(st.sampled_from(["revolute", "prismatic"]))
        row = {}
        if draw(st.booleans()) or kind == "prismatic":
            row["type"] = kind
        row.update(
            theta=draw(num(-math.pi * A, math.pi * A)),
            d=draw(num(-L, L)),
            a=draw(num(-L, L)),
            alpha=draw(num(-math.pi * A, math.pi * A)),
        )
        span = 2 * math.pi * A if kind == "revolute" else L
        row["limits"] = sorted([draw(num(-span, span)), draw(num(-span, span))])
        if draw(st.booleans()):
            unit = A if kind == "revolute" else L
            row["speed"] = draw(st.floats(0.01 * unit, 10 * unit))
        if draw(st.booleans()):
            row["direction"] = draw(st.sampled_from([1, -1]))
        if names is not None:
            row["name"] = names[i]
        joints.append(row)
    doc = {
        "convention": draw(st.sampled_from(["standard", "modified"])),
        "units": {"length": length, "angle": angle},
        "joints": joints,
    }
    for key in ("base", "tool"):
        if draw(st.booleans()):
            frame = {}
            if draw(st.booleans()):
                frame["xyz"] = [draw(num(-L, L)) for _ in range(3)]
            if draw(st.booleans()):
                frame["rpy"] = [
                    draw(num(-math.pi * A, math.pi * A)),
                    draw(num(-math.pi / 2 * A, math.pi / 2 * A)),
                    draw(num(-math.pi * A, math.pi * A)),
                ]
            doc[key] = frame
    joint_names = names if names is not None else [f"J{i + 1}" for i in range(n)]
    if n >= 2 and draw(st.booleans()):
        groups = draw(
            st.lists(
                st.lists(st.sampled_from(joint_names), min_size=2, max_size=3, unique=True),
                max_size=3,
            )
        )
        doc["singularity"] = {"pairs": groups}
    for key in ("name", "description", "source"):
        if draw(st.booleans()):
            doc[key] = draw(st.text(string.ascii_letters + " -_.:'\"#", max_size=12))
    return doc


def _expected_robot(doc):
    """Build the robot a document describes, converting units here, not in the loader."""
    L = 1e-3 if doc["units"]["length"] == "mm" else 1.0
    A = DEG if doc["units"]["angle"] == "deg" else 1.0
    rows, types, qlim, speeds, dirs, names = [], [], [], [], [], []
    for i, row in enumerate(doc["joints"]):
        kind = row.get("type", "revolute")
        unit = A if kind == "revolute" else L
        rows.append([row["theta"] * A, row["d"] * L, row["a"] * L, row["alpha"] * A])
        types.append(kind)
        qlim.append([v * unit for v in row["limits"]])
        speeds.append(row["speed"] * unit if "speed" in row else DEFAULT_SPEED[kind])
        dirs.append(row.get("direction", 1))
        names.append(row.get("name", f"J{i + 1}"))

    def frame(key):
        T = np.eye(4)
        f = doc.get(key) or {}
        T[:3, :3] = Rotation.from_euler("xyz", np.multiply(f.get("rpy", [0, 0, 0]), A)).as_matrix()
        T[:3, 3] = np.multiply(f.get("xyz", [0, 0, 0]), L)
        return T

    return dharm.Robot.from_dh(
        rows,
        convention=doc["convention"],
        joint_types=types,
        qlim=qlim,
        qd_max=speeds,
        directions=dirs,
        names=names,
        base=frame("base"),
        tool=frame("tool"),
        # A file without a singularity section watches what the geometry finds.
        watched=(
            [tuple(g) for g in doc["singularity"].get("pairs", [])]
            if "singularity" in doc
            else None
        ),
    )


@SETTINGS
@given(
    doc=robot_docs(),
    first=st.sampled_from([".yaml", ".json"]),
    second=st.sampled_from([".yaml", ".json"]),
)
def test_random_valid_files_round_trip(doc, first, second):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        p = _dump(doc, d / f"random{first}")
        robot = dharm.load(p)
        expected = _expected_robot(doc)
        assert_same_robot(robot, expected, tol=1e-12, metadata=False)
        assert robot.name == (doc.get("name") or "random")
        assert robot.description == doc.get("description", "")
        again = dharm.load(dharm.save(robot, d / f"again{second}"))
        assert_same_robot(robot, again, tol=1e-12)


def _paths(node, prefix=()):
    """Every (path, value) below a document node."""
    items = (
        node.items()
        if isinstance(node, dict)
        else enumerate(node)
        if isinstance(node, list)
        else []
    )
    for key, value in items:
        yield prefix + (key,), value
        yield from _paths(value, prefix + (key,))


def _required_paths(doc):
    yield ("convention",)
    yield ("units",)
    yield ("joints",)
    yield ("units", "length")
    yield ("units", "angle")
    for i, _ in enumerate(doc["joints"]):
        for key in ("theta", "d", "a", "alpha", "limits"):
            yield ("joints", i, key)
        yield ("joints", i, "limits", 0)


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


# Junk values for mutations, huge integers included.
JUNK = st.recursive(
    st.none()
    | st.booleans()
    | st.floats()
    | st.integers()
    | st.just(10**400)
    | st.text(max_size=6)
    | st.sampled_from(["", "m", "deg", "revolute", "J1", "1.5", ".nan", "~", "[1, 2]"]),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.text(max_size=4) | st.integers(-3, 3), children, max_size=3)
    ),
    max_leaves=8,
)


def _location_words(path):
    if len(path) >= 2 and path[0] == "joints" and isinstance(path[1], int):
        return [f"row {path[1] + 1}"]
    return [str(path[0])]


def _load_outcome(p):
    """Load p; return the robot or the DharmError. Any other exception fails the test."""
    try:
        return dharm.load(p)
    except dharm.DharmError as exc:
        assert isinstance(exc, dharm.RobotFileError), repr(exc)
        assert p.name in str(exc)
        return exc


@SETTINGS
@given(doc=robot_docs(), suffix=st.sampled_from([".yaml", ".json"]), data=st.data())
def test_deleting_a_required_key_is_a_robot_file_error(doc, suffix, data):
    path = data.draw(st.sampled_from(list(_required_paths(doc))), label="path")
    _delete(list(path))(doc)
    with tempfile.TemporaryDirectory() as tmp:
        p = _dump(doc, Path(tmp) / f"mutant{suffix}")
        before = _snapshot(Path(tmp))
        outcome = _load_outcome(p)
        assert isinstance(outcome, dharm.RobotFileError), f"deleting {path} still loaded"
        msg = str(outcome)
        for w in _location_words(path):
            assert w in msg, (w, msg)
        if isinstance(path[-1], str):
            assert path[-1] in msg
        assert _snapshot(Path(tmp)) == before


@SETTINGS
@given(doc=robot_docs(), suffix=st.sampled_from([".yaml", ".json"]), junk=JUNK, data=st.data())
def test_junk_in_any_field_is_a_dharm_error_or_still_a_robot(doc, suffix, junk, data):
    path, original = data.draw(st.sampled_from(list(_paths(doc))), label="path")
    _set(list(path), junk)(doc)
    with tempfile.TemporaryDirectory() as tmp:
        p = _dump(doc, Path(tmp) / f"mutant{suffix}")
        before = _snapshot(Path(tmp))
        outcome = _load_outcome(p)
        if _is_number(original) and isinstance(junk, (str, bool, list, dict)):
            # Every number in a robot file is checked to be a number.
            assert isinstance(outcome, dharm.RobotFileError), f"{junk!r} at {path} loaded"
            for w in _location_words(path):
                assert w in str(outcome), (w, str(outcome))
        if isinstance(outcome, dharm.Robot):
            assert outcome.n == len(outcome.joint_names) >= 1
        assert _snapshot(Path(tmp)) == before


@SETTINGS
@given(
    doc=robot_docs(),
    suffix=st.sampled_from([".yaml", ".json"]),
    key=st.text(string.ascii_letters + "_", min_size=1, max_size=8),
    junk=JUNK,
    data=st.data(),
)
def test_an_unknown_key_anywhere_is_named(doc, suffix, key, junk, data):
    targets = [()] + [("joints", i) for i in range(len(doc["joints"]))]
    target = data.draw(st.sampled_from(targets), label="target")
    node = doc
    for k in target:
        node = node[k]
    if key in node or key in {"name", "description", "source", "convention", "units", "joints"}:
        return
    known_row = {"type", "theta", "d", "a", "alpha", "limits", "name", "direction", "speed"}
    known_top = {"base", "tool", "singularity"}
    if key in (known_row if target else known_top):
        return
    node[key] = junk
    with tempfile.TemporaryDirectory() as tmp:
        p = _dump(doc, Path(tmp) / f"mutant{suffix}")
        outcome = _load_outcome(p)
        assert isinstance(outcome, dharm.RobotFileError)
        assert key in str(outcome)
        if target:
            assert f"row {target[1] + 1}" in str(outcome)


def test_save_writes_clean_numbers_that_reload_exactly(tmp_path):
    text = HANDWRITTEN["six_mm_deg.yaml"]
    robot = dharm.load(_write(tmp_path, "six_mm_deg.yaml", text))
    saved = dharm.save(robot, tmp_path / "clean.yaml").read_text()
    assert "00000000" not in saved and "99999999" not in saved, saved
    again = dharm.load(tmp_path / "clean.yaml")
    assert np.array_equal(again.qlim, robot.qlim) and np.array_equal(again.F, robot.F)
    assert np.array_equal(again.qd_max, robot.qd_max)
    limits = yaml.safe_load(saved)["joints"][0]["limits"]
    assert all(isinstance(v, int) for v in limits), limits
