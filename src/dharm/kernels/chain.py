"""Forward kinematics, joint frames and Jacobians of one configuration of the chain (numba).

The helpers ``_fk_into``, ``_frames_into``, ``_axes_into`` and ``_jacobian_into`` take
the chain as ``(F, types, q, …)`` and are the one home of this algebra: every other
kernel (IK, measures, control, the block kernels of `dharm.kernels.chain_blocks`) calls
them. The entry points called from Python, `fk`, `joint_frames`, `jacobian` and
`jacobian_tool` (one kernel, `_entry`, made once per result), take the packed chain
(`dharm.kernels.packed`) and write into the caller's array: few arguments, no
allocation, no result to box, for control loops that call them one configuration at a
time. They return False (the output untouched) when q holds a NaN/inf, so that the
caller names the bad entry without paying for a separate numpy check.
"""

from __future__ import annotations

import numpy as np

from dharm.kernels import FK, FRAMES, JACOBIAN, JACOBIAN_TOOL
from dharm.kernels._jit import njit


@njit(cache=True, inline="always")
def _start(F):
    # The 3x4 top of F_0 as a 12-tuple (rows): scalars instead of arrays keep the
    # products in registers, and indexing F in place makes no array view (each view
    # costs a reference count).
    return (
        F[0, 0, 0], F[0, 0, 1], F[0, 0, 2], F[0, 0, 3],
        F[0, 1, 0], F[0, 1, 1], F[0, 1, 2], F[0, 1, 3],
        F[0, 2, 0], F[0, 2, 1], F[0, 2, 2], F[0, 2, 3],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _store(A, out):
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = A[0], A[1], A[2], A[3]
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = A[4], A[5], A[6], A[7]
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = A[8], A[9], A[10], A[11]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _moved(A, kind, q):
    # A · M(q): a rotation about z (kind 0) or a translation along z (kind 1).
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = A
    if kind == 0:
        c = np.cos(q)
        s = np.sin(q)
        a00, a01 = c * a00 + s * a01, c * a01 - s * a00
        a10, a11 = c * a10 + s * a11, c * a11 - s * a10
        a20, a21 = c * a20 + s * a21, c * a21 - s * a20
    else:
        a03 += q * a02
        a13 += q * a12
        a23 += q * a22
    return (a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23)


@njit(cache=True, inline="always")
def _fixed(A, F, j):
    # A · F_j, a fixed transform of the chain (only its top 3 rows are read).
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23 = A
    f00, f01, f02, f03 = F[j, 0, 0], F[j, 0, 1], F[j, 0, 2], F[j, 0, 3]
    f10, f11, f12, f13 = F[j, 1, 0], F[j, 1, 1], F[j, 1, 2], F[j, 1, 3]
    f20, f21, f22, f23 = F[j, 2, 0], F[j, 2, 1], F[j, 2, 2], F[j, 2, 3]
    return (
        a00 * f00 + a01 * f10 + a02 * f20,
        a00 * f01 + a01 * f11 + a02 * f21,
        a00 * f02 + a01 * f12 + a02 * f22,
        a00 * f03 + a01 * f13 + a02 * f23 + a03,
        a10 * f00 + a11 * f10 + a12 * f20,
        a10 * f01 + a11 * f11 + a12 * f21,
        a10 * f02 + a11 * f12 + a12 * f22,
        a10 * f03 + a11 * f13 + a12 * f23 + a13,
        a20 * f00 + a21 * f10 + a22 * f20,
        a20 * f01 + a21 * f11 + a22 * f21,
        a20 * f02 + a21 * f12 + a22 * f22,
        a20 * f03 + a21 * f13 + a22 * f23 + a23,
    )


@njit(cache=True, inline="always")
def _step(A, kind, q, F, j):
    # A · M(q) · F_j: one joint and the fixed transform after it.
    return _fixed(_moved(A, kind, q), F, j)


@njit(cache=True, reads=("F", "types", "q"))
def _fk_into(F, types, q, out):
    A = _start(F)
    for i in range(types.shape[0]):
        A = _step(A, types[i], q[i], F, i + 1)
    _store(A, out)


@njit(cache=True, reads=("q",))
def finite(q):
    """Return True when every entry of the 1-D array q is finite."""
    for i in range(q.shape[0]):
        if not np.isfinite(q[i]):
            return False
    return True


@njit(cache=True, reads=("F", "types", "q"))
def _frames_into(F, types, q, frames):
    # frames[i] = F_0 M_1 … F_{i-1} M_i(q_i): joint i's frame after its motion (z = its axis).
    A = _start(F)
    for i in range(types.shape[0]):
        A = _moved(A, types[i], q[i])
        _store(A, frames[i])
        A = _fixed(A, F, i + 1)


@njit(cache=True, reads=("F", "types", "q"))
def _axes_into(F, types, q, Z):
    # Joint axes z_i in the base frame (the joint frames' third columns) into Z (3, n).
    A = _start(F)
    for i in range(types.shape[0]):
        A = _moved(A, types[i], q[i])
        Z[0, i] = A[2]
        Z[1, i] = A[6]
        Z[2, i] = A[10]
        A = _fixed(A, F, i + 1)


@njit(cache=True, reads=("F", "types", "q"))
def _jacobian_into(F, types, q, J, tool_frame):
    # Geometric Jacobian, rows [v; w], reference point the tool origin; returns the tool pose.
    n = types.shape[0]
    # Pass 1: store each joint's axis z_i (rows 3-5) and origin o_i (rows 0-2) in J.
    A = _start(F)
    for i in range(n):
        A = _moved(A, types[i], q[i])
        J[0, i] = A[3]
        J[1, i] = A[7]
        J[2, i] = A[11]
        J[3, i] = A[2]
        J[4, i] = A[6]
        J[5, i] = A[10]
        A = _fixed(A, F, i + 1)
    px = A[3]
    py = A[7]
    pz = A[11]
    for i in range(n):
        zx = J[3, i]
        zy = J[4, i]
        zz = J[5, i]
        if types[i] == 0:
            dx = px - J[0, i]
            dy = py - J[1, i]
            dz = pz - J[2, i]
            J[0, i] = zy * dz - zz * dy
            J[1, i] = zz * dx - zx * dz
            J[2, i] = zx * dy - zy * dx
        else:
            J[0, i] = zx
            J[1, i] = zy
            J[2, i] = zz
            J[3, i] = 0.0
            J[4, i] = 0.0
            J[5, i] = 0.0
    if tool_frame:
        # Express both blocks in the tool frame: multiply by Rᵀ (R's columns are A[0,4,8]…).
        for i in range(n):
            for b in range(0, 6, 3):
                x = J[b, i]
                y = J[b + 1, i]
                z = J[b + 2, i]
                J[b, i] = A[0] * x + A[4] * y + A[8] * z
                J[b + 1, i] = A[1] * x + A[5] * y + A[9] * z
                J[b + 2, i] = A[2] * x + A[6] * y + A[10] * z
    return A  # the tool pose (12-tuple), for callers that need it too


# ---------------------------------------------------------------- entry points from Python
@njit(cache=True, inline="always")
def kinds(chain):
    """Return the joints' kind codes (n,) int64 of a packed chain (see `dharm.kernels.packed`).

    A copy of the same type as ``robot.joint_codes``, not a float view of the chain: the
    helpers above then compile once for every caller (a view compiled each of them a
    second time, about 2.5 s of a cold start; the copy costs ~10 ns of a ~600 ns call).
    """
    n = chain.shape[0] - 1
    codes = np.empty(n, dtype=np.int64)
    for i in range(n):
        codes[i] = np.int64(chain[i, 3, 0])
    return codes


def _entry(name: str, what: int, result: str):
    # The kernel of (chain, q, out) for one result (`dharm.kernels.FK`, …). `what` is a
    # constant of the closure: numba drops the other results' branches before typing (so
    # `out` may be 2-D or 3-D) and caches the kernel like a plain one (its cache key holds
    # the closure's values); the name gives it its own cache file (`chain.fk-…`).
    def entry(chain, q, out):
        if not finite(q):
            return False
        codes = kinds(chain)
        if what == FRAMES:
            _frames_into(chain, codes, q, out)
        elif what == FK:
            _fk_into(chain, codes, q, out)
        else:
            _jacobian_into(chain, codes, q, out, what == JACOBIAN_TOOL)
        return True

    entry.__name__ = entry.__qualname__ = name
    entry.__doc__ = (
        f"Write {result} of one configuration q (n,) into out; False if q is not finite."
    )
    return njit(cache=True, reads=("chain", "q"))(entry)


# The entries' names, what they compute and what they write.
_ENTRIES = {
    "fk": (FK, "T_base_tool (4, 4)"),
    "joint_frames": (FRAMES, "the joint frames (n, 4, 4)"),
    "jacobian": (JACOBIAN, "J (6, n) in base axes"),
    "jacobian_tool": (JACOBIAN_TOOL, "J (6, n) in tool axes"),
}
fk, joint_frames, jacobian, jacobian_tool = (_entry(k, *v) for k, v in _ENTRIES.items())


def direct(kernel):
    """Return the compiled entry of `fk`, `jacobian` or `jacobian_tool`, without dispatch.

    It takes (chain, q, out) as float64 C-contiguous aligned arrays of 3, 1 and 2
    dimensions and skips numba's per-call typing of its arguments (about a quarter of a
    call); it does not check them either, so the caller must (`Robot.fk` does).
    """
    from numba.core import types

    def array(ndim: int, readonly: bool):
        return types.Array(types.float64, ndim, "C", readonly=readonly)

    return kernel.compile((array(3, True), array(1, True), array(2, False)))
