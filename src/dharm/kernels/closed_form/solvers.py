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


# The compiled entry points, one set per family: each closes over its constant family, so
# numba inlines `_solve`/`_solve_batch`/`_nearest_one` with only that family's code, and
# compiles a family only for the arms that use it. Made lazily, on a family's first use.
_NAMES = {
    SPHERICAL_6R: "spherical_6r",
    UR_6R: "ur_6r",
    SRS_7R_Q3: "srs_7r_q3",
    SRS_7R_PSI: "srs_7r_psi",
}
_READS = ("F", "types", "geo", "qlim", "T", "free", "q_ref")
_NR = ("p", "types", "T", "q0")
_NRB = ("p", "types", "T", "Q0")
_MADE: dict = {}


def _named(f, what, family):
    # A distinct name per family: numba names the cache files after it (`solvers._solve_ur_6r`).
    f.__name__ = f"_{what}_{_NAMES[family]}"
    f.__qualname__ = f.__name__
    return f


def _entries(family):
    """Return the compiled entries of one family (dict: what → kernel), made once."""
    if family in _MADE:
        return _MADE[family]

    def one(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
        return _solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)

    def batch(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
        return _solve_batch(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)

    def nearest_one(p, types, T, q0, out):
        _nearest_one(family, p, types, T, q0, out)

    def nearest_batch(p, types, T, Q0):
        return _nearest_batch(family, p, types, T, Q0)

    batch = _named(batch, "solve_batch", family)
    nearest_batch = _named(nearest_batch, "nearest_batch", family)
    made = {
        "solve": njit(reads=_READS)(_named(one, "solve", family)),
        "solve_batch": njit(parallel=True, reads=_READS)(batch),
        # Thread-free twins (the same results) for stacks below `PARALLEL_IK_FROM`.
        "solve_batch_serial": njit(reads=_READS)(batch),
        "nearest_one": njit(reads=_NR)(_named(nearest_one, "nearest_one", family)),
        "nearest_batch": njit(parallel=True, reads=_NRB)(nearest_batch),
        "nearest_batch_serial": njit(reads=_NRB)(nearest_batch),
    }
    _MADE[family] = made
    return made


def solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (k, n), flags (k,), status) of every verified solution inside the limits.

    See `_solve`; `family` picks the compiled solver of that family.
    """
    return _entries(family)["solve"](F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


def solve_batch(
    family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup, *, parallel=True
):
    """Return (Q (K, n), offsets (N + 1,), flags (K,), status (N,)) for targets T (N, 4, 4).

    See `_solve_batch`; `parallel=False` runs the thread-free twin (the same results).
    """
    kernel = _entries(family)["solve_batch" if parallel else "solve_batch_serial"]
    return kernel(F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup)


def nearest_solver(family):
    """Return the compiled ``nearest_one(p, types, T, q0, out)`` of a 6-axis family.

    Writes into out (n + N_STATS,) the solution nearest q0 (n,) inside the limits and its
    stats row (see `_nearest_one`); p from `pack`.
    """
    if family not in (SPHERICAL_6R, UR_6R):  # the 7R families have a free parameter
        raise KeyError(family)
    return _entries(family)["nearest_one"]


def nearest_batch(family, p, types, T, Q0, *, parallel=True):
    """Return out (N, n + N_STATS): `nearest_solver`'s row for each target T (N, 4, 4), Q0 (N, n)."""
    nearest_solver(family)  # a 6-axis family
    kernel = _entries(family)["nearest_batch" if parallel else "nearest_batch_serial"]
    return kernel(p, types, T, Q0)
