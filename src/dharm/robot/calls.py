"""How a kinematics method reaches its kernel: a stack of configurations, `out=`, bad q.

`Robot.fk` and `Robot.jacobian` call the single-configuration kernel of
`dharm.kernels.chain` themselves for the common case (one float64 ndarray q (n,), no
`out`); everything else comes here. One configuration goes through that kernel,
which also reports a non-finite entry (then named by `dharm.se3.check_finite`); a stack
goes through the block kernels (`dharm.kernels.chain_blocks`), multi-threaded from
`dharm.kernels.PARALLEL_FROM` configurations on.
"""

from __future__ import annotations

import math

import numpy as np

from dharm.errors import InputError, ShapeError
from dharm.kernels import FK, FRAMES, JACOBIAN, JACOBIAN_TOOL
from dharm.se3 import check_finite

__all__ = [
    "FK",
    "FRAMES",
    "JACOBIAN",
    "JACOBIAN_TOOL",
    "check_out",
    "check_start",
    "random_q",
    "run",
]


def _blocks(count: int):
    # The multi-threaded block kernel for large stacks, its serial twin (the same bits)
    # below `dharm.kernels.PARALLEL_FROM`.
    # (Every size runs the block code: a short stack through the single-configuration
    # kernels would compile seconds less but differ from a long one by an ulp, and a
    # chunked map must give the bits of one call.)
    from dharm.kernels import PARALLEL_FROM, chain_blocks

    return chain_blocks.blocks if count >= PARALLEL_FROM else chain_blocks.blocks_serial


#: result code (FK, …) -> its single-configuration kernel, filled on the first call (numba
#: is imported then) from the one table of those kernels, `dharm.kernels.chain._ENTRIES`.
_SINGLE: dict = {}


def _single(what: int):
    from dharm.kernels import chain as k

    _SINGLE.update({code: getattr(k, name) for name, (code, _) in k._ENTRIES.items()})
    return _SINGLE[what]


def check_start(robot, q, name: str) -> np.ndarray:
    """Return one configuration q (n,) as a float64 copy: right shape, finite, inside the limits.

    Raises ShapeError or InputError naming the joint that is outside its limits.
    """
    a = robot.check_q(q, name=name)
    if a.shape != (robot.n,):
        raise ShapeError(
            f"{name}: expected one configuration ({robot.n},) for {robot.name}, got shape {a.shape}"
        )
    check_finite(a, name=name)
    outside = np.flatnonzero((a < robot.qlim[:, 0]) | (a > robot.qlim[:, 1]))
    if outside.size:
        i = int(outside[0])
        raise InputError(
            f"{name}: joint {robot.joint_names[i]} = {a[i]:.6g} is outside its limits "
            f"[{robot.qlim[i, 0]:.6g}, {robot.qlim[i, 1]:.6g}]"
        )
    return a.copy()


def random_q(robot, size, seed) -> np.ndarray:
    """Return configurations drawn uniformly inside `robot`'s limits, (n,) or (size, n)."""
    from dharm.checks import check_seed

    rng = np.random.default_rng(check_seed(seed))
    if size is not None:
        dims = np.atleast_1d(size)
        if dims.dtype.kind not in "iu" or (dims < 0).any():
            raise InputError(f"size: expected a non-negative integer or shape, got {size!r}")
    shape = (robot.n,) if size is None else (*np.atleast_1d(size), robot.n)
    return rng.uniform(robot.qlim[:, 0], robot.qlim[:, 1], size=shape)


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


def run(robot, q, what: int, out=None, tail: tuple = ()) -> np.ndarray:
    """Return `what` (FK, FRAMES, JACOBIAN, JACOBIAN_TOOL) for q (n,) or (..., n), checked.

    The result has q's leading dimensions + `tail`; it is written into `out` when given
    (checked by `check_out`). Raises ShapeError/InputError for a bad q (shape, type,
    non-finite entry); `out` is then untouched.
    """
    a = robot.check_q(q)
    shape = a.shape[:-1] + tail
    if out is None:
        res = np.empty(shape)
    else:
        check_out(out, shape, a)
        res = out
    chain = robot.chain
    if a.ndim == 1:
        kernel = _SINGLE.get(what) or _single(what)
        a = np.ascontiguousarray(a)  # one compiled copy per kernel (a strided q is copied)
        if not kernel(chain, a, res):
            check_finite(a, name="q")
        return res
    check_finite(a, name="q")
    flat = np.ascontiguousarray(a.reshape(-1, robot.n))
    _blocks(len(flat))(chain, flat, what, res.reshape(len(flat), math.prod(tail)))
    return res
