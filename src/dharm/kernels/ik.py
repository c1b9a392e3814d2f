"""Numerical inverse kinematics: restarts of the one Levenberg–Marquardt descent (numba).

Each attempt runs `dharm.kernels.lm.descend`; the answer is verified by a fresh FK.
A restart draws q uniformly inside the limits from a per-target splitmix64 stream, so
results do not depend on thread scheduling.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from dharm.kernels._jit import njit
from dharm.kernels.chain import _fk_into, kinds
from dharm.kernels.linalg import cholesky_solve as _cholesky_solve  # noqa: F401 (control)
from dharm.kernels.linalg import masked_errors as _masked_errors
from dharm.kernels.linalg import pose_residual
from dharm.kernels.lm import (
    _pose_jacobian,  # noqa: F401 (control, until it switches)
    descend,
)
from dharm.kernels.lm import limit as _limit
from dharm.kernels.lm import workspace as _workspace

TWO_PI = 2.0 * np.pi

# Status codes returned with every solve.
CONVERGED = 0
ITERATIONS = 1  # budget spent, best residual above tolerance
NON_FINITE = 2  # target or q0 not finite


@njit(cache=True, inline="always")
def _splitmix(state):
    state = (state + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = state
    z = ((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = z ^ (z >> np.uint64(31))
    return state, (z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, reads=("F", "types", "T", "qlim", "w"))
def _descend(F, types, T, q, qlim, w, tol_pos, tol_rot, max_iter, limits, work):
    """`dharm.kernels.lm.descend` with no joint held (the closed-form polish calls it).

    Deprecated: call `lm.descend` with a `held` mask.
    """
    held = np.zeros(q.shape[0], dtype=np.bool_)
    return descend(F, types, T, q, qlim, w, held, tol_pos, tol_rot, max_iter, limits, work)


# Layout of the stats row every solve returns.
S_ITERATIONS, S_RESTARTS, S_STATUS, S_POS, S_ROT, S_MPOS, S_MROT, S_INSIDE = range(8)
N_STATS = 8


# Inlined into its one caller, `_solve_verified`: one compiled function fewer.
@njit(cache=True, inline="always")
def _solve_into(F, types, qlim, o, T, q0, q_out, stats, q, best, held, work):
    # Writes q_out and stats[S_ITERATIONS], stats[S_RESTARTS], stats[S_STATUS] and the
    # search's own residual in stats[S_POS], stats[S_ROT] (the verification overwrites it).
    n = types.shape[0]
    stats[S_ITERATIONS] = 0.0
    stats[S_RESTARTS] = 0.0
    for i in range(n):
        q_out[i] = q0[i]  # never leave q_out uninitialised, even when refusing to start
    for r in range(4):
        for c in range(4):
            if not math.isfinite(T[r, c]):
                stats[S_STATUS] = NON_FINITE
                return
    for i in range(n):
        if not math.isfinite(q0[i]):
            stats[S_STATUS] = NON_FINITE
            return
    w = o.weights
    limits = o.joint_limits
    restarts = o.restarts
    # A target beyond the reach bound cannot be met: one descent finds the closest pose,
    # restarts would only spend time.
    dx = T[0, 3] - F[0, 0, 3]
    dy = T[1, 3] - F[0, 1, 3]
    dz = T[2, 3] - F[0, 2, 3]
    if (
        w[0] > 0.0
        and w[1] > 0.0
        and w[2] > 0.0
        and math.sqrt(dx * dx + dy * dy + dz * dz) > o.reach
    ):
        restarts = 0
    for i in range(n):
        held[i] = False
        best[i] = q0[i]  # what comes back when every descent diverges (a target at 1e308)
    best_E = np.inf
    best_pos = np.inf
    best_ang = np.inf
    total = 0
    # The restart stream depends on the seed and the target, not on the target's place
    # in a batch: a single solve and the same target inside a batch give the same q.
    state = o.seed
    for r in range(3):
        for c in range(4):
            state, u = _splitmix(state ^ np.uint64(np.int64(T[r, c] * 1e12) & 0x7FFFFFFFFFFFFFFF))
    # The first restart starts from the middle of the limits (unless the start was
    # there already): from there a descent meets the target more often than from a
    # random draw (LWR4: 9.2 against 12.3 iterations per solve; Panda: 16 against 28).
    mid = 1 if o.restart_mid else 0
    if mid:
        same = True
        for i in range(n):
            v = _limit(q0[i], qlim[i, 0], qlim[i, 1], types[i] == 0) if limits else q0[i]
            if abs(v - 0.5 * (qlim[i, 0] + qlim[i, 1])) > 1e-9:
                same = False
        if same:
            mid = 0
    for attempt in range(restarts + 1):
        if attempt == 0:
            for i in range(n):
                q[i] = _limit(q0[i], qlim[i, 0], qlim[i, 1], types[i] == 0) if limits else q0[i]
        elif attempt == mid:
            for i in range(n):
                q[i] = 0.5 * (qlim[i, 0] + qlim[i, 1])
        else:
            for i in range(n):
                state, u = _splitmix(state)
                q[i] = qlim[i, 0] + u * (qlim[i, 1] - qlim[i, 0])
        # Every other random restart descends without the limits and then wraps the
        # revolute joints into them by whole turns: clamping can trap a descent against a
        # limit that a free descent walks around.
        free = limits and attempt > mid and (attempt - mid) % 2 == 1
        it, pos, ang, ok = descend(
            F, types, T, q, qlim, w, held, o.tol_pos, o.tol_rot, o.max_iterations,
            limits and not free, work,
        )  # fmt: skip
        total += it
        if free:
            inside = True
            for i in range(n):
                v = _limit(q[i], qlim[i, 0], qlim[i, 1], types[i] == 0)
                turns = (v - q[i]) / TWO_PI
                if abs(turns - np.floor(turns + 0.5)) > 1e-12:
                    inside = False  # clamped, not wrapped: the pose would change
                q[i] = v
            if not inside:
                continue  # the free solution needs a joint outside its limits
        score = pos + ang
        finite = math.isfinite(score)
        for i in range(n):
            if not math.isfinite(q[i]):
                finite = False
        if finite and (ok or score < best_E):
            best_E = score
            best_pos = pos
            best_ang = ang
            for i in range(n):
                best[i] = q[i]
        if ok:
            stats[S_RESTARTS] = attempt
            stats[S_STATUS] = CONVERGED
            break
    else:
        stats[S_RESTARTS] = restarts
        stats[S_STATUS] = ITERATIONS
    for i in range(n):
        q_out[i] = best[i]
    stats[S_ITERATIONS] = total
    stats[S_POS] = best_pos
    stats[S_ROT] = best_ang


@njit(cache=True, reads=("F", "types", "qlim", "T", "q0"))
def _solve_verified(F, types, qlim, o, T, q0, q, st):
    """Solve one target T (4, 4) from q0 (n,) into q (n,) and stats st (N_STATS,).

    F (n + 1, 4, 4) and types (n,): the chain (a packed chain serves as F); qlim (n, 2);
    o: one `IK_OPTIONS` record. Returns the verdict: True when FK of q meets the
    tolerances on the weighted axes and, under `o.joint_limits`, q lies inside the limits.
    """
    n = types.shape[0]
    # One scratch allocation for the search (q, best, the verification's pose and
    # residual) and one for the descent's workspace: allocations were a fifth of a solve.
    s = np.empty(2 * n + 22)
    held = np.empty(n, dtype=np.bool_)
    _solve_into(F, types, qlim, o, T, q0, q, st, s[:n], s[n : 2 * n], held, _workspace(n))
    # The verdict is re-derived from a fresh FK of the returned q, never taken from the search.
    A = s[2 * n : 2 * n + 16].reshape((4, 4))
    e = s[2 * n + 16 : 2 * n + 22]
    _fk_into(F, types, q, A)
    st[S_POS], st[S_ROT] = pose_residual(T, A, e)
    st[S_MPOS], st[S_MROT] = _masked_errors(e, o.weights)
    inside = 1.0
    for i in range(n):
        if not (q[i] >= qlim[i, 0] and q[i] <= qlim[i, 1]):
            inside = 0.0
    st[S_INSIDE] = inside
    if st[S_STATUS] == NON_FINITE:
        return False
    return (
        st[S_MPOS] <= o.tol_pos and st[S_MROT] <= o.tol_rot and (inside > 0.0 or not o.joint_limits)
    )


def solve(chain, qlim, opts, T, q0):
    """Solve one target T (4, 4) from q0 (n,); return (q, stats (N_STATS,)).

    chain: the packed chain (`robot.chain`); qlim (n, 2); opts: `ik_options(...)`. A
    Python wrapper of `dharm.kernels.ik_entry.solve_one` (the compiled entry `robot.ik`
    uses), for the rarer calls: the time budget's rounds and the diagnosis.
    """
    from dharm.kernels.ik_entry import solve_one

    n = chain.shape[0] - 1
    out = np.zeros(n + N_STATS)
    solve_one(chain, qlim, opts, T, q0, out)
    return out[:n], out[n:]


@njit(cache=True, parallel=True, reads=("chain", "qlim", "opts", "T", "Q0"))
def solve_batch(chain, qlim, opts, T, Q0):
    """Solve targets T (N, 4, 4) from Q0 (N, n) across all cores; return (Q, stats (N, N_STATS)).

    chain: the packed chain; qlim (n, 2); opts: `ik_options(...)` (one record).
    """
    N = T.shape[0]
    types = kinds(chain)
    Q = np.empty((N, types.shape[0]))
    st = np.zeros((N, N_STATS))
    for k in prange(N):
        # The record is taken inside the loop: a parallel loop cannot capture one.
        _solve_verified(chain, types, qlim, opts[0], T[k], Q0[k], Q[k], st[k])
    return Q, st


@njit(cache=True)
def pose_status(T, tol):
    """Return 0 when T (4, 4) is a finite homogeneous transform to tol, else a code > 0."""
    for r in range(4):
        for c in range(4):
            if not math.isfinite(T[r, c]):
                return 1
    if abs(T[3, 0]) > tol or abs(T[3, 1]) > tol or abs(T[3, 2]) > tol or abs(T[3, 3] - 1.0) > tol:
        return 2
    for a in range(3):
        for b in range(3):
            d = T[0, a] * T[0, b] + T[1, a] * T[1, b] + T[2, a] * T[2, b]
            if abs(d - (1.0 if a == b else 0.0)) > tol:
                return 3
    det = (
        T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
        - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
        + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0])
    )
    return 4 if det < 0.0 else 0


@njit(cache=True, reads=("F", "types", "T", "q", "w"))
def _verify_into(F, types, T, q, w, out):
    A = np.empty((4, 4))
    e = np.empty(6)
    _fk_into(F, types, q, A)
    out[0], out[1] = pose_residual(T, A, e)
    out[2], out[3] = _masked_errors(e, w)


@njit(cache=True)
def verify(F, types, T, q, w):
    """Return [|Δp| [m], angle [rad], masked |Δp|, masked |rotation vector|] of FK(q) vs T."""
    out = np.empty(4)
    _verify_into(F, types, T, q, w, out)
    return out


@njit(cache=True, parallel=True)
def verify_batch(F, types, T, Q, w):
    """Return `verify` (N, 4) for targets T (N, 4, 4) and configurations Q (N, n)."""
    N = T.shape[0]
    out = np.empty((N, 4))
    for k in prange(N):
        _verify_into(F, types, T[k], Q[k], w, out[k])
    return out


@njit(cache=True, reads=("chain", "qlim", "opts", "T", "q0"))
def solve_path(chain, qlim, opts, T, q0):
    """Solve targets T (N, 4, 4) in order, each warm-started from the previous answer.

    chain: the packed chain; qlim (n, 2); opts: `ik_options(...)`, as a rule with no
    restarts and no reach bound (a local descent from the neighbour stays on its branch).
    Returns (Q (N, n), stats (N, N_STATS)); a failed sample keeps its best q and the
    next sample starts from it.
    """
    N = T.shape[0]
    types = kinds(chain)
    n = types.shape[0]
    o = opts[0]
    Q = np.empty((N, n))
    st = np.zeros((N, N_STATS))
    prev = q0.copy()
    for k in range(N):
        _solve_verified(chain, types, qlim, o, T[k], prev, Q[k], st[k])
        for i in range(n):
            prev[i] = Q[k, i]
    return Q, st


# Thread-free twins of the batch kernels, for stacks too small to pay for the thread pool.
solve_batch_serial = njit(cache=True, reads=("chain", "qlim", "opts", "T", "Q0"))(
    solve_batch.py_func
)
verify_batch_serial = njit(cache=True)(verify_batch.py_func)
