"""The verified solve every closed-form family shares (numba): candidates → solutions.

A family writes raw candidates (each joint wrapped to (−π, π]) in blocks of
`PER_VALUE` rows, one block per value of the free parameter; `_select` keeps those FK
confirms (polishing the few a singularity rounded), without duplicates; `_expand` adds
the 2π-shifted copies inside the limits. `_solve` and `_solve_batch` run the three for
one target or a stack, inlined with a constant family (see `solvers`).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dharm.kernels._jit import njit
from dharm.kernels.chain import _fk_into
from dharm.kernels.closed_form.spherical import spherical_6r
from dharm.kernels.closed_form.srs import srs_7r, srs_7r_psi
from dharm.kernels.closed_form.subproblems import TWO_PI, wrap
from dharm.kernels.closed_form.ur import ur_6r
from dharm.kernels.ik import pose_status
from dharm.kernels.linalg import pose_residual
from dharm.kernels.lm import polish

# Family codes (a constant per compiled entry point).
SPHERICAL_6R = 0
UR_6R = 1
SRS_7R_Q3 = 2  # free parameter: joint 3's angle [rad]
SRS_7R_PSI = 3  # free parameter: the arm angle ψ [rad]

#: Candidates per free value: 2 (first joint or elbow) × 2 × 2 (wrist).
PER_VALUE = 8

# Candidates this close to the target [rad, or m per m of arm] are polished, not dropped.
_POLISH = 1e-5
_ALL = np.ones(6)
# Status codes of a solve.
OK = 0
BAD_POSE = 1


@njit(cache=True, inline="always")
def _raw(family, F, geo, T, free, q_ref, raw, rflags):
    # Raw candidates in blocks of PER_VALUE rows, one block per free value; unused rows
    # get the flag −1. Returns the number of rows used (blocks × PER_VALUE). Inlined
    # with a constant `family` (see `solve`): numba prunes the other families' branches,
    # so a UR arm never compiles the spherical-wrist or 7R code.
    for i in range(free.shape[0]):
        a = i * PER_VALUE
        b = a + PER_VALUE
        if family == SPHERICAL_6R:
            c = spherical_6r(F, geo, T, q_ref, raw[a:b], rflags[a:b])
        elif family == UR_6R:
            c = ur_6r(F, geo, T, q_ref, raw[a:b], rflags[a:b])
        elif family == SRS_7R_Q3:
            c = srs_7r(F, geo, T, free[i], q_ref, raw[a:b], rflags[a:b])
        else:
            c = srs_7r_psi(F, geo, T, free[i], q_ref, raw[a:b], rflags[a:b])
        for j in range(a + c, b):
            rflags[j] = -1
    return free.shape[0] * PER_VALUE


@njit(cache=True)
def _copies(qlim, q, first, copies):
    # The 2π-shifted copies of q inside the limits: first value and count per joint.
    total = 1
    eps = 1e-12
    for d in range(q.shape[0]):
        lo = qlim[d, 0]
        hi = qlim[d, 1]
        v = q[d] + TWO_PI * np.ceil((lo - eps - q[d]) / TWO_PI)
        if v < lo - eps:  # rounding in ceil
            v += TWO_PI
        first[d] = v
        copies[d] = int(np.floor((hi + eps - v) / TWO_PI)) + 1 if v <= hi + eps else 0
        total *= copies[d]
    return total


@njit(cache=True)
def _reproduces(F, types, T, q, A, tol_pos, tol_rot_chord):
    # FK of q within tol_pos [m] of T's position and within the rotation tolerance, given as
    # the chord ‖R − R*‖_F = 2√2 sin(θ/2) (no trigonometry needed).
    _fk_into(F, types, q, A)
    dx = A[0, 3] - T[0, 3]
    dy = A[1, 3] - T[1, 3]
    dz = A[2, 3] - T[2, 3]
    if dx * dx + dy * dy + dz * dz > tol_pos * tol_pos:
        return False
    s = 0.0
    for r in range(3):
        for c in range(3):
            d = A[r, c] - T[r, c]
            s += d * d
    return s <= tol_rot_chord * tol_rot_chord


@njit(cache=True, reads=("F", "types", "T", "qlim"))
def _select(F, types, T, qlim, raw, rflags, m, tol_pos, tol_rot, dedup, block):
    """Keep the raw candidates FK confirms, without duplicates, in raw[:k]; return (k, copies).

    Rows flagged −1 are unused. Duplicates are looked for among candidates of the same
    `block` of raw rows (those of one free-parameter value, the values being distinct
    modulo 2π: different values cannot give the same solution). copies is how many
    2π-shifted joint vectors of the kept ones lie inside the limits.
    """
    n = raw.shape[1]
    A = np.empty((4, 4))  # `_fk_into` writes the whole pose
    first = np.empty(n)
    copies = np.empty(n, dtype=np.int64)
    chord = 2.0 * np.sqrt(2.0) * np.sin(0.5 * tol_rot)
    e = np.empty(6)
    scale = 0.0
    for j in range(F.shape[0]):
        scale += np.sqrt(F[j, 0, 3] ** 2 + F[j, 1, 3] ** 2 + F[j, 2, 3] ** 2)
    scale = max(scale, 1e-3)
    k = 0
    start = 0  # first kept row of the current block
    total = 0
    for i in range(m):
        if i % block == 0:
            start = k
        if rflags[i] < 0:
            continue
        if not _reproduces(F, types, T, raw[i], A, tol_pos, chord):
            # Near a singularity the closed form loses digits (an angle read from a
            # direction of length ~1e-7); a few Gauss–Newton steps restore them.
            pe, re = pose_residual(T, A, e)
            if pe > _POLISH * scale or re > _POLISH:
                continue
            polish(F, types, T, raw[i], _ALL, 0.01 * tol_pos, 0.01 * tol_rot, 8)
            for d in range(n):
                raw[i, d] = wrap(raw[i, d])
            if not _reproduces(F, types, T, raw[i], A, tol_pos, chord):
                continue
        dup = False
        for j in range(start, k):
            same = True
            for d in range(n):
                if abs(wrap(raw[i, d] - raw[j, d])) > dedup:
                    same = False
                    break
            if same:
                dup = True
                break
        if dup:
            continue
        c = _copies(qlim, raw[i], first, copies)
        if c == 0:
            continue
        for d in range(n):
            raw[k, d] = raw[i, d]
        rflags[k] = rflags[i]
        k += 1
        total += c
    return k, total


@njit(cache=True, reads=("qlim",))
def _expand(qlim, raw, rflags, k, out, oflags):
    # Write every 2π copy inside the limits of raw[:k] into out; return the count.
    n = raw.shape[1]
    first = np.empty(n)
    copies = np.empty(n, dtype=np.int64)
    idx = np.zeros(n, dtype=np.int64)
    count = 0
    for i in range(k):
        total = _copies(qlim, raw[i], first, copies)
        for d in range(n):
            idx[d] = 0
        for _ in range(total):
            for d in range(n):
                out[count, d] = min(max(first[d] + TWO_PI * idx[d], qlim[d, 0]), qlim[d, 1])
            oflags[count] = rflags[i]
            count += 1
            for d in range(n):  # odometer over the copies
                idx[d] += 1
                if idx[d] < copies[d]:
                    break
                idx[d] = 0
    return count


@njit(cache=True, inline="always")
def _solve(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (k, n), flags (k,), status) of every verified solution inside the limits.

    `free` holds the free parameter's values (joint 3 or ψ [rad]) for the 7R family, one
    ignored entry otherwise. A solution reproduces T to tol_pos [m] and tol_rot [rad];
    two closer than `dedup` [rad] in every joint are one. status is `BAD_POSE` when T is
    not a finite homogeneous transform.
    """
    n = types.shape[0]
    if pose_status(T, 1e-6) != 0:
        return np.empty((0, n)), np.empty(0, dtype=np.int64), BAD_POSE
    n_raw = PER_VALUE * free.shape[0]
    raw = np.empty((n_raw, n))
    rflags = np.empty(n_raw, dtype=np.int64)
    m = _raw(family, F, geo, T, free, q_ref, raw, rflags)
    k, total = _select(F, types, T, qlim, raw, rflags, m, tol_pos, tol_rot, dedup, PER_VALUE)
    out = np.empty((total, n))
    oflags = np.empty(total, dtype=np.int64)
    _expand(qlim, raw, rflags, k, out, oflags)
    return out, oflags, OK


@njit(cache=True, inline="always")
def _solve_batch(family, F, types, geo, qlim, T, free, q_ref, tol_pos, tol_rot, dedup):
    """Return (Q (K, n), offsets (N + 1,), flags (K,), status (N,)) for targets T (N, 4, 4).

    Runs on all cores. Target t's solutions are Q[offsets[t]:offsets[t + 1]]; a target
    that is not a finite pose has none and status `BAD_POSE`.
    """
    N = T.shape[0]
    n = types.shape[0]
    n_raw = PER_VALUE * free.shape[0]
    raw = np.empty((N, n_raw, n))
    rflags = np.empty((N, n_raw), dtype=np.int64)
    kept = np.zeros(N, dtype=np.int64)
    totals = np.zeros(N, dtype=np.int64)
    status = np.zeros(N, dtype=np.int64)
    for t in prange(N):
        if pose_status(T[t], 1e-6) != 0:
            status[t] = BAD_POSE
            continue
        m = _raw(family, F, geo, T[t], free, q_ref, raw[t], rflags[t])
        kept[t], totals[t] = _select(
            F, types, T[t], qlim, raw[t], rflags[t], m, tol_pos, tol_rot, dedup, PER_VALUE
        )
    offsets = np.zeros(N + 1, dtype=np.int64)
    for t in range(N):
        offsets[t + 1] = offsets[t] + totals[t]
    out = np.empty((offsets[N], n))
    oflags = np.empty(offsets[N], dtype=np.int64)
    for t in prange(N):
        a = offsets[t]
        b = offsets[t + 1]
        _expand(qlim, raw[t], rflags[t], kept[t], out[a:b], oflags[a:b])
    return out, offsets, oflags, status
