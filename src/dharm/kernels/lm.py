"""The one Levenberg–Marquardt descent over the canonical chain (numba).

IK (`dharm.kernels.ik`), the closed-form polish, the guard's step-back and the escapes
use it. The step solves (Jᵀ W J + λ I) dq = Jᵀ W e with e = [p* − p; log(R* Rᵀ)] in
the base frame and λ = μ · E + λ_min, E = ½ eᵀ W e: large far from the target (a short,
gradient-like step that does not whip near a singularity) and vanishing at the target
(Gauss–Newton's fast convergence). μ adapts: halved after a step that lowers E,
quadrupled after one that does not (the step is then rejected). Joint limits are
enforced by wrapping revolute joints by 2π where that lands inside, else clamping; a
joint resting on a limit whose step points outwards is held for that step (an active
set). Joints marked `held` never move: the descent runs over the others alone.

Entry points: `workspace(n)` makes the scratch arrays of a descent (reuse them across
calls), `descend(...)` runs one descent in place, `descend_once(...)` (Python) runs one
from a copy of q0 and returns the result, `polish(...)` runs the same loop with no limit
or held joint (a much smaller compile, for the closed-form polish).

Units: F, T in [m]; q in [rad] (revolute) or [m] (prismatic); tolerances [m], [rad].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into
from dharm.kernels.linalg import cholesky_solve, masked_errors, pose_residual

__all__ = ["descend", "descend_once", "limit", "polish", "workspace"]

TWO_PI = 2.0 * np.pi
LAMBDA_MIN = 1e-10

#: Stall test: after STALL_FIRST iterations and then every STALL_WINDOW iterations the
#: error must have dropped below STALL_RATIO times its value at the last test (at the
#: start, first), or the descent gives up. Chosen on LWR4 and Panda descents from random
#: and mid-limit starts (iterations per solve until success; 6, 6, 0.3 before).
STALL_FIRST = 6
STALL_WINDOW = 3
STALL_RATIO = 0.5
#: A descent whose |Δp| + angle is below POLISH_BELOW [m + rad] may run POLISH_FACTOR
#: times the iteration budget.
POLISH_BELOW = 1e-3
POLISH_FACTOR = 4


@njit(cache=True)
def limit(q, lo, hi, revolute):
    """Return q inside [lo, hi]: wrapped by whole turns (revolute) where that lands inside, else clamped."""
    if q >= lo and q <= hi:
        return q
    if revolute:
        k = np.floor((q - lo) / TWO_PI)
        w = q - k * TWO_PI
        if w >= lo and w <= hi:
            return w
    return min(max(q, lo), hi)


@njit(cache=True)
def _pose_jacobian(F, types, q, A_out, J):
    # Tool pose into A_out (3x4) and the world Jacobian into J, in one pass.
    A = _jacobian_into(F, types, q, J, False)
    for r in range(3):
        for c in range(4):
            A_out[r, c] = A[4 * r + c]


@njit(cache=True)
def _energy(e, w):
    E = 0.0
    for r in range(6):
        E += 0.5 * w[r] * e[r] * e[r]
    return E


@njit(cache=True)
def _normal_equations(J, w, e, lam, H0, g):
    # H0 = Jᵀ W J + λ I, g = Jᵀ W e. Column i of W J is held in six scalars: half the
    # multiplications of summing J[r, i] w[r] J[r, j] and the same sums, in the same
    # order, to the bit.
    n = J.shape[1]
    for i in range(n):
        a0 = J[0, i] * w[0]
        a1 = J[1, i] * w[1]
        a2 = J[2, i] * w[2]
        a3 = J[3, i] * w[3]
        a4 = J[4, i] * w[4]
        a5 = J[5, i] * w[5]
        g[i] = a0 * e[0] + a1 * e[1] + a2 * e[2] + a3 * e[3] + a4 * e[4] + a5 * e[5]
        for j in range(i + 1):
            h = (
                a0 * J[0, j] + a1 * J[1, j] + a2 * J[2, j]
                + a3 * J[3, j] + a4 * J[4, j] + a5 * J[5, j]
            )  # fmt: skip
            H0[i, j] = h
            H0[j, i] = h
        H0[i, i] += lam


@njit(cache=True)
def _active_step(H0, g, q, qlim, held, limits, H, gf, free, dq):
    # Solve for dq over the free joints. Active set: a joint resting on a limit whose
    # step points outwards is held still and the step re-solved for the others
    # (clamping alone stalls there). Returns False when the system is not SPD. H0 may be
    # overwritten.
    n = q.shape[0]
    edge = False
    for i in range(n):
        free[i] = not held[i]
        if held[i] or (limits and (q[i] <= qlim[i, 0] or q[i] >= qlim[i, 1])):
            edge = True
    if not edge:
        # Nothing held and no joint on a limit (the common case): the active set stays
        # empty, so H0 is solved in place (the next iteration rebuilds it), no copy.
        return cholesky_solve(H0, g, n, dq)
    solved = False
    for _ in range(3):
        for i in range(n):
            for j in range(n):
                H[i, j] = H0[i, j] if (free[i] and free[j]) else (1.0 if i == j else 0.0)
            gf[i] = g[i] if free[i] else 0.0
        solved = cholesky_solve(H, gf, n, dq)
        if not solved or not limits:
            break
        changed = False
        for i in range(n):
            if free[i] and (
                (q[i] <= qlim[i, 0] and dq[i] < 0.0) or (q[i] >= qlim[i, 1] and dq[i] > 0.0)
            ):
                free[i] = False
                changed = True
        if not changed:
            break
    return solved


@njit(cache=True, reads=("F", "types", "T", "qlim", "w", "held"))
def descend(F, types, T, q, qlim, w, held, tol_pos, tol_rot, max_iter, limits, work):
    """Run LM from q (n,) toward T (4, 4), q updated in place; return (iterations, |Δp|, angle, ok).

    qlim (n, 2) bounds the joints when `limits`; w (6,) weights the task rows (a zero
    weight drops the row from the descent and from the success test); held (n,) bool
    marks joints that never move; tol_pos [m] and tol_rot [rad] end the descent;
    max_iter its budget (up to POLISH_FACTOR times more close to the target); work the
    scratch of `workspace(n)`. Given None, `held` and `qlim` compile away: no active set,
    no limit (numba prunes those branches; `polish` is that copy).
    """
    n = types.shape[0]
    A, J, e, e_new, H, g, dq, q_new, A_new, H0, gf, free, J_new = work
    _pose_jacobian(F, types, q, A, J)
    pos, ang = pose_residual(T, A, e)
    E = _energy(e, w)
    mu = 0.1
    it = 0
    E_check = E
    # Close to the target (near a singularity convergence turns linear) the descent is
    # polished for up to POLISH_FACTOR times the budget instead of being restarted.
    while it < max_iter or (it < POLISH_FACTOR * max_iter and pos + ang < POLISH_BELOW):
        mp, mr = masked_errors(e, w)
        if mp <= tol_pos and mr <= tol_rot:
            return it, pos, ang, True
        if it >= STALL_FIRST and (it - STALL_FIRST) % STALL_WINDOW == 0:
            # A descent whose error has not fallen below STALL_RATIO of its value a window
            # ago is caught in a local minimum or against a limit: a restart is cheaper.
            if E > STALL_RATIO * E_check and pos + ang > POLISH_BELOW:
                break
            E_check = E
        it += 1
        _normal_equations(J, w, e, mu * E + LAMBDA_MIN, H0, g)
        if held is None:
            solved = cholesky_solve(H0, g, n, dq)
        else:
            solved = _active_step(H0, g, q, qlim, held, limits, H, gf, free, dq)
        if not solved:
            mu *= 4.0
            continue
        for i in range(n):
            v = q[i] + dq[i]
            if qlim is None:
                q_new[i] = v
            else:
                q_new[i] = limit(v, qlim[i, 0], qlim[i, 1], types[i] == 0) if limits else v
        # The trial's Jacobian is computed with its pose: most trials are accepted.
        _pose_jacobian(F, types, q_new, A_new, J_new)
        pos_new, ang_new = pose_residual(T, A_new, e_new)
        E_new = _energy(e_new, w)
        if E_new < E:
            for i in range(n):
                q[i] = q_new[i]
            E = E_new
            pos, ang = pos_new, ang_new
            J, J_new = J_new, J
            A, A_new = A_new, A
            e, e_new = e_new, e
            mu = max(mu * 0.5, 1e-6)
        else:
            mu *= 4.0
            if mu > 1e8:
                break  # stuck: a local minimum or a limit; let a restart try
    mp, mr = masked_errors(e, w)
    return it, pos, ang, mp <= tol_pos and mr <= tol_rot


@njit(cache=True, reads=("F", "types", "T", "w"))
def polish(F, types, T, q, w, tol_pos, tol_rot, max_iter):
    """`descend` without limits or held joints: q (n,) polished toward T in place.

    ``descend(F, types, T, q, None, w, None, ..., False, work)``: the same loop, λ
    schedule, normal equations and Cholesky solve, compiled without the active set and
    the limits (about a quarter of `descend`'s compile, which a closed-form arm otherwise
    pays only for this), for the closed-form solvers' candidates that lost digits near a
    singularity. Returns True when the tolerances are met.
    """
    n = types.shape[0]
    # Its own scratch, not `workspace`'s (one kernel fewer to compile); the active set's
    # H, gf and free are never touched here.
    A = np.empty((3, 4))
    A_new = np.empty((3, 4))
    J = np.empty((6, n))
    J_new = np.empty((6, n))
    H0 = np.empty((n, n))
    v = np.empty(12 + 3 * n)
    free = np.empty(0, dtype=np.bool_)
    work = (
        A, J, v[0:6], v[6:12], H0, v[12 : 12 + n], v[12 + n : 12 + 2 * n],
        v[12 + 2 * n : 12 + 3 * n], A_new, H0, v[12 : 12 + n], free, J_new,
    )  # fmt: skip
    return descend(F, types, T, q, None, w, None, tol_pos, tol_rot, max_iter, False, work)[3]


@njit(cache=True)
def workspace(n):
    """Return the scratch arrays of `descend` for an n-joint chain (a tuple; reuse it).

    Five allocations and no reshape: the pairs of matrices are the two halves of one
    3-D array, the vectors views of one buffer (a reshaped view costs more than an
    allocation here).
    """
    P = np.empty((2, 3, 4))
    M = np.empty((2, 6, n))
    S = np.empty((2, n, n))
    v = np.empty(12 + 4 * n)
    e = v[0:6]
    e_new = v[6:12]
    g = v[12 : 12 + n]
    dq = v[12 + n : 12 + 2 * n]
    q_new = v[12 + 2 * n : 12 + 3 * n]
    gf = v[12 + 3 * n : 12 + 4 * n]
    free = np.empty(n, dtype=np.bool_)
    return (P[0], M[0], e, e_new, S[0], g, dq, q_new, P[1], S[1], gf, free, M[1])


def descend_once(F, types, T, q0, qlim, w, held, tol_pos, tol_rot, max_iter, limits):
    """Run one `descend` from a copy of q0 (n,); return (q, iterations, |Δp| [m], angle [rad], ok).

    A Python call: held (n,) bool joints stay at q0 (the guard's step-back pins joints
    this way), the others descend within qlim when `limits`.
    """
    q = np.array(q0, dtype=np.float64)
    held = np.ascontiguousarray(held, dtype=np.bool_)
    it, pos, ang, ok = descend(
        F, types, T, q, qlim, w, held, tol_pos, tol_rot, max_iter, limits, workspace(q.shape[0])
    )
    return q, int(it), float(pos), float(ang), bool(ok)
