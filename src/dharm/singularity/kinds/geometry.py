"""Points the kinds name: the wrist centre of a singular configuration."""

from __future__ import annotations

import numpy as np


def wrist_centre(O, Z) -> np.ndarray | None:
    """The midpoint of the common normal of the last two axes (their intersection for a
    spherical wrist) [m]; None when they are parallel or the arm has fewer than 4 joints."""
    if len(O) < 4:
        return None
    p1, d1, p2, d2 = O[-2], Z[-2], O[-1], Z[-1]
    w = p1 - p2
    b = d1 @ d2
    den = 1.0 - b * b
    if den < 1e-12:
        return None
    t1 = (b * (d2 @ w) - (d1 @ w)) / den
    t2 = ((d2 @ w) - b * (d1 @ w)) / den
    return 0.5 * (p1 + t1 * d1 + p2 + t2 * d2)
