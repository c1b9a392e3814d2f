"""``"dls"``: damped least squares q̇ = Jᵀ(J Jᵀ + λ² I)⁻¹ v with a fixed λ (`damping`).

Finite at a singularity, at the cost of task error everywhere. The joint speed and
position limits are recorded, not enforced.
"""

from __future__ import annotations

from dharm.motion.controllers.base import Controller
from dharm.motion.controllers.pinv import _plain

__all__ = ["DampedLeastSquares"]


class DampedLeastSquares(Controller):
    """q̇ = Jᵀ(J Jᵀ + λ² I)⁻¹ v, λ = options.damping [m] at every cycle."""

    name = "dls"
    summary = "damped least squares with a fixed λ; limits recorded, not enforced"

    def run(self, robot, path, q0, options, pairs, out) -> tuple[int, int]:
        from dharm.kernels.control import track_plain

        return _plain(track_plain, robot, path, q0, options.record(path), pairs, out)
