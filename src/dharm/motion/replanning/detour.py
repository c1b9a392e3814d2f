"""Replanning by a detour: a smooth bump of the tool path along the escape direction."""

from __future__ import annotations

import numpy as np

from dharm.errors import InputError
from dharm.motion.replanning.base import Candidate, Problem, Strategy, deviation, path_from_poses
from dharm.motion.screening import screen
from dharm.singularity.thresholds import WARNING

__all__ = ["Detour"]


class Detour(Strategy):
    """A bump of `detour` [m] over the risky stretch, towards the escape direction at
    the worst sample (`dharm.singularity.escape`); none when nothing is risky."""

    name = "detour"

    def propose(self, problem: Problem) -> list[Candidate]:
        from dharm.singularity.escapes import escape

        robot, path, original, margin = (
            problem.robot,
            problem.path,
            problem.original,
            problem.detour,
        )
        risky = np.flatnonzero(original.states >= WARNING)
        if risky.size == 0:
            return []
        P = np.asarray(original.measures.parallel_index)
        worst = int(risky[np.argmax(P[risky])])
        try:
            esc = escape(robot, path.poses[worst], original.q[worst], margin)
        except InputError:
            return []
        # A smooth bump over the risky stretch (and as long again on either side), zero
        # at its ends.
        half = max(risky[-1] - risky[0], 1)
        a, b = max(0, risky[0] - half), min(len(path) - 1, risky[-1] + half)
        k = np.arange(len(path))
        bump = np.where(
            (k >= a) & (k <= b), 0.5 * (1 - np.cos(2 * np.pi * (k - a) / max(b - a, 1))), 0.0
        )
        poses = path.poses.copy()
        poses[:, :3, 3] += margin * bump[:, None] * esc.direction
        p = path_from_poses(path.t, poses, path.dt)
        rep = screen(robot, p, problem.q0, thresholds=problem.thresholds)
        detail = f"{margin * 1e3:.3g} mm towards {np.round(esc.direction, 3).tolist()}"
        return [Candidate(self.name, detail, p, rep, deviation(poses, path.poses))]
