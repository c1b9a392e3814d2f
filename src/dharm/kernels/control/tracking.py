"""The tracking loop: a whole Cartesian path tracked in one compiled call (numba).

Each cycle computes the Jacobian once, the pose error and the figures from it, and
solves for q̇ with `dharm.kernels.control.rate` (pinv, dls, or the guarded solve with
limits, self-motion and the P-penalty, seed 000 §3.2: λ_P·(P(q + τ q̇) − p_on)₊² added
to the damped least-squares cost, P of the worst watched pair linearised as P + τ ∇P·q̇).
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import nullspace as ns
from dharm.kernels._jit import njit
from dharm.kernels.chain import finite
from dharm.kernels.control.rate import _figures, _limited_solve, _solve, damping2
from dharm.kernels.ik import _pose_jacobian, pose_residual

#: Controllers of `track`.
PINV, DLS, GUARDED = 0, 1, 2
#: Status codes returned by `track`.
COMPLETED, OVERRUN, NON_FINITE = 0, 1, 2

# Slots of `track`'s params array: feedback gain [1/s], damping [m], σ where damping
# starts, self-motion gain [rad²/s], tolerances [m], [rad], SVD cut-off, the self-motion
# objective's weights α (alignment) and β (manipulability), its activation p_on, its
# share of the speed limits, the P-penalty λ_P [m²/s²].
T_GAIN, T_DAMPING, T_SIGMA_DAMPING, T_NULL_GAIN, T_TOL_POS, T_TOL_ROT, T_RCOND = range(7)
T_NULL_ALPHA, T_NULL_BETA, T_P_ON, T_NULL_SHARE, T_P_PENALTY, T_P_HORIZON = range(7, 13)
TRACK_PARAMS = 13
# Columns of `track`'s figures array.
F_POS, F_ROT, F_SIGMA, F_COND, F_P, F_DAMPING, F_SCALE = range(7)
TRACK_FIGURES = 7


@njit(cache=True)
def _penalty(J, types, pairs, weight, horizon, p_on, g, coef):
    # g = ∇P of the worst watched pair (P = |c|, ∇P = sign(c) ∇c); coef = [λ_P τ², λ_P τ P̃]
    # with P̃ = P − p_on past the activation, zero (and no penalty) below it.
    g[:] = 0.0
    c, m = ns.worst_pair(J, types, pairs)
    over = abs(c) - p_on
    coef[0] = weight * horizon * horizon if over > 0.0 else 0.0
    coef[1] = weight * horizon * max(over, 0.0)
    if m >= 0:
        ns.cos_gradient(J, types, pairs[m, 0], pairs[m, 1], 1.0 if c >= 0.0 else -1.0, g)


@njit(cache=True)
def track(F, types, pairs, poses, twists, dt, q0, mode, params, sw, qd_max, qlim, out):
    """Track poses (N, 4, 4) with feed-forward twists (N, 6) from q0; return (M, status).

    Each cycle k: e = [p* − p; log(R* Rᵀ)] against pose min(k, N − 1), v = twist + gain·e
    (no feed-forward after the path's end), q̇ from the `mode` controller, q ← q + q̇ dt.
    After the path the loop holds its last pose until the errors are within tol_pos [m]
    and tol_rot [rad] (COMPLETED) or out's rows run out (OVERRUN); NON_FINITE if q stops
    being finite. Row k of out (N + overrun cycles, 2n + TRACK_FIGURES) receives
    [q | q̇ | figures (F_* columns)], the last written row commanding q̇ = 0. params holds
    the T_* slots. Only GUARDED enforces the speed and position limits and adds the
    self-motion (n > 6, α or β > 0, gain > 0) and the P-penalty (λ_P > 0).
    """
    N = poses.shape[0]
    n = types.shape[0]
    gain, lam, rcond = params[T_GAIN], params[T_DAMPING], params[T_RCOND]
    alpha, beta, p_on = params[T_NULL_ALPHA], params[T_NULL_BETA], params[T_P_ON]
    guarded = mode == GUARDED
    use_null = guarded and n > 6 and params[T_NULL_GAIN] > 0.0 and (alpha > 0.0 or beta > 0.0)
    use_push = guarded and params[T_P_PENALTY] > 0.0 and pairs.shape[0] > 0
    p = min(6, n)
    q = q0.copy()
    A = np.empty((3, 4))
    J = np.empty((6, n))
    G = np.empty((p, max(6, n)))
    Qm = np.empty((p, p))
    sig2 = np.empty(p)
    e = np.empty(6)
    b = np.empty(6)
    figs = np.empty(5)
    qd = np.zeros(n)
    blocked = np.zeros(n, dtype=np.bool_)
    pen = (np.zeros(n if use_push else 0), np.zeros(2))
    grad = np.zeros(n if use_null else 0)
    null = (grad, params[T_NULL_SHARE] * qd_max, params[T_NULL_GAIN : T_NULL_GAIN + 1],
            np.empty(n), np.empty((6, 6)), qd_max)  # fmt: skip
    M6 = null[4]
    for k in range(out.shape[0]):
        kk = min(k, N - 1)
        row = out[k]
        row[:n] = q
        row[n : 2 * n] = 0.0
        f = row[2 * n :]
        if not finite(q):
            f[:] = np.nan
            return k + 1, NON_FINITE
        _pose_jacobian(F, types, q, A, J)
        pe, re = pose_residual(poses[kk], A, e)
        _figures(J, types, pairs, figs)
        f[F_POS], f[F_ROT], f[F_SIGMA], f[F_COND], f[F_P] = pe, re, figs[0], figs[2], figs[4]
        f[F_DAMPING], f[F_SCALE] = 0.0, 1.0
        if not (np.isfinite(pe) and np.isfinite(re)):
            return k + 1, NON_FINITE
        if k >= N - 1 and pe <= params[T_TOL_POS] and re <= params[T_TOL_ROT]:
            return k + 1, COMPLETED
        if k == out.shape[0] - 1:
            break
        for r in range(6):
            b[r] = sw[r] * ((twists[kk, r] if k < N else 0.0) + gain * e[r])
        if mode == PINV:
            lam2 = 0.0
        elif mode == DLS:
            lam2 = lam * lam
        else:
            lam2 = damping2(figs[0], params[T_SIGMA_DAMPING], lam)
        f[F_DAMPING] = np.sqrt(lam2)
        blocked[:] = False
        if guarded:
            if use_null:
                if figs[0] < params[T_SIGMA_DAMPING]:
                    # Near a rank loss the arm's own σ_min matters more than a spent
                    # redundancy: the self-motion climbs the manipulability instead.
                    ns.objective_gradient(J, types, pairs, p_on, 0.0, 1.0, grad, M6)
                else:
                    ns.objective_gradient(J, types, pairs, p_on, alpha, beta, grad, M6)
            if use_push:
                _penalty(J, types, pairs, params[T_P_PENALTY], params[T_P_HORIZON], p_on, *pen)
            f[F_SCALE] = _limited_solve(
                J, sw, b, lam2, rcond, blocked, G, Qm, sig2, qd, pen, null, q, qd_max, qlim, dt
            )
        else:
            none = (grad[:0], qd_max, params[:1], qd, M6, qd_max)
            _solve(J, sw, b, lam2, rcond, blocked, G, Qm, sig2, qd, (pen[0][:0], pen[1]), none)
        if not finite(qd):
            return k + 1, NON_FINITE
        row[n : 2 * n] = qd
        q += qd * dt
    return out.shape[0], OVERRUN
