"""Bring-up: selftest and compare find a flipped α, a reversed joint, a length typed in mm."""

from __future__ import annotations

import math
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import dharm
from _robots import irb120_table, ur5_table
from dharm.bringup import compare, selftest

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
DEG = math.pi / 180


def _robot(table, **kw):
    return dharm.Robot.from_dh(table, **kw)


@pytest.mark.parametrize("name", ["ur5", "puma560", "stanford", "iiwa14"])
def test_selftest_passes_on_good_models(name):
    rep = selftest(dharm.load(name), samples=8)
    assert rep.passed, str(rep)
    assert rep.round_trip.pos_error <= 1e-8 and rep.round_trip.rot_error <= 1e-8
    assert rep.zero_frames.shape == (rep.robot.n, 4, 4)


def test_selftest_sweep_radius_is_the_distance_from_the_axis():
    r = _robot(irb120_table(), name="irb120")
    rep = selftest(r, samples=4)
    p = rep.zero_tool[:3, 3]
    assert rep.joints[0].fit == "circle"
    assert rep.joints[0].radius == pytest.approx(math.hypot(p[0], p[1]), abs=1e-12)
    assert rep.joints[5].fit == "point"  # the flange lies on J6
    prismatic = selftest(dharm.load("stanford"), samples=4).joints[2]
    assert prismatic.kind == "prismatic" and prismatic.fit == "line" and prismatic.passed


def test_selftest_names_a_length_typed_in_mm():
    t = irb120_table()
    t[3, 1] = 302.0
    text = str(selftest(_robot(t, name="irb120_mm"), samples=2))
    assert "row 4 (J4) d" in text and "millimetres" in text


def test_selftest_writes_sweep_pngs(tmp_path):
    rep = selftest(_robot(ur5_table(), name="ur5"), samples=2, points=16)
    paths = rep.write_pngs(tmp_path / "png")
    assert [p.name for p in paths] == [f"sweep_J{i}.png" for i in range(1, 7)]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(x.name for x in (tmp_path / "png").iterdir()) == sorted(p.name for p in paths)


def _slips(table, convention="standard", qlim=None):
    # (what was done, the row it names, the broken model) for one table.
    base = dict(convention=convention, qlim=qlim)
    alpha_row = next(i for i in range(1, len(table) - 1) if abs(table[i, 3]) > 1e-6)
    t = table.copy()
    t[alpha_row, 3] *= -1
    yield "alpha sign", alpha_row + 1, _robot(t, **base)
    dirs = np.ones(len(table))
    dirs[2] = -1
    yield "joint direction", 3, _robot(table, directions=dirs, **base)
    c, row = max(
        ((c, i) for i in range(1, len(table) - 1) for c in (1, 2)),
        key=lambda ci: abs(table[ci[1], ci[0]]),
    )
    t = table.copy()
    t[row, c] *= 1000
    yield "length unit", row + 1, _robot(t, **base)


def _cases():
    panda = dharm.load("panda")
    yield "irb120", _robot(irb120_table()), list(_slips(irb120_table()))
    yield "ur5", _robot(ur5_table()), list(_slips(ur5_table()))
    urdf = dharm.Robot.from_urdf(
        ROBOTS / "panda_description/urdf/panda.urdf", tip_link="panda_hand_tcp"
    )
    yield "panda-urdf", urdf, list(_slips(panda.dh.rows, "modified", panda.qlim))


@pytest.mark.parametrize(
    "label,reference,slips", list(_cases()), ids=lambda x: x if isinstance(x, str) else ""
)
def test_compare_names_the_slip_and_its_row(label, reference, slips):
    for kind, row, broken in slips:
        rep = compare(broken, reference, samples=5)
        assert not rep.same
        assert rep.causes, (label, kind)
        first = rep.causes[0]
        assert (first.kind, first.row) == (kind, row), (label, kind, row, str(rep))
        assert len(rep.causes) == 1, str(rep)
        assert f"row {row} (" in str(rep)


def test_compare_offset_and_length_row_by_row():
    t = ur5_table()
    t[2, 0] += 0.3 * DEG
    t[1, 2] += 0.001
    rep = compare(_robot(t), _robot(ur5_table()), samples=3)
    found = {(c.row, c.kind) for c in rep.causes}
    assert found == {(2, "length"), (3, "offset")}


def test_compare_models_of_one_arm_are_same_up_to_base_and_tool():
    urdf = dharm.Robot.from_urdf(ROBOTS / "ur_description/urdf/ur5_robot.urdf", tip_link="ee_link")
    rep = compare(dharm.load("ur5"), urdf, samples=3)
    assert rep.geometry_same and not rep.causes
    same = compare(dharm.load("ur5"), dharm.load("ur5").to_dh("modified"), Q=[0.1] * 6, samples=3)
    assert same.same and "Q1" in same.labels


def test_compare_refuses_different_arms():
    with pytest.raises(dharm.InputError, match="one arm"):
        compare(dharm.load("ur5"), dharm.load("panda"))
    with pytest.raises(dharm.InputError, match="samples"):
        compare(dharm.load("ur5"), dharm.load("ur5"), samples=-1)
    with pytest.raises(dharm.ShapeError):
        compare(dharm.load("ur5"), dharm.load("ur5"), Q=[0.1, 0.2])


def test_compare_finds_the_base_and_tool_between_two_models():
    r = dharm.load("ur5")
    base = dharm.se3.pose([0.1, 0.2, 0.3], rpy=[0.1, 0.2, 0.3])
    tool = dharm.se3.pose([0, 0.02, 0.1], rpy=[0, 0.4, 1])
    moved = dharm.Robot.from_dh(r.dh.rows, base=base, tool=tool, qlim=r.qlim)
    rep = compare(r, moved, samples=3)
    assert rep.geometry_same and not rep.same and not rep.causes
    assert np.allclose(rep.base_offset, base, atol=1e-12) and np.allclose(
        rep.tool_offset, tool, atol=1e-12
    )
    assert "tool_offset xyz [0.000 20.000 100.000] mm" in str(rep)
    urdf = dharm.Robot.from_urdf(
        ROBOTS / "panda_description/urdf/panda.urdf", tip_link="panda_hand_tcp"
    )
    hand = compare(dharm.load("panda"), urdf, samples=3).tool_offset
    assert hand[2, 3] == pytest.approx(0.1034, abs=1e-9)  # the Panda hand's TCP, 103.4 mm out
