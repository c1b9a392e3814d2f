"""Replanning by a small offset: the whole path shifted along the tool's z axis."""

from __future__ import annotations

import numpy as np

from dharm.motion.path import Path
from dharm.motion.replanning.base import Candidate, Problem, Strategy, deviation
from dharm.motion.screening import screen

__all__ = ["Offset", "shifted"]


def shifted(path: Path, shift_tool) -> Path:
    """Return `path` with every pose moved by shift_tool (3,) [m] in its own tool axes."""
    poses = path.poses.copy()
    poses[:, :3, 3] += poses[:, :3, :3] @ shift_tool
    return Path(t=path.t, poses=poses, twists=path.twists, dt=path.dt)


class Offset(Strategy):
    """The path shifted by ±`offset` [m] along the tool z axis (two candidates)."""

    name = "offset"

    def propose(self, problem: Problem) -> list[Candidate]:
        robot, path, offset = problem.robot, problem.path, problem.offset
        out = []
        for sign in (1.0, -1.0):
            p = shifted(path, np.array([0.0, 0.0, sign * offset]))
            # The shifted path starts a little off the arm's tool: screen it from there.
            start = robot.ik(p.poses[0], problem.q0, restarts=0)
            if not start.success:
                continue
            rep = screen(robot, p, start.q, thresholds=problem.thresholds)
            detail = f"{sign * offset * 1e3:+.2g} mm along the tool z axis"
            out.append(Candidate(self.name, detail, p, rep, deviation(p.poses, path.poses)))
        return out
