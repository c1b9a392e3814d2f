"""Edge validation shared by every module: counts, seeds, pairs of numbers, values shown in messages.

Array checks live beside the pose helpers (`dharm.se3.as_real_array`, `check_array`,
`check_finite`); what is here needs nothing but the standard library, so any layer may
import it.
"""

from __future__ import annotations

import math
import numbers
import reprlib

from dharm.errors import InputError

__all__ = ["MAX_COUNT", "MAX_LENGTH", "check_count", "check_pair", "check_seed", "shown"]

#: Largest link length, offset, base/tool shift or prismatic travel [m]: beyond it no
#: arm, a typing slip (a 1e308 m link makes every figure overflow to inf or NaN).
MAX_LENGTH = 1e5
#: Counts and seeds go to the kernels as 64-bit integers (a seed grows by one per round).
MAX_COUNT = 2**63

_SHOW = reprlib.Repr()
_SHOW.maxlevel = 2
_SHOW.maxlist = _SHOW.maxtuple = _SHOW.maxdict = _SHOW.maxset = 6
_SHOW.maxstring = _SHOW.maxother = 60
_SHOW.maxlong = 40


def shown(value) -> str:
    """Return a short one-line repr of `value` for a message (long values cut with "...")."""
    return " ".join(_SHOW.repr(value).split())  # numpy's reprs of arrays span lines


def check_count(value, *, name: str, lo: int = 0) -> int:
    """Return `value` as an int in [lo, 2**63), or raise InputError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name}: expected an integer ≥ {lo}, got {shown(value)}")
    v = int(value)
    if v < lo or v >= MAX_COUNT:
        raise InputError(f"{name}: expected an integer ≥ {lo} and below 2**63, got {v}")
    return v


def check_seed(seed, *, name: str = "seed") -> int | None:
    """Return a random seed: None (fresh entropy) or an integer in [0, 2**63)."""
    return None if seed is None else check_count(seed, name=name)


def check_pair(value, *, name: str, expected: str) -> tuple[float, float]:
    """Return `value` as two finite floats, or raise InputError naming `name`.

    expected: what the pair holds, for the message, e.g. "(lower, upper) [rad or m]".
    Conditions between the two (lower ≤ upper, ≥ 0) are the caller's.
    """
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected {expected}, got {shown(value)}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"{name}: expected {expected}, both finite, got ({a}, {b})")
    return a, b
