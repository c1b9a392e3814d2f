"""How a kinematics method reaches its kernel: a stack of configurations, `out=`, bad q.

One configuration goes through the single-configuration kernel, which also reports a
non-finite entry (then named by `dharm.se3.check_finite`); a stack goes through the
block kernels, multi-threaded from `dharm.kernels.PARALLEL_FROM` configurations on.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

from dharm.errors import InputError, ShapeError
from dharm.se3 import check_finite

__all__ = ["check_out", "kernels", "pick", "run"]

_kernels: ModuleType | None = None


def kernels() -> ModuleType:
    """Return `dharm.kernels.chain`, imported on the first kinematics call (numba with it)."""
    global _kernels
    if _kernels is None:
        from dharm.kernels import chain

        _kernels = chain
    return _kernels


def pick(batch, count: int):
    """Return the batch kernel for `count` configurations: `batch` or its serial twin.

    The multi-threaded kernel for large stacks, its serial twin (the same bits) below
    `dharm.kernels.PARALLEL_FROM`.
    """
    from dharm.kernels import PARALLEL_FROM

    return batch if count >= PARALLEL_FROM else getattr(kernels(), batch.__name__ + "_serial")


def check_out(out, shape: tuple, q: np.ndarray) -> None:
    """Raise InputError/ShapeError unless `out` can take a result of `shape` for q.

    `out` must be a writeable, C-contiguous float64 numpy array of exactly that shape
    that shares no memory with q.
    """
    if not isinstance(out, np.ndarray):
        raise InputError(f"out: expected a numpy array of shape {shape}, got {type(out).__name__}")
    if out.shape != shape:
        raise ShapeError(
            f"out: expected shape {shape} for q of shape {q.shape}, got shape {out.shape}"
        )
    if out.dtype != np.float64:
        raise InputError(f"out: expected dtype float64, got {out.dtype}")
    if not out.flags.c_contiguous:
        raise InputError(
            "out: expected a C-contiguous array (e.g. from np.empty), got a strided view"
        )
    if not out.flags.writeable:
        raise InputError("out: expected a writeable array, got a read-only one")
    if np.may_share_memory(out, q):
        raise InputError("out: expected an array that does not share memory with q")


def run(robot, q, single, batch, extra=(), out=None, tail=()):
    """Return `single`'s or `batch`'s result for q (n,) or (..., n), checked at the edge.

    Without `out`, `batch` allocates its result; with `out` (checked against the
    result's shape, q's leading dimensions + `tail`), `batch` is the kernel that writes
    into it. Raises ShapeError/InputError for a bad q (shape, type, non-finite entry).
    """
    F, codes = robot.F, robot.joint_codes
    a = robot.check_q(q)
    if out is None:
        if a.ndim == 1:
            res, ok = single(F, codes, a, *extra)
            if not ok:
                check_finite(a, name="q")
            return res
        check_finite(a, name="q")
        flat = np.ascontiguousarray(a.reshape(-1, robot.n))
        res = pick(batch, len(flat))(F, codes, flat, *extra)
        return res.reshape(a.shape[:-1] + res.shape[1:])
    check_out(out, a.shape[:-1] + tail, a)
    check_finite(a, name="q")
    if a.ndim == 1:
        out[...] = single(F, codes, a, *extra)[0]
    else:
        flat = np.ascontiguousarray(a.reshape(-1, robot.n))
        pick(batch, len(flat))(F, codes, flat, *extra, out.reshape((-1,) + tail))
    return out
