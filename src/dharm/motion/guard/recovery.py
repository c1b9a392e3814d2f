"""Stepping back at once (``recovery="step_back"``): plan on entering critical, then move.

On entering critical (once per critical episode) the guard plans a step-back
(`dharm.motion.guard.step_back.plan_step_back`) and, until the joints are there,
overwrites the cycle's command with a move towards the target at most `STEP_BACK_SPEED`
of each joint's speed limit.
"""

from __future__ import annotations

import numpy as np

from dharm.singularity.thresholds import CRITICAL

__all__ = ["STEP_BACK_GAIN_PER_CYCLE", "STEP_BACK_REACHED", "STEP_BACK_SPEED", "Recovery"]

#: Share of each joint's speed limit a step-back moves at [-], and its feedback gain,
#: as a fraction of the servo rate (as `tracking.GAIN_PER_CYCLE`).
STEP_BACK_SPEED = 0.5
STEP_BACK_GAIN_PER_CYCLE = 0.1
#: A step-back target counts as reached within this joint distance [rad, m].
STEP_BACK_REACHED = 1e-4


class Recovery:
    """The step-back in progress: its target and whether this episode already had one."""

    __slots__ = ("stepped", "target")

    def __init__(self):
        self.target = None  # the joint target (n,) being moved to
        self.stepped = False  # a step-back was made in this critical episode

    def reset(self) -> None:
        """Forget the target and the episode."""
        self.target = None
        self.stepped = False

    def command(self, plan, q, state: int, dt: float, qd_max, qd):
        """Overwrite qd (n,) with the move towards the target; return (target, speed scale).

        `plan(q)` returns the joint target when a new step-back is due. Returns
        (None, None) and leaves qd alone when no step-back is in progress; while one is,
        no joint is frozen (the caller reports none).
        """
        if state != CRITICAL and self.target is None:
            self.stepped = False
        if state == CRITICAL and self.target is None and not self.stepped:
            self.target = plan(q)
            self.target.flags.writeable = False
            self.stepped = True
        target = self.target
        if target is None:
            return None, None
        gap = target - q
        if np.abs(gap).max() <= STEP_BACK_REACHED:
            self.target = None
            return None, None
        cmd = (STEP_BACK_GAIN_PER_CYCLE / dt) * gap
        ratio = float(np.max(np.abs(cmd) / qd_max))
        if ratio > STEP_BACK_SPEED:
            cmd *= STEP_BACK_SPEED / ratio
        qd[:] = cmd
        return target, (min(1.0, STEP_BACK_SPEED / ratio) if ratio > 0 else 1.0)
