"""numba-compiled array code over the canonical chain.

The chain is ``T_base_tool(q) = F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n`` with ``F``
an (n + 1, 4, 4) float64 array of fixed transforms and ``types`` an (n,) int64 array
(0: revolute, a rotation by q about local z; 1: prismatic, a translation by q along z),
or both packed into one array (`dharm.kernels.packed`). Importing a kernel module
imports numba, so higher layers import them lazily (this package and `packed` do not).
"""

REVOLUTE = 0
PRISMATIC = 1

#: What `dharm.kernels.chain_blocks.blocks` computes for each configuration.
FK, FRAMES, JACOBIAN, JACOBIAN_TOOL = 0, 1, 2, 3

#: Stacks of at least this many configurations run on the multi-threaded (prange) batch
#: kernels of FK, Jacobians, joint frames and measures; smaller ones on their serial
#: twins, which give the same bits. Below it a batch takes about a millisecond on one
#: core, and a parallel kernel costs seconds of compiling on first use (and a thread
#: pool start) that a path of a few thousand samples never pays back.
PARALLEL_FROM = 16384
#: The same for IK targets (10 µs to a few ms each): `dharm check` re-solves a few
#: thousand samples, which the serial twin does in a fraction of a second.
PARALLEL_IK_FROM = 4096
