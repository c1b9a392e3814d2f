"""A joint angle as shown to users: one full-turn copy that lies inside the joint's limits.

A singular condition repeats every full turn of a revolute joint, so the catalogue and
the watched pairs show it wrapped to (-180°, 180°]; a joint whose range is not centred
on 0 (Panda's J6: -1° to 215°) would then read -171.9° where the arm can only reach
188.1°. The copy shown is the wrapped one when the joint can reach it, else the nearest
reachable one; none reachable is said in words.
"""

from __future__ import annotations

import math

_TURN = 2 * math.pi


def in_limits(x: float, lo: float, hi: float) -> float | None:
    """Return the copy x + 2πk [rad] inside [lo, hi] nearest to x wrapped to (-π, π]; None if none."""
    wrapped = math.remainder(x, _TURN)
    if wrapped <= -math.pi:
        wrapped = math.pi
    tol = 1e-9
    if lo - tol <= wrapped <= hi + tol:
        return wrapped
    k_lo, k_hi = math.ceil((lo - tol - wrapped) / _TURN), math.floor((hi + tol - wrapped) / _TURN)
    if k_lo > k_hi:
        return None
    k = k_lo if abs(k_lo) <= abs(k_hi) else k_hi
    return wrapped + k * _TURN


def degrees_text(x: float, lo: float, hi: float) -> str:
    """The angle x [rad] in degrees as `in_limits` picks it ("188.1°", "90° (outside the limits)")."""
    shown = in_limits(x, lo, hi)
    if shown is None:
        return f"{round(math.degrees(math.remainder(x, _TURN)), 4) + 0.0:.4g}° (outside the limits)"
    return f"{round(math.degrees(shown), 4) + 0.0:.4g}°"
