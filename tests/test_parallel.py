"""The chunked map's home below its users: the chunk rule, and the former paths kept."""

from __future__ import annotations

import pytest

import dharm.distributed
import dharm.distributed.batches
import dharm.distributed.chunks
from dharm import parallel


class _Client:
    # What the chunk rule reads of an executor: its worker threads.
    def __init__(self, threads):
        self.threads = threads

    def scheduler_info(self):
        return {"workers": {f"w{i}": {"nthreads": t} for i, t in enumerate(self.threads)}}


def test_distributed_re_exports_the_one_chunked_map():
    for name in ("ChunkError", "chunk_size", "map_batches", "run_chunks"):
        assert getattr(dharm.distributed, name) is getattr(parallel, name), name
    assert dharm.distributed.chunks.spans is parallel.spans
    assert dharm.distributed.batches.map_batches is parallel.map_batches
    assert issubclass(parallel.ChunkError, dharm.DharmError)


def test_chunks_cover_the_rows_once_on_block_boundaries():
    client = _Client([2, 2])
    for total in (1, 4095, 4097, 100_000, 3_000_001):
        size = parallel.chunk_size(total, client)
        assert size % parallel.ALIGN == 0 and size >= parallel.MIN_ROWS
        rows = parallel.spans(total, size)
        assert rows[0][0] == 0 and rows[-1][1] == total
        assert all(a[1] == b[0] for a, b in zip(rows, rows[1:], strict=False))
        assert all(start % parallel.ALIGN == 0 for start, _ in rows)
    assert parallel.chunk_size(10, client, 7) == 7
    with pytest.raises(dharm.InputError, match="chunk: expected a positive integer"):
        parallel.chunk_size(10, client, 0)
