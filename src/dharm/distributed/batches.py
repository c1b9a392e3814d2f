"""Large batches on a Dask cluster: FK and IK of a large stack, split along its first axis.

`map_batches` (any batch function) lives in `dharm.parallel`, below the layers that use
it, and is re-exported here.
"""

from __future__ import annotations

import numpy as np

from dharm.errors import ShapeError
from dharm.parallel import map_batches

__all__ = ["fk", "ik", "map_batches"]


def fk(robot, Q, *, client, chunk: int | None = None, progress: bool = False) -> np.ndarray:
    """Return ``robot.fk(Q)`` for a large stack Q (N, n) computed on `client`; (N, 4, 4)."""
    Q = robot.check_q(Q, name="Q")
    if Q.ndim != 2:
        raise ShapeError(f"Q: expected a stack (N, {robot.n}), got shape {Q.shape}")
    return map_batches(robot.fk, Q, client=client, chunk=chunk, progress=progress)


def ik(robot, T, q0=None, *, client, chunk: int | None = None, progress: bool = False, **options):
    """Return ``robot.ik(T, q0, **options)`` for a stack T (N, 4, 4) solved on `client`.

    q0: None, one configuration (n,), or one per target (N, n). Returns an IKResult of
    arrays, as a local batch solve; every success is verified by FK in the worker.
    """
    T = np.asarray(T, dtype=np.float64)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise ShapeError(f"T: expected a stack of poses (N, 4, 4), got shape {T.shape}")
    if q0 is None:
        q0 = robot.qlim.mean(axis=1)
    q0 = robot.check_q(q0, name="q0")
    Q0 = np.ascontiguousarray(np.broadcast_to(q0, (len(T), robot.n)))
    return map_batches(robot.ik, T, Q0, client=client, chunk=chunk, progress=progress, **options)
