"""Forward kinematics, joint frames and Jacobians of a stack of configurations (numba).

`blocks` computes one of them (`dharm.kernels.FK`, `FRAMES`, `JACOBIAN`, `JACOBIAN_TOOL`) for the rows
of Q (N, n) on the packed chain (`dharm.kernels.packed`), writing into the caller's
array seen as (N, m): m = 16 (a pose), 16·n (the joint frames) or 6·n (J, row-major).
It runs on all cores (prange); `blocks_serial` is its thread-free twin (the same bits),
for stacks below `dharm.kernels.PARALLEL_FROM`. Both expect finite input (the caller
checks).

A batch runs in blocks of B configurations. Inside a block every step is a loop over
the B lanes on structure-of-arrays scratch (entry e of lane b at [e * B + b]) and the
joints' sin/cos come from the branch-free `_sincos_lanes`, so LLVM vectorises across
configurations (libm's sin/cos would not vectorise). Each prange task allocates its
scratch once and runs _TASK consecutive blocks. The arithmetic is that of the
single-configuration kernels (`dharm.kernels.chain`), except that sin/cos may differ by
an ulp and products may fuse into FMAs (fastmath "contract"): results agree to a few ulps
of the arm's size (below 1e-15 for arms of about a metre).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from dharm.kernels import FK, FRAMES, JACOBIAN, JACOBIAN_TOOL
from dharm.kernels._jit import njit
from dharm.kernels.chain import _fk_into, _frames_into, _jacobian_into, kinds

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
def _lane_store(A, b, row, o):
    # row[o : o + 16] = lane b's transform (4, 4), row-major.
    for e in range(12):
        row[o + e] = A[e * B + b]
    row[o + 12], row[o + 13], row[o + 14], row[o + 15] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _lanes_axes(A, P, i):
    # Pass 1 of `_jacobian_into`, lane-wise: joint i's origin (r = 0-2) and axis (3-5)
    # into P at [(6i + r)B + b].
    o = 6 * i * B
    for b in range(B):
        P[o + b] = A[3 * B + b]
        P[o + B + b] = A[7 * B + b]
        P[o + 2 * B + b] = A[11 * B + b]
        P[o + 3 * B + b] = A[2 * B + b]
        P[o + 4 * B + b] = A[6 * B + b]
        P[o + 5 * B + b] = A[10 * B + b]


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
def _columns(kind, A, P, i, n, tool, out, k0, m):
    # Column i of the block's m Jacobians: out[k0 + b, r * n + i].
    for b in range(m):
        vx, vy, vz, wx, wy, wz = _column_lane(kind, A, P, b)
        if tool:
            vx, vy, vz = _turn_lane(A, b, vx, vy, vz)
            wx, wy, wz = _turn_lane(A, b, wx, wy, wz)
        row = out[k0 + b]
        row[i], row[n + i], row[2 * n + i] = vx, vy, vz
        row[3 * n + i], row[4 * n + i], row[5 * n + i] = wx, wy, wz


@njit(cache=True)
def _one(chain, types, q, what, row):
    # One configuration through the single-configuration kernel (libm sin/cos).
    n = types.shape[0]
    if what == FK:
        _fk_into(chain, types, q, row.reshape((4, 4)))
    elif what == FRAMES:
        _frames_into(chain, types, q, row.reshape((n, 4, 4)))
    else:
        _jacobian_into(chain, types, q, row.reshape((6, n)), what == JACOBIAN_TOOL)


@njit(cache=True, fastmath={"contract"})
def _task(chain, Q, what, out, t):
    # Task t: blocks [t·_TASK, (t + 1)·_TASK) of Q's rows; scratch allocated once.
    types = kinds(chain)
    n = types.shape[0]
    X = np.empty(n * B)
    A = np.empty(12 * B)
    s = np.empty(B)
    c = np.empty(B)
    P = np.empty(6 * n * B if what >= JACOBIAN else 0)
    k1 = t * _TASK * B  # task t's configurations: [k1, kend)
    kend = min(Q.shape[0], k1 + _TASK * B)
    for k0 in range(k1, kend, B):
        m = min(B, kend - k0)
        if not _lanes_load(types, Q, k0, m, X):
            for k in range(k0, k0 + m):
                _one(chain, types, Q[k], what, out[k])
            continue
        _lanes_start(chain[0], A)
        for i in range(n):
            _lanes_moved(A, types[i], X[i * B : (i + 1) * B], s, c)
            if what == FRAMES:
                for b in range(m):
                    _lane_store(A, b, out[k0 + b], 16 * i)
            elif what != FK:
                _lanes_axes(A, P, i)
            _lanes_fixed(A, chain[i + 1])
        if what == FK:
            for b in range(m):
                _lane_store(A, b, out[k0 + b], 0)
        elif what != FRAMES:
            for i in range(n):
                Pi = P[6 * i * B : 6 * (i + 1) * B]
                _columns(types[i], A, Pi, i, n, what == JACOBIAN_TOOL, out, k0, m)


@njit(cache=True)
def _tasks(N):
    # Number of prange tasks for N configurations (_TASK blocks each, the last fewer).
    return ((N + B - 1) // B + _TASK - 1) // _TASK


# Parallel even though it returns nothing: a cached plain function calling a parallel one
# can crash when loaded from numba's cache (numba issues #4807 and #8578).
@njit(cache=True, parallel=True, reads=("chain", "Q"))
def blocks(chain, Q, what, out):
    """Write `what` (FK, FRAMES, JACOBIAN, JACOBIAN_TOOL) of the rows of Q (N, n) into out (N, m)."""
    for t in prange(_tasks(Q.shape[0])):
        _task(chain, Q, what, out, t)


#: The thread-free twin of `blocks` (the same bits): no parallel compile, no thread pool.
blocks_serial = njit(cache=True, reads=("chain", "Q"))(blocks.py_func)
