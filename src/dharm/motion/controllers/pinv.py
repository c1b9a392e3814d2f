"""``"pinv"``: the plain pseudo-inverse q̇ = J⁺ v, the naive baseline.

Singular values at or below `RCOND`·σ_max count as zero. The joint speed and position
limits are recorded, not enforced.
"""

from __future__ import annotations

from dharm.motion.controllers.base import Controller, run_loop

__all__ = ["PseudoInverse"]


class PseudoInverse(Controller):
    """q̇ = J⁺ v: exact where J is well conditioned, unbounded near a singularity."""

    name = "pinv"
    summary = "plain pseudo-inverse J⁺v; limits recorded, not enforced"

    def run(self, robot, path, q0, options, pairs, out) -> tuple[int, int]:
        from dharm.kernels.control import track_plain

        o = options.record(path)
        o["damping"] = 0.0
        return _plain(track_plain, robot, path, q0, o, pairs, out)


def _plain(kernel, robot, path, q0, o, pairs, out) -> tuple[int, int]:
    # The unweighted loop shared by pinv and dls.
    return run_loop(kernel, robot, path, q0, pairs, o, out)
