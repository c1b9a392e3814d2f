"""Field readers for task files: numbers, vectors, choices, errors that name the field."""

from __future__ import annotations

import math

import numpy as np

from dharm.errors import TaskFileError


class Where:
    """Builds TaskFileError messages that name the file and the field."""

    def __init__(self, where):
        self.where = str(where)

    def error(self, field: str, message: str) -> TaskFileError:
        """Return the error for `field` (raise it)."""
        return TaskFileError(f"{self.where}: {field}: {message}")


def read_number(value, at: Where, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise at.error(field, f"expected a number, got {value!r}")
    if not math.isfinite(value):
        raise at.error(field, f"expected a finite number, got {value!r}")
    return float(value)


def read_vector(value, n: int, at: Where, field: str) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise at.error(field, f"expected a list of {n} numbers, got {value!r}")
    return np.array([read_number(v, at, f"{field}[{i}]") for i, v in enumerate(value)])


def read_text(value, at: Where, field: str) -> str:
    if not isinstance(value, str):
        raise at.error(field, f"expected text, got {value!r}")
    return value


def read_choice(value, options, at: Where, field: str) -> str:
    if not isinstance(value, str) or value not in options:
        raise at.error(field, f"expected one of {list(options)}, got {value!r}")
    return value
