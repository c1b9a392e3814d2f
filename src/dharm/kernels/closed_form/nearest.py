"""The solution nearest a reference, from closed-form solutions wrapped to (−π, π] (numba).

A revolute joint's reading can be shifted by whole turns without moving the arm, and
the distance to the reference is a sum over joints, so the nearest reading of each
candidate is chosen joint by joint: the shift that lands inside the limits closest to
the reference. This avoids listing every 2π copy (512 rows per pose on a UR arm).
`types` (n,) is the chain's joint types (0: revolute).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit

TWO_PI = 2.0 * np.pi


@njit(cache=True, reads=("raw", "q0", "qlim", "types"))
def _nearest_into(raw, q0, qlim, types, out):
    # Returns True when some candidate has a reading inside the limits; out gets the best.
    n = q0.shape[0]
    best = np.inf
    cand = np.empty(n)
    for r in range(raw.shape[0]):
        d2 = 0.0
        ok = True
        for j in range(n):
            v = raw[r, j]
            if types[j] == 0:
                # Start from the copy nearest q0, then step by whole turns into the limits.
                v += TWO_PI * np.round((q0[j] - v) / TWO_PI)
                if v > qlim[j, 1]:
                    v -= TWO_PI * np.ceil((v - qlim[j, 1]) / TWO_PI)
                elif v < qlim[j, 0]:
                    v += TWO_PI * np.ceil((qlim[j, 0] - v) / TWO_PI)
            if v < qlim[j, 0] or v > qlim[j, 1]:
                ok = False
                break
            cand[j] = v
            d2 += (v - q0[j]) ** 2
        if ok and d2 < best:
            best = d2
            for j in range(n):
                out[j] = cand[j]
    return best < np.inf


@njit(cache=True)
def nearest(raw, q0, qlim, types):
    """Return (q (n,), found) for candidates raw (k, n)."""
    out = q0.copy()
    found = _nearest_into(raw, q0, qlim, types, out)
    return out, found


@njit(cache=True, parallel=True)
def nearest_batch(raw, offsets, Q0, qlim, types):
    """Return (Q (N, n), found (N,)) for packed candidates: target t owns raw[offsets[t]:offsets[t+1]]."""
    N = Q0.shape[0]
    Q = Q0.copy()
    found = np.zeros(N, dtype=np.bool_)
    for t in prange(N):
        found[t] = _nearest_into(raw[offsets[t] : offsets[t + 1]], Q0[t], qlim, types, Q[t])
    return Q, found


# Thread-free twin (the same results) for stacks below `dharm.kernels.PARALLEL_IK_FROM`.
nearest_batch_serial = njit(cache=True)(nearest_batch.py_func)
