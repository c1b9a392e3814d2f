"""Model findings: a link that dwarfs the rest of the arm is named by its row."""

from __future__ import annotations

import pytest

import dharm
from _robots import ur5_table
from _vendor_arms import VENDOR


@pytest.mark.parametrize("row,col,value", [(1, 2, -3.02), (2, 2, -3.9225), (3, 1, 109.15)])
def test_scale_jump_named_by_row(row, col, value):
    t = ur5_table()
    t[row, col] = value
    found = [str(f) for f in dharm.Robot.from_dh(t).check()]
    field = "da"[col - 1]
    assert any(
        f.startswith(f"row {row + 1} (J{row + 1}) {field}") and "next-largest" in f for f in found
    ), found


@pytest.mark.parametrize("name", dharm.list_models())
def test_builtin_models_have_no_scale_jump(name):
    assert not [f for f in dharm.load(name).check() if "next-largest" in f.message]


@pytest.mark.parametrize("name", sorted(VENDOR))
def test_vendor_tables_with_long_wrist_offsets_have_no_scale_jump(name):
    # KR 6: d4 = 420 mm beside a3 = 35 mm; LR Mate: d1 = 330 mm: designs, not slips.
    assert not [f for f in VENDOR[name]().check() if "next-largest" in f.message]


def test_self_checks_pass_on_a_good_table():
    from dharm.diagnostics import self_checks

    checks = self_checks(dharm.Robot.from_dh(ur5_table()))
    assert [c.name for c in checks] == [
        "jacobian vs finite differences",
        "link transforms multiply to fk",
        "single-joint sweeps are circles",
    ]
    assert all(c.passed for c in checks)


def test_the_former_names_still_work():
    from dharm import diagnostics

    robot = dharm.Robot.from_dh(ur5_table())
    with pytest.warns(DeprecationWarning, match="self_checks"):
        old = diagnostics.verify(robot, samples=5)
    assert old == diagnostics.self_checks(robot, samples=5)
    assert isinstance(old[0], diagnostics.VerifyResult)
    assert diagnostics.check_robot(robot) == diagnostics.model_findings(robot) == robot.check()


def test_a_table_typed_wholly_in_millimetres_says_so_without_a_self_median():
    # ABB IRB 140 typed in mm into from_dh (metres): every length is "long", and the
    # finding said "352 m beside a median link length of 352 m", a median of itself.
    table = [[0, 352, 70, -90], [-90, 0, 360, 0], [0, 0, 0, -90], [0, 380, 0, 90]]
    texts = [str(f) for f in dharm.Robot.from_dh(table).check() if " m " in str(f)]
    assert texts and all("longer than any arm's link" in t for t in texts)
    assert "row 1 (J1) d: 352 m is longer than any arm's link" in texts[0]
