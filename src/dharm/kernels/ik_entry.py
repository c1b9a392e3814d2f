"""`robot.ik`'s numerical entry (numba): pose check, restarts, verification in one call.

`solve_one(chain, qlim, opts, T, q0, out)`: the packed chain (`robot.chain`), the limits
(n, 2), the options (`dharm.kernels.ik_options.ik_options`: one record), the target
and the start; one output row, q then the stats row of `dharm.kernels.ik` (status
`NON_FINITE` also when T is not a homogeneous transform to ``opts.pose_tol``). It
returns the verdict (`dharm.kernels.ik._solve_verified`) and a success's figures. `direct()` returns its
compiled entry, which skips numba's per-call typing of the arguments.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import kinds
from dharm.kernels.ik import (
    N_STATS,
    NON_FINITE,
    S_ITERATIONS,
    S_POS,
    S_RESTARTS,
    S_ROT,
    S_STATUS,
    _solve_verified,
    pose_status,
)


@njit(cache=True, reads=("chain", "qlim", "opts", "T", "q0"))
def solve_one(chain, qlim, opts, T, q0, out):
    """Solve T (4, 4) from q0 (n,) into out (n + N_STATS,): q, then the stats row.

    Returns (ok, iterations, restarts, |Δp| [m], angle [rad]): the verdict and the
    figures a success reports, so that the caller need not read them from `out`.
    """
    types = kinds(chain)
    n = types.shape[0]
    o = opts[0]
    if pose_status(T, o.pose_tol) != 0:
        for i in range(n):
            out[i] = q0[i]
        for i in range(N_STATS):
            out[n + i] = 0.0
        out[n + S_STATUS] = NON_FINITE
        return False, np.int64(0), np.int64(0), 0.0, 0.0
    ok = _solve_verified(chain, types, qlim, o, T, q0, out[:n], out[n:])
    st = out[n:]
    return ok, np.int64(st[S_ITERATIONS]), np.int64(st[S_RESTARTS]), st[S_POS], st[S_ROT]


def direct():
    """Return the compiled entry of `solve_one`, without numba's per-call dispatch.

    It takes (chain, qlim, opts, T, q0, out) as C-contiguous aligned arrays: float64 of
    3, 2, 2, 1 and 1 dimensions, opts an `IK_OPTIONS` record array; it does not check
    them (a wrong type is undefined behaviour), so the caller must (`dharm.ik.numerical`).
    """
    from numba import from_dtype, types

    from dharm.kernels.ik_options import IK_OPTIONS

    def array(dtype, ndim: int, readonly: bool = True):
        return types.Array(dtype, ndim, "C", readonly=readonly)

    f8 = types.float64
    record = from_dtype(IK_OPTIONS)
    return solve_one.compile(
        (
            array(f8, 3),
            array(f8, 2),
            array(record, 1),
            array(f8, 2),
            array(f8, 1),
            array(f8, 1, False),
        )
    )
