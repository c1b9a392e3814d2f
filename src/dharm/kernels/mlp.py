"""The learned IK network's forward pass (numba): pose and current configuration in, q out.

A network is three arrays: `params`, every layer's weights (out, in) row-major then its
bias, layer after layer; `dims` (L + 1,) int64, the widths [inputs, hidden…, outputs];
`norm`, the input scaling [origin x, y, z [m], 1 / reach [1/m], mid (n) [rad, m],
half-range (n)]. Features: the target position relative to the first joint's origin over
the reach, the first two columns of the target rotation (a continuous 6-D encoding),
and the current configuration scaled into [-1, 1] by the limits. ReLU between layers,
none after the last; the output is scaled by the limits: q = mid + half · y.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def features(T, qc, norm, x):
    """Write the network's inputs (9 + n,) for target T (4, 4) and current qc (n,) into x."""
    n = qc.shape[0]
    inv = norm[3]
    for r in range(3):
        x[r] = (T[r, 3] - norm[r]) * inv
        x[3 + r] = T[r, 0]
        x[6 + r] = T[r, 1]
    for i in range(n):
        x[9 + i] = (qc[i] - norm[4 + i]) / norm[4 + n + i]


@njit(cache=True, fastmath=True)
def _forward(params, dims, x, a, b, out):
    # Layers ping-pong between the work vectors a and b; the last writes into out.
    layers = dims.shape[0] - 1
    for i in range(dims[0]):
        a[i] = x[i]
    k = 0
    for layer in range(layers):
        n_in = dims[layer]
        n_out = dims[layer + 1]
        last = layer == layers - 1
        w0 = k
        b0 = k + n_in * n_out
        for o in range(n_out):
            s = params[b0 + o]
            row = w0 + o * n_in
            for i in range(n_in):
                s += params[row + i] * a[i]
            if last:
                out[o] = s
            else:
                b[o] = s if s > 0.0 else 0.0
        k = b0 + n_out
        a, b = b, a


@njit(cache=True)
def _propose_into(params, dims, norm, T, qc, x, a, b, y, q):
    n = qc.shape[0]
    features(T, qc, norm, x)
    _forward(params, dims, x, a, b, y)
    for i in range(n):
        q[i] = norm[4 + i] + norm[4 + n + i] * y[i]


@njit(cache=True)
def _work(dims):
    width = 0
    for d in dims:
        width = max(width, d)
    return np.empty(dims[0]), np.empty(width), np.empty(width), np.empty(dims[-1])


@njit(cache=True)
def propose(params, dims, norm, T, qc):
    """Return the network's configuration (n,) for one target T (4, 4) from qc (n,)."""
    x, a, b, y = _work(dims)
    q = np.empty(qc.shape[0])
    _propose_into(params, dims, norm, T, qc, x, a, b, y, q)
    return q


@njit(cache=True, parallel=True)
def propose_batch(params, dims, norm, T, QC):
    """Return proposals (N, n) for targets T (N, 4, 4) and current configurations QC (N, n)."""
    N = T.shape[0]
    Q = np.empty(QC.shape)
    blocks = (N + 63) // 64
    for k in prange(blocks):
        x, a, b, y = _work(dims)
        for t in range(k * 64, min(N, (k + 1) * 64)):
            _propose_into(params, dims, norm, T[t], QC[t], x, a, b, y, Q[t])
    return Q


@njit(cache=True)
def features_batch(norm, T, QC):
    """Return the network's inputs (N, 9 + n) for targets T (N, 4, 4) and QC (N, n)."""
    N = T.shape[0]
    X = np.empty((N, 9 + QC.shape[1]))
    for t in range(N):
        features(T[t], QC[t], norm, X[t])
    return X


# A stack too small to pay for the thread pool runs on one thread.
propose_batch_serial = njit(cache=True)(propose_batch.py_func)
