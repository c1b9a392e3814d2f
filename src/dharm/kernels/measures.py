"""Singularity measures of the canonical chain from its world Jacobian (numba).

Per configuration the kernels return five figures, in this row order (`ROWS`):

    sigma_min, sigma_max   smallest and largest of the min(6, n) singular values of the
                           6×n world Jacobian (linear rows [m/rad], angular rows [rad/rad])
    condition              sigma_max / sigma_min, +inf when sigma_min <= 1e-12 · sigma_max
                           (this includes sigma_min == 0 and an all-zero Jacobian)
    manipulability         the product of those singular values: √det(J Jᵀ) for n ≥ 6,
                           √det(Jᵀ J) for n < 6 (where det(J Jᵀ) is always 0)
    parallel_index         max |z_i · z_j| over the watched pairs (0 when none), clipped to 1

Singular values come from the one Jacobi SVD (`dharm.kernels.linalg.jacobi`) of the
min(6, n) rows or columns of J. Batches rotate `LANES` configurations in lockstep
(`linalg.jacobi_lanes`); a lone configuration runs the same rotations in scalar code.

Watched pairs are an (m, 2) int64 array of 0-based joint indices. Single forms return
``ok = False`` for non-finite q, like `dharm.kernels.chain`.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit
from dharm.kernels.chain import _axes_into, _jacobian_into, finite
from dharm.kernels.linalg import jacobi, jacobi_lanes

#: Row order of the (5, N) arrays the kernels return.
ROWS = ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index")

#: Configurations rotated in lockstep: enough independent divisions and square roots
#: to hide their latency (32 ran fastest on AVX-512 among 4, 8, 16, 24, 32 and 64).
LANES = 32

#: Layout of a thresholds record th (6,) float64 (`Thresholds.as_array`): on P, on σ_min,
#: on the condition number (≤ 0: the condition number is not used), warning then critical.
TH_P_WARNING, TH_P_CRITICAL, TH_S_WARNING, TH_S_CRITICAL, TH_C_WARNING, TH_C_CRITICAL = range(6)
THRESHOLDS = 6
#: State codes (`dharm.singularity.State`).
NORMAL, WARNING, CRITICAL = 0, 1, 2

#: sigma_min at or below this fraction of sigma_max counts as exactly singular.
SINGULAR_RATIO = 1e-12

# Configurations per prange task: amortises the scratch arrays each task allocates.
_TASK = 16 * LANES


@njit(cache=True, inline="always")
def _load_lane(J, W, lane):
    # Copy J (6, n) into lane `lane` of W as min(6, n) vectors of length max(6, n):
    # the rows of J when n > 6, its columns otherwise.
    n = J.shape[1]
    if n > 6:
        for r in range(6):
            for c in range(n):
                W[r, c, lane] = J[r, c]
    else:
        for r in range(6):
            for c in range(n):
                W[c, r, lane] = J[r, c]


@njit(cache=True, inline="always")
def axis_cos(A, types, i, j, revolute_row, prismatic_row):
    """Return z_i · z_j, joint axes read from A: rows revolute_row.. +2 of column i for a
    revolute joint, prismatic_row.. for a prismatic one (3, 0 in a world Jacobian, whose
    angular column is a revolute joint's axis and linear column a prismatic one's;
    0, 0 in the (3, n) axes of `chain._axes_into`)."""
    ri = revolute_row if types[i] == 0 else prismatic_row
    rj = revolute_row if types[j] == 0 else prismatic_row
    return A[ri, i] * A[rj, j] + A[ri + 1, i] * A[rj + 1, j] + A[ri + 2, i] * A[rj + 2, j]


@njit(cache=True, inline="always")
def _worst(A, types, pairs, revolute_row, prismatic_row):
    best, which, cw = -1.0, -1, 0.0
    for m in range(pairs.shape[0]):
        c = axis_cos(A, types, pairs[m, 0], pairs[m, 1], revolute_row, prismatic_row)
        if abs(c) > best:
            best, which, cw = abs(c), m, c
    return cw, which


@njit(cache=True)
def worst_pair(J, types, pairs):
    """Return (c, m): the cosine of the watched pair closest to parallel in the world
    Jacobian J (6, n) and its row of pairs (m, 2); (0, -1) when nothing is watched.

    The one home of P: P = min(|c|, 1) (`_pair_index`, `parallel_index`), and the
    guard's frozen joint and the P-penalty's gradient come from m.
    """
    return _worst(J, types, pairs, 3, 0)


@njit(cache=True, inline="always")
def _pair_index(J, types, pairs):
    # P from the world Jacobian J (6, n).
    return min(abs(_worst(J, types, pairs, 3, 0)[0]), 1.0)


@njit(cache=True, inline="always")
def _finish(lo, hi, prod, out, col):
    out[0, col] = lo
    out[1, col] = hi
    out[2, col] = np.inf if lo <= SINGULAR_RATIO * hi else hi / lo
    out[3, col] = prod


@njit(cache=True)
def _jacobi_one(W, p, L, out):
    """Write measures 0-3 of the p vectors W[:, :L] (overwritten) into out[:, 0]."""
    sig2 = np.empty(p)
    jacobi(W, p, L, sig2, W, False)
    lo = np.inf
    hi = 0.0
    prod = 1.0
    for i in range(p):
        sv = np.sqrt(sig2[i])
        lo = min(lo, sv)
        hi = max(hi, sv)
        prod *= sv
    _finish(lo, hi, prod, out, 0)


@njit(cache=True)
def _jacobi_lanes(W, p, L, norm2, out):
    """Write measures 0-3 of each lane of W (p, L, K) (overwritten) into out[:, lane].

    norm2 (p, K) is scratch.
    """
    jacobi_lanes(W, p, L, norm2)
    for lane in range(W.shape[2]):
        lo = np.inf
        hi = 0.0
        prod = 1.0
        for i in range(p):
            sv = np.sqrt(norm2[i, lane])
            lo = min(lo, sv)
            hi = max(hi, sv)
            prod *= sv
        _finish(lo, hi, prod, out, lane)


@njit(cache=True)
def _run_task(F, types, pairs, Q, Q0, joints, grid, sizes, start, stop, out):
    # Measures of configurations start..stop-1 into out[:, 0:stop-start]. With Q
    # non-empty they are rows of Q; otherwise grid points: C-order flat index t over
    # the grid `sizes`, joints[a] set to grid[a, index_a], the other joints from Q0.
    n = types.shape[0]
    p = min(6, n)
    L = max(6, n)
    J = np.empty((6, n))
    q = Q0.copy()
    W = np.empty((p, L, LANES))
    norm2 = np.empty((p, LANES))
    block = np.empty((5, LANES))
    for first in range(start, stop, LANES):
        used = min(LANES, stop - first)
        for lane in range(LANES):
            if lane < used:
                t = first + lane
                if Q.shape[0] > 0:
                    _jacobian_into(F, types, Q[t], J, False)
                else:
                    for a in range(joints.shape[0] - 1, -1, -1):
                        q[joints[a]] = grid[a, t % sizes[a]]
                        t //= sizes[a]
                    _jacobian_into(F, types, q, J, False)
                _load_lane(J, W, lane)
                block[4, lane] = _pair_index(J, types, pairs)
            else:
                # Idle lanes get zero vectors, which the rotations skip.
                for i in range(p):
                    for k in range(L):
                        W[i, k, lane] = 0.0
        _jacobi_lanes(W, p, L, norm2, block)
        for lane in range(used):
            for r in range(5):
                out[r, first - start + lane] = block[r, lane]


@njit(cache=True)
def figures(J, types, pairs, out):
    """Write the figures (5,) of the world Jacobian J (6, n) into out; rows as in `ROWS`.

    The one home of a configuration's figures: `measures`, the tracking loop and the
    guard cycle all call it on the Jacobian they already have.
    """
    n = J.shape[1]
    p = min(6, n)
    L = max(6, n)
    W = np.empty((p, L))
    # Element loops, not W[:, :] = J: an array assignment compiles numpy's broadcasting
    # and its error messages, seconds of first-use compiling for six rows.
    for r in range(6):
        for c in range(n):
            if n > 6:
                W[r, c] = J[r, c]
            else:
                W[c, r] = J[r, c]
    res = np.zeros((5, 1))
    res[4, 0] = _pair_index(J, types, pairs)
    _jacobi_one(W, p, L, res)
    for r in range(5):
        out[r] = res[r, 0]


@njit(cache=True)
def measures(F, types, q, pairs):
    """Return (figures (5,), ok) for one configuration q (n,); rows as in `ROWS`."""
    n = types.shape[0]
    out = np.zeros(5)
    if not finite(q):
        return out, False
    J = np.empty((6, n))
    _jacobian_into(F, types, q, J, False)
    figures(J, types, pairs, out)
    return out, True


@njit(cache=True, parallel=True)
def measures_batch(F, types, Q, pairs):
    """Return figures (5, N) for configurations Q (N, n); rows as in `ROWS`."""
    N = Q.shape[0]
    out = np.empty((5, N))
    empty_i = np.zeros(0, dtype=np.int64)
    empty_g = np.zeros((0, 1))
    q0 = np.zeros(types.shape[0])
    tasks = (N + _TASK - 1) // _TASK
    for k in prange(tasks):
        start = k * _TASK
        stop = min(N, start + _TASK)
        _run_task(
            F, types, pairs, Q, q0, empty_i, empty_g, empty_i, start, stop, out[:, start:stop]
        )
    return out


@njit(cache=True, parallel=True)
def measures_grid(F, types, pairs, q0, joints, grid, sizes, start, count, out):
    """Write the figures of grid points start..start+count-1 (C order) into out (5, count).

    joints (k,) int64 are the scanned joints, grid (k, m) their values (row a uses its
    first sizes[a] entries), q0 (n,) the values of the other joints, out (5, count) the
    figures of those points (rows as in `ROWS`). Configurations and Jacobians live in
    per-task scratch only, so a call needs no memory beyond `out`.
    """
    noQ = np.zeros((0, types.shape[0]))
    tasks = (count + _TASK - 1) // _TASK
    for k in prange(tasks):
        lo = start + k * _TASK
        hi = min(start + count, lo + _TASK)
        _run_task(
            F, types, pairs, noQ, q0, joints, grid, sizes, lo, hi, out[:, lo - start : hi - start]
        )


@njit(cache=True, inline="always")
def _axes_index(F, types, q, pairs, Z):
    # P from the joint axes z_i in the base frame, Z (3, n).
    _axes_into(F, types, q, Z)
    return min(abs(_worst(Z, types, pairs, 0, 0)[0]), 1.0)


@njit(cache=True)
def parallel_index(F, types, q, pairs):
    """Return (P, ok) for one configuration: max |z_i · z_j| over pairs (m, 2), 0 if m = 0."""
    if not finite(q):
        return 0.0, False
    return _axes_index(F, types, q, pairs, np.empty((3, types.shape[0]))), True


@njit(cache=True, parallel=True)
def parallel_index_batch(F, types, Q, pairs):
    """Return P (N,) for configurations Q (N, n)."""
    N = Q.shape[0]
    out = np.empty(N)
    tasks = (N + _TASK - 1) // _TASK
    for k in prange(tasks):
        Z = np.empty((3, types.shape[0]))
        for t in range(k * _TASK, min(N, (k + 1) * _TASK)):
            out[t] = _axes_index(F, types, Q[t], pairs, Z)
    return out


# The same batch kernels compiled without threads: for a few hundred configurations
# (a screened path, a guard's look-ahead) starting the thread pool costs more than the
# work, and on a busy machine waiting for a worker thread can take milliseconds.
measures_batch_serial = njit(cache=True)(measures_batch.py_func)
parallel_index_batch_serial = njit(cache=True)(parallel_index_batch.py_func)


# ----------------------------------------------------------------------------- the state rule
@njit(cache=True, inline="always")
def _past(P, sigma, cond, p_th, s_th, c_th, p_band, s_factor):
    # Past a threshold, with its band: p_band lowers the P threshold, s_factor raises
    # the σ threshold and lowers the condition one (c_th ≤ 0: condition not used).
    if P >= p_th - p_band or sigma <= s_th * s_factor:
        return True
    return c_th > 0.0 and cond >= c_th / s_factor


@njit(cache=True)
def classify(state, P, sigma, cond, th, band, factor):
    """Return the next state code from the previous one: the one state rule.

    A configuration is critical when a figure is past its critical threshold (P ≥ p,
    σ_min ≤ s, condition ≥ c; th (6,) as `TH_*`), else warning when one is past its
    warning threshold, else normal. With hysteresis (band > 0 [-] on P, factor > 1 [-]
    on σ_min and the condition) a state is left only once every figure is back beyond
    the band: P < p − band, σ_min > s·factor, condition < c / factor. band = 0,
    factor = 1 and any previous state give the plain rule.
    """
    pw, sw, cw = th[TH_P_WARNING], th[TH_S_WARNING], th[TH_C_WARNING]
    pc, sc, cc = th[TH_P_CRITICAL], th[TH_S_CRITICAL], th[TH_C_CRITICAL]
    crit_enter = _past(P, sigma, cond, pc, sc, cc, 0.0, 1.0)
    warn_enter = _past(P, sigma, cond, pw, sw, cw, 0.0, 1.0)
    if state == CRITICAL:
        if crit_enter or _past(P, sigma, cond, pc, sc, cc, band, factor):
            return CRITICAL
        if warn_enter or _past(P, sigma, cond, pw, sw, cw, band, factor):
            return WARNING
        return NORMAL
    if crit_enter:
        return CRITICAL
    if warn_enter:
        return WARNING
    if state == WARNING and _past(P, sigma, cond, pw, sw, cw, band, factor):
        return WARNING
    return NORMAL


@njit(cache=True)
def classify_batch(P, sigma, cond, th):
    """Return the state codes (N,) int8 of figures P, sigma, cond (N,): the plain rule."""
    out = np.empty(P.shape[0], dtype=np.int8)
    for k in range(P.shape[0]):
        out[k] = classify(NORMAL, P[k], sigma[k], cond[k], th, 0.0, 1.0)
    return out
