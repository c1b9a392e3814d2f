"""Closed-form IK of a 6R arm with a spherical wrist (Pieper; Puma560-like), numba.

Axes 4, 5, 6 meet in one point (the wrist centre), axes 2 ∥ 3, axis 1 ∦ axis 2: the
wrist centre fixes joints 1 to 3 (first joint, then the planar elbow), the orientation
joints 4 to 6 (an Euler split). Up to 8 candidates, each joint wrapped to (−π, π].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.closed_form.subproblems import (
    G_SCALE,
    _euler,
    _mm,
    _mrz,
    _planar,
    _put,
    _rot,
    _shoulder,
    _tm,
    _wrist_point,
)


@njit(cache=True, reads=("F", "geo", "T", "q_ref"))
def spherical_6r(F, geo, T, q_ref, raw, flags):
    """Write the raw candidates of a 6R arm with a spherical wrist; return their count.

    geo: [scale, c_tool (3), p4 (3)] with c_tool the wrist centre in the tool frame and
    p4 in joint 4's frame (before its motion). raw (≥ 8, 6), flags (≥ 8,).
    """
    scale = geo[G_SCALE]
    c, R2, t2, R3, P3, k, RTe = _wrist_point(F, geo, T)  # c: the wrist centre
    R4, R5 = _rot(F[4]), _rot(F[5])
    n1, shoulders, f1 = _shoulder(F, c, k, scale, q_ref[0])
    m = 0
    q = np.empty(6)
    for i in range(n1):
        q1, RW2, c2 = shoulders[i]  # c2: the wrist centre in joint 2's frame
        n3, q2a, q3a, q2b, q3b, f2 = _planar(t2, R2, P3, c2, scale, q_ref[1])
        for j in range(n3):
            q2 = q2a if j == 0 else q2b
            q3 = q3a if j == 0 else q3b
            R03 = _mm(_mrz(_mm(_mrz(RW2, q2), R2), q3), R3)
            nw, a1, b1, c1, a2, b2, cc2, f3 = _euler(R4, R5, _tm(R03, RTe), q_ref[3])
            for w in range(nw):
                q[0], q[1], q[2] = q1, q2, q3
                if w == 0:
                    q[3], q[4], q[5] = a1, b1, c1
                else:
                    q[3], q[4], q[5] = a2, b2, cc2
                m = _put(raw, flags, m, q, f1 | f2 | f3)
    return m
