"""A task file's lengths checked against the arm before any path is built or solved.

A file in millimetres that declares metres puts its targets kilometres away (and a
file in metres declaring millimetres moves the tool a fraction of a millimetre): both
used to surface only after the whole check ran, as "leaves the workspace". These
checks run as the file is read and name the field and the unit it probably meant.
"""

from __future__ import annotations

import numpy as np

from dharm.io.fields import Where

#: A target this far beyond the arm's reach (a share of it) is out of reach [-].
MARGIN = 0.05
#: A tool this many times longer than the arm itself cannot be meant [-].
TOOL_FACTOR = 2.0
#: A task in mm whose path travels less than this [m], all of its lengths below 1, is
#: taken for a task in metres.
TINY_TRAVEL = 1e-3


def _hint(unit: str, distance: float, bound: float) -> str:
    if unit == "m" and distance / 1000 <= bound:
        return (
            ": the numbers look like millimetres, and the file declares units: {length: m}; "
            "declare {length: mm}?"
        )
    return f": check the lengths' unit (the file declares units: {{length: {unit}}})"


def check_tool(robot, arm_reach: float, at: Where, unit: str) -> None:
    """Refuse a tool (already on `robot`) more than TOOL_FACTOR times the arm's reach [m]."""
    offset = float(np.linalg.norm(robot.tool[:3, 3]))
    if offset > TOOL_FACTOR * arm_reach:
        raise at.error(
            "tool",
            f"the tool's origin is {offset:.4g} m from the flange, {offset / arm_reach:.3g} "
            f"times the reach of {robot.name} ({arm_reach:.4g} m)" + _hint(unit, offset, arm_reach),
        )


def reach_check(robot, at: Where, unit: str):
    """Return check(field, T_to, via) raising when a segment's target or via point is out of reach.

    Out of reach: farther from the arm's first joint than its reach (with the tool) by
    more than MARGIN of it. Called by `dharm.app.task_path.read_path` for each segment
    before the segment's samples are made.
    """
    origin = robot.F[0][:3, 3]
    bound = robot.reach

    def check(field: str, T_to: np.ndarray, via) -> None:
        for what, p in (("target", T_to[:3, 3]), ("via point", via)):
            if p is None:
                continue
            d = float(np.linalg.norm(np.asarray(p) - origin))
            if d > bound * (1 + MARGIN):
                raise at.error(
                    field,
                    f"the {what} is {d:.4g} m from the first joint of {robot.name}, beyond its "
                    f"reach of {bound:.4g} m (with the tool)" + _hint(unit, d, bound),
                )

    return check


def check_travel(path, rows, robot, at: Where, unit: str) -> None:
    """Refuse a task in mm whose path barely moves and whose lengths all look like metres."""
    if unit != "mm":
        return
    p = path.poses[:, :3, 3]
    travel = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    if travel >= TINY_TRAVEL:
        return
    numbers = []
    for row in rows:
        for key in ("to", "by"):
            numbers += list(row.get(key, {}).get("xyz", []))
        numbers += list(row.get("via", []))
    if not numbers or max(abs(float(x)) for x in numbers) >= 1:
        return
    raise at.error(
        "path",
        f"the path moves the tool {travel * 1e3:.3g} mm in all, with every length below 1: "
        f"the numbers look like metres, and the file declares units: {{length: mm}} "
        f"(the reach of {robot.name} is {robot.reach * 1e3:.4g} mm); declare {{length: m}}?",
    )
