"""Closed-form IK of a UR-type 6R arm (axes 2 ∥ 3 ∥ 4, axes 5 and 6 meet), numba.

The point where axes 5 and 6 meet fixes joint 1; the orientation then fixes the sum of
the three parallel joints and joints 5, 6; the planar elbow gives joints 2, 3 and joint
4 is the rest of the sum. Up to 8 candidates, each joint wrapped to (−π, π].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.closed_form.subproblems import (
    G_SCALE,
    _euler,
    _mm,
    _mrz,
    _mt,
    _mv,
    _planar,
    _put,
    _rot,
    _rzm,
    _rzv,
    _shoulder,
    _sub,
    _tm,
    _wrist_point,
    _zangle,
)


@njit(cache=True)
def _flip(R):
    # The part S of R with R e_z = ±e_z that is not a rotation about z: I or Rx(π).
    return 1.0 if R[8] > 0.0 else -1.0


@njit(cache=True, reads=("F", "geo", "T", "q_ref"))
def ur_6r(F, geo, T, q_ref, raw, flags):
    """Write the raw candidates of a UR-type 6R arm; return their count.

    geo: [scale, y_tool (3), p4 (3), delta5 (3)]: Y (axes 5 and 6 meet there) in the tool
    frame, X (a point on axis 4) in joint 4's frame, Y − X in joint 5's frame.
    """
    scale = geo[G_SCALE]
    delta5 = (geo[7], geo[8], geo[9])
    Y, R2, t2, R3, P3, kX, RTe = _wrist_point(F, geo, T)
    R4, R5 = _rot(F[4]), _rot(F[5])
    # Rz(q2) R2 Rz(q3) R3 Rz(q4) = Rz(φ) · S, S = I or Rx(π) = diag(1, −1, −1).
    sgn = _flip(R2) * _flip(R3)
    S = (1.0, 0.0, 0.0, 0.0, sgn, 0.0, 0.0, 0.0, sgn)
    SR4 = _mm(S, R4)
    d_local = _mv(SR4, delta5)  # Y − X in joint 2's frame, before Rz(φ)
    kY = kX + d_local[2]
    phi_ref = _zangle(_mt(_mrz(_mm(_mrz(_rzm(q_ref[1], R2), q_ref[2]), R3), q_ref[3]), S))
    n1, shoulders, f1 = _shoulder(F, Y, kY, scale, q_ref[0])
    m = 0
    q = np.empty(6)
    for i in range(n1):
        q1, RW2, Y2 = shoulders[i]  # Y2: Y in joint 2's frame
        nw, p1, a1, b1, p2, a2, b2, f2 = _euler(SR4, R5, _tm(RW2, RTe), phi_ref)
        for w in range(nw):
            phi = p1 if w == 0 else p2
            X2 = _sub(Y2, _rzv(phi, d_local))
            n3, q2a, q3a, q2b, q3b, f3 = _planar(t2, R2, P3, X2, scale, q_ref[1])
            RphiS = _rzm(phi, S)
            for j in range(n3):
                q2 = q2a if j == 0 else q2b
                q3 = q3a if j == 0 else q3b
                R24 = _mm(_mrz(_rzm(q2, R2), q3), R3)
                q[0], q[1], q[2] = q1, q2, q3
                q[3] = _zangle(_tm(R24, RphiS))
                if w == 0:
                    q[4], q[5] = a1, b1
                else:
                    q[4], q[5] = a2, b2
                m = _put(raw, flags, m, q, f1 | f2 | f3)
    return m
