"""Work that outgrows one machine, on a Dask cluster (extra ``dask``).

Every function takes a ``client=`` (a ``dask.distributed.Client``); `connect` and
`session` make one from ``"local[:N]"`` or a scheduler address. Results equal a local
run: the same compiled kernels run in the workers on chunks aligned to their blocks.
"""

from dharm.distributed.batches import fk, ik, map_batches
from dharm.distributed.chunks import ChunkError, chunk_size, run_chunks
from dharm.distributed.cluster import ClusterError, connect, session

__all__ = [
    "ChunkError",
    "ClusterError",
    "chunk_size",
    "connect",
    "fk",
    "ik",
    "map_batches",
    "run_chunks",
    "session",
]
