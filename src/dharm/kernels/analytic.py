"""Closed-form inverse kinematics on the canonical chain (numba): every solution.

Three families, each written directly on the fixed transforms ``F`` (offsets, joint
directions, base and tool are already folded in):

- ``SPHERICAL_6R`` (Pieper): axes 4, 5, 6 meet in one point, axes 2 ∥ 3.
- ``UR_6R``: axes 2 ∥ 3 ∥ 4, axes 5 and 6 meet (UR-type offset wrist).
- ``SRS_7R``: axes 1, 2, 3 meet at the shoulder, 5, 6, 7 at the wrist; the
  redundancy is a free parameter, joint 3's angle or the arm angle ψ.

They are assembled from the sub-problems of `dharm.kernels.subproblems`. `geo` is a small per-robot array of constants found once from the geometry
(points fixed in the tool frame and in joint frames), see `dharm.ik.analytic`.
Raw candidates have every joint wrapped to (−π, π]; `solve` verifies them by FK,
removes duplicates and adds the 2π-shifted copies that fall inside the limits.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit
from dharm.kernels.chain import _fk_into
from dharm.kernels.ik import _descend, _workspace, pose_residual, pose_status
from dharm.kernels.subproblems import (  # noqa: F401  (flags re-exported)
    _TINY,
    ELBOW_SINGULAR,
    PI,
    SHOULDER_SINGULAR,
    TWO_PI,
    WRIST_SINGULAR,
    _add,
    _axis_angle,
    _dot,
    _euler,
    _euler_first,
    _first_joint,
    _joint2_frame,
    _mm,
    _mrz,
    _mt,
    _mv,
    _planar,
    _put,
    _rot,
    _rzm,
    _rzv,
    _sub,
    _tm,
    _trans,
    _trig,
    _tv,
    _zangle,
    wrap,
)

SPHERICAL_6R = 0
UR_6R = 1
SRS_7R_Q3 = 2  # free parameter: joint 3's angle [rad]
SRS_7R_PSI = 3  # free parameter: the arm angle ψ [rad]

#: Candidates per free value: 2 (first joint or elbow) × 2 × 2 (wrist).
PER_VALUE = 8


# Candidates this close to the target [rad, or m per m of arm] are polished, not dropped.
_POLISH = 1e-5
_ALL = np.ones(6)
# Status codes of `solve`.
OK = 0
BAD_POSE = 1

# Layout of geo: [length scale, family constants...]
G_SCALE = 0


# --------------------------------------------------------------------------- families
@njit(cache=True, reads=("F", "geo", "T", "q_ref"))
def spherical_6r(F, geo, T, q_ref, raw, flags):
    """Write the raw candidates of a 6R arm with a spherical wrist; return their count.

    geo: [scale, c_tool (3), p4 (3)] with c_tool the wrist centre in the tool frame and
    p4 in joint 4's frame (before its motion). raw (≥ 8, 6), flags (≥ 8,).
    """
    scale = geo[G_SCALE]
    c_tool = (geo[1], geo[2], geo[3])
    p4 = (geo[4], geo[5], geo[6])
    RT = _rot(T)
    c = _add(_mv(RT, c_tool), _trans(T))
    R2, t2 = _rot(F[2]), _trans(F[2])
    R3 = _rot(F[3])
    P3 = _add(_mv(R3, p4), _trans(F[3]))
    k = t2[2] + R2[8] * P3[2]
    RTe = _mt(RT, _rot(F[6]))  # R(T · F_6⁻¹)
    R4, R5 = _rot(F[4]), _rot(F[5])
    n1, q1a, q1b, f1 = _first_joint(F, c, k, scale, q_ref[0])
    m = 0
    q = np.empty(6)
    for i in range(n1):
        q1 = q1a if i == 0 else q1b
        RW2, tW2 = _joint2_frame(F, q1)
        c2 = _tv(RW2, _sub(c, tW2))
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
    y_tool = (geo[1], geo[2], geo[3])
    p4 = (geo[4], geo[5], geo[6])
    delta5 = (geo[7], geo[8], geo[9])
    RT = _rot(T)
    Y = _add(_mv(RT, y_tool), _trans(T))
    R2, t2 = _rot(F[2]), _trans(F[2])
    R3 = _rot(F[3])
    R4, R5 = _rot(F[4]), _rot(F[5])
    P3 = _add(_mv(R3, p4), _trans(F[3]))
    kX = t2[2] + R2[8] * P3[2]
    # Rz(q2) R2 Rz(q3) R3 Rz(q4) = Rz(φ) · S, S = I or Rx(π) = diag(1, −1, −1).
    sgn = _flip(R2) * _flip(R3)
    S = (1.0, 0.0, 0.0, 0.0, sgn, 0.0, 0.0, 0.0, sgn)
    SR4 = _mm(S, R4)
    d_local = _mv(SR4, delta5)  # Y − X in joint 2's frame, before Rz(φ)
    kY = kX + d_local[2]
    RTe = _mt(RT, _rot(F[6]))
    phi_ref = _zangle(_mt(_mrz(_mm(_mrz(_rzm(q_ref[1], R2), q_ref[2]), R3), q_ref[3]), S))
    n1, q1a, q1b, f1 = _first_joint(F, Y, kY, scale, q_ref[0])
    m = 0
    q = np.empty(6)
    for i in range(n1):
        q1 = q1a if i == 0 else q1b
        RW2, tW2 = _joint2_frame(F, q1)
        Y2 = _tv(RW2, _sub(Y, tW2))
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


# --------------------------------------------------------------------------- verified solve
@njit(cache=True, inline="always")
def _raw(family, F, geo, T, free, q_ref, raw, rflags):
    # Raw candidates in blocks of PER_VALUE rows, one block per free value; unused rows
    # get the flag −1. Returns the number of rows used (blocks × PER_VALUE). Inlined
    # with a constant `family` (see `solve`): numba prunes the other families' branches,
    # so a UR arm never compiles the spherical-wrist or 7R code.
    for i in range(free.shape[0]):
        a = i * PER_VALUE
        b = a + PER_VALUE
        if family == SPHERICAL_6R:
            c = spherical_6r(F, geo, T, q_ref, raw[a:b], rflags[a:b])
        elif family == UR_6R:
            c = ur_6r(F, geo, T, q_ref, raw[a:b], rflags[a:b])
        elif family == SRS_7R_Q3:
            c = srs_7r(F, geo, T, free[i], q_ref, raw[a:b], rflags[a:b])
        else:
            c = srs_7r_psi(F, geo, T, free[i], q_ref, raw[a:b], rflags[a:b])
        for j in range(a + c, b):
            rflags[j] = -1
    return free.shape[0] * PER_VALUE


@njit(cache=True)
def _copies(qlim, q, first, copies):
    # The 2π-shifted copies of q inside the limits: first value and count per joint.
    total = 1
    eps = 1e-12
    for d in range(q.shape[0]):
        lo = qlim[d, 0]
        hi = qlim[d, 1]
        v = q[d] + TWO_PI * np.ceil((lo - eps - q[d]) / TWO_PI)
        if v < lo - eps:  # rounding in ceil
            v += TWO_PI
        first[d] = v
        copies[d] = int(np.floor((hi + eps - v) / TWO_PI)) + 1 if v <= hi + eps else 0
        total *= copies[d]
    return total


@njit(cache=True)
def _reproduces(F, types, T, q, A, tol_pos, tol_rot_chord):
    # FK of q within tol_pos [m] of T's position and within the rotation tolerance, given as
    # the chord ‖R − R*‖_F = 2√2 sin(θ/2) (no trigonometry needed).
    _fk_into(F, types, q, A)
    dx = A[0, 3] - T[0, 3]
    dy = A[1, 3] - T[1, 3]
    dz = A[2, 3] - T[2, 3]
    if dx * dx + dy * dy + dz * dz > tol_pos * tol_pos:
        return False
    s = 0.0
    for r in range(3):
        for c in range(3):
            d = A[r, c] - T[r, c]
            s += d * d
    return s <= tol_rot_chord * tol_rot_chord


@njit(cache=True, reads=("F", "types", "T", "qlim"))
def _select(F, types, T, qlim, raw, rflags, m, tol_pos, tol_rot, dedup, block):
    """Keep the raw candidates FK confirms, without duplicates, in raw[:k]; return (k, copies).

    Rows flagged −1 are unused. Duplicates are looked for among candidates of the same
    `block` of raw rows (those of one free-parameter value, the values being distinct
    modulo 2π: different values cannot give the same solution). copies is how many
    2π-shifted joint vectors of the kept ones lie inside the limits.
    """
    n = raw.shape[1]
    A = np.empty((4, 4))  # `_fk_into` writes the whole pose
    first = np.empty(n)
    copies = np.empty(n, dtype=np.int64)
    chord = 2.0 * np.sqrt(2.0) * np.sin(0.5 * tol_rot)
    e = np.empty(6)
    work = _workspace(1)
    n_work = 1
    scale = 0.0
    for j in range(F.shape[0]):
        scale += np.sqrt(F[j, 0, 3] ** 2 + F[j, 1, 3] ** 2 + F[j, 2, 3] ** 2)
    scale = max(scale, 1e-3)
    k = 0
    start = 0  # first kept row of the current block
    total = 0
    for i in range(m):
        if i % block == 0:
            start = k
        if rflags[i] < 0:
            continue
        if not _reproduces(F, types, T, raw[i], A, tol_pos, chord):
            # Near a singularity the closed form loses digits (an angle read from a
            # direction of length ~1e-7); a few Gauss–Newton steps restore them.
            pe, re = pose_residual(T, A, e)
            if pe > _POLISH * scale or re > _POLISH:
                continue
            if n_work != n:
                work = _workspace(n)
                n_work = n
            _descend(
                F, types, T, raw[i], qlim, _ALL, 0.01 * tol_pos, 0.01 * tol_rot, 8, False, work
            )
            for d in range(n):
                raw[i, d] = wrap(raw[i, d])
            if not _reproduces(F, types, T, raw[i], A, tol_pos, chord):
                continue
        dup = False
        for j in range(start, k):
            same = True
            for d in range(n):
                if abs(wrap(raw[i, d] - raw[j, d])) > dedup:
                    same = False
                    break
            if same:
                dup = True
                break
        if dup:
            continue
        c = _copies(qlim, raw[i], first, copies)
        if c == 0:
            continue
        for d in range(n):
            raw[k, d] = raw[i, d]
        rflags[k] = rflags[i]
        k += 1
        total += c
    return k, total


@njit(cache=True, reads=("qlim",))
def _expand(qlim, raw, rflags, k, out, oflags):
    # Write every 2π copy inside the limits of raw[:k] into out; return the count.
    n = raw.shape[1]
    first = np.empty(n)
    copies = np.empty(n, dtype=np.int64)
    idx = np.zeros(n, dtype=np.int64)
    count = 0
    for i in range(k):
        total = _copies(qlim, raw[i], first, copies)
        for d in range(n):
            idx[d] = 0
        for _ in range(total):
            for d in range(n):
                out[count, d] = min(max(first[d] + TWO_PI * idx[d], qlim[d, 0]), qlim[d, 1])
            oflags[count] = rflags[i]
            count += 1
            for d in range(n):  # odometer over the copies
                idx[d] += 1
                if idx[d] < copies[d]:
                    break
                idx[d] = 0
    return count


@njit(cache=True, inline="always")
def _solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (k, n), flags (k,), status) of every verified solution inside the limits.

    `free` holds the free parameter's values (joint 3 or ψ [rad]) for the 7R family, one
    ignored entry otherwise. A solution reproduces T to tol_pos [m] and tol_rot [rad];
    two closer than `dedup` [rad] in every joint are one. status is `BAD_POSE` when T is
    not a finite homogeneous transform.
    """
    n = types.shape[0]
    if pose_status(T, 1e-6) != 0:
        return np.empty((0, n)), np.empty(0, dtype=np.int64), BAD_POSE
    n_raw = PER_VALUE * free.shape[0]
    raw = np.empty((n_raw, n))
    rflags = np.empty(n_raw, dtype=np.int64)
    m = _raw(family, F, geo, T, free, q_ref, raw, rflags)
    k, total = _select(F, types, T, qlim, raw, rflags, m, tol_pos, tol_rot, dedup, PER_VALUE)
    out = np.empty((total, n))
    oflags = np.empty(total, dtype=np.int64)
    _expand(qlim, raw, rflags, k, out, oflags)
    return out, oflags, OK


@njit(cache=True, inline="always")
def _solve_batch(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (K, n), offsets (N + 1,), flags (K,), status (N,)) for targets T (N, 4, 4).

    Runs on all cores. Target t's solutions are Q[offsets[t]:offsets[t + 1]]; a target
    that is not a finite pose has none and status `BAD_POSE`.
    """
    N = T.shape[0]
    n = types.shape[0]
    n_raw = PER_VALUE * free.shape[0]
    raw = np.empty((N, n_raw, n))
    rflags = np.empty((N, n_raw), dtype=np.int64)
    kept = np.zeros(N, dtype=np.int64)
    totals = np.zeros(N, dtype=np.int64)
    status = np.zeros(N, dtype=np.int64)
    for t in prange(N):
        if pose_status(T[t], 1e-6) != 0:
            status[t] = BAD_POSE
            continue
        m = _raw(family, F, geo, T[t], free, q_ref, raw[t], rflags[t])
        kept[t], totals[t] = _select(
            F, types, T[t], qlim, raw[t], rflags[t], m, tol_pos, tol_rot, dedup, PER_VALUE
        )
    offsets = np.zeros(N + 1, dtype=np.int64)
    for t in range(N):
        offsets[t + 1] = offsets[t] + totals[t]
    out = np.empty((offsets[N], n))
    oflags = np.empty(offsets[N], dtype=np.int64)
    for t in prange(N):
        a = offsets[t]
        b = offsets[t + 1]
        _expand(qlim, raw[t], rflags[t], kept[t], out[a:b], oflags[a:b])
    return out, offsets, oflags, status


# --------------------------------------------------------------------------- one solver per family
# A constant family inlined into each entry point: one family's code per compiled
# solver, compiled only for the arms that use it. `solve` and `solve_batch` pick.


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_spherical_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SPHERICAL_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_spherical_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SPHERICAL_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_ur_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(UR_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_ur_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(UR_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_srs_7r_q3(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SRS_7R_Q3, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_srs_7r_q3(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SRS_7R_Q3, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_srs_7r_psi(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SRS_7R_PSI, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_srs_7r_psi(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SRS_7R_PSI, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


_SOLVE = {
    SPHERICAL_6R: _solve_spherical_6r,
    UR_6R: _solve_ur_6r,
    SRS_7R_Q3: _solve_srs_7r_q3,
    SRS_7R_PSI: _solve_srs_7r_psi,
}
_SOLVE_BATCH = {
    SPHERICAL_6R: _solve_batch_spherical_6r,
    UR_6R: _solve_batch_ur_6r,
    SRS_7R_Q3: _solve_batch_srs_7r_q3,
    SRS_7R_PSI: _solve_batch_srs_7r_psi,
}
# Thread-free twins (the same results) for stacks below `dharm.kernels.PARALLEL_IK_FROM`.
_READS = ("F", "types", "geo", "qlim", "T", "free", "q_ref")
_SOLVE_BATCH_SERIAL = {
    c: njit(cache=True, reads=_READS)(f.py_func) for c, f in _SOLVE_BATCH.items()
}


def solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (k, n), flags (k,), status) of every verified solution inside the limits.

    See `_solve`; `family` picks the compiled solver of that family.
    """
    return _SOLVE[family](F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


def solve_batch(
    family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup, *, parallel=True
):
    """Return (Q (K, n), offsets (N + 1,), flags (K,), status (N,)) for targets T (N, 4, 4).

    See `_solve_batch`; `parallel=False` runs the thread-free twin (the same results).
    """
    kernels = _SOLVE_BATCH if parallel else _SOLVE_BATCH_SERIAL
    return kernels[family](F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)
