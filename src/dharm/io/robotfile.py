"""The YAML/JSON robot file: a DH table with declared units (see DESIGN.md, "Robot files").

Errors name the file, the field and the row, say what was expected, and change nothing.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from dharm.errors import DharmError, RobotFileError
from dharm.robot import DEFAULT_SPEED, PRISMATIC, REVOLUTE, Robot

LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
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


class _Where:
    """Builds error messages that name the file and the field."""

    def __init__(self, path: str):
        self.path = path

    def error(self, field: str, message: str) -> RobotFileError:
        return RobotFileError(f"{self.path}: {field}: {message}")


def read_robot_file(path) -> Robot:
    """Return the robot described by a .yaml/.yml/.json robot file."""
    from dharm.io.document import read_document

    data = read_document(path, RobotFileError)
    return robot_from_dict(data, _Where(str(Path(path))))


def _number(value, where: _Where, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise where.error(field, f"expected a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        shown = value if isinstance(value, float) else "an integer beyond the float range"
        raise where.error(field, f"expected a finite number, got {shown}")
    return x


def _vector(value, n: int, where: _Where, field: str) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise where.error(field, f"expected a list of {n} numbers, got {value!r}")
    return np.array([_number(v, where, f"{field}[{i}]") for i, v in enumerate(value)])


def _transform(value, where: _Where, field: str, length: float, angle: float) -> np.ndarray:
    from dharm.se3 import pose

    if value is None:
        return np.eye(4)
    if not isinstance(value, dict) or set(value) - {"xyz", "rpy"}:
        raise where.error(field, f"expected a mapping with keys xyz and rpy, got {value!r}")
    xyz = _vector(value.get("xyz", [0, 0, 0]), 3, where, f"{field}.xyz") * length
    rpy = _vector(value.get("rpy", [0, 0, 0]), 3, where, f"{field}.rpy") * angle
    return pose(xyz, rpy=rpy)


def robot_from_dict(data, where: _Where) -> Robot:
    """Return the robot of a parsed robot file; `where` names the file in errors."""
    if not isinstance(data, dict):
        raise where.error("document", f"expected a mapping of fields, got {type(data).__name__}")
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise where.error(
            ", ".join(sorted(map(str, unknown))),
            f"unknown field; expected some of {sorted(_TOP_KEYS)}",
        )
    for key in ("convention", "units", "joints"):
        if key not in data:
            raise where.error(key, "missing (required)")
    convention = data["convention"]
    if convention not in ("standard", "modified"):
        raise where.error("convention", f"expected 'standard' or 'modified', got {convention!r}")
    units = data["units"]
    if not isinstance(units, dict) or set(units) != {"length", "angle"}:
        raise where.error("units", f"expected {{length: m|mm, angle: rad|deg}}, got {units!r}")
    if not isinstance(units["length"], str) or units["length"] not in LENGTH_UNITS:
        raise where.error(
            "units.length", f"expected one of {list(LENGTH_UNITS)}, got {units['length']!r}"
        )
    if not isinstance(units["angle"], str) or units["angle"] not in ANGLE_UNITS:
        raise where.error(
            "units.angle", f"expected one of {list(ANGLE_UNITS)}, got {units['angle']!r}"
        )
    length, angle = LENGTH_UNITS[units["length"]], ANGLE_UNITS[units["angle"]]
    joints = data["joints"]
    if not isinstance(joints, list) or not joints:
        raise where.error("joints", f"expected a non-empty list of joint rows, got {joints!r}")

    rows, types, qlim, speeds, dirs, names = [], [], [], [], [], []
    for i, row in enumerate(joints):
        at = f"joints row {i + 1}"
        if not isinstance(row, dict):
            raise where.error(
                at,
                f"expected a mapping such as {{type: revolute, theta: 0, d: 0, a: 0, alpha: 0, limits: [lo, hi]}}, got {row!r}",
            )
        unknown = set(row) - _JOINT_KEYS
        if unknown:
            raise where.error(
                f"{at}, {sorted(map(str, unknown))[0]}",
                f"unknown field; expected some of {sorted(_JOINT_KEYS)}",
            )
        kind = row.get("type", REVOLUTE)
        if kind not in (REVOLUTE, PRISMATIC):
            raise where.error(f"{at}, type", f"expected 'revolute' or 'prismatic', got {kind!r}")
        for key in ("theta", "d", "a", "alpha", "limits"):
            if key not in row:
                raise where.error(f"{at}, {key}", "missing (required)")
        theta, d, a, alpha = (
            _number(row[k], where, f"{at}, {k}") for k in ("theta", "d", "a", "alpha")
        )
        rows.append([theta * angle, d * length, a * length, alpha * angle])
        motion_unit = angle if kind == REVOLUTE else length
        lim = _vector(row["limits"], 2, where, f"{at}, limits") * motion_unit
        if lim[0] > lim[1]:
            raise where.error(
                f"{at}, limits", f"expected [lower, upper] with lower ≤ upper, got {row['limits']}"
            )
        qlim.append(lim)
        speed = row.get("speed")
        if speed is None:
            speeds.append(DEFAULT_SPEED[kind])
        else:
            s = _number(speed, where, f"{at}, speed")
            if s <= 0:
                raise where.error(f"{at}, speed", f"expected a positive speed, got {speed!r}")
            speeds.append(s * motion_unit)
        direction = row.get("direction", 1)
        if direction not in (1, -1) or isinstance(direction, bool):
            raise where.error(f"{at}, direction", f"expected 1 or -1, got {direction!r}")
        dirs.append(float(direction))
        name = row.get("name", f"J{i + 1}")
        if not isinstance(name, str) or not name:
            raise where.error(f"{at}, name", f"expected a joint name, got {name!r}")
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
        value = data.get(key, "")
        if not isinstance(value, str):
            raise where.error(key, f"expected text, got {value!r}")
        text[key] = value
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
            name=text["name"] or Path(where.path).stem,
            watched=watched,
            description=text["description"],
            source=text["source"],
        )
    except DharmError as exc:
        raise where.error("model", str(exc)) from None


def _watched(section, names, where: _Where):
    if section is None:
        return ()
    if not isinstance(section, dict) or set(section) - {"pairs"}:
        raise where.error("singularity", f"expected {{pairs: [[J4, J6], …]}}, got {section!r}")
    groups = section.get("pairs") or []
    if not isinstance(groups, list):
        raise where.error(
            "singularity.pairs", f"expected a list of joint-name lists, got {groups!r}"
        )
    out = []
    for i, g in enumerate(groups):
        if not isinstance(g, list) or len(g) < 2 or any(j not in names for j in g):
            raise where.error(
                f"singularity.pairs row {i + 1}",
                f"expected ≥ 2 joint names from {names}, got {g!r}",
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
    deg = 180.0 / math.pi
    joints = []
    for i, name in enumerate(robot.joint_names):
        theta, d, a, alpha = robot.dh.rows[i]
        motion = deg if robot.joint_types[i] == REVOLUTE else 1.0
        row = {
            "name": name,
            "type": robot.joint_types[i],
            "theta": float(theta * deg),
            "d": float(d),
            "a": float(a),
            "alpha": float(alpha * deg),
            "limits": [float(v * motion) for v in robot.qlim[i]],
            "speed": float(robot.qd_max[i] * motion),
        }
        if robot.directions[i] < 0:
            row["direction"] = -1
        joints.append(row)

    def frame(T):
        xyz, rpy = as_xyz_rpy(T, degrees=True)
        return {"xyz": xyz.tolist(), "rpy": rpy.tolist()}

    return {
        "name": robot.name,
        "description": robot.description,
        "source": robot.source,
        "convention": robot.dh.convention.value,
        "units": {"length": "m", "angle": "deg"},
        "joints": joints,
        "base": frame(robot.base),
        "tool": frame(robot.tool),
        "singularity": {"pairs": [list(g) for g in robot.watched]},
    }


def write_robot_file(robot: Robot, path) -> None:
    """Write a DH robot to a .yaml/.yml/.json robot file."""
    p = Path(path)
    data = robot_to_dict(robot)
    if p.suffix.lower() == ".json":
        text = json.dumps(data, indent=2)
    else:
        import yaml

        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)
    from dharm.io.atomic import write_text

    write_text(p, text, error=RobotFileError)
