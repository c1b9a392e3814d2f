"""`robot.ik`'s numerical entry (numba): pose check, restarts, verification in one call.

A prepared solver passes four inputs — `p` (its tolerances, reach and the chain: see
`pack`), `ip` (its integer options), the joint types, T and q0 — and one output row:
q, then the stats row of `dharm.kernels.ik` (status `NON_FINITE` also when T is not a
homogeneous transform to the pose tolerance).
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.ik import N_STATS, NON_FINITE, S_STATUS, _solve_verified, pose_status

# Layout of p: [tol_pos, tol_rot, reach, pose_tol, F ((n + 1)·16), qlim (2n), w (6)];
# of ip: [max_iterations, restarts, joint_limits (0/1), seed].
_HEAD = 4


def pack(F, qlim, w, tol_pos, tol_rot, reach, pose_tol, max_iterations, restarts, limits, seed):
    """Return (p float64, ip int64) of one prepared numerical solver (see the module)."""
    p = np.concatenate([[tol_pos, tol_rot, reach, pose_tol], F.ravel(), qlim.ravel(), w])
    ip = np.array([max_iterations, restarts, int(bool(limits)), seed], dtype=np.int64)
    return np.ascontiguousarray(p), ip


@njit(cache=True, reads=("p", "ip", "types", "T", "q0"))
def solve_one(p, ip, types, T, q0, out):
    """Solve T (4, 4) from q0 (n,) into out (n + N_STATS,): q, then the stats row."""
    n = types.shape[0]
    a = _HEAD + 16 * (n + 1)
    F = p[_HEAD:a].reshape((n + 1, 4, 4))
    qlim = p[a : a + 2 * n].reshape((n, 2))
    w = p[a + 2 * n : a + 2 * n + 6]
    if pose_status(T, p[3]) != 0:
        for i in range(n):
            out[i] = q0[i]
        for i in range(N_STATS):
            out[n + i] = 0.0
        out[n + S_STATUS] = NON_FINITE
        return
    _solve_verified(
        F, types, T, q0, qlim, w, p[0], p[1], ip[0], ip[1], ip[2] != 0, np.uint64(ip[3]), p[2],
        out[:n], out[n:],
    )  # fmt: skip
