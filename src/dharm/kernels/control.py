"""Resolved-rate control kernels: the whole tracking loop and one guard cycle (numba).

Every cycle solves ``J q̇ ≈ v`` (v a tool twist [vx vy vz wx wy wz] in base axes) in
the task-weighted sense

    min ‖W^½ (J q̇ − v)‖² + λ² ‖q̇‖²        →  q̇ = Σ_i σ_i / (σ_i² + λ²) · v_i u_iᵀ W^½ v

through a one-sided (Hestenes) Jacobi SVD of W^½ J. The SVD makes every variant one
formula: λ = 0 with a cut-off at `rcond`·σ_max is the plain pseudo-inverse, a fixed λ
is damped least squares, and a λ that rises as σ_min falls (`damping2`) is the
singularity-robust inverse of Nakamura–Hanafusa and Chiaverini. A singular value of
exactly zero is skipped, so the result is finite at an exact singularity whatever λ.

Joints are "blocked" by zeroing their columns before the SVD: a joint stopped at a
position limit (tracking) or frozen by the guard gets q̇ = 0 and the others solve the
task alone. On a redundant arm (n > 6) the self-motion of `dharm.kernels.nullspace`
(the one projector, objective and gradient replanning uses too) is added: its gradient
once per cycle from the cycle's Jacobian, projected onto the null space of the joints
left free. The P-penalty (seed 000 §3.2) adds λ_P·(P(q + τ q̇) − p_on)₊² to the damped
least-squares cost (P of the worst watched pair, linearised: P + τ ∇P·q̇), solved by
the normal equations (`_penalised_solve`): it holds the arm back from the alignment at
the cost of task accuracy, and costs nothing while P < p_on.

The Jacobian is computed once per cycle; σ_min, condition, manipulability and P come
from it (`_figures`).

Units: Jacobian linear rows [m/rad], angular rows [rad/rad]; λ and σ in the same mixed
units; q̇ [rad/s, m/s]; dt [s].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import nullspace as ns
from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into, finite
from dharm.kernels.ik import _cholesky_solve as _cholesky_n
from dharm.kernels.ik import _pose_jacobian, pose_residual
from dharm.kernels.measures import _jacobi_one, _pair_index

#: Controllers of `track`.
PINV, DLS, GUARDED = 0, 1, 2
#: Status codes returned by `track`.
COMPLETED, OVERRUN, NON_FINITE = 0, 1, 2
#: Status codes returned by `guard_step` (nothing is written unless OK).
OK, BAD_INPUT, OVERFLOW = 0, 1, 2
#: Inputs larger than this [rad, m, m/s, rad/s] are refused by the guard: their
#: products would overflow (the square of 1e154 is past the largest double).
HUGE = 1e150
#: Guard states (the same codes as `dharm.singularity.state`).
NORMAL, WARNING, CRITICAL = 0, 1, 2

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

# Slots of `guard_step`'s params array.
G_LATENCY, G_LAMBDA_MIN, G_LAMBDA_MAX, G_SIGMA_DAMPING, G_RCOND, G_DEFAULT_FREEZE = range(6)
G_P_WARNING, G_P_CRITICAL, G_S_WARNING, G_S_CRITICAL, G_C_WARNING, G_C_CRITICAL = range(6, 12)
G_P_BAND, G_S_FACTOR = range(12, 14)
GUARD_PARAMS = 14
# Slots of `guard_step`'s figures output.
O_SIGMA, O_COND, O_MANIP, O_P, O_DAMPING, O_SCALE, O_PAIR = range(7)
GUARD_FIGURES = 7

_SWEEPS = 30
# Rows whose cosine is below this are orthogonal to rounding: not rotated.
_COS2 = 1e-26
# A row whose squared norm is below this fraction of ‖J‖_F² is rounding noise.
_FLOOR2 = 1e-30


@njit(cache=True, inline="always")
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@njit(cache=True, inline="always")
def damping2(sigma, sigma_damping, lam_max):
    """Return λ² [mixed units²]: 0 for σ ≥ sigma_damping, rising as (1 − (σ/σ_d)²)² to λ_max².

    The square makes λ² continuous with a continuous slope at σ_d (C¹), so the joint
    velocities do not jump when the damping switches on.
    """
    if sigma >= sigma_damping:
        return 0.0
    r = sigma / sigma_damping
    u = 1.0 - r * r
    return lam_max * lam_max * u * u


@njit(cache=True)
def _load(J, sw, blocked, G):
    # G: the rows of W^½ J (n ≥ 6) or its columns (n < 6), blocked columns zeroed.
    for r in range(6):
        for c in range(J.shape[1]):
            x = 0.0 if blocked[c] else sw[r] * J[r, c]
            if J.shape[1] >= 6:
                G[r, c] = x
            else:
                G[c, r] = x


@njit(cache=True)
def _svd(G, Q, sig2):
    """Rotate the p rows of G (p, L) until mutually orthogonal (one-sided Jacobi).

    Q (p, p) receives the accumulated rotation (G_after = Q · G_before) and sig2 (p,)
    the squared row norms, the squared singular values. Returns σ_max².
    """
    p, L = G.shape
    Q[:, :] = 0.0
    for i in range(p):
        Q[i, i] = 1.0
        sig2[i] = _dot(G[i], G[i])
    floor2 = sig2.sum() * _FLOOR2
    for _sweep in range(_SWEEPS):
        rotated = False
        for i in range(p - 1):
            for j in range(i + 1, p):
                a, b = sig2[i], sig2[j]
                if a <= floor2 or b <= floor2:
                    continue
                g = _dot(G[i], G[j])
                if g * g <= _COS2 * a * b:
                    continue
                rotated = True
                zeta = (b - a) / (2.0 * g)
                t = 1.0 / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                if zeta < 0.0:
                    t = -t
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = c * t
                ai = aj = 0.0
                for k in range(L):
                    x, y = G[i, k], G[j, k]
                    xi = c * x - s * y
                    yj = s * x + c * y
                    G[i, k] = xi
                    G[j, k] = yj
                    ai += xi * xi
                    aj += yj * yj
                sig2[i], sig2[j] = ai, aj
                for k in range(p):
                    x, y = Q[i, k], Q[j, k]
                    Q[i, k] = c * x - s * y
                    Q[j, k] = s * x + c * y
        if not rotated:
            break
    return sig2.max()


@njit(cache=True)
def _apply(G, Q, sig2, b, lam2, cut2, qd):
    """Write q̇ = Σ_i σ_i/(σ_i² + λ²) v_i u_iᵀ b into qd, skipping σ_i² ≤ cut2.

    Rows of G are σ_i v_iᵀ (n ≥ 6; rows of Q are u_iᵀ) or σ_i u_iᵀ (n < 6; rows of Q
    are v_iᵀ): either way one division per singular value and no 1/σ.
    """
    n = qd.shape[0]
    wide = n >= 6
    left, right = (Q, G) if wide else (G, Q)  # rows: σ-scaled or unit u_iᵀ, v_iᵀ
    qd[:] = 0.0
    for i in range(G.shape[0]):
        if sig2[i] <= cut2:
            continue
        proj = 0.0
        for r in range(6):
            proj += left[i, r] * b[r]
        f = proj / (sig2[i] + lam2)
        for c in range(n):
            qd[c] += f * right[i, c]


@njit(cache=True)
def _cholesky6(M):
    """Factor the SPD 6×6 M = L Lᵀ in place (L in the lower triangle); return log det L.

    Returns -1e300 when M is not positive definite to rounding (a pivot ≤ 0).
    """
    out = 0.0
    for j in range(6):
        d = M[j, j]
        for k in range(j):
            d -= M[j, k] * M[j, k]
        if d <= 0.0:
            return -1e300
        d = np.sqrt(d)
        M[j, j] = d
        out += np.log(d)
        for i in range(j + 1, 6):
            s = M[i, j]
            for k in range(j):
                s -= M[i, k] * M[j, k]
            M[i, j] = s / d
    return out


@njit(cache=True)
def _gram(J, sw, blocked, lam2, M):
    # M = Jw Jwᵀ + λ² I (lower triangle), Jw = W^½ J without the blocked columns.
    n = J.shape[1]
    for r in range(6):
        for c in range(r + 1):
            s = 0.0
            for k in range(n):
                if not blocked[k]:
                    s += J[r, k] * J[c, k]
            M[r, c] = sw[r] * sw[c] * s
        M[r, r] += lam2


@njit(cache=True)
def _speed_ratio(qd, qd_max):
    worst = 0.0
    for i in range(qd.shape[0]):
        worst = max(worst, abs(qd[i]) / qd_max[i])
    return worst


@njit(cache=True)
def _cholesky_solve(J, sw, b, lam2, blocked, qd, M):
    """Write q̇ = Jwᵀ (Jw Jwᵀ + λ² I)⁻¹ b into qd, Jw = W^½ J without the blocked columns.

    The 6×6 normal equations by Cholesky: cheaper than the SVD, for callers whose λ² is
    bounded away from zero (the guard's damping_min), which keeps the system SPD.
    """
    _gram(J, sw, blocked, lam2, M)
    if _cholesky6(M) < -1e299:  # not SPD (λ² too small for a rank-deficient J): stand still
        qd[:] = 0.0
        return
    y = np.empty(6)
    for i in range(6):
        s = b[i]
        for k in range(i):
            s -= M[i, k] * y[k]
        y[i] = s / M[i, i]
    for i in range(5, -1, -1):
        s = y[i]
        for k in range(i + 1, 6):
            s -= M[k, i] * y[k]
        y[i] = s / M[i, i]
    y *= sw
    for c in range(J.shape[1]):
        qd[c] = 0.0 if blocked[c] else _dot(J[:, c], y)


@njit(cache=True)
def _penalised_solve(J, sw, b, lam2, blocked, pen, qd):
    """Write the P-penalised damped solution into qd (n,): the normal equations

        (Jwᵀ Jw + λ² I + λ_P τ² g gᵀ) q̇ = Jwᵀ b − λ_P τ P g,   Jw = W^½ J (free columns),

    the minimum of ‖W^½(J q̇ − v)‖² + λ²‖q̇‖² + λ_P·(P + τ g·q̇)², g = ∇P, by Cholesky.
    pen: (g (n,), [λ_P τ², λ_P τ P]). Stands still if the system is not positive definite.
    """
    g, coef = pen
    n = J.shape[1]
    H = np.empty((n, n))
    r = np.empty(n)
    tr = 0.0
    for i in range(n):
        for j in range(i + 1):
            s = 0.0
            if not (blocked[i] or blocked[j]):
                for k in range(6):
                    s += sw[k] * sw[k] * J[k, i] * J[k, j]
                s += coef[0] * g[i] * g[j]
            H[i, j] = s
            H[j, i] = s
        tr += H[i, i]
        s = 0.0
        if not blocked[i]:
            for k in range(6):
                s += sw[k] * J[k, i] * b[k]
            s -= coef[1] * g[i]
        r[i] = s
    for i in range(n):
        H[i, i] += lam2 + 1e-12 * tr + 1e-300 if not blocked[i] else 1.0
    if not _cholesky_n(H, r, n, qd):
        qd[:] = 0.0


@njit(cache=True)
def _solve(J, sw, b, lam2, rcond, blocked, G, Q, sig2, qd, pen, null):
    """One weighted (damped) solve with blocked columns, plus the self-motion.

    G empty (0 rows): the Cholesky route (λ² > 0 required); pen[0] not empty: the
    P-penalised normal equations (`_penalised_solve`); else the SVD route. null: (gradient (n,) or empty, budget (n,), gain (1,),
    scratch z (n,), M (6, 6), qd_max (n,)): the self-motion `nullspace.descend` adds.
    """
    if G.shape[0] == 0:
        _cholesky_solve(J, sw, b, lam2, blocked, qd, Q)
        return
    if pen[0].shape[0] > 0:
        _penalised_solve(J, sw, b, lam2, blocked, pen, qd)
        return
    _load(J, sw, blocked, G)
    top = _svd(G, Q, sig2)
    cut2 = max(rcond * rcond * top, 1e-300)
    _apply(G, Q, sig2, b, lam2, cut2, qd)
    grad, budget, gain, z, M, qd_max = null
    if grad.shape[0] > 0:
        ns.descend(J, blocked, grad, budget, gain[0], z, M)
        # The task keeps priority: the self-motion is shortened so that task + self-motion
        # stays inside the speed limits, never the task slowed down for it.
        s = _room(qd, z, qd_max)
        for c in range(qd.shape[0]):
            qd[c] += s * z[c]


@njit(cache=True)
def _room(qd, z, qd_max):
    # Largest s in [0, 1] with |qd_i + s z_i| ≤ qd_max_i for every joint (0 if qd is over).
    s = 1.0
    for i in range(qd.shape[0]):
        m = qd_max[i]
        if abs(qd[i]) >= m:
            return 0.0
        if z[i] > 0.0:
            s = min(s, (m - qd[i]) / z[i])
        elif z[i] < 0.0:
            s = min(s, (-m - qd[i]) / z[i])
    return max(s, 0.0)


@njit(cache=True)
def _limited_solve(J, sw, b, lam2, rcond, blocked, G, Q, sig2, qd, pen, null, q, qd_max, qlim, dt):
    """Solve, then enforce the limits; return the uniform speed scale applied (≤ 1).

    A joint at a position limit that the solution would push further is blocked and the
    task re-solved by the others; a joint that would cross a limit within dt has its step
    cut to land on it. Then q̇ is scaled uniformly so that max |q̇_i|/q̇max_i ≤ 1.
    """
    n = q.shape[0]
    scale = 1.0
    for _attempt in range(n + 1):
        _solve(J, sw, b, lam2, rcond, blocked, G, Q, sig2, qd, pen, null)
        r = _speed_ratio(qd, qd_max)
        scale = 1.0
        if r > 1.0:
            scale = 1.0 / r
            for c in range(n):
                # The clip only removes the rounding of the division (ratio ≤ 1 exactly).
                qd[c] = min(max(qd[c] * scale, -qd_max[c]), qd_max[c])
        again = False
        for c in range(n):
            if blocked[c]:
                continue
            lo = qlim[c, 0]
            hi = qlim[c, 1]
            if (q[c] >= hi and qd[c] > 0.0) or (q[c] <= lo and qd[c] < 0.0):
                blocked[c] = True
                again = True
        if not again:
            break
    for c in range(n):
        if blocked[c]:
            qd[c] = 0.0
            continue
        # Only outward motion is cut: a joint already outside may always move back in.
        nxt = q[c] + qd[c] * dt
        if qd[c] > 0.0 and nxt > qlim[c, 1]:
            qd[c] = max(0.0, (qlim[c, 1] - q[c]) / dt)
        elif qd[c] < 0.0 and nxt < qlim[c, 0]:
            qd[c] = min(0.0, (qlim[c, 0] - q[c]) / dt)
    return scale


@njit(cache=True)
def _figures(J, types, pairs, out):
    """Write [σ_min, σ_max, condition, manipulability, P] of J (6, n) into out (5,)."""
    n = J.shape[1]
    p = min(6, n)
    L = max(6, n)
    W = np.empty((p, L))
    if n > 6:
        W[:, :] = J
    else:
        W[:, :] = J.T
    res = np.zeros((5, 1))
    res[4, 0] = _pair_index(J, types, pairs)
    _jacobi_one(W, p, L, res)
    for r in range(5):
        out[r] = res[r, 0]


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


@njit(cache=True, inline="always")
def _past(P, sigma, cond, p_th, s_th, c_th, p_band, s_factor):
    # Past a threshold, with its band: p_band lowers the P threshold, s_factor raises
    # the σ threshold and lowers the condition one (c_th ≤ 0: condition not used).
    if P >= p_th - p_band or sigma <= s_th * s_factor:
        return True
    return c_th > 0.0 and cond >= c_th / s_factor


@njit(cache=True)
def classify(state, P, sigma, cond, params):
    """Return the next state (NORMAL/WARNING/CRITICAL) from the previous one, with hysteresis.

    A state is entered when a figure passes its threshold (P ≥ p, σ ≤ s, condition ≥ c)
    and left only once every figure is back beyond the band (P < p − p_band, σ > s·s_factor,
    condition < c / s_factor).
    """
    pb, sf = params[G_P_BAND], params[G_S_FACTOR]
    pw, sw, cw = params[G_P_WARNING], params[G_S_WARNING], params[G_C_WARNING]
    pc, sc, cc = params[G_P_CRITICAL], params[G_S_CRITICAL], params[G_C_CRITICAL]
    crit_enter = _past(P, sigma, cond, pc, sc, cc, 0.0, 1.0)
    warn_enter = _past(P, sigma, cond, pw, sw, cw, 0.0, 1.0)
    if state == CRITICAL:
        if crit_enter or _past(P, sigma, cond, pc, sc, cc, pb, sf):
            return CRITICAL
        if warn_enter or _past(P, sigma, cond, pw, sw, cw, pb, sf):
            return WARNING
        return NORMAL
    if crit_enter:
        return CRITICAL
    if warn_enter:
        return WARNING
    if state == WARNING and _past(P, sigma, cond, pw, sw, cw, pb, sf):
        return WARNING
    return NORMAL


@njit(cache=True, inline="always")
def _sane(x):
    # Finite and small enough that products of it cannot overflow.
    for i in range(x.shape[0]):
        if not (abs(x[i]) <= HUGE):
            return False
    return True


@njit(cache=True)
def guard_step(
    F, types, pairs, q, qd_prev, v, dt, params, sw, qd_max, qlim, freeze, io, qd, frozen, out
):
    """One guard cycle; return OK, or BAD_INPUT / OVERFLOW with nothing written.

    BAD_INPUT: q, qd_prev or v not finite or beyond ±HUGE; OVERFLOW: the figures or the
    joint velocities did not come out finite. The measures and the solve use the
    predicted configuration q + qd_prev·latency, from one Jacobian. io (int64): [state,
    cycles spent critical], updated in place. In critical the joints of freeze (n,) bool
    are frozen or, with params[G_DEFAULT_FREEZE] > 0, the later joint of the aligned
    watched pair (if P ≥ p_warning; none when σ_min alone made it critical): its column
    duplicates the other's, so holding it removes the ill-conditioned direction while the
    joints between (the elbow, the wrist's middle joint) keep the position. Writes q̇ into
    qd, the frozen mask into frozen, O_* into out.
    """
    n = types.shape[0]
    if not (_sane(q) and _sane(qd_prev) and _sane(v)):
        return BAD_INPUT
    x = q + qd_prev * params[G_LATENCY]
    J = np.empty((6, n))
    _jacobian_into(F, types, x, J, False)
    figs = np.empty(5)
    _figures(J, types, pairs, figs)
    sigma, cond, P = figs[0], figs[2], figs[4]
    _c, pair = ns.worst_pair(J, types, pairs)
    if not (np.isfinite(sigma) and np.isfinite(figs[3]) and np.isfinite(P)):
        return OVERFLOW
    state = classify(io[0], P, sigma, cond, params)
    mask = np.zeros(n, dtype=np.bool_)
    if state == CRITICAL:
        if params[G_DEFAULT_FREEZE] <= 0.0:
            mask[:] = freeze
        elif pair >= 0 and P >= params[G_P_WARNING]:
            mask[max(pairs[pair, 0], pairs[pair, 1])] = True
    lam2 = params[G_LAMBDA_MIN] ** 2
    if state != NORMAL:
        lam2 += damping2(sigma, params[G_SIGMA_DAMPING], params[G_LAMBDA_MAX])
    # An empty G selects the Cholesky route: λ² ≥ damping_min² > 0 keeps it SPD.
    G, M, none = np.empty((0, 0)), np.empty((6, 6)), np.empty(0)
    res = np.empty(n)
    null = (none, qd_max, params[:1], res, M, qd_max)
    scale = _limited_solve(
        J, sw, sw * v, lam2, params[G_RCOND], mask.copy(), G, M, none, res, (none, none), null,
        x, qd_max, qlim, dt,
    )  # fmt: skip
    if not (finite(res) and np.isfinite(scale)):
        return OVERFLOW
    qd[:] = res
    frozen[:] = mask
    io[1] = io[1] + 1 if state == CRITICAL else 0
    io[0] = state
    out[O_SIGMA], out[O_COND], out[O_MANIP], out[O_P] = sigma, cond, figs[3], P
    out[O_DAMPING], out[O_SCALE], out[O_PAIR] = np.sqrt(lam2), scale, pair
    return OK
