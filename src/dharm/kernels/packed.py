"""The packed chain: the whole canonical chain in one array, for kernels with few arguments.

``chain`` is a float64 (n + 1, 4, 4) array: ``chain[i, :3, :]`` is the top of the fixed
transform F_i, and the bottom row, always (0, 0, 0, 1) in F, carries joint data instead:
``chain[i, 3, 0]`` is the kind code of joint i + 1 (0 revolute, 1 prismatic; unused,
-1, in the last transform). The kernels read F_i through its first three rows and the
kinds through `dharm.kernels.chain.kinds` (an int64 copy), so one array is the chain's single
argument. Packing needs numpy only (no numba): models build it when they are made.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pack_chain"]


def pack_chain(F: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """Return the packed chain (n + 1, 4, 4), read-only, of F (n + 1, 4, 4) and codes (n,)."""
    chain = np.array(F, dtype=np.float64)
    chain[:-1, 3, 0] = codes
    chain[-1, 3, 0] = -1.0
    chain.flags.writeable = False
    return chain
