"""The guarded tracking loop: scheduled damping, task weights, limits, self-motion (numba).

Per cycle, from the cycle's one Jacobian (`tracking.observe`): λ² rises as σ_min falls
below o.sigma_damping (`rate.damping2`, up to o.damping²); on a redundant arm the
self-motion gradient of `dharm.kernels.nullspace` (alignment of the watched pairs,
weight o.null_alpha, activation o.p_on; manipulability, o.null_beta; inside the damping
zone the manipulability alone: near a rank loss the arm's own σ_min matters more than a
spent redundancy); with o.p_penalty > 0 the P-penalty (seed 000 §3.2)
λ_P·(P(q + τ q̇) − p_on)₊², P of the worst watched pair linearised as P + τ ∇P·q̇, added
to the damped least-squares cost; then `rate._limited_solve` enforces the joint speed
and position limits. The self-motion uses at most o.null_share of each speed limit.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import nullspace as ns
from dharm.kernels._jit import njit
from dharm.kernels.control import options as opt
from dharm.kernels.control.rate import _limited_solve, damping2, no_penalty, scratch, self_motion
from dharm.kernels.control.tracking import GO, advance, begin, start

__all__ = ["track_guarded"]


@njit(cache=True)
def _penalty(J, types, pairs, weight, horizon, p_on, g, coef):
    # g = ∇P of the worst watched pair (P = |c|, ∇P = sign(c) ∇c); coef = [λ_P τ², λ_P τ P̃]
    # with P̃ = P − p_on past the activation, zero (and no penalty) below it.
    for i in range(g.shape[0]):
        g[i] = 0.0
    c, m = ns.worst_pair(J, types, pairs)
    over = abs(c) - p_on
    coef[0] = weight * horizon * horizon if over > 0.0 else 0.0
    coef[1] = weight * horizon * max(over, 0.0)
    if m >= 0:
        ns.cos_gradient(J, types, pairs[m, 0], pairs[m, 1], 1.0 if c >= 0.0 else -1.0, g)


@njit(cache=True)
def track_guarded(F, types, pairs, poses, twists, dt, q0, o, sw, qd_max, qlim, out):
    """Track poses (N, 4, 4) with twists (N, 6) from q0, guarded; return (M, status).

    sw (6,): square roots of the task weights [x y z rx ry rz]; qd_max (n,) [rad/s, m/s]
    and qlim (n, 2) [rad, m]: the limits enforced. Rows and status as in
    `dharm.kernels.control.tracking.track_plain`; F_SCALE records the uniform speed scale.
    """
    n = q0.shape[0]
    K = out.shape[0]
    use_null = n > 6 and o.null_gain > 0.0 and (o.null_alpha > 0.0 or o.null_beta > 0.0)
    use_push = o.p_penalty > 0.0 and pairs.shape[0] > 0
    cyc = start(q0)
    q, J, b, figs = cyc[0], cyc[2], cyc[4], cyc[5]
    ws = scratch(n, False)
    blocked, qd = ws[0], ws[4]
    pen = (np.zeros(n), np.zeros(2)) if use_push else no_penalty()
    null = self_motion(qd_max, n if use_null else 0, o.null_share, o.null_gain)
    grad, M6 = null[0], null[4]
    for k in range(K):
        row = out[k]
        end = begin(F, types, pairs, poses, twists, k, K, cyc, row, o, sw)
        if end != GO:
            return k + 1, end
        lam2 = damping2(figs[0], o.sigma_damping, o.damping)
        row[2 * n + opt.F_DAMPING] = np.sqrt(lam2)
        for i in range(n):
            blocked[i] = False
        if use_null:
            if figs[0] < o.sigma_damping:
                ns.objective_gradient(J, types, pairs, o.p_on, 0.0, 1.0, grad, M6)
            else:
                ns.objective_gradient(J, types, pairs, o.p_on, o.null_alpha, o.null_beta, grad, M6)
        if use_push:
            _penalty(J, types, pairs, o.p_penalty, o.p_horizon, o.p_on, pen[0], pen[1])
        row[2 * n + opt.F_SCALE] = _limited_solve(
            J, sw, b, lam2, o.rcond, ws, pen, null, q, qd_max, qlim, dt
        )
        if not advance(row, q, qd, dt):
            return k + 1, opt.NON_FINITE
    return K, opt.OVERRUN
