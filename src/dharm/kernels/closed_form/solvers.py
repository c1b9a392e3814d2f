"""Compiled entry points of the closed-form families (numba): one per family and use.

Each entry inlines `select._solve`, `select._solve_batch` or `_nearest_one` with a
constant family, so numba compiles only that family's code, and only for the arms that
use it (a UR arm never compiles the spherical-wrist or 7R code). `solve`, `solve_batch`
and `nearest_solver` pick the entry by family code.

`nearest_one` serves `robot.ik`: validation of the target, every candidate, FK
verification, the reading nearest q0 inside the limits and its residual, in one
compiled call with four inputs — a solver's `pack` (its tolerances, the chain's fixed
transforms, the limits and the family's constants, laid out by `pack`), the joint
types, T and q0 — and one output row (q, then the stats row of `dharm.kernels.ik`).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit
from dharm.kernels.closed_form.nearest import _nearest_into
from dharm.kernels.closed_form.select import (
    PER_VALUE,
    SPHERICAL_6R,
    SRS_7R_PSI,
    SRS_7R_Q3,
    UR_6R,
    _raw,
    _select,
    _solve,
    _solve_batch,
)
from dharm.kernels.ik import (
    CONVERGED,
    ITERATIONS,
    N_STATS,
    NON_FINITE,
    S_INSIDE,
    S_MPOS,
    S_MROT,
    S_POS,
    S_ROT,
    S_STATUS,
    _verify_into,
    pose_status,
)

#: Status of `nearest_one` when the closed form has no solution inside the limits.
NO_SOLUTION = 3
# Layout of a pack: [tol_pos, tol_rot, select_pos, select_rot, dedup, pose_tol,
# F ((n + 1)·16), qlim (2n), geo (…)]; see `pack`.
_HEAD = 6
_ALL = np.ones(6)
_ONE = np.zeros(1)


def pack(F, qlim, geo, tol_pos, tol_rot, select_pos, select_rot, dedup, pose_tol):
    """Return the pack (float64, 1-D) of one closed-form solver: options, chain, limits, geo.

    tol_pos [m], tol_rot [rad]: the success test of the returned solution; select_pos,
    select_rot, dedup: the candidates' own FK test and duplicate distance; pose_tol: how
    far T may be from a homogeneous transform.
    """
    head = [tol_pos, tol_rot, select_pos, select_rot, dedup, pose_tol]
    return np.ascontiguousarray(np.concatenate([head, F.ravel(), qlim.ravel(), geo]))


@njit(cache=True, inline="always")
def _unpack(p, n):
    a = _HEAD + 16 * (n + 1)
    F = p[_HEAD:a].reshape((n + 1, 4, 4))
    qlim = p[a : a + 2 * n].reshape((n, 2))
    return F, qlim, p[a + 2 * n :]


@njit(cache=True, inline="always")
def _nearest_one(family, p, types, T, q0, out):
    # out (n + N_STATS,): q nearest q0, then [iterations, restarts, status, |Δp|, angle,
    # masked |Δp|, masked angle, inside]. Status: CONVERGED (within the tolerances),
    # ITERATIONS (the nearest solution misses them), NO_SOLUTION, NON_FINITE (T is not a
    # finite homogeneous transform or q0 not finite: the caller explains).
    n = types.shape[0]
    F, qlim, geo = _unpack(p, n)
    for i in range(n):
        out[i] = q0[i]
    for i in range(N_STATS):
        out[n + i] = 0.0
    for s in (S_POS, S_ROT, S_MPOS, S_MROT):
        out[n + s] = np.inf
    finite = True
    for i in range(n):
        if not np.isfinite(q0[i]):
            finite = False
    if not finite or pose_status(T, p[5]) != 0:
        out[n + S_STATUS] = NON_FINITE
        return
    raw = np.empty((PER_VALUE, n))
    rflags = np.empty(PER_VALUE, dtype=np.int64)
    m = _raw(family, F, geo, T, _ONE, q0, raw, rflags)
    k, _ = _select(F, types, T, qlim, raw, rflags, m, p[2], p[3], p[4], PER_VALUE)
    q = out[:n]
    if not _nearest_into(raw[:k], q0, qlim, types, q):
        out[n + S_STATUS] = NO_SOLUTION
        return
    v = np.empty(4)
    _verify_into(F, types, T, q, _ALL, v)
    out[n + S_POS], out[n + S_ROT], out[n + S_MPOS], out[n + S_MROT] = v[0], v[1], v[2], v[3]
    out[n + S_INSIDE] = 1.0
    ok = v[0] <= p[0] and v[1] <= p[1]
    out[n + S_STATUS] = CONVERGED if ok else ITERATIONS


@njit(cache=True, inline="always")
def _nearest_batch(family, p, types, T, Q0):
    N = T.shape[0]
    out = np.empty((N, types.shape[0] + N_STATS))
    for t in prange(N):
        _nearest_one(family, p, types, T[t], Q0[t], out[t])
    return out


# A constant family inlined into each entry point: one family's code per compiled
# solver, compiled only for the arms that use it. `solve` and `solve_batch` pick.


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_spherical_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SPHERICAL_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_spherical_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SPHERICAL_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_ur_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(UR_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_ur_6r(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(UR_6R, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_srs_7r_q3(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SRS_7R_Q3, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_srs_7r_q3(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SRS_7R_Q3, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_srs_7r_psi(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve(SRS_7R_PSI, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


@njit(cache=True, parallel=True, reads=("F", "types", "geo", "qlim", "T", "free", "q_ref"))
def _solve_batch_srs_7r_psi(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    return _solve_batch(SRS_7R_PSI, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


_SOLVE = {
    SPHERICAL_6R: _solve_spherical_6r,
    UR_6R: _solve_ur_6r,
    SRS_7R_Q3: _solve_srs_7r_q3,
    SRS_7R_PSI: _solve_srs_7r_psi,
}
_SOLVE_BATCH = {
    SPHERICAL_6R: _solve_batch_spherical_6r,
    UR_6R: _solve_batch_ur_6r,
    SRS_7R_Q3: _solve_batch_srs_7r_q3,
    SRS_7R_PSI: _solve_batch_srs_7r_psi,
}
# Thread-free twins (the same results) for stacks below `dharm.kernels.PARALLEL_IK_FROM`.
_READS = ("F", "types", "geo", "qlim", "T", "free", "q_ref")
_SOLVE_BATCH_SERIAL = {
    c: njit(cache=True, reads=_READS)(f.py_func) for c, f in _SOLVE_BATCH.items()
}


def solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (k, n), flags (k,), status) of every verified solution inside the limits.

    See `_solve`; `family` picks the compiled solver of that family.
    """
    return _SOLVE[family](F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


def solve_batch(
    family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup, *, parallel=True
):
    """Return (Q (K, n), offsets (N + 1,), flags (K,), status (N,)) for targets T (N, 4, 4).

    See `_solve_batch`; `parallel=False` runs the thread-free twin (the same results).
    """
    kernels = _SOLVE_BATCH if parallel else _SOLVE_BATCH_SERIAL
    return kernels[family](F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


# --------------------------------------------------------------------------- nearest q0
_NR = ("p", "types", "T", "q0")
_NRB = ("p", "types", "T", "Q0")


@njit(cache=True, reads=_NR)
def _nearest_one_spherical_6r(p, types, T, q0, out):
    _nearest_one(SPHERICAL_6R, p, types, T, q0, out)


@njit(cache=True, reads=_NR)
def _nearest_one_ur_6r(p, types, T, q0, out):
    _nearest_one(UR_6R, p, types, T, q0, out)


@njit(cache=True, parallel=True, reads=_NRB)
def _nearest_batch_spherical_6r(p, types, T, Q0):
    return _nearest_batch(SPHERICAL_6R, p, types, T, Q0)


@njit(cache=True, parallel=True, reads=_NRB)
def _nearest_batch_ur_6r(p, types, T, Q0):
    return _nearest_batch(UR_6R, p, types, T, Q0)


_NEAREST_ONE = {SPHERICAL_6R: _nearest_one_spherical_6r, UR_6R: _nearest_one_ur_6r}
_NEAREST_BATCH = {SPHERICAL_6R: _nearest_batch_spherical_6r, UR_6R: _nearest_batch_ur_6r}
_NEAREST_BATCH_SERIAL = {
    c: njit(cache=True, reads=_NRB)(f.py_func) for c, f in _NEAREST_BATCH.items()
}


def nearest_solver(family):
    """Return the compiled ``nearest_one(p, types, T, q0, out)`` of a 6-axis family.

    Writes into out (n + N_STATS,) the solution nearest q0 (n,) inside the limits and its
    stats row (see `_nearest_one`); p from `pack`.
    """
    return _NEAREST_ONE[family]


def nearest_batch(family, p, types, T, Q0, *, parallel=True):
    """Return out (N, n + N_STATS): `nearest_solver`'s row for each target T (N, 4, 4), Q0 (N, n)."""
    kernels = _NEAREST_BATCH if parallel else _NEAREST_BATCH_SERIAL
    return kernels[family](p, types, T, Q0)
