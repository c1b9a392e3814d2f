"""The one field parser of robot files and task files: numbers, vectors, text, units, poses.

Every reader takes the parsed value, a `Where` (which file, which error class) and the
field's name, and returns a checked Python or numpy value or raises the file's error
naming the file and the field, saying what was expected and what came. Messages stay
short whatever came: values are shown cut (`shown`), whole messages at `MAX_MESSAGE`.
"""

from __future__ import annotations

import math
import re

import numpy as np

from dharm.checks import MAX_LENGTH, shown
from dharm.errors import DharmError

__all__ = [
    "ANGLE_UNITS",
    "LENGTH_UNITS",
    "MAX_LENGTH",
    "MAX_MAGNITUDE",
    "MAX_MESSAGE",
    "Where",
    "read_choice",
    "read_fields",
    "read_number",
    "read_text",
    "read_transform",
    "read_units",
    "read_vector",
    "shown",
    "strict_float",
]

LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
#: Largest magnitude of a number in a file [the file's units]: 1e308 is no robot's size.
MAX_MAGNITUDE = 1e9
#: Longest error message [characters].
MAX_MESSAGE = 400

# A decimal number as URDF and XML Schema write it: no "1_0", "inf", "nan" or "0x10".
_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


class Where:
    """Names a file (or a dict's origin) in errors of class `error`."""

    def __init__(self, where, error: type[DharmError]):
        self.where = str(where)
        self.kind = error

    def error(self, field: str, message: str) -> DharmError:
        """Return the error for `field` (raise it); the message is cut to MAX_MESSAGE."""
        text = f"{self.where}: {field}: {message}"
        if len(text) > MAX_MESSAGE:
            text = text[: MAX_MESSAGE - 1] + "…"
        return self.kind(text)


def read_fields(data, at: Where, keys, required=()) -> dict:
    """Return a file's parsed document `data` if it is a mapping of fields, each one of
    `keys` and every one of `required` present.

    Unknown fields are named, all of them (sorted); the message lists `keys` in their order.
    """
    if not isinstance(data, dict):
        raise at.error("document", f"expected a mapping of fields, got {type(data).__name__}")
    unknown = sorted(str(k) for k in set(data) - set(keys))
    if unknown:
        raise at.error(", ".join(unknown), f"unknown field; expected some of {list(keys)}")
    for key in required:
        if key not in data:
            raise at.error(key, "missing (required)")
    return data


def read_number(value, at: Where, field: str, *, bound: float | None = MAX_MAGNITUDE) -> float:
    """Return `value` as a float: a finite int or float (not a bool), |x| ≤ bound."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise at.error(field, f"expected a number, got {shown(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise at.error(
            field, "expected a finite number, got an integer beyond the float range"
        ) from None
    if not math.isfinite(x):
        raise at.error(field, f"expected a finite number, got {x}")
    if bound is not None and abs(x) > bound:
        raise at.error(field, f"expected a number of magnitude at most {bound:g}, got {x:g}")
    return x


def read_vector(value, n: int, at: Where, field: str, **options) -> np.ndarray:
    """Return a list of `n` numbers as an array (n,); options go to `read_number`."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise at.error(field, f"expected a list of {n} numbers, got {shown(value)}")
    return np.array([read_number(v, at, f"{field}[{i}]", **options) for i, v in enumerate(value)])


def read_text(value, at: Where, field: str) -> str:
    """Return `value` if it is text."""
    if not isinstance(value, str):
        raise at.error(field, f"expected text, got {shown(value)}")
    return value


def read_choice(value, options, at: Where, field: str) -> str:
    """Return `value` if it is one of the strings `options`."""
    if not isinstance(value, str) or value not in options:
        raise at.error(field, f"expected one of {list(options)}, got {shown(value)}")
    return value


def read_units(units, at: Where) -> tuple[float, float]:
    """Return (metres per length unit, radians per angle unit) of a ``units`` mapping."""
    if not isinstance(units, dict) or set(units) != {"length", "angle"}:
        raise at.error("units", f"expected {{length: m|mm, angle: rad|deg}}, got {shown(units)}")
    length = read_choice(units["length"], tuple(LENGTH_UNITS), at, "units.length")
    angle = read_choice(units["angle"], tuple(ANGLE_UNITS), at, "units.angle")
    return LENGTH_UNITS[length], ANGLE_UNITS[angle]


def read_transform(value, at: Where, field: str, length: float, angle: float) -> np.ndarray:
    """Return the pose (4, 4) [m] of ``{xyz: [x, y, z], rpy: [r, p, y]}`` (either key optional).

    `length` and `angle` convert the file's units to metres and radians.
    """
    from dharm.se3 import pose

    if not isinstance(value, dict) or not value or set(value) - {"xyz", "rpy"}:
        raise at.error(field, f"expected a mapping with keys xyz and/or rpy, got {shown(value)}")
    xyz = read_vector(value.get("xyz", [0, 0, 0]), 3, at, f"{field}.xyz") * length
    rpy = read_vector(value.get("rpy", [0, 0, 0]), 3, at, f"{field}.rpy") * angle
    return pose(xyz, rpy=rpy)


def strict_float(text) -> float | None:
    """Return the decimal number `text` spells ("0.1", "-2e-3"), or None for anything else.

    Python's float() also takes "1_0" (ten), "inf", "nan" and surrounding blanks, none of
    which a URDF number is.
    """
    if not isinstance(text, str) or not _DECIMAL.fullmatch(text):
        return None
    x = float(text)
    return x if math.isfinite(x) else None
