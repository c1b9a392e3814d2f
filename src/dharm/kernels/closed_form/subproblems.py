"""Small closed-form pieces for analytic IK (numba): rotation algebra and sub-problems.

Rotations are 9-tuples (row-major) and vectors 3-tuples, so the arithmetic stays in
registers. The sub-problems:

- `_trig`:   a cos x + b sin x = c (0, 1 or 2 solutions);
- `_planar`: two parallel revolute axes placing a point at a given distance from the
  first axis (the elbow), then the first angle from the xy angles;
- `_euler`:  Rz(a) · A · Rz(b) · B · Rz(c) = R (the wrist), `_euler_first` its first half
  Rz(a) · A · Rz(b) · u = w.

`_planar` and `_euler_first` share their shape: an inner angle from `_trig_flagged`, then
the outer angle that turns the point it gives onto a known direction (`_turns`).
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit

PI = np.pi
TWO_PI = 2.0 * np.pi

# Flags on a solution (bit field).
WRIST_SINGULAR = 1  # the outer wrist axes line up: the split between them is a representative
SHOULDER_SINGULAR = 2  # the first joint (or the shoulder) is undetermined: a representative
ELBOW_SINGULAR = 4  # an elbow or inner angle is undetermined: a representative

# How far c / √(a² + b²) may exceed 1 by rounding and still count as tangent.
_CLAMP = 1e-12
# Relative size under which a direction's xy part counts as zero (a singular angle).
_TINY = 1e-12
# Layout of a family's geo array: [length scale [m], family constants...].
G_SCALE = 0


# --------------------------------------------------------------------------- algebra
@njit(cache=True)
def _rot(F):
    return (F[0, 0], F[0, 1], F[0, 2], F[1, 0], F[1, 1], F[1, 2], F[2, 0], F[2, 1], F[2, 2])


@njit(cache=True)
def _trans(F):
    return (F[0, 3], F[1, 3], F[2, 3])


@njit(cache=True)
def _mm(A, B):
    return (
        A[0] * B[0] + A[1] * B[3] + A[2] * B[6], A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
        A[0] * B[2] + A[1] * B[5] + A[2] * B[8], A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
        A[3] * B[1] + A[4] * B[4] + A[5] * B[7], A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
        A[6] * B[0] + A[7] * B[3] + A[8] * B[6], A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
        A[6] * B[2] + A[7] * B[5] + A[8] * B[8],
    )  # fmt: skip


@njit(cache=True)
def _t(A):
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])


@njit(cache=True)
def _tm(A, B):
    return _mm(_t(A), B)  # Aᵀ B


@njit(cache=True)
def _mt(A, B):
    return _mm(A, _t(B))  # A Bᵀ


@njit(cache=True)
def _mv(A, v):
    return (
        A[0] * v[0] + A[1] * v[1] + A[2] * v[2],
        A[3] * v[0] + A[4] * v[1] + A[5] * v[2],
        A[6] * v[0] + A[7] * v[1] + A[8] * v[2],
    )


@njit(cache=True)
def _tv(A, v):
    return _mv(_t(A), v)  # Aᵀ v


@njit(cache=True)
def _rzm(x, A):
    # Rz(x) · A
    c = np.cos(x)
    s = np.sin(x)
    return (
        c * A[0] - s * A[3], c * A[1] - s * A[4], c * A[2] - s * A[5],
        s * A[0] + c * A[3], s * A[1] + c * A[4], s * A[2] + c * A[5],
        A[6], A[7], A[8],
    )  # fmt: skip


@njit(cache=True)
def _mrz(A, x):
    # A · Rz(x)
    c = np.cos(x)
    s = np.sin(x)
    return (
        c * A[0] + s * A[1], c * A[1] - s * A[0], A[2],
        c * A[3] + s * A[4], c * A[4] - s * A[3], A[5],
        c * A[6] + s * A[7], c * A[7] - s * A[6], A[8],
    )  # fmt: skip


@njit(cache=True)
def _rzv(x, v):
    c = np.cos(x)
    s = np.sin(x)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


@njit(cache=True)
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _zangle(M):
    # The angle of a rotation about z (or of its z-rotation part) [rad].
    return np.arctan2(M[3], M[0])


@njit(cache=True)
def _axis_angle(k, x, A):
    # Rot(k, x) · A for a unit axis k (Rodrigues).
    c = np.cos(x)
    s = np.sin(x)
    v = 1.0 - c
    kx, ky, kz = k
    R = (
        c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s,
        ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s,
        kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v,
    )  # fmt: skip
    return _mm(R, A)


@njit(cache=True)
def wrap(x):
    """Return x wrapped to (−π, π] [rad]."""
    if x > -PI and x <= PI:
        return x
    y = x - TWO_PI * np.floor((x + PI) / TWO_PI)  # in [−π, π) up to rounding
    if y <= -PI:
        y += TWO_PI
    elif y > PI:
        y -= TWO_PI
    return y


# --------------------------------------------------------------------------- sub-problems
@njit(cache=True)
def _trig(a, b, c, scale):
    """Solve a cos x + b sin x = c; return (count, x1, x2).

    count −1: a = b = c = 0 (any x), 0: no solution, 1 (tangent) or 2. `scale` is the
    size of the terms, for the degenerate test. |c| above √(a² + b²) by at most a
    relative 1e-12 (rounding) counts as tangent.
    """
    r = np.sqrt(a * a + b * b)
    if r <= 1e-13 * scale:
        if abs(c) <= 1e-10 * scale:
            return -1, 0.0, 0.0
        return 0, 0.0, 0.0
    ratio = c / r
    if ratio > 1.0:
        if ratio - 1.0 > _CLAMP:
            return 0, 0.0, 0.0
        ratio = 1.0
    elif ratio < -1.0:
        if -1.0 - ratio > _CLAMP:
            return 0, 0.0, 0.0
        ratio = -1.0
    base = np.arctan2(b, a)
    half = np.arctan2(np.sqrt(max(0.0, 1.0 - ratio * ratio)), ratio)
    if half == 0.0 or half == PI:
        return 1, base + half, base + half
    return 2, base + half, base - half


@njit(cache=True)
def _trig_flagged(a, b, c, scale):
    """`_trig` with "any x" as the representative x = 0; return (count, x1, x2, flags).

    count 0, 1 or 2; flags `ELBOW_SINGULAR` when x was undetermined.
    """
    n, x1, x2 = _trig(a, b, c, scale)
    if n == -1:
        return 1, 0.0, x2, ELBOW_SINGULAR
    return n, x1, x2, 0


@njit(cache=True)
def _turns(n, v1, v2, target, on_axis, scale, ref, flags):
    """Return (a1, a2, flags): Rz(a_i) turns v_i's xy part to the direction angle `target`.

    For the first n ≤ 2 vectors (the others give 0). Where that xy part vanishes (or
    `on_axis`), a_i is undetermined: a_i = ref and the flag `SHOULDER_SINGULAR` is set.
    """
    a1 = 0.0
    a2 = 0.0
    for i in range(n):
        v = v1 if i == 0 else v2
        if on_axis or np.hypot(v[0], v[1]) <= _TINY * scale:
            a = ref
            flags |= SHOULDER_SINGULAR
        else:
            a = target - np.arctan2(v[1], v[0])
        if i == 0:
            a1 = a
        else:
            a2 = a
    return a1, a2, flags


@njit(cache=True)
def _euler_first(A, u, w, ref, scale):
    """Solve Rz(a) · A · Rz(b) · u = w (|u| = |w|); return (count, a1, b1, a2, b2, flags).

    The z row gives b (type `_trig`), then a from the xy angles. When A Rz(b) u is
    along z (a is undetermined), a = ref and the flag `SHOULDER_SINGULAR` is set.
    """
    ax, ay, az = A[6], A[7], A[8]  # Aᵀ e_z
    ka = ax * u[0] + ay * u[1]
    kb = ay * u[0] - ax * u[1]
    kc = w[2] - az * u[2]
    nb, b1, b2, flags = _trig_flagged(ka, kb, kc, scale)
    v1 = _mv(A, _rzv(b1, u))
    v2 = _mv(A, _rzv(b2, u)) if nb == 2 else v1
    a1, a2, flags = _turns(nb, v1, v2, np.arctan2(w[1], w[0]), False, scale, ref, flags)
    return nb, a1, b1, a2, b2, flags


@njit(cache=True)
def _euler(A, B, R, ref):
    """Solve Rz(a) · A · Rz(b) · B · Rz(c) = R; return (count, (a, b, c) ×2, flags).

    At a wrist singularity (the first and last axes line up) a = ref and c takes the rest;
    the flag `WRIST_SINGULAR` is set.
    """
    u = (B[2], B[5], B[8])
    w = (R[2], R[5], R[8])
    nb, a1, b1, a2, b2, f = _euler_first(A, u, w, ref, 1.0)
    flags = WRIST_SINGULAR if f & SHOULDER_SINGULAR else 0
    if f & ELBOW_SINGULAR:
        flags |= ELBOW_SINGULAR
    c1 = 0.0
    c2 = 0.0
    if nb >= 1:
        c1 = _zangle(_tm(_mm(_mrz(_rzm(a1, A), b1), B), R))
    if nb >= 2:
        c2 = _zangle(_tm(_mm(_mrz(_rzm(a2, A), b2), B), R))
    return nb, a1, b1, c1, a2, b2, c2, flags


@njit(cache=True)
def _elbow_point(tx, ty, R2, px, py, x3):
    # The xy part of t + R2 · Rz(x3) · P (`_planar`), for R2 · e_z = ±e_z.
    c = np.cos(x3)
    s = np.sin(x3)
    qx = c * px - s * py
    qy = s * px + c * py
    return tx + R2[0] * qx + R2[1] * qy, ty + R2[3] * qx + R2[4] * qy


@njit(cache=True)
def _planar(t2, R2, P3, p2, scale, ref):
    """Place point p2 = Rz(x2) · (t2 + R2 · Rz(x3) · P3), with R2 · e_z = ±e_z.

    p2 is known in the first joint's frame. The xy-norm of p2 is independent of x2 and
    gives x3 (type `_trig`), then x2 from the xy angles. Returns (count, x2a, x3a,
    x2b, x3b, flags); x2 = ref (flag `SHOULDER_SINGULAR`) when p2 lies on the first axis.
    """
    tx = t2[0] + R2[2] * P3[2]
    ty = t2[1] + R2[5] * P3[2]
    b00, b01, b10, b11 = R2[0], R2[1], R2[3], R2[4]
    ux = b00 * tx + b10 * ty
    uy = b01 * tx + b11 * ty
    px, py = P3[0], P3[1]
    rho2 = p2[0] * p2[0] + p2[1] * p2[1]
    ka = 2.0 * (ux * px + uy * py)
    kb = 2.0 * (uy * px - ux * py)
    kc = rho2 - (tx * tx + ty * ty) - (px * px + py * py)
    n3, x3a, x3b, flags = _trig_flagged(ka, kb, kc, scale * scale)
    wa = _elbow_point(tx, ty, R2, px, py, x3a)
    wb = _elbow_point(tx, ty, R2, px, py, x3b) if n3 == 2 else wa
    on_axis = np.sqrt(rho2) <= _TINY * scale
    x2a, x2b, flags = _turns(n3, wa, wb, np.arctan2(p2[1], p2[0]), on_axis, scale, ref, flags)
    return n3, x2a, x3a, x2b, x3b, flags


@njit(cache=True)
def _first_joint(F, p_world, k, scale, ref):
    """Solve for q1 such that the point p has coordinate k along joint 2's axis.

    With p1 = F_0⁻¹ p, r = R(F_1) e_z and t1 = translation of F_1:
    (Rz(q1) r) · p1 = k + r · t1. Returns (count, q1a, q1b, flags).
    """
    R0 = _rot(F[0])
    p1 = _tv(R0, _sub(p_world, _trans(F[0])))
    r = (F[1, 0, 2], F[1, 1, 2], F[1, 2, 2])
    t1 = _trans(F[1])
    ka = r[0] * p1[0] + r[1] * p1[1]
    kb = r[0] * p1[1] - r[1] * p1[0]
    kc = k + _dot(r, t1) - r[2] * p1[2]
    n, x1, x2 = _trig(ka, kb, kc, scale)
    if n == -1:
        return 1, ref, ref, SHOULDER_SINGULAR
    return n, x1, x2, 0


@njit(cache=True)
def _joint2_frame(F, q1, p):
    # (q1, rotation R of F_0 · Rz(q1) · F_1 (joint 2's frame, before its motion), p in it).
    RA = _mrz(_rot(F[0]), q1)
    R = _mm(RA, _rot(F[1]))
    t = _add(_mv(RA, _trans(F[1])), _trans(F[0]))
    return q1, R, _tv(R, _sub(p, t))


@njit(cache=True)
def _shoulder(F, p, k, scale, ref):
    """Solve joint 1 for a point p (base frame) [m]; return (count, (q1, R, p2) ×2, flags).

    q1 puts p at coordinate k [m] along joint 2's axis (`_first_joint`); R is the rotation
    of joint 2's frame F_0 · Rz(q1) · F_1 (before its motion), p2 the point p in it.
    """
    n1, q1a, q1b, f1 = _first_joint(F, p, k, scale, ref)
    return n1, (_joint2_frame(F, q1a, p), _joint2_frame(F, q1b, p)), f1


@njit(cache=True)
def _wrist_point(F, geo, T):
    """What both 6R families read first from the chain, geo and the target T.

    geo[1:4] is a wrist point in the tool frame, geo[4:7] a point of axis 4 in joint 4's
    frame (before its motion). Returns (the wrist point in the base frame, R and t
    of F_2, R of F_3, the axis-4 point in joint 3's frame, its coordinate along joint 2's
    axis, R(T · F_6⁻¹)).
    """
    RT = _rot(T)
    p = _add(_mv(RT, (geo[1], geo[2], geo[3])), _trans(T))
    R2, t2 = _rot(F[2]), _trans(F[2])
    R3 = _rot(F[3])
    P3 = _add(_mv(R3, (geo[4], geo[5], geo[6])), _trans(F[3]))
    k = t2[2] + R2[8] * P3[2]
    return p, R2, t2, R3, P3, k, _mt(RT, _rot(F[6]))


@njit(cache=True)
def _put(raw, flags, m, q, f):
    n = raw.shape[1]
    for j in range(n):
        raw[m, j] = wrap(q[j])
    flags[m] = f
    return m + 1
