"""One guard cycle: state with hysteresis, freezing and the damped solve (numba).

The measures and the solve use one Jacobian at the predicted configuration; the solve
is `dharm.kernels.control.rate`'s Cholesky route with limits.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into, finite
from dharm.kernels.control.rate import _limited_solve, damping2
from dharm.kernels.measures import (  # noqa: F401  (classify and the codes re-exported)
    CRITICAL,
    NORMAL,
    THRESHOLDS,
    WARNING,
    classify,
    figures,
    worst_pair,
)

#: Status codes returned by `guard_step` (nothing is written unless OK).
OK, BAD_INPUT, OVERFLOW = 0, 1, 2
#: Inputs larger than this [rad, m, m/s, rad/s] are refused by the guard: their
#: products would overflow (the square of 1e154 is past the largest double).
HUGE = 1e150

# Slots of `guard_step`'s params array; slots G_THRESHOLDS.. hold a thresholds record
# (`dharm.kernels.measures.TH_*`, the state rule's layout).
G_LATENCY, G_LAMBDA_MIN, G_LAMBDA_MAX, G_SIGMA_DAMPING, G_RCOND, G_DEFAULT_FREEZE = range(6)
G_THRESHOLDS = 6
G_P_WARNING, G_P_CRITICAL, G_S_WARNING, G_S_CRITICAL, G_C_WARNING, G_C_CRITICAL = range(6, 12)
G_P_BAND, G_S_FACTOR = range(12, 14)
GUARD_PARAMS = 14
# Slots of `guard_step`'s figures output.
O_SIGMA, O_COND, O_MANIP, O_P, O_DAMPING, O_SCALE, O_PAIR = range(7)
GUARD_FIGURES = 7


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
    figures(J, types, pairs, figs)
    sigma, cond, P = figs[0], figs[2], figs[4]
    _c, pair = worst_pair(J, types, pairs)
    if not (np.isfinite(sigma) and np.isfinite(figs[3]) and np.isfinite(P)):
        return OVERFLOW
    th = params[G_THRESHOLDS : G_THRESHOLDS + THRESHOLDS]
    state = classify(io[0], P, sigma, cond, th, params[G_P_BAND], params[G_S_FACTOR])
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
