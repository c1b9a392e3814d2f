"""One guard cycle: state with hysteresis, freezing and the damped solve (numba).

The measures and the solve use one Jacobian at the predicted configuration; the solve
is the guarded tracking loop's step (`dharm.kernels.control.rate._limited_solve`, one
compiled copy for both), on its Cholesky route. Options come as one `GUARD_OPTIONS`
record, the state carried between cycles and the cycle's findings as one `GUARD_STATE`
record (`dharm.kernels.control.options`).
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into, finite
from dharm.kernels.control.options import FROZEN_MASK, FROZEN_NONE
from dharm.kernels.control.rate import _limited_solve, damping2, no_penalty, scratch, self_motion
from dharm.kernels.measures import CRITICAL, NORMAL, TH_P_WARNING, classify, figures, worst_pair

__all__ = ["BAD_INPUT", "FROZEN_MASK", "FROZEN_NONE", "HUGE", "OK", "OVERFLOW", "guard_step"]

#: Status codes returned by `guard_step` (nothing is written unless OK).
OK, BAD_INPUT, OVERFLOW = 0, 1, 2
#: Inputs larger than this [rad, m, m/s, rad/s] are refused by the guard: their
#: products would overflow (the square of 1e154 is past the largest double).
HUGE = 1e150


@njit(cache=True, inline="always")
def _sane(x):
    # Finite and small enough that products of it cannot overflow.
    for i in range(x.shape[0]):
        if not (abs(x[i]) <= HUGE):
            return False
    return True


@njit(cache=True)
def guard_step(F, types, pairs, q, qd_prev, v, dt, o, qd_max, qlim, freeze, s, qd):
    """One guard cycle; return OK, or BAD_INPUT / OVERFLOW with nothing written.

    q, qd_prev (n,) the joints and the previous command (or measured speeds); v (6,) the
    wanted twist; dt [s]; o: one-element `GUARD_OPTIONS` array; qd_max (n,) and qlim
    (n, 2): the limits kept; freeze (n,) bool: the joints frozen in critical unless
    o.freeze_pair; s: one-element `GUARD_STATE` array, updated in place; q̇ written into
    qd (n,).

    BAD_INPUT: q, qd_prev or v not finite or beyond ±HUGE; OVERFLOW: the figures or the
    joint velocities did not come out finite. The measures and the solve use the
    predicted configuration q + qd_prev·latency, from one Jacobian. In critical the joints
    of freeze are frozen or, with o.freeze_pair, the later joint of the aligned watched
    pair (if P ≥ the P warning threshold; none when σ_min alone made it critical): its
    column duplicates the other's, so holding it removes the ill-conditioned direction
    while the joints between (the elbow, the wrist's middle joint) keep the position.
    """
    g = o[0]
    n = types.shape[0]
    if not (_sane(q) and _sane(qd_prev) and _sane(v)):
        return BAD_INPUT
    x = q + qd_prev * g.latency
    J = np.empty((6, n))
    _jacobian_into(F, types, x, J, False)
    figs = np.empty(5)
    figures(J, types, pairs, figs)
    sigma, cond, P = figs[0], figs[2], figs[4]
    _c, pair = worst_pair(J, types, pairs)
    if not (np.isfinite(sigma) and np.isfinite(figs[3]) and np.isfinite(P)):
        return OVERFLOW
    th, sw, b = np.empty(6), np.empty(6), np.empty(6)
    for i in range(6):
        th[i], sw[i] = g.th[i], g.sw[i]
        b[i] = sw[i] * v[i]
    r = s[0]
    state = classify(r.state, P, sigma, cond, th, g.p_band, g.s_factor)
    ws = scratch(n, True)
    blocked = ws[0]
    frozen = FROZEN_NONE
    if state == CRITICAL:
        if not g.freeze_pair:
            frozen = FROZEN_MASK
            for i in range(n):
                blocked[i] = freeze[i]
        elif pair >= 0 and P >= th[TH_P_WARNING]:
            frozen = max(pairs[pair, 0], pairs[pair, 1])
            blocked[frozen] = True
    lam2 = g.damping_min**2
    if state != NORMAL:
        lam2 += damping2(sigma, g.sigma_damping, g.damping)
    # The Cholesky route: λ² ≥ damping_min² > 0 keeps it SPD.
    null = self_motion(qd_max, 0, 0.0, 0.0)
    scale = _limited_solve(J, sw, b, lam2, g.rcond, ws, no_penalty(), null, x, qd_max, qlim, dt)
    res = ws[4]
    if not (finite(res) and np.isfinite(scale)):
        return OVERFLOW
    for i in range(n):
        qd[i] = res[i]
    r.critical = r.critical + 1 if state == CRITICAL else 0
    r.state, r.frozen, r.pair = state, frozen, pair
    r.sigma_min, r.condition, r.manipulability, r.parallel_index = sigma, cond, figs[3], P
    r.damping, r.speed_scale = np.sqrt(lam2), scale
    return OK
