"""Splitting work into chunks for a cluster and running them, results in order.

The chunk rule: about `PER_WORKER` chunks per worker thread, so a slow or lost worker
costs little and the progress bar moves, but never smaller than `MIN_ROWS` rows (below
that the per-chunk overhead of a few milliseconds dominates) and always a multiple of
`ALIGN` rows, so every chunk starts on the same 32-configuration block boundary as a
local run and the compiled kernels give bit-identical results. Pass ``chunk=`` to
override: larger chunks cost more memory per worker (each holds its inputs and
results), smaller ones more scheduling overhead.
"""

from __future__ import annotations

import math

from dharm.errors import DharmError, InputError

__all__ = ["ALIGN", "MIN_ROWS", "PER_WORKER", "ChunkError", "chunk_size", "run_chunks", "spans"]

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
