"""``"guarded"`` (the default): damping scheduled by σ_min, task weights, limits enforced.

λ² = 0 for σ_min ≥ `sigma_damping`, rising smoothly to `damping`² at σ_min = 0; task
weights W (`task_weights`) so that the heavily weighted axes keep their accuracy when
the damping trades error for speed; self-motion on redundant arms (n > 6) that keeps
the watched axis pairs apart (`nullspace="parallel"`, from P = `nullspace_from`;
`dharm.kernels.nullspace`) at up to half the speed limits and never at the task's
expense (inside the damping zone it climbs the manipulability instead: near a rank loss
the arm's own σ_min matters more than a spent redundancy); an optional P-penalty
(`p_penalty`, seed 000 §3.2: holds the arm back from an alignment, trading accuracy);
and the joint speed and position limits enforced: q̇ is scaled uniformly (its direction
kept) so that max |q̇_i|/q̇max_i ≤ 1, and a joint at a position limit stops there while
the others take over its share of the task.
"""

from __future__ import annotations

import numpy as np

from dharm.motion.controllers.base import Controller, run_loop

__all__ = ["Guarded"]


class Guarded(Controller):
    """Scheduled damping, task weights, self-motion, P-penalty; speed and position limits."""

    name = "guarded"
    enforces_limits = True
    summary = "σ_min-scheduled damping, task weights, self-motion; limits enforced"

    def run(self, robot, path, q0, options, pairs, out) -> tuple[int, int]:
        from dharm.kernels.control import track_guarded

        return run_loop(
            track_guarded,
            robot,
            path,
            q0,
            pairs,
            options.record(path),
            np.sqrt(np.asarray(options.task_weights)),
            robot.qd_max,
            robot.qlim,
            out,
        )
