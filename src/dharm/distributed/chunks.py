"""The chunk rule and the chunk runner, re-exported from their home `dharm.parallel`.

They moved below the layers that use them (singularity, learn), which sit under
`dharm.distributed`; this module keeps the former import path working.
"""

from __future__ import annotations

from dharm.parallel import (
    ALIGN,
    MIN_ROWS,
    PER_WORKER,
    ChunkError,
    chunk_size,
    run_chunks,
    spans,
)

__all__ = ["ALIGN", "MIN_ROWS", "PER_WORKER", "ChunkError", "chunk_size", "run_chunks", "spans"]
