"""One guard cycle: state with hysteresis, freezing and the damped solve (numba).

The measures and the solve use one Jacobian at the predicted configuration; the solve
is `dharm.kernels.control.rate`'s Cholesky route with limits.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import nullspace as ns
from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into, finite
from dharm.kernels.control.rate import _figures, _limited_solve, damping2

#: Status codes returned by `guard_step` (nothing is written unless OK).
OK, BAD_INPUT, OVERFLOW = 0, 1, 2
#: Inputs larger than this [rad, m, m/s, rad/s] are refused by the guard: their
#: products would overflow (the square of 1e154 is past the largest double).
HUGE = 1e150
#: Guard states (the same codes as `dharm.singularity.state`).
NORMAL, WARNING, CRITICAL = 0, 1, 2

# Slots of `guard_step`'s params array.
G_LATENCY, G_LAMBDA_MIN, G_LAMBDA_MAX, G_SIGMA_DAMPING, G_RCOND, G_DEFAULT_FREEZE = range(6)
G_P_WARNING, G_P_CRITICAL, G_S_WARNING, G_S_CRITICAL, G_C_WARNING, G_C_CRITICAL = range(6, 12)
G_P_BAND, G_S_FACTOR = range(12, 14)
GUARD_PARAMS = 14
# Slots of `guard_step`'s figures output.
O_SIGMA, O_COND, O_MANIP, O_P, O_DAMPING, O_SCALE, O_PAIR = range(7)
GUARD_FIGURES = 7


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
