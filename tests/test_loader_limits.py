"""The loaders' limits: hostile robot files, task files and URDFs end in one short DharmError.

Each case was once a raw traceback, minutes of work, a huge message or a silently wrong
model (issue 9's fuzzing). Every error must be the file's own error class, name the
file, and stay under a few hundred characters.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import dharm
from _robots import PROBE_YAML, alias_bomb
from dharm.app.task import load_task
from dharm.io.fields import MAX_MESSAGE

BOMB = alias_bomb(9, "x")


def _short(exc, path):
    text = str(exc)
    assert path.name in text, text
    assert len(text) <= MAX_MESSAGE, len(text)
    return text


def _refused(tmp_path, name, text, error=dharm.RobotFileError, load=dharm.load):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(error) as info:
        load(path)
    return _short(info.value, path)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_deep_nesting_is_refused(tmp_path, suffix):
    # Far beyond Python's recursion limit, and just beyond dharm's own bound.
    for depth in (50_000, 40):
        text = '{"name": ' + "[" * depth + "]" * depth + "}"
        assert "nested" in _refused(tmp_path, f"deep{depth}{suffix}", text)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_a_5000_digit_number_is_refused(tmp_path, suffix):
    doc = PROBE_YAML.replace("d: 0.3", "d: " + "9" * 5000)
    if suffix == ".json":
        doc = '{"name": ' + "9" * 5000 + "}"
    assert "number" in _refused(tmp_path, f"digits{suffix}", doc)


def test_an_integer_beyond_the_float_range_is_refused(tmp_path):
    doc = PROBE_YAML.replace("d: 0.3", "d: " + "9" * 400)
    assert "beyond the float range" in _refused(tmp_path, "big.yaml", doc)


def test_yaml_tags_that_build_other_types_are_refused(tmp_path):
    for tag in ("!!set {a, b}", "2024-01-01", "!!binary aGVsbG8="):
        text = _refused(tmp_path, "tag.yaml", PROBE_YAML.replace("name: probe", f"name: {tag}"))
        assert "name" in text and "not a value dharm reads" in text


def test_an_alias_bomb_fails_fast_with_a_short_message(tmp_path):
    assert len(BOMB) < 600
    text = _refused(tmp_path, "bomb.yaml", BOMB)
    assert "aliases" in text
    task = BOMB.replace("name: *i", "robot: ur5\nunits: {length: m, angle: deg}\nname: *i")
    text = _refused(tmp_path, "bomb_task.yaml", task, dharm.TaskFileError, load_task)
    assert "aliases" in text


def test_a_few_aliases_still_load(tmp_path):
    doc = PROBE_YAML.replace("limits: [-170, 170]}", "limits: *lim}").replace(
        "limits: *lim}", "limits: &lim [-170, 170]}", 1
    )
    robot = dharm.load(_write(tmp_path, "anchors.yaml", doc))
    assert np.allclose(np.degrees(robot.qlim), [[-170, 170]] * 3)


#: PROBE_YAML with its joints written once and merged (``<<: *j1``), as YAML allows.
MERGED = PROBE_YAML.replace(
    "  - {type: revolute, theta: 0, d: 0.3,", "  - &j1 {type: revolute, theta: 0, d: 0.3,"
).replace("  - {type: revolute, theta: 0, d: 0, a:", "  - {<<: *j1, d: 0, a:")


def test_yaml_merge_keys_load_with_the_mapping_s_own_keys_winning(tmp_path):
    # Was a bug: the duplicate-key check built the `<<` key itself and the file failed
    # with "could not determine a constructor for the tag 'tag:yaml.org,2002:merge'".
    assert MERGED.count("<<: *j1") == 2
    merged = dharm.load(_write(tmp_path, "merged.yaml", MERGED))
    plain = dharm.load(_write(tmp_path, "plain.yaml", PROBE_YAML))
    assert np.allclose(merged.F, plain.F) and np.allclose(merged.qlim, plain.qlim)
    # A task's second segment merges the first and moves back: 0.6 s of path in all.
    task = "robot: ur5\nunits: {length: m, angle: deg}\nstart: [0, -70, 80, -100, -90, 0]\n"
    task += "path: [&p {type: line, by: {xyz: [0.02, 0, 0]}, duration: 0.3},\n"
    task += "       {<<: *p, by: {xyz: [-0.02, 0, 0]}}]\n"
    path = load_task(_write(tmp_path, "task.yaml", task)).path
    assert math.isclose(path.t[-1], 0.6) and np.allclose(path.poses[0], path.poses[-1])


def test_a_key_twice_beside_a_merge_and_a_bad_merge_are_refused_by_line(tmp_path):
    twice = MERGED.replace("{<<: *j1, d: 0, a: 0.4,", "{<<: *j1, d: 0, d: 0.1, a: 0.4,")
    assert "line 6" in (text := _refused(tmp_path, "twice.yaml", twice)), text
    assert "'d' appears twice" in text
    scalar = MERGED.replace("<<: *j1, d: 0, a: 0.4", "<<: 5, d: 0, a: 0.4")
    text = _refused(tmp_path, "scalar.yaml", scalar)
    assert "line 6" in text and "merging" in text, text


def test_a_merge_bomb_fails_fast_with_a_short_message(tmp_path):
    # Each level merges the one below nine times: 9**9 keys once flattened.
    bomb = "a: &a {x: 1}\n" + "".join(
        f"{b}: &{b} {{<<: [{', '.join(['*' + a] * 9)}], {b}: 1}}\n"
        for a, b in zip("abcdefgh", "bcdefghi", strict=True)
    )
    assert "aliases" in _refused(tmp_path, "merge_bomb.yaml", bomb + "name: *i\n")


def test_a_self_referencing_alias_is_refused(tmp_path):
    assert "contains it" in _refused(tmp_path, "loop.yaml", "name: &a [*a]\n")


def test_duplicate_keys_are_an_error_in_json_as_in_yaml(tmp_path):
    data = json.loads(json.dumps(_robot_dict()))
    text = json.dumps(data)[:-1] + ', "name": "again"}'
    assert "'name' appears twice" in _refused(tmp_path, "dup.json", text)
    assert "appears twice" in _refused(tmp_path, "dup.yaml", PROBE_YAML + "name: again\n")


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("d: 0.3", "d: 1e308", "magnitude"),
        ("a: 0.4", "a: 2e5", "no robot's size"),
        ("limits: [-170, 170]", "limits: [-1e300, 1e300]", "magnitude"),
    ],
)
def test_magnitudes_that_cannot_be_a_robot_are_refused(tmp_path, old, new, words):
    assert words in _refused(tmp_path, "huge.yaml", PROBE_YAML.replace(old, new, 1))


@pytest.mark.parametrize("number", ["1_0", "0_.3", "010", "0x10", "0b11", "1:30"])
def test_yaml_1_1_number_forms_are_not_read_as_numbers(tmp_path, number):
    # YAML 1.1 reads 1_0 as 10 (a 10 m link), 010 as 8, 1:30 as 90: all refused by name.
    text = _refused(tmp_path, "forms.yaml", PROBE_YAML.replace("d: 0.3", f"d: {number}", 1))
    assert "joints row 1, d" in text and repr(number) in text


def test_json_number_forms_still_load(tmp_path):
    doc = PROBE_YAML.replace("d: 0.3", "d: 3e-1", 1).replace("a: 0.4", "a: .4", 1)
    path = tmp_path / "ok.yaml"
    path.write_text(doc.replace("limits: [-170, 170]", "limits: [-1.7E+2, +170]"))
    robot = dharm.load(path)
    assert robot.dh.rows[0, 1] == 0.3 and robot.dh.rows[1, 2] == 0.4
    assert np.allclose(np.degrees(robot.qlim), [[-170, 170]] * 3)


def test_a_tool_at_1e308_is_refused(tmp_path):
    doc = PROBE_YAML + "tool: {xyz: [1e308, 0, 0]}\n"
    assert "tool.xyz[0]" in _refused(tmp_path, "tool.yaml", doc)
    doc = PROBE_YAML + "tool: {xyz: [3e5, 0, 0]}\n"
    assert "tool.xyz" in _refused(tmp_path, "tool2.yaml", doc)


def test_messages_are_cut(tmp_path):
    doc = PROBE_YAML.replace("name: probe", "name: [" + ", ".join(["x" * 50] * 2000) + "]")
    text = _refused(tmp_path, "long.yaml", doc)
    assert "..." in text or "…" in text


def test_a_huge_integer_in_a_task_file_is_a_task_file_error(tmp_path):
    task = "robot: ur5\nunits: {length: m, angle: deg}\nstart: [0, -70, 80, -100, -90, 0]\n"
    task += (
        f"servo_period: {10**400}\npath: [{{type: line, by: {{xyz: [0.01, 0, 0]}}, duration: 1}}]\n"
    )
    text = _refused(tmp_path, "t.yaml", task, dharm.TaskFileError, load_task)
    assert "servo_period" in text and "float range" in text


# ----------------------------------------------------------------------------- URDF
def _urdf(axis="0 0 1", limit='<limit lower="-1" upper="1" velocity="2" effort="1"/>',
          xyz="0 0 0.1", kind="revolute", head='<?xml version="1.0"?>'):  # fmt: skip
    return (
        f'{head}\n<robot name="one">\n  <link name="a"/>\n  <link name="b"/>\n'
        f'  <joint name="shoulder_pan_joint" type="{kind}">\n'
        f'    <origin xyz="{xyz}" rpy="0 0 0"/>\n    <parent link="a"/>\n'
        f'    <child link="b"/>\n    <axis xyz="{axis}"/>\n    {limit}\n  </joint>\n</robot>\n'
    )


def _urdf_refused(tmp_path, text, **options):
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(dharm.URDFError) as info:
        dharm.Robot.from_urdf(path, **options)
    return _short(info.value, path)


def test_urdf_numbers_are_strict(tmp_path):
    for bad in ("1_0 0 0", "inf 0 0", "nan 0 0", "0x1 0 0", "1,0 0"):
        assert "decimal" in _urdf_refused(tmp_path, _urdf(xyz=bad))
    bad_limit = '<limit lower="-1_0" upper="1" velocity="2" effort="1"/>'
    assert "<limit lower>" in _urdf_refused(tmp_path, _urdf(limit=bad_limit))


def test_urdf_axes_are_normalised_safely(tmp_path):
    path = tmp_path / "axes.urdf"
    for axis, expected in (("1e200 1e200 0", [1, 1, 0]), ("1e-200 0 -1e-200", [1, 0, -1])):
        path.write_text(_urdf(axis=axis))
        robot = dharm.Robot.from_urdf(path)
        z = robot.joint_frames(np.zeros(1))[0, :3, 2]
        assert np.allclose(z, np.array(expected) / np.linalg.norm(expected), atol=1e-15)
    assert "non-zero" in _urdf_refused(tmp_path, _urdf(axis="0 0 0"))


def test_a_revolute_joint_without_limits_needs_an_explicit_opt_in(tmp_path):
    for limit in ("", '<limit velocity="2" effort="1"/>'):
        text = _urdf_refused(tmp_path, _urdf(limit=limit))
        assert "'shoulder_pan_joint'" in text and "default_limits" in text
    path = tmp_path / "opt_in.urdf"
    path.write_text(_urdf(limit=""))
    robot = dharm.Robot.from_urdf(path, default_limits=(-math.pi, math.pi))
    assert robot.qlim.tolist() == [[-math.pi, math.pi]]
    for bad in ((1, -1), (0, math.inf), "pi"):
        with pytest.raises(dharm.InputError, match="default_limits"):
            dharm.Robot.from_urdf(path, default_limits=bad)


def test_prismatic_limits_of_1e308_are_refused(tmp_path):
    limit = '<limit lower="-1e308" upper="1e308" velocity="1" effort="1"/>'
    assert "magnitude" in _urdf_refused(tmp_path, _urdf(kind="prismatic", limit=limit))


def test_a_bogus_encoding_is_a_urdf_error(tmp_path):
    for head in (
        '<?xml version="1.0" encoding="bogus"?>',
        '<?xml version="1.0" encoding="utf-32"?>',
    ):
        _urdf_refused(tmp_path, _urdf(head=head))
    path = tmp_path / "latin.urdf"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(dharm.URDFError):
        dharm.Robot.from_urdf(path)


def test_an_xml_entity_bomb_is_a_urdf_error(tmp_path):
    entities = '<!ENTITY a "aaaaaaaaaa">' + "".join(
        f'<!ENTITY {b} "{("&" + a + ";") * 10}">' for a, b in zip("abcdefg", "bcdefgh", strict=True)
    )
    text = _urdf().replace('<robot name="one">', f'<!DOCTYPE r [{entities}]>\n<robot name="&h;">')
    _urdf_refused(tmp_path, text)


# ----------------------------------------------------------------------------- helpers
def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _robot_dict():
    import yaml

    return yaml.safe_load(PROBE_YAML)
