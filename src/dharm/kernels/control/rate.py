"""The rate solver with limits: one weighted (damped) solve of J q̇ ≈ v per cycle (numba).

Every cycle solves ``J q̇ ≈ v`` (v a tool twist [vx vy vz wx wy wz] in base axes) in
the task-weighted sense

    min ‖W^½ (J q̇ − v)‖² + λ² ‖q̇‖²        →  q̇ = Σ_i σ_i / (σ_i² + λ²) · v_i u_iᵀ W^½ v

through the one-sided (Hestenes) Jacobi SVD of W^½ J (`dharm.kernels.linalg.jacobi`,
the one SVD; the Cholesky routes use `linalg.damped_solve` and `linalg.cholesky_solve`).
The SVD makes every variant one formula: λ = 0 with a cut-off at `rcond`·σ_max is the
plain pseudo-inverse, a fixed λ is damped least squares, and a λ that rises as σ_min falls (`damping2`) is the
singularity-robust inverse of Nakamura–Hanafusa and Chiaverini. A singular value of
exactly zero is skipped, so the result is finite at an exact singularity whatever λ.

Joints are "blocked" by zeroing their columns before the SVD: a joint stopped at a
position limit (tracking) or frozen by the guard gets q̇ = 0 and the others solve the
task alone. On a redundant arm (n > 6) the self-motion of `dharm.kernels.nullspace`
is added, projected onto the null space of the joints left free. The P-penalty is
solved by the normal equations (`_penalised_solve`). `_limited_solve` enforces the
joint speed and position limits: it is the one solve step of the guard cycle and the
guarded tracking loop, which make its scratch with `scratch`, `no_penalty` and
`self_motion` (so both share one compiled copy).

Units: Jacobian linear rows [m/rad], angular rows [rad/rad]; λ and σ in the same mixed
units; q̇ [rad/s, m/s]; dt [s].
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import nullspace as ns
from dharm.kernels._jit import njit
from dharm.kernels.linalg import cholesky_solve, damped_solve, jacobi


@njit(cache=True)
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
def _apply(G, Q, sig2, b, lam2, cut2, qd):
    """Write q̇ = Σ_i σ_i/(σ_i² + λ²) v_i u_iᵀ b into qd, skipping σ_i² ≤ cut2.

    Rows of G are σ_i v_iᵀ (n ≥ 6; rows of Q are u_iᵀ) or σ_i u_iᵀ (n < 6; rows of Q
    are v_iᵀ): either way one division per singular value and no 1/σ.
    """
    n = qd.shape[0]
    wide = n >= 6
    left, right = (Q, G) if wide else (G, Q)  # rows: σ-scaled or unit u_iᵀ, v_iᵀ
    for c in range(n):
        qd[c] = 0.0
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
def svd_solve(J, sw, b, lam2, rcond, blocked, G, Q, sig2, qd):
    """Write q̇ = Σ_i σ_i/(σ_i² + λ²) v_i u_iᵀ b into qd (n,), the SVD of W^½ J (free columns).

    b = W^½ v (6,); singular values at or below rcond·σ_max are skipped (λ = 0: the
    pseudo-inverse). G (min(6, n), max(6, n)), Q (p, p), sig2 (p,) are scratch.
    """
    _load(J, sw, blocked, G)
    top = jacobi(G, G.shape[0], G.shape[1], sig2, Q, True)
    cut2 = max(rcond * rcond * top, 1e-300)
    _apply(G, Q, sig2, b, lam2, cut2, qd)


@njit(cache=True)
def _speed_ratio(qd, qd_max):
    worst = 0.0
    for i in range(qd.shape[0]):
        worst = max(worst, abs(qd[i]) / qd_max[i])
    return worst


@njit(cache=True)
def _cholesky_solve(J, sw, b, lam2, blocked, qd, M):
    """Write q̇ = Jwᵀ (Jw Jwᵀ + λ² I)⁻¹ b into qd, Jw = W^½ J without the blocked columns.

    The 6×6 normal equations by Cholesky (`linalg.damped_solve`): cheaper than the SVD,
    for callers whose λ² is bounded away from zero (the guard's damping_min), which
    keeps the system SPD.
    """
    y = np.empty(6)
    if not damped_solve(J, sw, blocked, b, lam2, y, M):
        # Not SPD (λ² too small for a rank-deficient J): stand still.
        for c in range(qd.shape[0]):
            qd[c] = 0.0
        return
    for i in range(6):
        y[i] *= sw[i]
    for c in range(J.shape[1]):
        s = 0.0
        if not blocked[c]:
            for r in range(6):
                s += J[r, c] * y[r]
        qd[c] = s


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
    if not cholesky_solve(H, r, n, qd):
        for c in range(n):
            qd[c] = 0.0


@njit(cache=True)
def scratch(n, cholesky):
    """Return the solve's scratch for n joints: (blocked (n,) bool, G, Q, sig2, qd (n,)).

    cholesky: G empty (0, 0) and Q (6, 6), the Cholesky route (λ² > 0 required); else G
    (min(6, n), max(6, n)), Q (p, p) and sig2 (p,) for the SVD. qd receives q̇; blocked
    starts all False (the caller marks frozen joints).
    """
    p = min(6, n)
    if cholesky:
        G, Q, sig2 = np.empty((0, 0)), np.empty((6, 6)), np.empty(0)
    else:
        G, Q, sig2 = np.empty((p, max(6, n))), np.empty((p, p)), np.empty(p)
    return np.zeros(n, dtype=np.bool_), G, Q, sig2, np.zeros(n)


@njit(cache=True)
def no_penalty():
    """Return the P-penalty argument of a solve without it: (empty g, coefficients (2,))."""
    return np.zeros(0), np.zeros(2)


@njit(cache=True)
def self_motion(qd_max, size, share, gain):
    """Return the self-motion argument of a solve: (gradient (size,), budget, gain, z, M).

    size n: the caller writes the gradient of `dharm.kernels.nullspace` into it each
    cycle; 0: no self-motion. budget (n,) = share·qd_max [rad/s, m/s]; gain (1,) [rad²/s];
    z (n,) and M (6, 6) are scratch.
    """
    n = qd_max.shape[0]
    budget = np.empty(n)
    for i in range(n):
        budget[i] = share * qd_max[i]
    g = np.empty(1)
    g[0] = gain
    return np.zeros(size), budget, g, np.empty(n), np.empty((6, 6))


@njit(cache=True)
def _solve(J, sw, b, lam2, rcond, ws, pen, null, qd_max):
    """One weighted (damped) solve with blocked columns, plus the self-motion, into ws's qd.

    ws: `scratch` (G empty: the Cholesky route); pen[0] not empty: the P-penalised
    normal equations (`_penalised_solve`); else the SVD route. null: `self_motion`,
    added by `nullspace.descend` when its gradient is not empty.
    """
    blocked, G, Q, sig2, qd = ws
    if G.shape[0] == 0:
        _cholesky_solve(J, sw, b, lam2, blocked, qd, Q)
        return
    if pen[0].shape[0] > 0:
        _penalised_solve(J, sw, b, lam2, blocked, pen, qd)
        return
    svd_solve(J, sw, b, lam2, rcond, blocked, G, Q, sig2, qd)
    grad, budget, gain, z, M = null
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
def _limited_solve(J, sw, b, lam2, rcond, ws, pen, null, q, qd_max, qlim, dt):
    """Solve into ws's qd, then enforce the limits; return the uniform speed scale (≤ 1).

    A joint at a position limit that the solution would push further is blocked (in
    ws's blocked) and the task re-solved by the others; a joint that would cross a limit
    within dt has its step cut to land on it. Then q̇ is scaled uniformly so that
    max |q̇_i|/q̇max_i ≤ 1.
    """
    blocked, qd = ws[0], ws[4]
    n = q.shape[0]
    scale = 1.0
    for _attempt in range(n + 1):
        _solve(J, sw, b, lam2, rcond, ws, pen, null, qd_max)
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
