"""The YAML/JSON robot file: a DH table with declared units (see DESIGN.md, "Robot files").

Errors name the file, the field and the row, say what was expected, and change nothing.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from dharm.errors import DharmError, RobotFileError
from dharm.io.fields import (
    ANGLE_UNITS,
    LENGTH_UNITS,
    MAX_LENGTH,
    Where,
    read_choice,
    read_fields,
    read_number,
    read_text,
    read_transform,
    read_units,
    read_vector,
    shown,
)
from dharm.robot import DEFAULT_SPEED, PRISMATIC, REVOLUTE, Robot

__all__ = ["ANGLE_UNITS", "LENGTH_UNITS", "read_robot_file", "robot_from_dict", "robot_to_dict"]

_JOINT_KEYS = {"type", "theta", "d", "a", "alpha", "limits", "name", "direction", "speed"}
_TOP_KEYS = {
    "name",
    "description",
    "source",
    "convention",
    "units",
    "joints",
    "base",
    "tool",
    "singularity",
}


def read_robot_file(path) -> Robot:
    """Return the robot described by a .yaml/.yml/.json robot file."""
    from dharm.io.document import read_document

    data = read_document(path, RobotFileError)
    return robot_from_dict(data, Where(str(Path(path)), RobotFileError))


def _length(value, where: Where, field: str, unit: float) -> float:
    x = read_number(value, where, field) * unit
    if abs(x) > MAX_LENGTH:
        raise where.error(
            field, f"{x:g} m is no robot's size: expected at most {MAX_LENGTH:g} m in magnitude"
        )
    return x


def _transform(value, where: Where, field: str, length: float, angle: float) -> np.ndarray:
    if value is None or value == {}:
        return np.eye(4)
    T = read_transform(value, where, field, length, angle)
    if np.abs(T[:3, 3]).max() > MAX_LENGTH:
        raise where.error(
            f"{field}.xyz", f"no robot's size: expected at most {MAX_LENGTH:g} m in magnitude"
        )
    return T


def robot_from_dict(data, where: Where) -> Robot:
    """Return the robot of a parsed robot file; `where` names the file in errors."""
    read_fields(data, where, sorted(_TOP_KEYS), required=("convention", "units", "joints"))
    convention = read_choice(data["convention"], ("standard", "modified"), where, "convention")
    length, angle = read_units(data["units"], where)
    joints = data["joints"]
    if not isinstance(joints, list) or not joints:
        raise where.error("joints", f"expected a non-empty list of joint rows, got {shown(joints)}")

    rows, types, qlim, speeds, dirs, names = [], [], [], [], [], []
    for i, row in enumerate(joints):
        at = f"joints row {i + 1}"
        if not isinstance(row, dict):
            raise where.error(
                at,
                f"expected a mapping such as {{type: revolute, theta: 0, d: 0, a: 0, alpha: 0, limits: [lo, hi]}}, got {shown(row)}",
            )
        unknown = set(row) - _JOINT_KEYS
        if unknown:
            raise where.error(
                f"{at}, {sorted(map(str, unknown))[0]}",
                f"unknown field; expected some of {sorted(_JOINT_KEYS)}",
            )
        kind = read_choice(row.get("type", REVOLUTE), (REVOLUTE, PRISMATIC), where, f"{at}, type")
        for key in ("theta", "d", "a", "alpha", "limits"):
            if key not in row:
                raise where.error(f"{at}, {key}", "missing (required)")
        theta = read_number(row["theta"], where, f"{at}, theta") * angle
        alpha = read_number(row["alpha"], where, f"{at}, alpha") * angle
        d, a = (_length(row[k], where, f"{at}, {k}", length) for k in ("d", "a"))
        rows.append([theta, d, a, alpha])
        motion_unit = angle if kind == REVOLUTE else length
        lim = read_vector(row["limits"], 2, where, f"{at}, limits") * motion_unit
        if lim[0] > lim[1]:
            raise where.error(
                f"{at}, limits", f"expected [lower, upper] with lower ≤ upper, got {row['limits']}"
            )
        qlim.append(lim)
        speed = row.get("speed")
        if speed is None:
            speeds.append(DEFAULT_SPEED[kind])
        else:
            s = read_number(speed, where, f"{at}, speed")
            if s <= 0:
                raise where.error(f"{at}, speed", f"expected a positive speed, got {speed!r}")
            speeds.append(s * motion_unit)
        direction = row.get("direction", 1)
        if direction not in (1, -1) or isinstance(direction, bool):
            raise where.error(f"{at}, direction", f"expected 1 or -1, got {shown(direction)}")
        dirs.append(float(direction))
        name = row.get("name", f"J{i + 1}")
        if not isinstance(name, str) or not name:
            raise where.error(f"{at}, name", f"expected a joint name, got {shown(name)}")
        if name in names:
            raise where.error(
                f"{at}, name",
                f"expected a distinct joint name, got {name!r} again (row {names.index(name) + 1})",
            )
        names.append(name)
        types.append(kind)

    base = _transform(data.get("base"), where, "base", length, angle)
    tool = _transform(data.get("tool"), where, "tool", length, angle)
    watched = _watched(data.get("singularity"), names, where)
    text = {}
    for key in ("name", "description", "source"):
        text[key] = read_text(data.get(key, ""), where, key)
    try:
        return Robot.from_dh(
            rows,
            convention=convention,
            joint_types=types,
            qlim=qlim,
            qd_max=speeds,
            directions=dirs,
            names=names,
            base=base,
            tool=tool,
            name=text["name"] or Path(where.where).stem,
            watched=watched,
            description=text["description"],
            source=text["source"],
        )
    except DharmError as exc:
        raise where.error("model", str(exc)) from None


def _watched(section, names, where: Where):
    if section is None:
        return None  # found from the geometry
    if not isinstance(section, dict) or set(section) - {"pairs"}:
        raise where.error("singularity", f"expected {{pairs: [[J4, J6], …]}}, got {shown(section)}")
    groups = section.get("pairs") or []
    if not isinstance(groups, list):
        raise where.error(
            "singularity.pairs", f"expected a list of joint-name lists, got {shown(groups)}"
        )
    out = []
    for i, g in enumerate(groups):
        if not isinstance(g, list) or len(g) < 2 or any(j not in names for j in g):
            raise where.error(
                f"singularity.pairs row {i + 1}",
                f"expected ≥ 2 joint names from {names}, got {shown(g)}",
            )
        out.append(tuple(g))
    return tuple(out)


def robot_to_dict(robot: Robot) -> dict:
    """Return the robot-file mapping of a DH robot, in metres and degrees."""
    from dharm.se3 import as_xyz_rpy

    if robot.dh is None:
        raise RobotFileError(
            f"{robot.name}: a robot file holds a DH table, and this robot came from a URDF chain; save it as .urdf"
        )
    rad = math.pi / 180.0
    joints = []
    for i, name in enumerate(robot.joint_names):
        theta, d, a, alpha = robot.dh.rows[i]
        motion = rad if robot.joint_types[i] == REVOLUTE else 1.0
        row = {
            "name": name,
            "type": robot.joint_types[i],
            "theta": _clean(theta, rad),
            "d": _clean(d, 1.0),
            "a": _clean(a, 1.0),
            "alpha": _clean(alpha, rad),
            "limits": [_clean(v, motion) for v in robot.qlim[i]],
            "speed": _clean(robot.qd_max[i], motion),
        }
        if robot.directions[i] < 0:
            row["direction"] = -1
        joints.append(row)

    def frame(T):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Gimbal lock detected")
            xyz, rpy = as_xyz_rpy(T)
        return {"xyz": [_clean(v, 1.0) for v in xyz], "rpy": _clean_rpy(rpy)}

    data = {
        "name": robot.name,
        "description": robot.description,
        "source": robot.source,
        "convention": robot.dh.convention.value,
        "units": {"length": "m", "angle": "deg"},
        "joints": joints,
        "base": frame(robot.base),
        "tool": frame(robot.tool),
    }
    # Only declared pairs are written: pairs found from the geometry are found again on load.
    if robot.watched_declared is not None:
        data["singularity"] = {"pairs": [list(g) for g in robot.watched_declared]}
    return data


def _clean(x_si, unit: float) -> float:
    """Return the shortest decimal v with v · unit == x_si exactly (what the loader computes).

    A 250° limit is stored as 250 · π/180 rad; dividing back gives 250.00000000000003,
    while 250 reloads to the very same radians. Falls back to x_si / unit.
    """
    x = float(x_si)
    v = x / unit
    for digits in range(1, 18):
        c = float(f"{v:.{digits}g}")
        if c * unit == x:
            return _plain(c)
    return _plain(v)


def _clean_rpy(rpy) -> list:
    """Return rpy [deg] with the fewest digits whose rotation equals that of `rpy` [rad].

    An rpy read back from a matrix is not the file's 45° to the last bit, so "equal"
    is to rounding (2 ulp of 1), well inside what any pose comparison resolves.
    """
    from dharm.se3 import pose

    R = pose(rpy=rpy)[:3, :3]
    deg = np.degrees(np.asarray(rpy, dtype=np.float64))
    for digits in range(1, 18):
        c = [float(f"{v:.{digits}g}") for v in deg]
        if np.abs(pose(rpy=np.radians(c))[:3, :3] - R).max() <= 4.5e-16:
            return [_plain(v) for v in c]
    return [_plain(float(v)) for v in deg]


def _plain(v: float):
    # 90 rather than 90.0, and never -0.0, in the file.
    return int(v) if v.is_integer() and abs(v) < 1e15 else v + 0.0


def write_robot_file(robot: Robot, path) -> None:
    """Write a DH robot to a .yaml/.yml/.json robot file."""
    p = Path(path)
    data = robot_to_dict(robot)
    if p.suffix.lower() == ".json":
        text = json.dumps(data, indent=2, ensure_ascii=False)  # "→", "°" as written
    else:
        import yaml

        text = yaml.safe_dump(
            data, sort_keys=False, default_flow_style=None, width=120, allow_unicode=True
        )
    from dharm.io.atomic import write_text

    write_text(p, text, error=RobotFileError)
