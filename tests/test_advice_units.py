"""Advice that names a task-file setting gives it in the file's own length unit.

A task file reads `max_pos_error` and `max_deviation` in its declared unit; the advice
used to print only metres ("allow `max_pos_error: 0.000496` [m]"), which pasted into a
file in mm asks for a thousand times less. The arm is PR2's left arm (example-robot-data,
a URDF no other test checks), whose guarded tracking lags about 0.5 mm on this line.
"""

from __future__ import annotations

import re

from _vendor_arms import ROBOTS_DIR
from dharm.app.pipeline import run_check
from dharm.app.task import task_from_dict

PR2 = ROBOTS_DIR / "pr2_description" / "urdf" / "pr2.urdf"
TASK = {
    "name": "pr2_reach",
    "robot": str(PR2),
    "base_link": "torso_lift_link",
    "tip_link": "l_gripper_palm_link",
    "units": {"length": "mm", "angle": "deg"},
    "start": [30, 20, 40, -60, 20, -40, 0],
    "servo_period": 0.01,
    "path": [{"type": "line", "by": {"xyz": [100, 0, 0]}, "speed": 100}],
}


def test_the_advised_tolerance_pasted_into_the_file_makes_the_criterion_hold():
    first = run_check(task_from_dict(dict(TASK), where="pr2"))
    assert "position_error" in {c.name for c in first.judgement.failing}
    (text,) = [a.text for a in first.advice if "max_pos_error" in a.text]
    mm = float(re.search(r"`max_pos_error: ([0-9.e+-]+)` in a task file in mm", text)[1])
    m = float(re.search(r"`max_pos_error: ([0-9.e+-]+)` in m", text)[1])
    assert abs(mm - 1e3 * m) <= 1e-3 * mm
    second = run_check(task_from_dict({**TASK, "max_pos_error": mm}, where="pr2"))
    assert "position_error" not in {c.name for c in second.judgement.failing}
