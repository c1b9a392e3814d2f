"""The `path:` field of a task file: segments (lines, arcs) read into one timed Path.

See `dharm.app.task` for the segment fields. Errors name the file, the path row and field.
"""

from __future__ import annotations

import numpy as np

from dharm.errors import DharmError
from dharm.io.fields import Where, read_choice, read_number, read_text, read_vector, shown
from dharm.motion.path import (
    PEAK_RATE,
    Path,
    arc,
    circle_through,
    concatenate,
    line,
    rotation_between,
)

SEGMENT_TYPES = ("line", "arc")
_SEGMENT_KEYS = ("type", "name", "to", "by", "via", "speed", "angular_speed", "duration", "timing")
#: A segment shorter than this [m] (or turning less [rad]) does not move.
_STILL = 1e-12


def read_path(rows, T_start, at: Where, length, angle, dt, timing, units, check=None) -> Path:
    """Return the timed path of segment rows starting at T_start (4, 4); SI factors given.

    `check(field, T_to, via)`, if given, sees each segment's target and via point [m]
    before the segment's samples are made (`dharm.app.task_scale.reach_check`).
    """
    if not isinstance(rows, list) or not rows:
        raise at.error("path", f"expected a non-empty list of segments, got {shown(rows)}")
    pieces, T = [], T_start
    for i, row in enumerate(rows):
        piece = _segment(row, i, T, at, length, angle, dt, timing, units, check)
        pieces.append(piece)
        T = piece.poses[-1]
    return concatenate(*pieces)


def _segment(row, i, T_from, at: Where, length, angle, dt, default_timing, units, check) -> Path:
    label = f"path row {i + 1}"
    if isinstance(row, dict) and isinstance(row.get("name"), str):
        label += f" ({row['name']})"
    if not isinstance(row, dict):
        raise at.error(
            label, f"expected a mapping such as {{type: line, to: …, speed: …}}, got {shown(row)}"
        )
    unknown = sorted(str(k) for k in set(row) - set(_SEGMENT_KEYS))
    if unknown:
        raise at.error(
            f"{label}, {unknown[0]}", f"unknown field; expected some of {list(_SEGMENT_KEYS)}"
        )
    if "type" not in row:
        raise at.error(f"{label}, type", f"missing (required): one of {list(SEGMENT_TYPES)}")
    kind = read_choice(row["type"], SEGMENT_TYPES, at, f"{label}, type")
    if "name" in row:
        read_text(row["name"], at, f"{label}, name")
    timing = read_choice(
        row.get("timing", default_timing), tuple(PEAK_RATE), at, f"{label}, timing"
    )
    if ("to" in row) == ("by" in row):
        which = "both" if "to" in row else "neither"
        raise at.error(f"{label}, to/by", f"expected exactly one of to and by, got {which}")
    if kind == "line" and "via" in row:
        raise at.error(f"{label}, via", "only an arc has a via point")
    if kind == "arc" and "via" not in row:
        raise at.error(f"{label}, via", "missing (required for an arc): a point [x, y, z]")

    key = "to" if "to" in row else "by"
    T_to = _target(row[key], T_from, key == "by", at, f"{label}, {key}", length, angle)
    via = None
    if kind == "arc":
        via = read_vector(row["via"], 3, at, f"{label}, via") * length
        if key == "by":
            via = T_from[:3, 3] + via
        try:
            distance = circle_through(T_from[:3, 3], via, T_to[:3, 3]).length
        except DharmError as exc:
            raise at.error(f"{label}, via", str(exc)) from None
    else:
        distance = float(np.linalg.norm(T_to[:3, 3] - T_from[:3, 3]))
    if check is not None:
        check(f"{label}, {key}", T_to, via)
    turn = float(np.linalg.norm(rotation_between(T_from[:3, :3], T_to[:3, :3])))
    duration = _duration(row, label, at, distance, turn, length, angle, timing, units)
    try:
        if kind == "arc":
            return arc(T_from, via, T_to, duration, dt=dt, timing=timing)
        return line(T_from, T_to, duration, dt=dt, timing=timing)
    except DharmError as exc:
        raise at.error(label, str(exc)) from None


def _target(spec, T_from, relative, at: Where, field, length, angle) -> np.ndarray:
    from dharm.se3 import pose

    if not isinstance(spec, dict) or not spec or set(spec) - {"xyz", "rpy"}:
        raise at.error(field, f"expected a mapping with keys xyz and/or rpy, got {shown(spec)}")
    T = np.array(T_from)
    if "xyz" in spec:
        xyz = read_vector(spec["xyz"], 3, at, f"{field}.xyz") * length
        T[:3, 3] = T_from[:3, 3] + xyz if relative else xyz
    if "rpy" in spec:
        R = pose(rpy=read_vector(spec["rpy"], 3, at, f"{field}.rpy") * angle)[:3, :3]
        T[:3, :3] = R @ T_from[:3, :3] if relative else R
    return T


def _duration(row, label, at: Where, distance, turn, length, angle, timing, units) -> float:
    # `units`: the file's (length, angle) unit names, for messages.
    if ("speed" in row) == ("duration" in row):
        which = "both" if "speed" in row else "neither"
        raise at.error(
            f"{label}, speed/duration", f"expected exactly one of speed and duration, got {which}"
        )
    if "duration" in row:
        if "angular_speed" in row:
            raise at.error(f"{label}, angular_speed", "only with speed, not with duration")
        d = read_number(row["duration"], at, f"{label}, duration")
        if d <= 0:
            raise at.error(
                f"{label}, duration", f"expected a positive time [s], got {row['duration']!r}"
            )
        return d
    speed = read_number(row["speed"], at, f"{label}, speed")
    if speed <= 0:
        raise at.error(
            f"{label}, speed", f"expected a positive speed [{units[0]}/s], got {row['speed']!r}"
        )
    time = distance / (speed * length)
    if "angular_speed" in row:
        w = read_number(row["angular_speed"], at, f"{label}, angular_speed")
        if w <= 0:
            raise at.error(
                f"{label}, angular_speed",
                f"expected a positive turning speed [{units[1]}/s], got {row['angular_speed']!r}",
            )
        time = max(time, turn / (w * angle))
    elif distance <= _STILL and turn > _STILL:
        raise at.error(f"{label}, speed", "the segment only turns: give angular_speed or duration")
    if time <= 0:
        raise at.error(f"{label}, speed", "the segment does not move: give a duration for a pause")
    return PEAK_RATE[timing] * time
