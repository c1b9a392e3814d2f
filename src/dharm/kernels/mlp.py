"""The learned IK network's forward pass (numba): pose and current configuration in, q out.

A network is three arrays: `packed`, every layer's weights transposed (in, out)
row-major then its bias, layer after layer (`pack` builds it from torch's (out, in)
layout); `dims` (L + 1,) int64, the widths [inputs, hidden…, outputs]; `norm`, the
input scaling [origin x, y, z [m], 1 / reach [1/m], mid (n) [rad, m], half-range (n)].
Features: the target position relative to the first joint's origin over the reach, the
first two columns of the target rotation (a continuous 6-D encoding), and the current
configuration scaled into [-1, 1] by the limits. ReLU between layers, none after the
last; the output is scaled by the limits: q = mid + half · y.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit


def pack(params: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """Return the kernel's layout of `params` (each layer's (out, in) weights, then bias)."""
    out, k = [], 0
    for n_in, n_out in zip(dims[:-1], dims[1:], strict=True):
        out.append(params[k : k + n_in * n_out].reshape(n_out, n_in).T.ravel())
        out.append(params[k + n_in * n_out : k + n_in * n_out + n_out])
        k += n_in * n_out + n_out
    return np.ascontiguousarray(np.concatenate(out))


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
def _forward(packed, dims, x, a, b, y):
    # Each input scales a contiguous row of Wᵀ into the outputs (an axpy the compiler
    # vectorises); ReLU after every layer but the last, which writes y.
    layers = dims.shape[0] - 1
    for i in range(dims[0]):
        a[i] = x[i]
    k = 0
    for layer in range(layers):
        n_in = dims[layer]
        n_out = dims[layer + 1]
        bias = k + n_in * n_out
        for o in range(n_out):
            b[o] = packed[bias + o]
        for i in range(n_in):
            ai = a[i]
            if ai != 0.0:
                row = k + i * n_out
                for o in range(n_out):
                    b[o] += packed[row + o] * ai
        if layer < layers - 1:
            for o in range(n_out):
                a[o] = b[o] if b[o] > 0.0 else 0.0
        else:
            for o in range(n_out):
                y[o] = b[o]
        k = bias + n_out


@njit(cache=True)
def _propose_into(packed, dims, norm, T, qc, x, a, b, y, q):
    n = qc.shape[0]
    features(T, qc, norm, x)
    _forward(packed, dims, x, a, b, y)
    for i in range(n):
        q[i] = norm[4 + i] + norm[4 + n + i] * y[i]


@njit(cache=True)
def _work(dims):
    width = 0
    for d in dims:
        width = max(width, d)
    return np.empty(dims[0]), np.empty(width), np.empty(width), np.empty(dims[-1])


@njit(cache=True)
def propose(packed, dims, norm, T, qc):
    """Return (q (n,), ok) for one target T (4, 4) from qc (n,); ok False for NaN/inf input."""
    q = np.zeros(qc.shape[0])
    for i in range(qc.shape[0]):
        if not np.isfinite(qc[i]):
            return q, False
    for r in range(3):
        for c in range(4):
            if not np.isfinite(T[r, c]):
                return q, False
    x, a, b, y = _work(dims)
    _propose_into(packed, dims, norm, T, qc, x, a, b, y, q)
    return q, True


@njit(cache=True, parallel=True)
def propose_batch(packed, dims, norm, T, QC):
    """Return proposals (N, n) for targets T (N, 4, 4) and current configurations QC (N, n)."""
    N = T.shape[0]
    Q = np.empty(QC.shape)
    blocks = (N + 255) // 256
    for k in prange(blocks):
        x, a, b, y = _work(dims)
        for t in range(k * 256, min(N, (k + 1) * 256)):
            _propose_into(packed, dims, norm, T[t], QC[t], x, a, b, y, Q[t])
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
