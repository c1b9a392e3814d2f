"""Forward kinematics, joint frames and Jacobians of the canonical chain (numba).

Every function has a single-configuration form (no thread start-up cost, for control
loops) and a batch form over rows of a (N, n) array that runs on all cores (prange), in
blocks of configurations vectorised across the block (see "batches" below); ``*_batch``
allocates its result, ``*_batch_into`` writes into the caller's array. Single forms
return ``ok = False`` instead of raising when q holds a NaN/inf, so the caller can name
the bad entry without paying for a separate numpy check; batch forms expect finite input
(the caller checks).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from dharm.kernels._jit import njit


@njit(cache=True, inline="always")
def _step(A, kind, q, Fi):
    # Return A · M(q) · Fi with A a 12-tuple (rows of the 3x4 top of a homogeneous
    # transform): a rotation about z (kind 0) or a translation along z (kind 1), then Fi.
    # Scalars instead of arrays keep the product in registers.
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = A
    if kind == 0:
        c = np.cos(q)
        s = np.sin(q)
        a00, a01 = c * a00 + s * a01, c * a01 - s * a00
        a10, a11 = c * a10 + s * a11, c * a11 - s * a10
        a20, a21 = c * a20 + s * a21, c * a21 - s * a20
    else:
        a03 += q * a02
        a13 += q * a12
        a23 += q * a22
    return (
        a00 * Fi[0, 0] + a01 * Fi[1, 0] + a02 * Fi[2, 0],
        a00 * Fi[0, 1] + a01 * Fi[1, 1] + a02 * Fi[2, 1],
        a00 * Fi[0, 2] + a01 * Fi[1, 2] + a02 * Fi[2, 2],
        a00 * Fi[0, 3] + a01 * Fi[1, 3] + a02 * Fi[2, 3] + a03,
        a10 * Fi[0, 0] + a11 * Fi[1, 0] + a12 * Fi[2, 0],
        a10 * Fi[0, 1] + a11 * Fi[1, 1] + a12 * Fi[2, 1],
        a10 * Fi[0, 2] + a11 * Fi[1, 2] + a12 * Fi[2, 2],
        a10 * Fi[0, 3] + a11 * Fi[1, 3] + a12 * Fi[2, 3] + a13,
        a20 * Fi[0, 0] + a21 * Fi[1, 0] + a22 * Fi[2, 0],
        a20 * Fi[0, 1] + a21 * Fi[1, 1] + a22 * Fi[2, 1],
        a20 * Fi[0, 2] + a21 * Fi[1, 2] + a22 * Fi[2, 2],
        a20 * Fi[0, 3] + a21 * Fi[1, 3] + a22 * Fi[2, 3] + a23,
    )


@njit(cache=True, inline="always")
def _start(F0):
    return (
        F0[0, 0], F0[0, 1], F0[0, 2], F0[0, 3],
        F0[1, 0], F0[1, 1], F0[1, 2], F0[1, 3],
        F0[2, 0], F0[2, 1], F0[2, 2], F0[2, 3],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _store(A, out):
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = A[0], A[1], A[2], A[3]
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = A[4], A[5], A[6], A[7]
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = A[8], A[9], A[10], A[11]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _moved(A, kind, q):
    # A · M(q) without the fixed part (for joint frames).
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = A
    if kind == 0:
        c = np.cos(q)
        s = np.sin(q)
        a00, a01 = c * a00 + s * a01, c * a01 - s * a00
        a10, a11 = c * a10 + s * a11, c * a11 - s * a10
        a20, a21 = c * a20 + s * a21, c * a21 - s * a20
    else:
        a03 += q * a02
        a13 += q * a12
        a23 += q * a22
    return (a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23)


@njit(cache=True, reads=("F", "types", "q"))
def _fk_into(F, types, q, out):
    A = _start(F[0])
    for i in range(types.shape[0]):
        A = _step(A, types[i], q[i], F[i + 1])
    _store(A, out)


@njit(cache=True)
def finite(q):
    """Return True when every entry of the 1-D array q is finite."""
    for i in range(q.shape[0]):
        if not np.isfinite(q[i]):
            return False
    return True


@njit(cache=True)
def fk(F, types, q):
    """Return (T_base_tool (4, 4), ok) for one configuration q (n,)."""
    out = np.zeros((4, 4))
    if not finite(q):
        return out, False
    _fk_into(F, types, q, out)
    return out, True


@njit(cache=True, reads=("F", "types", "q"))
def _frames_into(F, types, q, frames):
    # frames[i] = F_0 M_1 … F_{i-1} M_i(q_i): joint i's frame after its motion (z = its axis).
    A = _start(F[0])
    for i in range(types.shape[0]):
        A = _moved(A, types[i], q[i])
        _store(A, frames[i])
        A = _step(A, 1, 0.0, F[i + 1])


@njit(cache=True)
def joint_frames(F, types, q):
    """Return (frames (n, 4, 4), ok) for one configuration."""
    frames = np.zeros((types.shape[0], 4, 4))
    if not finite(q):
        return frames, False
    _frames_into(F, types, q, frames)
    return frames, True


@njit(cache=True, reads=("F", "types", "q"))
def _axes_into(F, types, q, Z):
    # Joint axes z_i in the base frame (the joint frames' third columns) into Z (3, n).
    A = _start(F[0])
    for i in range(types.shape[0]):
        A = _moved(A, types[i], q[i])
        Z[0, i] = A[2]
        Z[1, i] = A[6]
        Z[2, i] = A[10]
        A = _step(A, 1, 0.0, F[i + 1])


@njit(cache=True, reads=("F", "types", "q"))
def _jacobian_into(F, types, q, J, tool_frame):
    # Geometric Jacobian, rows [v; w], reference point the tool origin; returns the tool pose.
    n = types.shape[0]
    # Pass 1: store each joint's axis z_i (rows 3-5) and origin o_i (rows 0-2) in J.
    A = _start(F[0])
    for i in range(n):
        A = _moved(A, types[i], q[i])
        J[0, i] = A[3]
        J[1, i] = A[7]
        J[2, i] = A[11]
        J[3, i] = A[2]
        J[4, i] = A[6]
        J[5, i] = A[10]
        A = _step(A, 1, 0.0, F[i + 1])
    px = A[3]
    py = A[7]
    pz = A[11]
    for i in range(n):
        zx = J[3, i]
        zy = J[4, i]
        zz = J[5, i]
        if types[i] == 0:
            dx = px - J[0, i]
            dy = py - J[1, i]
            dz = pz - J[2, i]
            J[0, i] = zy * dz - zz * dy
            J[1, i] = zz * dx - zx * dz
            J[2, i] = zx * dy - zy * dx
        else:
            J[0, i] = zx
            J[1, i] = zy
            J[2, i] = zz
            J[3, i] = 0.0
            J[4, i] = 0.0
            J[5, i] = 0.0
    if tool_frame:
        # Express both blocks in the tool frame: multiply by Rᵀ (R's columns are A[0,4,8]…).
        for i in range(n):
            for b in range(0, 6, 3):
                x = J[b, i]
                y = J[b + 1, i]
                z = J[b + 2, i]
                J[b, i] = A[0] * x + A[4] * y + A[8] * z
                J[b + 1, i] = A[1] * x + A[5] * y + A[9] * z
                J[b + 2, i] = A[2] * x + A[6] * y + A[10] * z
    return A  # the tool pose (12-tuple), for callers that need it too


@njit(cache=True)
def jacobian(F, types, q, tool_frame):
    """Return (J (6, n), ok) for one configuration; tool_frame selects the frame."""
    J = np.zeros((6, types.shape[0]))
    if not finite(q):
        return J, False
    _jacobian_into(F, types, q, J, tool_frame)
    return J, True


# --------------------------------------------------------------------------- batches
# A batch runs in blocks of B configurations. Inside a block every step is a loop over
# the B lanes on structure-of-arrays scratch (entry e of lane b at [e * B + b]) and the
# joints' sin/cos come from the branch-free `_sincos_lanes`, so LLVM vectorises across
# configurations (libm's sin/cos would not vectorise). Each prange task allocates its
# scratch once and runs _TASK consecutive blocks. The arithmetic is that of the
# single-configuration kernels, except that sin/cos may differ by an ulp and products may
# fuse into FMAs (fastmath "contract"): results agree to a few ulps of the arm's size
# (below 1e-15 for arms of about a metre).

B = 32  # configurations per block
Q_FAST = 1e5  # |q| bound of the block sin/cos [rad]; a block holding a larger (or non-finite)
# revolute value runs the single-configuration kernel per configuration (libm sin/cos).
_TASK = 32  # blocks per prange task

# Cody–Waite reduction x = k·π/2 + r, |r| ≲ π/4: _PIO2_HI is π/2 cut to 33 significant
# bits, so k·_PIO2_HI and x - k·_PIO2_HI are exact for |k| < 2**20; _PIO2_LO is the rest
# of π/2 rounded (its own error, 3.5e-27 · |k|, stays below 1e-21 for |x| ≤ Q_FAST).
_TWO_OVER_PI = 0.6366197723675814
_PIO2_HI = 1.5707963267341256  # 0x1.921fb544p+0
_PIO2_LO = 6.077100506506192e-11  # 0x1.0b4611a626331p-34
# Taylor coefficients of sin r = r + r·z·S(z) and cos r = 1 + z·C(z), z = r²: on
# |r| ≤ π/4 the first omitted terms are below 2e-19, far under half an ulp.
_S1, _S2, _S3, _S4, _S5, _S6, _S7, _S8 = (
    (-1) ** j / math.factorial(2 * j + 1) for j in range(1, 9)
)
_C1, _C2, _C3, _C4, _C5, _C6, _C7, _C8, _C9 = (
    (-1) ** j / math.factorial(2 * j) for j in range(1, 10)
)


@njit(cache=True, inline="always")
def _sincos_lanes(x, s, c):
    # s[b], c[b] = sin, cos of x[b] for the B lanes, to about an ulp; needs |x[b]| ≤ Q_FAST
    # (`_lanes_load` checks). Branch-free: the quadrant picks and signs are selects.
    for b in range(B):
        xb = x[b]
        k = np.floor(xb * _TWO_OVER_PI + 0.5)
        r = (xb - k * _PIO2_HI) - k * _PIO2_LO
        z = r * r
        ps = _S5 + z * (_S6 + z * (_S7 + z * _S8))
        ps = _S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * ps)))
        pc = _C5 + z * (_C6 + z * (_C7 + z * (_C8 + z * _C9)))
        pc = _C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * pc)))
        sr = r + r * z * ps
        cr = 1.0 + z * pc
        quadrant = np.int64(k) & 3
        odd = (quadrant & 1) == 1
        sv = cr if odd else sr
        cv = sr if odd else cr
        s[b] = -sv if (quadrant & 2) != 0 else sv
        c[b] = -cv if ((quadrant + 1) & 2) != 0 else cv


@njit(cache=True, reads=("types", "Q"))
def _lanes_load(types, Q, k0, m, X):
    # X[i * B + b] = Q[k0 + b, i], lanes past m padded with 0. Return True when every
    # revolute value is within ±Q_FAST (NaN and inf are not): the block can run.
    slow = 0
    for i in range(types.shape[0]):
        o = i * B
        for b in range(m):
            X[o + b] = Q[k0 + b, i]
        for b in range(m, B):
            X[o + b] = 0.0
        if types[i] == 0:
            for b in range(B):
                slow += not abs(X[o + b]) <= Q_FAST
    return slow == 0


@njit(cache=True, inline="always")
def _lanes_start(F0, A):
    for e in range(12):
        v = F0[e // 4, e % 4]
        for b in range(B):
            A[e * B + b] = v


@njit(cache=True, inline="always")
def _lanes_moved(A, kind, x, s, c):
    # A · M(x) lane-wise (`_moved`); x holds the lanes' joint values, s and c are scratch.
    if kind == 0:
        _sincos_lanes(x, s, c)
        for row in range(3):
            o = 4 * row * B
            for b in range(B):
                a0 = A[o + b]
                a1 = A[o + B + b]
                A[o + b] = c[b] * a0 + s[b] * a1
                A[o + B + b] = c[b] * a1 - s[b] * a0
    else:
        for row in range(3):
            o = 4 * row * B
            for b in range(B):
                A[o + 3 * B + b] += x[b] * A[o + 2 * B + b]


@njit(cache=True, inline="always")
def _lanes_fixed(A, Fi):
    # A · Fi lane-wise (the fixed part of `_step`).
    f00, f01, f02, f03 = Fi[0, 0], Fi[0, 1], Fi[0, 2], Fi[0, 3]
    f10, f11, f12, f13 = Fi[1, 0], Fi[1, 1], Fi[1, 2], Fi[1, 3]
    f20, f21, f22, f23 = Fi[2, 0], Fi[2, 1], Fi[2, 2], Fi[2, 3]
    for row in range(3):
        o = 4 * row * B
        for b in range(B):
            a0 = A[o + b]
            a1 = A[o + B + b]
            a2 = A[o + 2 * B + b]
            a3 = A[o + 3 * B + b]
            A[o + b] = a0 * f00 + a1 * f10 + a2 * f20
            A[o + B + b] = a0 * f01 + a1 * f11 + a2 * f21
            A[o + 2 * B + b] = a0 * f02 + a1 * f12 + a2 * f22
            A[o + 3 * B + b] = a0 * f03 + a1 * f13 + a2 * f23 + a3


@njit(cache=True, inline="always")
def _lane_store(A, b, T):
    # T (4, 4) = lane b's transform.
    for e in range(12):
        T[e // 4, e % 4] = A[e * B + b]
    T[3, 0], T[3, 1], T[3, 2], T[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True)
def _tasks(N):
    # Number of prange tasks for N configurations (_TASK blocks each, the last fewer).
    return ((N + B - 1) // B + _TASK - 1) // _TASK


# Each batch has a task body (scratch allocated once, then its blocks) and two parallel
# entry points over the tasks: `*_batch` allocates the result, `*_batch_into` writes into
# the caller's array. (Both are parallel: a cached plain function calling a parallel one
# can crash when loaded from numba's cache, numba issues #4807 and #8578.)
@njit(cache=True, fastmath={"contract"})
def _fk_task(F, types, Q, out, t):
    n = types.shape[0]
    X = np.empty(n * B)
    A = np.empty(12 * B)
    s = np.empty(B)
    c = np.empty(B)
    k1 = t * _TASK * B  # task t's configurations: [k1, kend)
    kend = min(Q.shape[0], k1 + _TASK * B)
    for k0 in range(k1, kend, B):
        m = min(B, kend - k0)
        if not _lanes_load(types, Q, k0, m, X):
            for k in range(k0, k0 + m):
                _fk_into(F, types, Q[k], out[k])
            continue
        _lanes_start(F[0], A)
        for i in range(n):
            _lanes_moved(A, types[i], X[i * B : (i + 1) * B], s, c)
            _lanes_fixed(A, F[i + 1])
        for b in range(m):
            _lane_store(A, b, out[k0 + b])


@njit(cache=True, parallel=True)
def fk_batch(F, types, Q):
    """Return T_base_tool (N, 4, 4) for configurations Q (N, n)."""
    out = np.empty((Q.shape[0], 4, 4))
    for t in prange(_tasks(Q.shape[0])):
        _fk_task(F, types, Q, out, t)
    return out


@njit(cache=True, parallel=True)
def fk_batch_into(F, types, Q, out):
    """Write T_base_tool of configurations Q (N, n) into out (N, 4, 4); return out."""
    for t in prange(_tasks(Q.shape[0])):
        _fk_task(F, types, Q, out, t)
    return out


@njit(cache=True, fastmath={"contract"})
def _frames_task(F, types, Q, out, t):
    n = types.shape[0]
    X = np.empty(n * B)
    A = np.empty(12 * B)
    s = np.empty(B)
    c = np.empty(B)
    k1 = t * _TASK * B  # task t's configurations: [k1, kend)
    kend = min(Q.shape[0], k1 + _TASK * B)
    for k0 in range(k1, kend, B):
        m = min(B, kend - k0)
        if not _lanes_load(types, Q, k0, m, X):
            for k in range(k0, k0 + m):
                _frames_into(F, types, Q[k], out[k])
            continue
        _lanes_start(F[0], A)
        for i in range(n):
            _lanes_moved(A, types[i], X[i * B : (i + 1) * B], s, c)
            for b in range(m):
                _lane_store(A, b, out[k0 + b, i])
            _lanes_fixed(A, F[i + 1])


@njit(cache=True, parallel=True)
def joint_frames_batch(F, types, Q):
    """Return frames (N, n, 4, 4) for configurations Q (N, n)."""
    out = np.empty((Q.shape[0], types.shape[0], 4, 4))
    for t in prange(_tasks(Q.shape[0])):
        _frames_task(F, types, Q, out, t)
    return out


@njit(cache=True, parallel=True)
def joint_frames_batch_into(F, types, Q, out):
    """Write the joint frames of configurations Q (N, n) into out (N, n, 4, 4); return out."""
    for t in prange(_tasks(Q.shape[0])):
        _frames_task(F, types, Q, out, t)
    return out


@njit(cache=True, fastmath={"contract"})
def _jacobian_task(F, types, Q, tool_frame, out, t):
    n = types.shape[0]
    X = np.empty(n * B)
    A = np.empty(12 * B)
    s = np.empty(B)
    c = np.empty(B)
    P = np.empty(6 * n * B)  # joint i's origin (r = 0-2), axis (3-5) at [(6i + r)B + b]
    k1 = t * _TASK * B  # task t's configurations: [k1, kend)
    kend = min(Q.shape[0], k1 + _TASK * B)
    for k0 in range(k1, kend, B):
        m = min(B, kend - k0)
        if not _lanes_load(types, Q, k0, m, X):
            for k in range(k0, k0 + m):
                _jacobian_into(F, types, Q[k], out[k], tool_frame)
            continue
        # Pass 1 of `_jacobian_into`, lane-wise: each joint's origin and axis.
        _lanes_start(F[0], A)
        for i in range(n):
            _lanes_moved(A, types[i], X[i * B : (i + 1) * B], s, c)
            o = 6 * i * B
            for b in range(B):
                P[o + b] = A[3 * B + b]
                P[o + B + b] = A[7 * B + b]
                P[o + 2 * B + b] = A[11 * B + b]
                P[o + 3 * B + b] = A[2 * B + b]
                P[o + 4 * B + b] = A[6 * B + b]
                P[o + 5 * B + b] = A[10 * B + b]
            _lanes_fixed(A, F[i + 1])
        # Pass 2 (and the tool-frame turn), written column by column.
        for i in range(n):
            Pi = P[6 * i * B : 6 * (i + 1) * B]
            if tool_frame:
                for b in range(m):
                    vx, vy, vz, wx, wy, wz = _column_lane(types[i], A, Pi, b)
                    vx, vy, vz = _turn_lane(A, b, vx, vy, vz)
                    wx, wy, wz = _turn_lane(A, b, wx, wy, wz)
                    _put_column(out, k0 + b, i, vx, vy, vz, wx, wy, wz)
            else:
                for b in range(m):
                    vx, vy, vz, wx, wy, wz = _column_lane(types[i], A, Pi, b)
                    _put_column(out, k0 + b, i, vx, vy, vz, wx, wy, wz)


@njit(cache=True, parallel=True)
def jacobian_batch(F, types, Q, tool_frame):
    """Return J (N, 6, n) for configurations Q (N, n)."""
    out = np.empty((Q.shape[0], 6, types.shape[0]))
    for t in prange(_tasks(Q.shape[0])):
        _jacobian_task(F, types, Q, tool_frame, out, t)
    return out


@njit(cache=True, parallel=True)
def jacobian_batch_into(F, types, Q, tool_frame, out):
    """Write J of configurations Q (N, n) into out (N, 6, n); return out."""
    for t in prange(_tasks(Q.shape[0])):
        _jacobian_task(F, types, Q, tool_frame, out, t)
    return out


@njit(cache=True, inline="always")
def _column_lane(kind, A, P, b):
    # Lane b's Jacobian column (v; w) from the joint's origin and axis P (pass 2 of
    # `_jacobian_into`); the tool origin is A's translation.
    zx = P[3 * B + b]
    zy = P[4 * B + b]
    zz = P[5 * B + b]
    if kind == 0:
        dx = A[3 * B + b] - P[b]
        dy = A[7 * B + b] - P[B + b]
        dz = A[11 * B + b] - P[2 * B + b]
        return zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx, zx, zy, zz
    return zx, zy, zz, 0.0, 0.0, 0.0


@njit(cache=True, inline="always")
def _turn_lane(A, b, x, y, z):
    # Rᵀ (x, y, z) with R lane b's tool rotation (the tool-frame turn of `_jacobian_into`).
    return (
        A[b] * x + A[4 * B + b] * y + A[8 * B + b] * z,
        A[B + b] * x + A[5 * B + b] * y + A[9 * B + b] * z,
        A[2 * B + b] * x + A[6 * B + b] * y + A[10 * B + b] * z,
    )


@njit(cache=True, inline="always")
def _put_column(out, k, i, vx, vy, vz, wx, wy, wz):
    out[k, 0, i] = vx
    out[k, 1, i] = vy
    out[k, 2, i] = vz
    out[k, 3, i] = wx
    out[k, 4, i] = wy
    out[k, 5, i] = wz


# Thread-free twins of the batch kernels (the same bits), for stacks below
# `dharm.kernels.PARALLEL_FROM`: no parallel compile, no thread pool.
fk_batch_serial = njit(cache=True)(fk_batch.py_func)
fk_batch_into_serial = njit(cache=True)(fk_batch_into.py_func)
joint_frames_batch_serial = njit(cache=True)(joint_frames_batch.py_func)
joint_frames_batch_into_serial = njit(cache=True)(joint_frames_batch_into.py_func)
jacobian_batch_serial = njit(cache=True)(jacobian_batch.py_func)
jacobian_batch_into_serial = njit(cache=True)(jacobian_batch_into.py_func)
