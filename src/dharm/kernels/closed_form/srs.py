"""Closed-form IK of a 7R S-R-S arm (shoulder axes 1-3 meet, wrist axes 5-7 meet), numba.

The redundancy is a free parameter: joint 3's angle (`srs_7r`) or the arm angle ψ
(`srs_7r_psi`). Per value: the elbow from the shoulder–wrist distance, the shoulder,
then the wrist (an Euler split). Up to 8 candidates per value, wrapped to (−π, π].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.closed_form.subproblems import (
    _TINY,
    ELBOW_SINGULAR,
    G_SCALE,
    PI,
    SHOULDER_SINGULAR,
    WRIST_SINGULAR,
    _add,
    _axis_angle,
    _dot,
    _euler,
    _euler_first,
    _mm,
    _mrz,
    _mt,
    _mv,
    _put,
    _rot,
    _rzv,
    _sub,
    _tm,
    _trans,
    _trig,
    _tv,
)


@njit(cache=True)
def _srs_consts(F, geo):
    w_tool = (geo[1], geo[2], geo[3])
    S = (geo[4], geo[5], geo[6])
    s3 = (geo[7], geo[8], geo[9])
    P = (geo[10], geo[11], geo[12])
    s4 = _tv(_rot(F[3]), _sub(s3, _trans(F[3])))
    return w_tool, S, s3, P, s4


@njit(cache=True)
def _srs_elbow(P, s4, D2, scale):
    # |Rz(q4) P − s4|² = D²  →  s4 · Rz(q4) P = (|P|² + |s4|² − D²) / 2.
    ka = s4[0] * P[0] + s4[1] * P[1]
    kb = s4[1] * P[0] - s4[0] * P[1]
    kc = 0.5 * (_dot(P, P) + _dot(s4, s4) - D2) - s4[2] * P[2]
    return _trig(ka, kb, kc, scale * scale)


@njit(cache=True)
def _srs_wrist(F, T, q, flags, raw, rflags, m, q_ref):
    # Given q1..q4, solve the wrist joints 5, 6, 7 and write up to two candidates.
    R = _rot(F[0])
    for i in range(4):
        R = _mm(_mrz(R, q[i]), _rot(F[i + 1]))
    Rw = _tm(R, _mt(_rot(T), _rot(F[7])))
    nw, a1, b1, c1, a2, b2, c2, f = _euler(_rot(F[5]), _rot(F[6]), Rw, q_ref[4])
    for w in range(nw):
        if w == 0:
            q[4], q[5], q[6] = a1, b1, c1
        else:
            q[4], q[5], q[6] = a2, b2, c2
        m = _put(raw, rflags, m, q, flags | f)
    return m


@njit(cache=True, reads=("F", "geo", "T", "q_ref"))
def srs_7r(F, geo, T, q3, q_ref, raw, flags):
    """Write the raw candidates of a 7R S-R-S arm for joint 3 fixed at q3; return the count.

    geo: [scale, w_tool (3), S (3), s3 (3), P (3)]: the wrist centre in the tool frame, the
    shoulder centre in the base frame and in joint 3's frame, the wrist centre in joint
    4's frame after its motion. Up to 8 candidates.
    """
    scale = geo[G_SCALE]
    w_tool, S, s3, P, s4 = _srs_consts(F, geo)
    W = _add(_mv(_rot(T), w_tool), _trans(T))
    d = _sub(W, S)
    n4, q4a, q4b = _srs_elbow(P, s4, _dot(d, d), scale)
    f4 = 0
    if n4 == -1:
        n4, q4a, f4 = 1, q_ref[3], ELBOW_SINGULAR
    wd = _tv(_rot(F[0]), d)
    R1, R2, R3 = _rot(F[1]), _rot(F[2]), _rot(F[3])
    t3 = _trans(F[3])
    dn = np.sqrt(_dot(d, d))
    m = 0
    q = np.empty(7)
    for i in range(n4):
        q4 = q4a if i == 0 else q4b
        d3 = _sub(_rzv(q3, _add(t3, _mv(R3, _rzv(q4, P)))), s3)
        u = _mv(R2, d3)
        ns, q1a, q2a, q1b, q2b, fs = _euler_first(R1, u, wd, q_ref[0], max(dn, 1e-300))
        for j in range(ns):
            q[0] = q1a if j == 0 else q1b
            q[1] = q2a if j == 0 else q2b
            q[2], q[3] = q3, q4
            m = _srs_wrist(F, T, q, f4 | fs, raw, flags, m, q_ref)
    return m


@njit(cache=True, reads=("F", "geo", "T", "q_ref"))
def srs_7r_psi(F, geo, T, psi, q_ref, raw, flags):
    """Write the raw candidates of a 7R S-R-S arm at arm angle ψ [rad]; return the count.

    ψ is the angle of the elbow about the shoulder–wrist line, measured from the plane
    that line spans with joint 1's axis (right-handed about S → W). The elbow point is
    the point of axis 4 closest to the shoulder centre. Up to 8 candidates.
    """
    scale = geo[G_SCALE]
    w_tool, S, s3, P, s4 = _srs_consts(F, geo)
    W = _add(_mv(_rot(T), w_tool), _trans(T))
    d = _sub(W, S)
    dn = np.sqrt(_dot(d, d))
    if dn <= _TINY * scale:
        return 0
    k = (d[0] / dn, d[1] / dn, d[2] / dn)
    # Reference: joint 1's axis with its component along S → W removed.
    R0 = _rot(F[0])
    z1 = (R0[2], R0[5], R0[8])
    zk = _dot(z1, k)
    ref = (z1[0] - zk * k[0], z1[1] - zk * k[1], z1[2] - zk * k[2])
    rn = np.sqrt(_dot(ref, ref))
    f0 = 0
    if rn <= 1e-9:
        # S → W along joint 1's axis: the reference plane is undefined; use base x.
        x0 = (R0[0], R0[3], R0[6])
        xk = _dot(x0, k)
        ref = (x0[0] - xk * k[0], x0[1] - xk * k[1], x0[2] - xk * k[2])
        rn = np.sqrt(_dot(ref, ref))
        f0 = SHOULDER_SINGULAR
    ref = (ref[0] / rn, ref[1] / rn, ref[2] / rn)
    side = (
        k[1] * ref[2] - k[2] * ref[1],
        k[2] * ref[0] - k[0] * ref[2],
        k[0] * ref[1] - k[1] * ref[0],
    )
    n4, q4a, q4b = _srs_elbow(P, s4, dn * dn, scale)
    f4 = f0
    if n4 == -1:
        n4, q4a, f4 = 1, q_ref[3], f0 | ELBOW_SINGULAR
    wd = _tv(R0, d)
    R1, R2, R3 = _rot(F[1]), _rot(F[2]), _rot(F[3])
    t3 = _trans(F[3])
    e4 = (0.0, 0.0, s4[2])  # elbow point in joint 4's frame
    elbow = _sub(e4, s4)  # S → elbow in joint 4's frame
    m = 0
    q = np.empty(7)
    for i in range(n4):
        q4 = q4a if i == 0 else q4b
        # One configuration on the self-motion circle, from a few trial q3 values.
        found = False
        R04 = R0
        for trial in range(4):
            q3 = q_ref[2] + 0.5 * PI * trial
            d3 = _sub(_rzv(q3, _add(t3, _mv(R3, _rzv(q4, P)))), s3)
            ns, q1, q2, _a, _b, fs = _euler_first(R1, _mv(R2, d3), wd, q_ref[0], dn)
            if ns >= 1:
                R04 = _mm(_mrz(_mm(_mrz(_mm(_mrz(R0, q1), R1), q2), R2), q3), R3)
                found = True
                break
        if not found:
            continue
        e = _mv(R04, elbow)
        psi0 = np.arctan2(_dot(e, side), _dot(e, ref))
        # Turn the upper arm about S → W to ψ; then the shoulder is an Euler problem.
        Rsh = _tm(R0, _axis_angle(k, psi - psi0, R04))  # R0ᵀ · R(joint 4 frame)
        ns, a1, b1, c1, a2, b2, c2, fs = _euler(R1, R2, _mt(Rsh, R3), q_ref[0])
        # Joint 3 is the Euler problem's last angle; a lined-up shoulder is a shoulder flag.
        fsh = SHOULDER_SINGULAR if fs & WRIST_SINGULAR else 0
        for j in range(ns):
            q[0] = a1 if j == 0 else a2
            q[1] = b1 if j == 0 else b2
            q[2] = c1 if j == 0 else c2
            q[3] = q4
            m = _srs_wrist(F, T, q, f4 | fsh, raw, flags, m, q_ref)
    return m
