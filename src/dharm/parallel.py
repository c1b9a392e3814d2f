"""The chunked map: work split into chunks run on an executor, results joined in order.

This is the one parallel-map primitive, placed below every layer that uses it
(`dharm.singularity`'s scan and catalogue, `dharm.learn`'s data sets, `dharm.app`'s
fleets, `dharm.distributed`). The executor is a ``client`` with Dask's ``submit`` /
``scheduler_info`` / ``cancel`` (a ``dask.distributed.Client``; `dharm.distributed`
makes one); only `run_chunks` touches it, and only it imports ``distributed``.

The chunk rule: about `PER_WORKER` chunks per worker thread, so a slow or lost worker
costs little and the progress bar moves, but never smaller than `MIN_ROWS` rows (below
that the per-chunk overhead of a few milliseconds dominates) and always a multiple of
`ALIGN` rows, so every chunk starts on the same 32-configuration block boundary as a
local run and the compiled kernels give bit-identical results. Pass ``chunk=`` to
override: larger chunks cost more memory per worker (each holds its inputs and
results), smaller ones more scheduling overhead.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from dharm.errors import DharmError, InputError, ShapeError

__all__ = [
    "ALIGN",
    "MIN_ROWS",
    "PER_WORKER",
    "ChunkError",
    "chunk_size",
    "map_batches",
    "run_chunks",
    "spans",
]

#: Chunk sizes are multiples of this many rows (the kernels' 32-lane block, times 128).
ALIGN = 4096
#: Smallest default chunk [rows].
MIN_ROWS = 4096
#: Default number of chunks per worker thread.
PER_WORKER = 4


class ChunkError(DharmError):
    """A chunk of distributed work failed; the message names its inputs."""


def _threads(client) -> int:
    info = client.scheduler_info()
    return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))


def chunk_size(
    total: int, client, chunk: int | None = None, *, align: int = ALIGN, smallest: int = MIN_ROWS
) -> int:
    """Return the rows per chunk for `total` rows on `client` (see the module's rule).

    align, smallest: the multiple and the floor of the default, for work whose rows are
    costly (the catalogue's seeds: 32 and 32).
    """
    if chunk is not None:
        if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
            raise InputError(f"chunk: expected a positive integer number of rows, got {chunk!r}")
        return chunk
    per = math.ceil(total / (PER_WORKER * _threads(client)))
    return max(smallest, align * math.ceil(per / align))


def spans(total: int, chunk: int) -> list[tuple[int, int]]:
    """Return the ``(start, stop)`` row ranges of chunks of `chunk` rows covering `total`."""
    return [(s, min(s + chunk, total)) for s in range(0, total, chunk)]


def _set_one_thread():
    # A worker thread runs one chunk at a time: its kernels should not spawn a thread per
    # core on top of the other workers (that oversubscribes the machine).
    import numba

    numba.set_num_threads(1)


def _call(func, args):
    _set_one_thread()
    return func(*args)


def run_chunks(client, func, chunk_args, *, label: str, describe, progress: bool = False):
    """Run ``func(*args)`` for every entry of `chunk_args` on `client`; return results in order.

    describe(i) names chunk i's inputs for an error message. A worker lost mid-run has
    its chunks rerun by the scheduler; a chunk that raises stops the run with a
    ChunkError naming its inputs, and no partial result is returned.
    """
    from distributed import as_completed

    futures = [client.submit(_call, func, args, pure=False) for args in chunk_args]
    index = {f.key: i for i, f in enumerate(futures)}
    results = [None] * len(futures)
    bar = None
    if progress:
        from rich.console import Console
        from rich.progress import Progress

        bar = Progress(console=Console(stderr=True), transient=False)
        bar.start()
        task = bar.add_task(f"{label} on {_threads(client)} worker threads", total=len(futures))
    try:
        for future in as_completed(futures):
            i = index[future.key]
            if future.status == "error":
                exc = future.exception()
                raise ChunkError(
                    f"{label}: chunk {i + 1} of {len(futures)} ({describe(i)}) failed: {type(exc).__name__}: {exc}"
                )
            results[i] = future.result()
            if bar is not None:
                bar.advance(task)
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        if bar is not None:
            bar.stop()
    return results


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
    chunk: rows per chunk (default: see the module's chunk rule).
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
