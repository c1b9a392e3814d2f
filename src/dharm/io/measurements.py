"""Calibration data files: CSV of joint readings and measured tool positions or poses.

One header line names the columns, then one line per pose; lines starting with ``#``
and blank lines are skipped. Columns, in any order:

- joint readings: the robot's joint names (``J1 … J6``) or ``q1 … qn`` [rad, or deg with
  `degrees=True`; prismatic joints m];
- a position: ``x y z`` [m, or mm with `mm=True`];
- an orientation: ``qx qy qz qw`` (a unit quaternion, scalar last).

`dharm calibrate identify` needs joints and x y z (and optionally the quaternion);
`dharm calibrate tcp` needs flange poses (x y z qx qy qz qw) or joint readings, from which
the flange poses follow by FK.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dharm.errors import DataFileError

POSITION = ("x", "y", "z")
QUATERNION = ("qx", "qy", "qz", "qw")


@dataclass(frozen=True)
class Measurements:
    """What a data file held: `Q` (m, n) [rad, m] or None, `positions` (m, 3) [m] or None,
    `poses` (m, 4, 4) or None (when a quaternion was given with the position)."""

    Q: np.ndarray | None
    positions: np.ndarray | None
    poses: np.ndarray | None

    def __len__(self) -> int:
        for a in (self.Q, self.positions):
            if a is not None:
                return len(a)
        return 0


def read_measurements(path, robot, *, degrees: bool = False, mm: bool = False) -> Measurements:
    """Return the measurements in the CSV file `path` for `robot` (see the module docstring).

    Raises DataFileError naming the file, the line and the column of what is wrong.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(f"{p}: cannot read the data file ({exc})") from None
    lines = [
        (i + 1, line)
        for i, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise DataFileError(f"{p}: expected a header line and one line per pose, got an empty file")
    header_no, header = lines[0]
    names = [c.strip() for c in next(csv.reader([header]))]
    lower = [c.lower() for c in names]
    if len(set(lower)) != len(lower):
        raise DataFileError(f"{p}, line {header_no}: column names repeat: {names}")
    joints = _joint_columns(p, header_no, names, lower, robot)
    known = (
        set(POSITION)
        | set(QUATERNION)
        | {c.lower() for c in robot.joint_names}
        | {f"q{i + 1}" for i in range(robot.n)}
    )
    unknown = [names[i] for i, c in enumerate(lower) if c not in known]
    if unknown:
        raise DataFileError(
            f"{p}, line {header_no}: unknown columns {unknown}; expected joint names "
            f"{list(robot.joint_names)} (or q1…q{robot.n}), x y z, qx qy qz qw"
        )
    for group in (POSITION, QUATERNION):
        present = [c for c in group if c in lower]
        if present and len(present) != len(group):
            raise DataFileError(
                f"{p}, line {header_no}: expected all of {' '.join(group)}, got only {present}"
            )
    rows = []
    for no, line in lines[1:]:
        cells = next(csv.reader([line]))
        if len(cells) != len(names):
            raise DataFileError(
                f"{p}, line {no}: expected {len(names)} values ({', '.join(names)}), got {len(cells)}"
            )
        row = []
        for c, cell in enumerate(cells):
            try:
                v = float(cell)
            except ValueError:
                raise DataFileError(
                    f"{p}, line {no}, column {names[c]}: expected a number, got {cell.strip()!r}"
                ) from None
            if not np.isfinite(v):
                raise DataFileError(
                    f"{p}, line {no}, column {names[c]}: expected a finite number, got {cell.strip()}"
                )
            row.append(v)
        rows.append(row)
    if not rows:
        raise DataFileError(f"{p}: expected one line per pose after the header, got none")
    data = np.array(rows)
    Q = None
    if joints is not None:
        Q = data[:, joints]
        if degrees:
            revolute = np.array([t == "revolute" for t in robot.joint_types])
            Q = np.where(revolute, np.radians(Q), Q)
    positions = poses = None
    if "x" in lower:
        positions = data[:, [lower.index(c) for c in POSITION]] * (1e-3 if mm else 1.0)
    if "qx" in lower:
        if positions is None:
            raise DataFileError(
                f"{p}, line {header_no}: a quaternion needs the position x y z beside it"
            )
        quat = data[:, [lower.index(c) for c in QUATERNION]]
        norm = np.linalg.norm(quat, axis=1)
        bad = np.flatnonzero(np.abs(norm - 1) > 1e-3)
        if bad.size:
            raise DataFileError(
                f"{p}, line {lines[1 + bad[0]][0]}: expected a unit quaternion qx qy qz qw, got norm {norm[bad[0]]:.6g}"
            )
        from dharm.se3 import pose

        poses = pose(positions, quat=quat / norm[:, None])
    return Measurements(Q, positions, poses)


def _joint_columns(p, no, names, lower, robot):
    by_name = [c.lower() for c in robot.joint_names]
    by_index = [f"q{i + 1}" for i in range(robot.n)]
    for scheme in (by_name, by_index):
        present = [c for c in scheme if c in lower]
        if present:
            if len(present) != robot.n:
                missing = [
                    names_
                    for names_, c in zip(robot.joint_names, scheme, strict=True)
                    if c not in lower
                ]
                raise DataFileError(
                    f"{p}, line {no}: joint columns for {robot.name} missing: {missing}"
                )
            return [lower.index(c) for c in scheme]
    return None
