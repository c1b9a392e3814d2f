"""The tracking loop: a whole Cartesian path tracked in one compiled call (numba).

Each controller has its own loop kernel, so a run compiles only the controllers it
uses: `track_plain` here (the pseudo-inverse and fixed damped least squares: one SVD
solve per cycle, limits recorded, not enforced) and
`dharm.kernels.control.guarded.track_guarded`. Both share the cycle's pieces below:

- `start`: the loop's per-cycle arrays (`rate.scratch` holds the solve's), and
  `begin`: a cycle's start (observe, stop or command) for both loops;
- `observe`: one Jacobian per cycle, from which the pose error e = [p* − p; log(R* Rᵀ)]
  against pose min(k, N − 1) and the figures (σ_min, condition, P) of the row come;
- `finished`: the path is over and the errors are within tol_pos [m] and tol_rot [rad];
- `command`: v = twist_k + gain·e (no feed-forward after the path's end), weighted;
- `advance`: the row records q̇ and q ← q + q̇ dt.

A row of out (N + overrun cycles, 2n + TRACK_FIGURES) is [q | q̇ | F_* columns]; the
last written row commands q̇ = 0. Options come as one `TRACK_OPTIONS` record o.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import finite
from dharm.kernels.control import options as opt
from dharm.kernels.control.rate import scratch, svd_solve
from dharm.kernels.ik import _pose_jacobian, pose_residual
from dharm.kernels.measures import figures

__all__ = ["GO", "advance", "begin", "command", "finished", "observe", "start", "track_plain"]

#: `begin`'s answer when the cycle goes on to its solve (otherwise a status code).
GO = -1


@njit(cache=True)
def start(q0):
    """Return a loop's per-cycle arrays: (q (a copy of q0), A (3, 4), J (6, n), e, b, figs).

    e (6,) the pose error, b (6,) the weighted command, figs (5,) the figures (`observe`).
    """
    return (
        q0.copy(),
        np.empty((3, 4)),
        np.empty((6, q0.shape[0])),
        np.empty(6),
        np.empty(6),
        np.empty(5),
    )


@njit(cache=True)
def observe(F, types, pairs, pose, q, A, J, e, figs, row):
    """Start row (2n + TRACK_FIGURES,) at q: [q | 0 | figures]; return False if not finite.

    Writes the tool pose into A (3, 4), the world Jacobian into J (6, n) (the cycle's
    only one), the pose error toward pose (4, 4) into e (6,) and [σ_min, σ_max,
    condition, manipulability, P] into figs (5,).
    """
    n = q.shape[0]
    for i in range(n):
        row[i] = q[i]
        row[n + i] = 0.0
    if not finite(q):
        for i in range(2 * n, row.shape[0]):
            row[i] = np.nan
        return False
    _pose_jacobian(F, types, q, A, J)
    pe, re = pose_residual(pose, A, e)
    figures(J, types, pairs, figs)
    f = 2 * n
    row[f + opt.F_POS] = pe
    row[f + opt.F_ROT] = re
    row[f + opt.F_SIGMA] = figs[0]
    row[f + opt.F_COND] = figs[2]
    row[f + opt.F_P] = figs[4]
    row[f + opt.F_DAMPING] = 0.0
    row[f + opt.F_SCALE] = 1.0
    return np.isfinite(pe) and np.isfinite(re)


@njit(cache=True)
def begin(F, types, pairs, poses, twists, k, K, cyc, row, o, sw):
    """Start cycle k of K: `observe` row k, then return GO with the command in b, or the
    status that ends the loop there (NON_FINITE, COMPLETED, or OVERRUN on the last row).

    cyc: `start`'s arrays; o: the `TRACK_OPTIONS` record; sw (6,) the weights' roots.
    """
    q, A, J, e, b, figs = cyc
    n = q.shape[0]
    N = poses.shape[0]
    if not observe(F, types, pairs, poses[min(k, N - 1)], q, A, J, e, figs, row):
        return opt.NON_FINITE
    if finished(row, n, k, N, o.tol_pos, o.tol_rot):
        return opt.COMPLETED
    if k == K - 1:
        return opt.OVERRUN
    command(twists, k, o.gain, e, sw, b)
    return GO


@njit(cache=True)
def finished(row, n, k, N, tol_pos, tol_rot):
    """Return True once the path is over (k ≥ N − 1) and the row's errors are within tol."""
    return k >= N - 1 and row[2 * n + opt.F_POS] <= tol_pos and row[2 * n + opt.F_ROT] <= tol_rot


@njit(cache=True)
def command(twists, k, gain, e, sw, b):
    """Write the weighted command b = W^½ (twist_k + gain·e) (6,); no twist past the path."""
    N = twists.shape[0]
    kk = min(k, N - 1)
    for r in range(6):
        ff = twists[kk, r] if k < N else 0.0
        b[r] = sw[r] * (ff + gain * e[r])


@njit(cache=True)
def advance(row, q, qd, dt):
    """Record q̇ (n,) in row and step q ← q + q̇ dt; return False if q̇ is not finite."""
    n = q.shape[0]
    if not finite(qd):
        return False
    for i in range(n):
        row[n + i] = qd[i]
        q[i] += qd[i] * dt
    return True


@njit(cache=True)
def track_plain(F, types, pairs, poses, twists, dt, q0, o, out):
    """Track poses (N, 4, 4) with twists (N, 6) from q0 by q̇ = J⁺v; return (M, status).

    o.damping λ [m]: 0 for the pseudo-inverse (singular values ≤ o.rcond·σ_max
    skipped), > 0 for fixed damped least squares. Unweighted; the speed and position
    limits are not enforced. Rows as in the module docstring; status COMPLETED,
    OVERRUN (out's rows ran out) or NON_FINITE.
    """
    n = q0.shape[0]
    K = out.shape[0]
    cyc = start(q0)
    q, J, b = cyc[0], cyc[2], cyc[4]
    blocked, G, Qm, sig2, qd = scratch(n, False)
    sw = np.ones(6)
    lam2 = o.damping * o.damping
    for k in range(K):
        row = out[k]
        end = begin(F, types, pairs, poses, twists, k, K, cyc, row, o, sw)
        if end != GO:
            return k + 1, end
        row[2 * n + opt.F_DAMPING] = o.damping
        svd_solve(J, sw, b, lam2, o.rcond, blocked, G, Qm, sig2, qd)
        if not advance(row, q, qd, dt):
            return k + 1, opt.NON_FINITE
    return K, opt.OVERRUN
