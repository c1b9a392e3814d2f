"""A recorded joint trajectory (CSV) read for `dharm.learn.from_log`, its units checked.

A header names the columns: ``q_<joint>`` (dharm's trajectory CSV) or ``<joint>``;
without a header the file holds exactly n columns, one per joint. Values are SI
(rad, m) unless ``degrees=True`` (revolute columns in degrees). A log whose values
mostly lie outside the joint limits, past a full turn, but inside them when read as
degrees is refused with that hint, rather than filtered down to nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dharm.checks import shown
from dharm.errors import InputError

#: Share of rows outside the limits from which a log is suspect (then checked as degrees).
SUSPECT = 0.5


def read_log(path, robot, *, degrees: bool = False) -> np.ndarray:
    """Return the joint columns of the CSV at `path` as (rows, n) [rad, m].

    Raises:
        InputError: unreadable file, a column missing from the header, a wrong count
            of bare columns, a non-number or non-finite value, or values that look
            like degrees while `degrees` is false (naming the share and a joint).
    """
    p = Path(path)
    try:
        first = p.read_text(encoding="utf-8").splitlines()[:1]
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: expected a readable CSV file of joint values, got {exc}") from None
    tokens = [t.strip() for t in first[0].split(",")] if first else []
    try:
        [float(t) for t in tokens]
        header = None
    except ValueError:
        header = tokens
    try:
        data = np.loadtxt(p, delimiter=",", skiprows=0 if header is None else 1, ndmin=2)
    except ValueError as exc:
        raise InputError(f"{p}: expected numbers in every row, got {shown(str(exc))}") from None
    if header is None:
        if data.shape[1] != robot.n:
            raise InputError(
                f"{p}: expected {robot.n} columns (one per joint of {robot.name}) or a header "
                f"naming them, got {data.shape[1]} columns"
            )
        raw = data
    else:
        raw = data[:, [_column(p, header, j, robot) for j in robot.joint_names]]
    if not np.isfinite(raw).all():
        r = int(np.argwhere(~np.isfinite(raw))[0, 0])
        raise InputError(f"{p}: row {r + 1}: expected finite joint values, got {raw[r].tolist()}")
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    if degrees:
        raw = np.where(revolute, np.radians(raw), raw)
    else:
        _refuse_degrees(p, robot, raw, revolute)
    return raw


def _column(p, header, joint, robot) -> int:
    for name in (f"q_{joint}", joint):
        if name in header:
            return header.index(name)
    raise InputError(
        f"{p}: expected a column q_{joint} or {joint} in the header (one per joint of "
        f"{robot.name}: {', '.join(robot.joint_names)}), got {shown(header)}"
    )


def _refuse_degrees(p, robot, raw, revolute) -> None:
    # Most rows outside the limits, revolute values past a full turn, and inside the
    # limits once read as degrees: a log in degrees, which the limit filter would
    # empty without a word.
    if not len(raw) or not revolute.any():
        return
    inside = robot.within_limits(raw)
    if inside.mean() >= SUSPECT:
        return
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    past = ((raw < lo) | (raw > hi)) & (np.abs(raw) > 2 * np.pi) & revolute
    as_degrees = robot.within_limits(np.where(revolute, np.radians(raw), raw))
    if not past.any() or as_degrees.mean() < 0.95:
        return
    worst = int(np.argmax(past.sum(axis=0)))
    raise InputError(
        f"{p}: {int((~inside).sum())} of {len(raw)} rows are outside the joint limits in "
        f"radians (column {robot.joint_names[worst]} reaches {np.abs(raw[:, worst]).max():.4g}, "
        f"limits [{lo[worst]:.4g}, {hi[worst]:.4g}] rad), and inside them read as degrees: "
        "pass degrees=True or convert the log to radians"
    )
