"""Large batches on a Dask cluster: any batch function split along its first axis."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from dharm.distributed.chunks import chunk_size, run_chunks, spans
from dharm.errors import InputError, ShapeError

__all__ = ["fk", "ik", "map_batches"]


def _call_on(func, arrays, kwargs):
    return func(*arrays, **kwargs)


def _concatenate(parts):
    first = parts[0]
    if isinstance(first, np.ndarray):
        return np.concatenate(parts, axis=0)
    if dataclasses.is_dataclass(first):
        fields = {
            f.name: np.concatenate([np.asarray(getattr(p, f.name)) for p in parts], axis=0)
            for f in dataclasses.fields(first)
        }
        return type(first)(**fields)
    raise InputError(
        f"map_batches: expected the function to return arrays or a dataclass of arrays, "
        f"got {type(first).__name__}"
    )


def map_batches(func, *arrays, client, chunk: int | None = None, progress: bool = False, **kwargs):
    """Return ``func(*arrays, **kwargs)`` computed chunk by chunk on a Dask `client`.

    arrays: numpy arrays with the same first dimension N (the rows split into chunks);
        each chunk calls ``func(*(a[start:stop] for a in arrays), **kwargs)`` in a worker.
    func: a batch function returning an array (N, …) or a dataclass of such arrays (an
        `IKResult` of a batch); it and `kwargs` are sent to the workers (picklable:
        e.g. ``robot.fk``).
    chunk: rows per chunk (default: see `dharm.distributed.chunks`).
    Returns the chunks' results joined along the first axis, in order; nothing partial:
    a failed chunk raises ChunkError naming its rows.
    """
    if not arrays:
        raise InputError("map_batches: expected at least one array to split")
    arrays = tuple(np.asarray(a) for a in arrays)
    total = arrays[0].shape[0] if arrays[0].ndim else None
    if total is None or any(a.ndim == 0 or a.shape[0] != total for a in arrays):
        raise ShapeError(
            "map_batches: expected arrays with one first dimension N, got shapes "
            f"{[a.shape for a in arrays]}"
        )
    if total == 0:
        return func(*arrays, **kwargs)
    rows = spans(total, chunk_size(total, client, chunk))
    # Each task carries its own rows (not a reference to scattered data), so a chunk whose
    # worker dies can be rerun anywhere: the scheduler still holds its inputs.
    name = getattr(func, "__qualname__", type(func).__name__)
    parts = run_chunks(
        client,
        functools.partial(_call_on, func),
        [(tuple(x[a:b] for x in arrays), kwargs) for a, b in rows],
        label=f"{name} over {total:,} rows",
        describe=lambda i: f"rows {rows[i][0]}–{rows[i][1] - 1}",
        progress=progress,
    )
    return _concatenate(parts)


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
