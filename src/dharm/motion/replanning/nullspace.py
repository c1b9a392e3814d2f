"""Replanning by self-motion: a redundant arm moves in its null space away from the
watched alignments, the tool on the path (`dharm.kernels.nullspace.nullspace_path`)."""

from __future__ import annotations

from dharm.motion.replanning.base import Candidate, Problem, Strategy
from dharm.motion.screening import screen_joints
from dharm.se3 import pose_error
from dharm.singularity.measures import watched_pairs

__all__ = ["Nullspace"]


class Nullspace(Strategy):
    """Self-motion away from the watched alignments (arms with more than 6 joints)."""

    name = "nullspace"

    def unavailable(self, robot) -> str:
        if robot.n > 6:
            return ""
        return f"{robot.name} has {robot.n} joints, no self-motion"

    def propose(self, problem: Problem) -> list[Candidate]:
        import numpy as np

        from dharm.kernels.nullspace import GRADIENT_GAIN, P_ON, SPEED_SHARE, nullspace_path

        robot, path = problem.robot, problem.path
        step_max = SPEED_SHARE * robot.qd_max * path.dt  # the tracker's self-motion budget
        Q, _status = nullspace_path(
            robot.F, robot.joint_codes, np.ascontiguousarray(path.poses), problem.q0,
            robot.qlim, step_max, watched_pairs(robot), P_ON, 1.0, 0.0, GRADIENT_GAIN, 1e-10,
        )  # fmt: skip
        dp, dr = pose_error(robot.fk(Q), path.poses)
        reached = (dp <= 1e-6) & (dr <= 1e-6)
        report = screen_joints(robot, path.t, Q, reached=reached, thresholds=problem.thresholds)
        detail = "self-motion away from the watched alignments"
        return [Candidate(self.name, detail, path, report, float(dp.max()))]
